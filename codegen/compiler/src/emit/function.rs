//! One kernel → one straight-line Rust function (tokens).
//!
//! Every scheduled node becomes one assignment `vID = …;` with operands that are other `vID`s,
//! inputs `group[index]` or literals; outputs are stored at the end. The nodes come in blocks
//! of one section label (one body, say); each block opens with a marker statement
//! `__aerovdc_section!(K);`, that [`super::format`] turns into a comment, and one declaration
//! of the block's values, `let [v12, v13, …]: [f64; N];`, each assigned exactly once below.
//!
//! Why not `let v12: f64 = …;` per value: every `let` opens a debug scope nested in the
//! previous one, and for kernels of thousands of values LLVM's DWARF writer recurses that deep
//! and overflows rustc's stack (SIGSEGV at `-C debuginfo` ≥ line tables). One `let` per block
//! keeps the nesting at the number of blocks. The optimised code is the same: the array
//! pattern binds separate scalars, no array is ever built.

use super::literal;
use crate::kernel::Kernel;
use crate::sym::count::add_operands;
use crate::sym::graph::{var_info, GRAPH};
use crate::sym::{as_const, fused_products, node, op_counts, schedule, Expr, Node};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::{HashMap, HashSet};

/// Name of the marker macro that stands for a section comment until formatting is done.
pub const SECTION_MARKER: &str = "__aerovdc_section";

/// What the statements compute on: one `f64` per value (the kernel `NAME`), or 4 lanes of the
/// body's lane type `L: math::Lanes` per value (the batched form `NAME_x4`, whose arrays hold
/// `[f64; 4]` per element; `super::batched`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    Scalar,
    X4,
}

impl Form {
    /// The type of a value, as written in the declarations.
    pub fn value_type(self) -> &'static str {
        match self {
            Form::Scalar => "f64",
            Form::X4 => "L",
        }
    }
}

/// One block of emitted statements: its label and the values it declares (of type `ty`); or,
/// if `plain`, a comment line of its own (`// label`, no values).
pub struct Section {
    pub label: String,
    pub names: Vec<String>,
    pub ty: &'static str,
    pub plain: bool,
}

/// The blocks met while emitting, indexed by the marker's argument.
#[derive(Default)]
pub struct Sections {
    pub blocks: Vec<Section>,
}

