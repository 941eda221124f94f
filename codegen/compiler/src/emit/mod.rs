//! `codegen::emit`: kernels → readable, formatted Rust source.
//!
//! The path: [`Kernel`]s (symbolic outputs in the [`crate::sym`] DAG) → tokens with `quote`
//! (`function.rs`) → checked by `syn` → formatted by `prettyplease` → section markers turned into
//! `// ---- Link 'name' ----` comments and a header comment block prepended (prettyplease drops
//! comments, so they are added as text afterwards) → checked by `syn` once more.
//!
//! The code is in the style of RobCoGen and wrenfold: straight-line single-assignment scalars
//! (`v123 = v45 * v67;`, declared once per block: `let [v123, …]: [f64; N];`), per-body blocks,
//! a header with operation counts, inputs by `&[f64; N]` and outputs by `&mut [f64; M]`: no
//! allocation, no matrix library, no `std`. Two things are left to the target:
//!
//! - a product that only one addition reads is fused with it: `M::mul_add(a, b, c)`
//!   ([`crate::sym::fused_products`]);
//! - each `sin`/`cos` is computed once; those of the inputs (joint and Euler angles) all at
//!   once, `let (sin, cos) = M::sin_cos_all([q[0], …]);`, the others by `M::sin_cos(x)`
//!   pairs or single `math::sin(x)`.
//!
//! `M` is the instruction set (`math::Isa`) the kernel's body `NAME_body<M>` is compiled for:
//! on x86-64 the public `NAME` calls `NAME_avx2` (the body with `math::Fma`, under
//! `#[target_feature(enable = "avx2,fma")]`) when `math::dispatch::fma()` finds AVX2 and FMA,
//! else the body with `math::Portable` (`a * b + c`, SSE2; fused on aarch64). So the default
//! build runs on any x86-64 CPU and is as fast as an x86-64-v3 build on one with AVX2.
//!
//! A kernel marked [`Kernel::batched`] is also emitted as `NAME_x4` (`batched.rs`): the same
//! statements on 4 lanes, one state each, every value of a lane type `L: math::Lanes`
//! (`math::Avx4` in the AVX2 entry, `math::PortableX4` in the other), arrays of `[f64; 4]`; each
//! lane returns what `NAME` returns for its state, to the bit. The header gives its counts, and
//! `BATCHED` / `batch_fn` list and call the batched forms through slices.
//!
//! `math` is the including module's child (`use super::math;`), which the host crate provides
//! (`aerovdc::robots::math`, that is aerovdc-math): std's or libm's sin, cos, sqrt, abs, its
//! `Isa` (`Baseline`, `Fma`, `Portable`) with `mul_add`, `sin_cos` and `sin_cos_all`, the lane
//! types (`Lanes`, `Avx4`, `PortableX4`), and `dispatch::fma`.
//!
//! A robot file ([`emit_robot`]) is meant to be `include!`d inside `pub mod NAME { … }` of a
//! module that has a `math` child: it holds only items and plain `//` comments.

mod batched;
mod function;
mod indices;
mod literal;

pub use batched::{batched_name, has_batched_form};
pub use function::section_label;
pub use literal::float_text;

use crate::kernel::Kernel;
use crate::model::Model;
use crate::sym::graph::var_info;
use crate::sym::{node, op_counts, Node, OpCounts};
use batched::{batch_dispatcher, batched_tokens};
use function::{kernel_tokens, uses_sign, Sections, SECTION_MARKER};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashSet;
use std::fmt::Write;

/// Why a set of kernels cannot be emitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmitError {
    #[error("kernel `{kernel}`: {what} `{name}` is not a usable Rust identifier")]
    BadIdentifier {
        kernel: String,
        what: &'static str,
        name: String,
    },
    #[error("kernel `{kernel}`: two arguments are named `{name}`")]
    DuplicateArgument { kernel: String, name: String },
    #[error("two kernels are named `{0}`")]
    DuplicateKernel(String),
    #[error("kernel `{kernel}` reads `{group}[{index}]` but has no input named `{group}`")]
    UnknownInput {
        kernel: String,
        group: String,
        index: usize,
    },
    #[error("kernel `{kernel}` reads `{group}[{index}]` but input `{group}` has length {len}")]
    IndexOutOfRange {
        kernel: String,
        group: String,
        index: usize,
        len: usize,
    },
    #[error("kernel `{kernel}` needs the non-finite constant {value} (a division by zero?)")]
    NonFiniteConstant { kernel: String, value: f64 },
    #[error("no kernel named `{name}` (there are: {available})")]
    NoSuchKernel { name: String, available: String },
    #[error("generated code does not parse ({0}); this is a bug of aerovdc-codegen")]
    Syntax(String),
}