impl Sections {
    /// The marker of a block, followed by the declaration of its values (if any).
    fn open(&mut self, label: String, values: &[Expr], form: Form) -> TokenStream {
        let k = Literal::usize_unsuffixed(self.blocks.len());
        let names: Vec<_> = values.iter().map(|&e| name(e)).collect();
        self.blocks.push(Section {
            label,
            names: names.iter().map(|n| n.to_string()).collect(),
            ty: form.value_type(),
            plain: false,
        });
        let mac = format_ident!("{}", SECTION_MARKER);
        if names.is_empty() {
            return quote!(#mac!(#k););
        }
        let len = Literal::usize_unsuffixed(names.len());
        let ty = format_ident!("{}", form.value_type());
        quote! {
            #mac!(#k);
            let [#(#names),*]: [#ty; #len];
        }
    }

    /// A marker that becomes the comment line `// text`.
    pub(super) fn comment(&mut self, text: &str) -> TokenStream {
        let k = Literal::usize_unsuffixed(self.blocks.len());
        self.blocks.push(Section {
            label: text.to_string(),
            names: Vec::new(),
            ty: "f64",
            plain: true,
        });
        let mac = format_ident!("{}", SECTION_MARKER);
        quote!(#mac!(#k);)
    }
}

/// The section label of a node: the label current when it was created (`""` if none).
pub fn section_label(e: Expr) -> String {
    GRAPH.with(|g| {
        let g = g.borrow();
        g.sections[g.section_of[e.id()] as usize].clone()
    })
}

/// The name of a scheduled node.
fn name(e: Expr) -> proc_macro2::Ident {
    format_ident!("v{}", e.id())
}

/// An input element as an array element: `q[3]` (an `f64`, or the `[f64; 4]` of its lanes).
fn element(k: u32) -> TokenStream {
    let v = var_info(k);
    let group = format_ident!("{}", v.group);
    let index = Literal::usize_unsuffixed(v.index);
    quote!(#group[#index])
}

/// An operand: an input element, a literal or a scheduled node. In the batched form a value
/// of `L`: `L::load(q[3])`, `L::splat(2.5)`.
fn atom(e: Expr, form: Form) -> TokenStream {
    match (node(e), form) {
        (Node::Const(bits), Form::Scalar) => literal::float(f64::from_bits(bits)),
        (Node::Const(bits), Form::X4) => {
            let c = literal::float(f64::from_bits(bits));
            quote!(L::splat(#c))
        }
        (Node::Var(k), Form::Scalar) => element(k),
        (Node::Var(k), Form::X4) => {
            let x = element(k);
            quote!(L::load(#x))
        }
        _ => {
            let n = name(e);
            quote!(#n)
        }
    }
}

/// The right operand of `+ - * /`: [`atom`], except that a constant stays a literal in the
/// batched form too (`v3 * 2.5`: the lane types take an `f64` on the right).
fn right(e: Expr, form: Form) -> TokenStream {
    match as_const(e) {
        Some(c) => literal::float(c),
        None => atom(e, form),
    }
}

/// The negation of an operand: `-v3`, or the negated literal.
fn negated(e: Expr, form: Form) -> TokenStream {
    match (as_const(e), form) {
        (Some(c), Form::Scalar) => literal::float(-c),
        (Some(c), Form::X4) => {
            let c = literal::float(-c);
            quote!(L::splat(#c))
        }
        (None, _) => {
            let a = atom(e, form);
            quote!(-#a)
        }
    }
}

/// `x ± y` as one multiply-add of the body's instruction set `M` (fused with aerovdc-math's
/// `Fma`, `a * b + c` with its `Baseline`), where `m` (one of x, y) is a product `a·b` that
/// only this addition reads: `mul_add(a, b, z)`, `mul_add(-a, b, x)` for `x − a·b`, and
/// `mul_add(a, b, -y)` for `a·b − y`. In the batched form `L::mul_add` of the lanes.
fn multiply_add(x: Expr, y: Expr, sub: bool, m: Expr, form: Form) -> TokenStream {
    let Node::Mul(a, b) = node(m) else {
        unreachable!("fused_products pairs additions with products only")
    };
    let (first, addend) = match (m == y, sub) {
        (true, false) => (atom(a, form), atom(x, form)),
        (true, true) => (negated(a, form), atom(x, form)),
        (false, false) => (atom(a, form), atom(y, form)),
        (false, true) => (atom(a, form), negated(y, form)),
    };
    let b = atom(b, form);
    match form {
        Form::Scalar => quote!(M::mul_add(#first, #b, #addend)),
        Form::X4 => quote!(L::mul_add(#first, #b, #addend)),
    }
}

/// The right-hand side of a scheduled node; `fused` is [`fused_products`]'s map. The batched
/// form computes the same operations on lanes: a constant factor goes to the right of a
/// product (`v3 * 2.5`, exactly `2.5 * v3`), sin, cos and sgn go lane by lane (`L::map`).
fn value(e: Expr, fused: &HashMap<Expr, Expr>, form: Form) -> TokenStream {
    let atom = |e| atom(e, form);
    let right = |e| right(e, form);
    // `f(a)` of a scalar function: `L::map(a, f)` lane by lane, or `L::g(a)` if the lanes
    // have it as vector instructions.
    let unary = |f: TokenStream, vector: Option<TokenStream>, a: Expr| {
        let a = atom(a);
        match (form, vector) {
            (Form::Scalar, _) => quote!(#f(#a)),
            (Form::X4, Some(g)) => quote!(L::#g(#a)),
            (Form::X4, None) => quote!(L::map(#a, #f)),
        }
    };
    match node(e) {
        Node::Add(a, b) => {
            let (x, y, sub) = add_operands(a, b);
            if let Some(&m) = fused.get(&e) {
                return multiply_add(x, y, sub, m, form);
            }
            // A constant goes last: `v3 + 1.5`, and `v3 - 1.5` for a negative one.
            let (x, y) = if as_const(x).is_some() && !sub {
                (y, x)
            } else {
                (x, y)
            };
            match as_const(y) {
                Some(c) if c.is_finite() && c < 0.0 => {
                    let (x, lit) = (atom(x), literal::positive(-c));
                    if sub {
                        quote!(#x + #lit)
                    } else {
                        quote!(#x - #lit)
                    }
                }
                _ => {
                    let (x, y) = (atom(x), right(y));
                    if sub {
                        quote!(#x - #y)
                    } else {
                        quote!(#x + #y)
                    }
                }
            }
        }
        Node::Mul(a, b) => {
            let (a, b) = match form {
                Form::X4 if as_const(a).is_some() && as_const(b).is_none() => (b, a),
                _ => (a, b),
            };
            let (a, b) = (atom(a), right(b));
            quote!(#a * #b)
        }
        Node::Div(a, b) => {
            let (a, b) = (atom(a), right(b));
            quote!(#a / #b)
        }
        Node::Neg(a) => {
            let a = atom(a);
            quote!(-#a)
        }
        Node::Sin(a) => unary(quote!(math::sin), None, a),
        Node::Cos(a) => unary(quote!(math::cos), None, a),
        Node::Sqrt(a) => unary(quote!(math::sqrt), Some(quote!(sqrt)), a),
        Node::Abs(a) => unary(quote!(math::abs), Some(quote!(abs)), a),
        Node::Sign(a) => unary(quote!(sign), None, a),
        Node::Const(_) | Node::Var(_) => atom(e),
    }
}

/// Moves the cos of every argument whose sin is also scheduled (or the other way round) to
/// right after the first of the two, so both come from one `M::sin_cos` call. The move is
/// safe: the only operand of either precedes both. Returns the new order and, for each paired
/// node, its partner and whether it is the first (the one that emits the call).
fn pair_sin_cos(scheduled: Vec<Expr>) -> (Vec<Expr>, HashMap<Expr, (Expr, bool)>) {
    let mut by_arg: HashMap<Expr, (Option<Expr>, Option<Expr>)> = HashMap::new();
    for &e in &scheduled {
        match node(e) {
            Node::Sin(a) => by_arg.entry(a).or_default().0 = Some(e),
            Node::Cos(a) => by_arg.entry(a).or_default().1 = Some(e),
            _ => {}
        }
    }
    let mut partner = HashMap::new();
    for (s, c) in by_arg.into_values() {
        if let (Some(s), Some(c)) = (s, c) {
            let (first, second) = if s < c { (s, c) } else { (c, s) };
            partner.insert(first, (second, true));
            partner.insert(second, (first, false));
        }
    }
    let mut order = Vec::with_capacity(scheduled.len());
    for &e in &scheduled {
        match partner.get(&e) {
            Some(&(_, false)) => {}
            Some(&(second, true)) => {
                order.push(e);
                order.push(second);
            }
            None => order.push(e),
        }
    }
    (order, partner)
}

/// The sin and cos nodes whose argument is an input or a constant (a joint angle, say), when
/// there are at least two such arguments: they are all computed up front by one
/// `M::sin_cos_all` call, whose branch-free part the compiler vectorises. Returns the
/// arguments in order of first use, and each such node's slot among them with whether it is
/// the sin.
fn batched_trig(scheduled: &[Expr]) -> (Vec<Expr>, HashMap<Expr, (usize, bool)>) {
    let mut args: Vec<Expr> = Vec::new();
    let mut slot = HashMap::new();
    for &e in scheduled {
        let (a, is_sin) = match node(e) {
            Node::Sin(a) => (a, true),
            Node::Cos(a) => (a, false),
            _ => continue,
        };
        if !matches!(node(a), Node::Var(_) | Node::Const(_)) {
            continue;
        }
        let k = args.iter().position(|&x| x == a).unwrap_or_else(|| {
            args.push(a);
            args.len() - 1
        });
        slot.insert(e, (k, is_sin));
    }
    if args.len() < 2 {
        return (Vec::new(), HashMap::new());
    }
    (args, slot)
}

/// The block of [`batched_trig`]'s nodes, which it takes out of `scheduled`: one
/// `M::sin_cos_all` call over the angles, padded with zeros to whole 4-lane vectors (AVX2; a
/// lane costs less than a scalar remainder; two SSE2 vectors each on the baseline path), then
/// each node's element. Empty when there is no batch. The batched form passes the `[f64; 4]`
/// of each angle to `L::sin_cos_all` (whole vectors already, no padding) and loads each
/// node's lanes.
fn batched_trig_tokens(
    scheduled: &mut Vec<Expr>,
    sections: &mut Sections,
    form: Form,
) -> TokenStream {
    let (angles, trig) = batched_trig(scheduled);
    let mut body = TokenStream::new();
    if angles.is_empty() {
        return body;
    }
    let mut batched: Vec<Expr> = scheduled
        .iter()
        .copied()
        .filter(|e| trig.contains_key(e))
        .collect();
    batched.sort_by_key(|e| trig[e]);
    body.extend(sections.open(
        "Sin and cos of every input angle, in one vectorised call".to_string(),
        &batched,
        form,
    ));
    match form {
        Form::Scalar => {
            let padded = angles.len().next_multiple_of(4);
            let n = Literal::usize_unsuffixed(padded);
            let zeros = (angles.len()..padded).map(|_| literal::float(0.0));
            let args = angles.iter().map(|&a| atom(a, form)).chain(zeros);
            body.extend(
                quote!(let (sin, cos): ([f64; #n], [f64; #n]) = M::sin_cos_all([#(#args),*]);),
            );
        }
        Form::X4 => {
            let n = Literal::usize_unsuffixed(angles.len());
            let args = angles.iter().map(|&a| match node(a) {
                Node::Var(k) => element(k),
                _ => {
                    let c = atom(a, Form::Scalar);
                    quote!([#c; 4])
                }
            });
            body.extend(quote! {
                let (sin, cos): ([[f64; 4]; #n], [[f64; 4]; #n]) = L::sin_cos_all([#(#args),*]);
            });
        }
    }
    for e in batched {
        let (k, is_sin) = trig[&e];
        let (v, k) = (name(e), Literal::usize_unsuffixed(k));
        let src = if is_sin { quote!(sin) } else { quote!(cos) };
        match form {
            Form::Scalar => body.extend(quote!(#v = #src[#k];)),
            Form::X4 => body.extend(quote!(#v = L::load(#src[#k]);)),
        }
    }
    scheduled.retain(|e| !trig.contains_key(e));
    body
}

/// Wraps each line of `text` at spaces to at most `width` characters (a longer word stays
/// whole). Continuation lines keep the indent, plus two for a `- ` list item.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut out = Vec::new();
    for line in text.lines() {
        let body = line.trim_start();
        let indent = line.len() - body.len();
        let hang = indent + if body.starts_with("- ") { 2 } else { 0 };
        let mut current = line[..indent].to_string();
        let mut has_word = false;
        for word in body.split(' ').filter(|w| !w.is_empty()) {
            if has_word && current.chars().count() + 1 + word.chars().count() > width {
                out.push(std::mem::replace(&mut current, " ".repeat(hang)));
                has_word = false;
            }
            if has_word {
                current.push(' ');
            }
            current.push_str(word);
            has_word = true;
        }
        out.push(if has_word { current } else { String::new() });
    }
    out
}

/// `#[doc = " line"]` attributes, one per line of `text` (wrapped at 96 columns), so they
/// print as `///` comments.
pub fn doc_lines(text: &str) -> TokenStream {
    let mut out = TokenStream::new();
    for line in wrap(text, 96) {
        let line = if line.is_empty() {
            String::new()
        } else {
            format!(" {line}")
        };
        out.extend(quote!(#[doc = #line]));
    }
    out
}

/// Whether a kernel's code calls the `sign` helper.
pub fn uses_sign(kernel: &Kernel) -> bool {
    schedule(&kernel.all_outputs())
        .into_iter()
        .any(|e| matches!(node(e), Node::Sign(_)))
}

/// The doc comment of a kernel's function: its doc, arguments and cost.
pub fn doc_text(kernel: &Kernel) -> String {
    let r = kernel.repeat;
    let mut s = kernel.doc.trim_end().to_string();
    s.push_str("\n\n# Arguments\n\n");
    for i in &kernel.inputs {
        s.push_str(&format!("- `{}` ({}): {}\n", i.name, i.len * r, i.doc));
    }
    for o in &kernel.outputs {
        s.push_str(&format!(
            "- `{}` ({}, written): {}\n",
            o.name,
            o.exprs.len() * r,
            o.doc
        ));
    }
    let counts = op_counts(&kernel.all_outputs());
    if r > 1 {
        s.push_str(&format!(
            "\n# Cost\n\n{r} slots of: {counts}\n\nLoop form: one slot's code, run {r} times.\n"
        ));
    } else {
        s.push_str(&format!("\n# Cost\n\n{counts}\n"));
    }
    s
}

/// The statements of a kernel's body in `form`: every scheduled node once, in blocks of one
/// section label, then the stores of the outputs.
pub fn statements(kernel: &Kernel, sections: &mut Sections, form: Form) -> TokenStream {
    let mut body = TokenStream::new();
    let fused = fused_products(&kernel.all_outputs());
    let products: HashSet<Expr> = fused.values().copied().collect();
    let mut scheduled = schedule(&kernel.all_outputs());
    scheduled.retain(|e| !products.contains(e));
    body.extend(batched_trig_tokens(&mut scheduled, sections, form));
    let (scheduled, partner) = pair_sin_cos(scheduled);
    let labels: Vec<String> = scheduled
        .iter()
        .map(|&e| match partner.get(&e) {
            Some(&(first, false)) => section_label(first),
            _ => section_label(e),
        })
        .collect();
    let mut start = 0;
    while start < scheduled.len() {
        let end = (start..scheduled.len())
            .find(|&i| labels[i] != labels[start])
            .unwrap_or(scheduled.len());
        let label = match labels[start].as_str() {
            "" => "(unlabelled)".to_string(),
            l => l.to_string(),
        };
        body.extend(sections.open(label, &scheduled[start..end], form));
        for &e in &scheduled[start..end] {
            match (partner.get(&e), node(e)) {
                // sin and cos of one argument come from one `sin_cos` call.
                (Some(&(cos, true)), Node::Sin(a)) => {
                    body.extend(sin_cos_pair(e, cos, a, form));
                }
                (Some(&(sin, true)), Node::Cos(a)) => {
                    body.extend(sin_cos_pair(sin, e, a, form));
                }
                (Some(&(_, false)), _) => {}
                _ => {
                    let (n, rhs) = (name(e), value(e, &fused, form));
                    body.extend(quote!(#n = #rhs;));
                }
            }
        }
        start = end;
    }
    for o in &kernel.outputs {
        body.extend(sections.open(format!("Output '{}'", o.name), &[], form));
        let n = format_ident!("{}", o.name);
        for (i, &e) in o.exprs.iter().enumerate() {
            let i = Literal::usize_unsuffixed(i);
            let v = match (form, node(e)) {
                (Form::Scalar, _) => atom(e, form),
                (Form::X4, Node::Const(_)) => {
                    let c = atom(e, Form::Scalar);
                    quote!([#c; 4])
                }
                (Form::X4, Node::Var(k)) => element(k),
                (Form::X4, _) => {
                    let v = name(e);
                    quote!(L::store(#v))
                }
            };
            body.extend(quote!(#n[#i] = #v;));
        }
    }
    body
}

/// `(vS, vC) = M::sin_cos(a);` (or `L::sin_cos` of the lanes): both from one reduction.
fn sin_cos_pair(sin: Expr, cos: Expr, a: Expr, form: Form) -> TokenStream {
    let (s, c, a) = (name(sin), name(cos), atom(a, form));
    match form {
        Form::Scalar => quote!((#s, #c) = M::sin_cos(#a);),
        Form::X4 => quote!((#s, #c) = L::sin_cos(#a);),
    }
}

/// The functions of one kernel. `sections` collects the labels its markers stand for.
///
/// The code is `NAME_body<M: math::Isa>` (`#[inline(always)]`, with `M::mul_add`,
/// `M::sin_cos`, `M::sin_cos_all`), instantiated twice: `NAME_avx2` with `math::Fma` under
/// `#[target_feature(enable = "avx2,fma")]` (x86-64 only), and inside the public `NAME` with
/// `math::Portable`; `NAME` takes the AVX2 one when `math::dispatch::fma()` says the CPU has
/// it. So a default x86-64 build runs on any x86-64 CPU and loses nothing on an x86-64-v3 one.
pub fn kernel_tokens(kernel: &Kernel, sections: &mut Sections) -> TokenStream {
    let fname = format_ident!("{}", kernel.name);
    let doc = doc_lines(&doc_text(kernel));
    let mut args = Vec::new();
    for i in &kernel.inputs {
        let (n, len) = (
            format_ident!("{}", i.name),
            Literal::usize_unsuffixed(i.len),
        );
        args.push(quote!(#n: &[f64; #len]));
    }
    for o in &kernel.outputs {
        let n = format_ident!("{}", o.name);
        let len = Literal::usize_unsuffixed(o.exprs.len());
        args.push(quote!(#n: &mut [f64; #len]));
    }

    // The arguments of the public function: whole arrays of all slots in the loop form.
    let full_args: Vec<TokenStream> = kernel
        .inputs
        .iter()
        .map(|i| {
            let (n, len) = (
                format_ident!("{}", i.name),
                Literal::usize_unsuffixed(i.len * kernel.repeat),
            );
            quote!(#n: &[f64; #len])
        })
        .chain(kernel.outputs.iter().map(|o| {
            let n = format_ident!("{}", o.name);
            let len = Literal::usize_unsuffixed(o.exprs.len() * kernel.repeat);
            quote!(#n: &mut [f64; #len])
        }))
        .collect();
    let body_doc = format!(
        " The code of [`{}`], for the instruction set `M`.",
        kernel.name
    );
    let loop_doc = format!(
        " The loop of [`{}`] over its slots, for the instruction set `M`.",
        kernel.name
    );
    let avx2_doc = format!(
        " [`{}`] compiled for x86-64-v3: AVX2 vectors and fused multiply-adds.",
        kernel.name
    );

    let body = statements(kernel, sections, Form::Scalar);

    // An input no output depends on (e.g. `q` of `rotor_aero_forces`: the rotors sit on B0 and
    // spin about their thrust axes) stays in the signature, which is the kernel's interface;
    // only such kernels allow `unused_variables`, so the rest of the `unused` lints stay on.
    let unread = leaves_an_input_unread(kernel, &body);
    let allow = if unread {
        quote!(#[allow(clippy::all, non_snake_case, unused_variables)])
    } else {
        quote!(#[allow(clippy::all, non_snake_case)])
    };
    let body_fn = format_ident!("{}_body", kernel.name);
    let names = argument_names(kernel);
    let generic_body = if kernel.repeat == 1 {
        quote! {
            #[doc = #body_doc]
            #allow
            #[inline(always)]
            fn #body_fn<M: math::Isa>(#(#args),*) {
                #body
            }
        }
    } else {
        // Loop form: the slot function once, and the loop over the slots' chunks.
        let slot = format_ident!("{}_slot", kernel.name);
        let repeat = Literal::usize_unsuffixed(kernel.repeat);
        let mut chunks = TokenStream::new();
        let mut call_args = Vec::new();
        for i in &kernel.inputs {
            let (n, len) = (
                format_ident!("{}", i.name),
                Literal::usize_unsuffixed(i.len),
            );
            chunks.extend(quote!(let (#n, _) = #n.as_chunks::<#len>();));
            call_args.push(quote!(&#n[k]));
        }
        for o in &kernel.outputs {
            let n = format_ident!("{}", o.name);
            let len = Literal::usize_unsuffixed(o.exprs.len());
            chunks.extend(quote!(let (#n, _) = #n.as_chunks_mut::<#len>();));
            call_args.push(quote!(&mut #n[k]));
        }
        quote! {
            /// One slot of the loop below.
            #allow
            #[inline(always)]
            fn #slot<M: math::Isa>(#(#args),*) {
                #body
            }

            #[doc = #loop_doc]
            #[allow(clippy::all, non_snake_case)]
            #[inline(always)]
            fn #body_fn<M: math::Isa>(#(#full_args),*) {
                #chunks
                for k in 0..#repeat {
                    #slot::<M>(#(#call_args),*);
                }
            }
        }
    };
    let avx2 = format_ident!("{}_avx2", kernel.name);
    let safety =
        sections.comment("SAFETY: `dispatch::fma()` is true only on a CPU with AVX2 and FMA.");
    quote! {
        #doc
        #[allow(clippy::all, non_snake_case, unused_unsafe)]
        pub fn #fname(#(#full_args),*) {
            #[cfg(target_arch = "x86_64")]
            if math::dispatch::fma() {
                #safety
                return unsafe { #avx2(#(#names),*) };
            }
            #body_fn::<math::Portable>(#(#names),*)
        }

        #[doc = #avx2_doc]
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        #[allow(clippy::all, non_snake_case)]
        fn #avx2(#(#full_args),*) {
            #body_fn::<math::Fma>(#(#names),*)
        }

        #generic_body
    }
}

/// The kernel's arguments in order: its inputs, then its outputs.
pub fn argument_names(kernel: &Kernel) -> Vec<proc_macro2::Ident> {
    kernel
        .inputs
        .iter()
        .map(|i| format_ident!("{}", i.name))
        .chain(kernel.outputs.iter().map(|o| format_ident!("{}", o.name)))
        .collect()
}

/// Whether `body` never reads one of the kernel's inputs (then its function allows
/// `unused_variables`).
pub fn leaves_an_input_unread(kernel: &Kernel, body: &TokenStream) -> bool {
    kernel
        .inputs
        .iter()
        .any(|i| !mentions(body, &format_ident!("{}", i.name)))
}

/// Whether `tokens` contain the identifier `ident` (at any depth).
pub fn mentions(tokens: &TokenStream, ident: &proc_macro2::Ident) -> bool {
    tokens.clone().into_iter().any(|t| match t {
        proc_macro2::TokenTree::Ident(i) => i == *ident,
        proc_macro2::TokenTree::Group(g) => mentions(&g.stream(), ident),
        _ => false,
    })
}