/// Names the generated file defines itself, which arguments and kernels must not shadow.
const RESERVED: &[&str] = &[
    "sign",
    "math",
    "f64",
    "NAME",
    "SOURCE",
    "N_ARM",
    "N_ROTORS",
    "N_DOF",
    "N_JOINTS",
    "JOINT_NAMES",
    "KERNELS",
    "run_kernel",
    "BATCHED",
    "BatchFn",
    "batch_fn",
    "run_by_name",
    SECTION_MARKER,
];

fn is_identifier(s: &str) -> bool {
    syn::parse_str::<syn::Ident>(s).is_ok() && !RESERVED.contains(&s) && !is_node_name(s)
}

/// `v` followed by digits: the names of scheduled nodes.
fn is_node_name(s: &str) -> bool {
    s.len() > 1 && s.starts_with('v') && s[1..].bytes().all(|b| b.is_ascii_digit())
}

/// Checks that a kernel can be emitted as valid Rust: identifiers, inputs read within bounds,
/// finite constants.
pub fn check_kernel(kernel: &Kernel) -> Result<(), EmitError> {
    kernel.with_graph(|| check_in_graph(kernel))
}

fn check_in_graph(kernel: &Kernel) -> Result<(), EmitError> {
    let bad = |what: &'static str, name: &str| EmitError::BadIdentifier {
        kernel: kernel.name.clone(),
        what,
        name: name.to_string(),
    };
    if !is_identifier(&kernel.name) {
        return Err(bad("the function name", &kernel.name));
    }
    let mut seen = HashSet::new();
    let names = kernel.inputs.iter().map(|i| ("input", &i.name));
    for (what, name) in names.chain(kernel.outputs.iter().map(|o| ("output", &o.name))) {
        if !is_identifier(name) {
            return Err(bad(what, name));
        }
        if !seen.insert(name.as_str()) {
            return Err(EmitError::DuplicateArgument {
                kernel: kernel.name.clone(),
                name: name.clone(),
            });
        }
    }
    // Every node the outputs reach (a superset of what is emitted).
    let mut stack = kernel.all_outputs();
    let mut seen_nodes = HashSet::new();
    while let Some(e) = stack.pop() {
        if !seen_nodes.insert(e) {
            continue;
        }
        let n = node(e);
        stack.extend(crate::sym::eval::children(&n));
        match n {
            Node::Const(bits) if !f64::from_bits(bits).is_finite() => {
                return Err(EmitError::NonFiniteConstant {
                    kernel: kernel.name.clone(),
                    value: f64::from_bits(bits),
                })
            }
            Node::Var(k) => {
                let v = var_info(k);
                match kernel.inputs.iter().find(|i| i.name == v.group) {
                    None => {
                        return Err(EmitError::UnknownInput {
                            kernel: kernel.name.clone(),
                            group: v.group,
                            index: v.index,
                        })
                    }
                    Some(i) if v.index >= i.len => {
                        return Err(EmitError::IndexOutOfRange {
                            kernel: kernel.name.clone(),
                            group: v.group,
                            index: v.index,
                            len: i.len,
                        })
                    }
                    Some(_) => {}
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// The functions of one kernel (and of its batched form `NAME_x4`, if it has one), as tokens.
/// Section markers (`__aerovdc_section!(K);`) are left in; [`emit_kernel_source`] and
/// [`emit_robot`] turn them into comments. The kernel should pass [`check_kernel`]; otherwise
/// the tokens may not compile.
pub fn emit_kernel(kernel: &Kernel) -> TokenStream {
    kernel.with_graph(|| {
        let mut sections = Sections::default();
        let mut tokens = kernel_tokens(kernel, &mut sections);
        tokens.extend(batched_tokens(kernel, &mut sections));
        tokens
    })
}

/// What a robot file needs of one kernel, computed inside the kernel's graph.
struct Emitted {
    tokens: TokenStream,
    counts: OpCounts,
    uses_sign: bool,
}

fn emit_in_graph(kernel: &Kernel, sections: &mut Sections) -> Result<Emitted, EmitError> {
    kernel.with_graph(|| {
        check_in_graph(kernel)?;
        let mut tokens = kernel_tokens(kernel, sections);
        tokens.extend(batched_tokens(kernel, sections));
        Ok(Emitted {
            tokens,
            counts: op_counts(&kernel.all_outputs()) * kernel.repeat,
            uses_sign: uses_sign(kernel),
        })
    })
}

/// The private `sign` helper the kernels call for `Node::Sign` (no `std` needed).
fn sign_helper() -> TokenStream {
    quote! {
        /// sgn(x): −1, 0 or +1 (0 for ±0 and NaN).
        #[allow(clippy::all, unused)]
        #[inline(always)]
        fn sign(x: f64) -> f64 {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        }
    }
}

/// `fn w(inputs: &[&[E]], outputs: &mut [&mut [E]]) -> bool`: kernel `k`'s function `f` behind
/// slices of elements `E` (`f64`, or `[f64; 4]` for the batched forms), false when a count or a
/// length does not match.
pub(crate) fn slice_wrapper(
    k: &Kernel,
    f: proc_macro2::Ident,
    w: proc_macro2::Ident,
    elem: TokenStream,
) -> TokenStream {
    let ins: Vec<_> = k
        .inputs
        .iter()
        .map(|i| format_ident!("in_{}", i.name))
        .collect();
    let outs: Vec<_> = k
        .outputs
        .iter()
        .map(|o| format_ident!("out_{}", o.name))
        .collect();
    quote! {
        #[allow(clippy::all, unused)]
        fn #w(inputs: &[&[#elem]], outputs: &mut [&mut [#elem]]) -> bool {
            let [#(#ins),*] = inputs else { return false };
            let [#(#outs),*] = outputs else { return false };
            #(let Ok(#ins) = (*#ins).try_into() else { return false };)*
            #(let Ok(#outs) = (&mut **#outs).try_into() else { return false };)*
            #f(#(#ins,)* #(#outs),*);
            true
        }
    }
}

/// `run_kernel(name, inputs, outputs)`: calls a kernel by name on slices (for tests and
/// benchmarks that go over every kernel; flight code calls the functions directly).
fn dispatcher(kernels: &[Kernel]) -> TokenStream {
    let wrappers = kernels.iter().map(|k| {
        slice_wrapper(
            k,
            format_ident!("{}", k.name),
            format_ident!("slices_{}", k.name),
            quote!(f64),
        )
    });
    let arms = kernels.iter().map(|k| {
        let name = &k.name;
        let w = format_ident!("slices_{}", k.name);
        quote! { #name => Some(#w as KernelFn), }
    });
    let signatures = kernels.iter().map(|k| {
        let name = &k.name;
        let ins = k
            .inputs
            .iter()
            .map(|i| Literal::usize_unsuffixed(i.len * k.repeat));
        let outs = k
            .outputs
            .iter()
            .map(|o| Literal::usize_unsuffixed(o.exprs.len() * k.repeat));
        quote! { (#name, &[#(#ins),*], &[#(#outs),*]), }
    });
    quote! {
        /// A kernel called through slices: inputs and outputs in the order of its arguments.
        /// False when a slice count or length does not match.
        pub type KernelFn = fn(&[&[f64]], &mut [&mut [f64]]) -> bool;

        /// Every kernel's name with the lengths of its input and output arrays.
        pub const SIGNATURES: &[(&str, &[usize], &[usize])] = &[#(#signatures)*];

        #(#wrappers)*

        /// The kernel called `name` behind the uniform slice interface, for tests and
        /// benchmarks that go over every kernel; flight code calls the functions directly.
        pub fn kernel_fn(name: &str) -> Option<KernelFn> {
            match name {
                #(#arms)*
                _ => None,
            }
        }

        /// Runs the kernel called `name` on slices. False when there is no such kernel or a
        /// slice count or length does not match.
        pub fn run_kernel(name: &str, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> bool {
            kernel_fn(name).is_some_and(|f| f(inputs, outputs))
        }
    }
}

/// Parses, formats, and replaces each section marker and the declaration after it by a comment
/// and a compact declaration (prettyplease would put one name per line).
fn format(tokens: TokenStream, sections: &Sections) -> Result<String, EmitError> {
    let file = syn::parse2::<syn::File>(tokens).map_err(|e| EmitError::Syntax(e.to_string()))?;
    let text = prettyplease::unparse(&file);
    let prefix = format!("{SECTION_MARKER}!(");
    let mut out = String::with_capacity(text.len() + 64 * sections.blocks.len());
    let mut previous_opens_block = false;
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let trimmed = line.trim_start();
        let marker = trimmed
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(");"))
            .and_then(|k| k.parse::<usize>().ok());
        let Some(k) = marker else {
            out.push_str(line);
            out.push('\n');
            previous_opens_block = line.ends_with('{');
            continue;
        };
        let indent = &line[..line.len() - trimmed.len()];
        let block = &sections.blocks[k];
        if block.plain {
            let _ = writeln!(out, "{indent}// {}", block.label.replace(['\n', '\r'], " "));
            previous_opens_block = false;
            continue;
        }
        if !previous_opens_block {
            out.push('\n');
        }
        let label = block.label.replace(['\n', '\r'], " ");
        let _ = writeln!(out, "{indent}// ---- {label} ----");
        previous_opens_block = false;
        if block.names.is_empty() {
            continue;
        }
        // Skip prettyplease's declaration (one or several lines, ending in `: [f64; N];`, or
        // `: [L; N];` in a batched body).
        let end = format!("]: [{}; {}];", block.ty, block.names.len());
        for l in lines.by_ref() {
            if l.ends_with(&end) {
                break;
            }
        }
        out.push_str(&declaration(indent, &block.names, block.ty));
    }
    syn::parse_file(&out).map_err(|e| EmitError::Syntax(e.to_string()))?;
    Ok(out)
}

/// `let [v1, v2, …]: [f64; N];` (`ty` for `f64`), on one line if it fits in 100 columns, else
/// wrapped.
fn declaration(indent: &str, names: &[String], ty: &str) -> String {
    let one_line = format!(
        "{indent}let [{}]: [{ty}; {}];\n",
        names.join(", "),
        names.len()
    );
    if one_line.len() <= 101 {
        return one_line;
    }
    let mut s = format!("{indent}let [\n");
    for line in function::wrap(&names.join(", "), 96 - indent.len()) {
        let _ = writeln!(s, "{indent}    {line}");
    }
    let _ = writeln!(s, "{indent}]: [{ty}; {}];", names.len());
    s
}

/// One kernel as formatted source: its function (with section comments) and, if it needs it,
/// the `sign` helper. What `aerovdc gen --kernel NAME` prints.
pub fn emit_kernel_source(kernel: &Kernel) -> Result<String, EmitError> {
    let mut sections = Sections::default();
    let e = emit_in_graph(kernel, &mut sections)?;
    let mut tokens = e.tokens;
    if e.uses_sign {
        tokens.extend(sign_helper());
    }
    let mut s = String::new();
    let _ = writeln!(s, "// Kernel `{}`: {}", kernel.name, e.counts);
    if let Some(note) = e.counts.fused_note() {
        let _ = writeln!(s, "// ({note})");
    }
    if has_batched_form(kernel) {
        let _ = writeln!(s, "// {}", batched_line(kernel, e.counts));
    }
    s.push('\n');
    s.push_str(&format(tokens, &sections)?);
    Ok(s)
}

/// The operation counts of a kernel's emitted code.
pub fn kernel_counts(kernel: &Kernel) -> OpCounts {
    kernel.with_graph(|| op_counts(&kernel.all_outputs())) * kernel.repeat
}

/// The header's line on a kernel's batched form: its op count per call and per state.
fn batched_line(kernel: &Kernel, counts: OpCounts) -> String {
    let total = counts.total();
    format!(
        "Batched form `{}`: 4 states per call, these {total} ops on 4 lanes each ({} lane ops; \
         per state {} vector ops with AVX2, {} with SSE2)",
        batched_name(kernel),
        4 * total,
        total.div_ceil(4),
        total.div_ceil(2)
    )
}

/// The header comment block of a robot file.
fn header(model: &Model, kernels: &[(&Kernel, OpCounts)]) -> String {
    let mut h = String::new();
    let source = &model.source;
    let _ = writeln!(
        h,
        "// Generated by aerovdc-codegen from {source} — do not edit."
    );
    let _ = writeln!(h, "//");
    let _ = writeln!(h, "// Robot: {}", model.name);
    let _ = writeln!(
        h,
        "// n = {} arm joints, m = {} rotors, N_d = 6 + n + m = {} degrees of freedom",
        model.n_arm(),
        model.n_rotors(),
        model.n_dof()
    );
    let joints: Vec<&str> = model.joint_names().collect();
    for line in function::wrap(&format!("Joints: {}", joints.join(", ")), 96) {
        let _ = writeln!(h, "// {line}");
    }
    let _ = writeln!(h, "//");
    let _ = writeln!(h, "// Kernels:");
    let mut total = OpCounts::default();
    for &(k, counts) in kernels {
        total += counts;
        let _ = writeln!(h, "//");
        if k.repeat > 1 {
            let _ = writeln!(h, "// - {} (loop form: {} slots)", k.name, k.repeat);
        } else {
            let _ = writeln!(h, "// - {}", k.name);
        }
        for line in function::wrap(&counts.to_string(), 92) {
            let _ = writeln!(h, "//     {line}");
        }
        if let Some(note) = counts.fused_note() {
            let _ = writeln!(h, "//     ({note})");
        }
        if has_batched_form(k) {
            for line in function::wrap(&batched_line(k, counts), 92) {
                let _ = writeln!(h, "//     {line}");
            }
        }
        for line in function::wrap(&k.doc, 92) {
            let _ = writeln!(h, "//     {line}");
        }
    }
    let _ = writeln!(h, "//");
    for line in function::wrap(&format!("All kernels: {total}"), 96) {
        let _ = writeln!(h, "// {line}");
    }
    // Lines holding only `//` and spaces are trimmed so the file has no trailing whitespace.
    h.lines().map(|l| l.trim_end().to_string() + "\n").collect()
}

/// The complete source of one robot's generated module: header comment, constants, one
/// function per kernel, helpers. Meant to be `include!`d inside `pub mod NAME { … }`, whose
/// parent provides `math` (`use super::math;`); see [`emit_robot_with`] for another path.
pub fn emit_robot(model: &Model, kernels: &[Kernel]) -> Result<String, EmitError> {
    emit_robot_with(model, kernels, "super::math")
}

/// [`emit_robot`] with the math functions taken from `math_path` (a Rust path, e.g.
/// `aerovdc_math`, the no_std crate of those functions).
pub fn emit_robot_with(
    model: &Model,
    kernels: &[Kernel],
    math_path: &str,
) -> Result<String, EmitError> {
    let math_path: syn::Path = syn::parse_str(math_path)
        .map_err(|e| EmitError::Syntax(format!("math path `{math_path}`: {e}")))?;
    let mut names = HashSet::new();
    let mut sections = Sections::default();
    let mut emitted = Vec::new();
    for k in kernels {
        if !names.insert(k.name.as_str()) {
            return Err(EmitError::DuplicateKernel(k.name.clone()));
        }
        emitted.push(emit_in_graph(k, &mut sections)?);
    }
    // Each kernel also defines NAME_body, NAME_avx2, (loop form) NAME_slot and (batched)
    // NAME_x4, NAME_x4_avx2, NAME_x4_body.
    for k in kernels {
        for suffix in ["_body", "_avx2", "_slot", "_x4", "_x4_avx2", "_x4_body"] {
            let helper = format!("{}{suffix}", k.name);
            if names.contains(helper.as_str()) {
                return Err(EmitError::DuplicateKernel(helper));
            }
        }
    }
    let name = &model.name;
    let source = model.source.clone();
    let [n, m, nd] =
        [model.n_arm(), model.n_rotors(), model.n_dof()].map(Literal::usize_unsuffixed);
    let joints: Vec<&str> = model.joint_names().collect();
    let cost_items = kernels.iter().zip(&emitted).map(|(k, e)| {
        let (k, c) = (&k.name, Literal::usize_unsuffixed(e.counts.total()));
        quote!((#k, #c))
    });
    let mut tokens = quote! {
        #[allow(unused_imports)]
        use #math_path as math;
        /// URDF `<robot name>`.
        pub const NAME: &str = #name;
        /// The URDF file these kernels were generated from.
        pub const SOURCE: &str = #source;
        /// n: number of arm joints.
        pub const N_ARM: usize = #n;
        /// m: number of rotors.
        pub const N_ROTORS: usize = #m;
        /// N_d = 6 + n + m degrees of freedom (§3.1.2).
        pub const N_DOF: usize = #nd;
        /// n + m movable joints.
        pub const N_JOINTS: usize = N_ARM + N_ROTORS;
        /// The movable joints: arm joints in chain order, then rotor joints.
        pub const JOINT_NAMES: [&str; N_JOINTS] = [#(#joints),*];
        /// Each kernel and its total operation count.
        pub const KERNELS: &[(&str, usize)] = &[#(#cost_items),*];
    };
    tokens.extend(indices::index_constants(model));
    for e in &emitted {
        tokens.extend(e.tokens.clone());
    }
    tokens.extend(dispatcher(kernels));
    tokens.extend(batch_dispatcher(kernels));
    if emitted.iter().any(|e| e.uses_sign) {
        tokens.extend(sign_helper());
    }
    let body = format(tokens, &sections)?;
    let counted: Vec<(&Kernel, OpCounts)> = kernels
        .iter()
        .zip(emitted.iter().map(|e| e.counts))
        .collect();
    let text = header(model, &counted) + "\n" + &body;
    syn::parse_file(&text).map_err(|e| EmitError::Syntax(e.to_string()))?;
    Ok(text)
}

/// Whether `name` (a URDF file stem) can name a robot module: a Rust identifier, not a
/// keyword, not `ALL`.
pub fn is_module_name(name: &str) -> bool {
    name != "ALL" && syn::parse_str::<syn::Ident>(name).is_ok()
}

/// The index of the generated robots, included by the root crate's `src/robots.rs`:
/// `pub mod NAME { include!(…/robots/NAME.rs) }` for each name, and `pub const ALL`.
/// `names` must pass [`is_module_name`]; each `NAME.rs` sits in `$OUT_DIR/aerovdc/`.
pub fn emit_index(names: &[&str]) -> String {
    let mut s =
        String::from("// Generated by aerovdc's build.rs from robots/*.urdf — do not edit.\n\n");
    for name in names {
        let _ = writeln!(
            s,
            "/// The generated kernels of `robots/{name}.urdf` (see the header of the file).\n\
             pub mod {name} {{\n    \
             include!(concat!(env!(\"OUT_DIR\"), \"/aerovdc/{name}.rs\"));\n\n    \
             /// This robot behind the `Robot` trait of the runtime.\n    \
             #[derive(Clone, Copy, Debug, Default)]\n    \
             pub struct Robot;\n}}\nimpl_robot!({name});\n"
        );
    }
    let list: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
    let _ = writeln!(
        s,
        "/// The module name (URDF file stem) of every generated robot, sorted.\n\
         pub const ALL: &[&str] = &[{}];\n",
        list.join(", ")
    );
    s.push_str(
        "/// Every generated robot's sizes and kernels, sorted by name (see [`RobotInfo`]).\n\
         pub const ROBOTS: &[RobotInfo] = &[\n",
    );
    for name in names {
        let _ = writeln!(
            s,
            "    RobotInfo {{\n        name: {name}::NAME,\n        module: {name:?},\n        \
             source: {name}::SOURCE,\n        n_arm: {name}::N_ARM,\n        \
             n_rotors: {name}::N_ROTORS,\n        n_dof: {name}::N_DOF,\n        \
             joint_names: &{name}::JOINT_NAMES,\n        kernels: {name}::KERNELS,\n        \
             signatures: {name}::SIGNATURES,\n        kernel_fn: {name}::kernel_fn,\n        \
             batched: {name}::BATCHED,\n        batch_fn: {name}::batch_fn,\n        \
             urdf: include_str!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/robots/{name}.urdf\")),\n    }},"
        );
    }
    s.push_str("];\n\n");
    s.push_str(
        "/// Calls the generic function `$f::<NAME::Robot, {NAME::N_JOINTS}, {NAME::N_DOF}>(args)`\n\
         /// for the generated robot whose module is `$module` (a `&str`): `Some(result)`, or `None`\n\
         /// for an unknown module. Code that needs a robot's const sizes picks it at run time so\n\
         /// (crate-internal: `#[macro_use] mod robots` in lib.rs).\n\
         macro_rules! with_robot {\n    \
         ($module:expr, $f:ident $(, $arg:expr)* $(,)?) => {\n        \
         match $module {\n",
    );
    for name in names {
        let _ = writeln!(
            s,
            "            {name:?} => Some($f::<$crate::robots::{name}::Robot, \
             {{ $crate::robots::{name}::N_JOINTS }}, {{ $crate::robots::{name}::N_DOF }}>($($arg),*)),"
        );
    }
    s.push_str("            _ => None,\n        }\n    };\n}\n");
    s
}

#[cfg(test)]
mod tests;
