//! Tests of the emitter on small kernels built by hand.

use super::*;
use crate::kernel::Kernel;
use crate::sym::{constant, reset, section, var};

/// A two-body kernel with sections, a shared sin/cos, a subtraction, a division, every
/// unary function and awkward constants.
fn sample() -> Kernel {
    reset();
    section("Link 'base'");
    let (q0, q1, dq0) = (var("q", 0), var("q", 1), var("dq", 0));
    let s = q0.sin();
    let c = q0.cos();
    let a = s * c - q1 * 2.5;
    section("Link 'link_1'");
    let b = (a / (q1 * q1 + 1.0)).sqrt() + dq0.abs() * dq0.sign();
    let d = s * 1e-300 + c * -0.1 - 3.0;
    Kernel::new("sample", "A test kernel (3.9).\nSecond line of doc.")
        .input("q", 2, "joint positions (rad)")
        .input("dq", 1, "joint rates (rad/s)")
        .output("out", vec![a, b, d, constant(-2.0), q1], "three values (N)")
}

#[test]
fn kernel_tokens_parse_and_read_well() {
    let k = sample();
    check_kernel(&k).unwrap();
    let tokens = emit_kernel(&k);
    syn::parse2::<syn::File>(tokens).expect("emit_kernel gives a valid item");
    let src = emit_kernel_source(&k).unwrap();
    syn::parse_file(&src).unwrap();
    assert!(src.contains("pub fn sample(q: &[f64; 2], dq: &[f64; 1], out: &mut [f64; 5])"));
    assert!(src.contains("// ---- Link 'base' ----"), "{src}");
    assert!(src.contains("// ---- Link 'link_1' ----"), "{src}");
    assert!(src.contains("// ---- Output 'out' ----"), "{src}");
    assert!(!src.contains(SECTION_MARKER), "{src}");
    assert!(src.contains("M::sin_cos(q[0])"), "{src}");
    assert!(src.contains("math::sqrt(") && src.contains("math::abs(dq[0])"));
    assert!(src.contains("sign(dq[0])") && src.contains("fn sign(x: f64) -> f64"));
    assert!(src.contains("/// A test kernel (3.9).") && src.contains("/// Second line of doc."));
    assert!(src.contains("- `q` (2): joint positions (rad)"));
    // sin and cos of q0 come from one sin_cos call even though both are used twice.
    assert_eq!(src.matches("M::sin_cos(").count(), 1, "{src}");
    assert_eq!(
        src.matches("math::sin(").count() + src.matches("math::cos(").count(),
        0,
        "{src}"
    );
    // a − b is a subtraction, a negative constant added is a subtraction too.
    assert!(src.contains(" - "), "{src}");
    assert!(src.contains(" - 3.0;"), "{src}");
    assert!(
        src.contains("out[3] = -2.0;") && src.contains("out[4] = q[1];"),
        "{src}"
    );
    assert!(src.contains("1e-300"), "{src}");
    // One generic body, its AVX2 + FMA entry, and the public function that picks one.
    let body = "fn sample_body<M: math::Isa>(q: &[f64; 2], dq: &[f64; 1], out: &mut [f64; 5])";
    assert!(src.contains(body), "{src}");
    assert!(
        src.contains("#[target_feature(enable = \"avx2,fma\")]\n"),
        "{src}"
    );
    assert!(src.contains("fn sample_avx2(q: &[f64; 2], dq: &[f64; 1], out: &mut [f64; 5])"));
    assert!(
        src.contains("    sample_body::<math::Fma>(q, dq, out)\n"),
        "{src}"
    );
    assert!(
        src.contains("    sample_body::<math::Portable>(q, dq, out)\n"),
        "{src}"
    );
    assert!(
        src.contains("    if math::dispatch::fma() {\n        // SAFETY: "),
        "{src}"
    );
    assert!(
        src.contains("return unsafe { sample_avx2(q, dq, out) };"),
        "{src}"
    );
    assert_eq!(src.matches("// ---- Link 'base' ----").count(), 1, "{src}");
}

#[test]
fn sections_come_in_blocks_and_open_after_a_blank_line() {
    let src = emit_kernel_source(&sample()).unwrap();
    let lines: Vec<&str> = src.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        if l.trim_start().starts_with("// ----") {
            let prev = lines[i - 1];
            assert!(
                prev.is_empty() || prev.ends_with('{'),
                "{prev:?} before {l:?}"
            );
        }
    }
    assert_eq!(src.matches("// ---- Link 'base' ----").count(), 1);
    assert!(
        !src.lines().any(|l| l.ends_with(' ')),
        "no trailing whitespace"
    );
}

#[test]
fn float_literals_round_trip() {
    let awkward = [
        0.0,
        1.0,
        2.0,
        -2.0,
        0.1,
        -0.1,
        1.0 / 3.0,
        1e-300,
        -1e-300,
        5e-324,
        f64::MIN_POSITIVE,
        1e16,
        123456789012345680.0,
        1e300,
        f64::MAX,
        -f64::MAX,
        9.81,
        2.9e-5,
        std::f64::consts::PI,
    ];
    for v in awkward {
        let tokens = literal::float(v);
        let text = tokens.to_string().replace(' ', "");
        let e: syn::Expr = syn::parse2(tokens).unwrap_or_else(|e| panic!("{v:?}: {e}"));
        let (negative, lit) = match e {
            syn::Expr::Unary(u) => (true, *u.expr),
            e => (false, e),
        };
        let syn::Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Float(f),
            ..
        }) = lit
        else {
            panic!("{v:?} is not a float literal: {text}")
        };
        let parsed: f64 = f.base10_parse().unwrap();
        let back = if negative { -parsed } else { parsed };
        assert_eq!(back.to_bits(), v.to_bits(), "{v:?} printed as {text}");
        assert!(
            text.len() <= 24,
            "{v:?} printed as {text}: not the shortest form"
        );
    }
    assert_eq!(float_text(2.0), "2.0");
    assert_eq!(float_text(1e-300), "1e-300");
}

fn model() -> crate::Model {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    crate::load_model(dir.join("thesis_sim_octo_arm2.urdf")).unwrap()
}

#[test]
fn robot_file_has_header_constants_and_parses() {
    let model = model();
    // Each kernel in its own graph, as `kernels::build_kernels` makes them: handles of the
    // two overlap, so emission must switch graphs.
    let k = Kernel::build(sample);
    let k2 = Kernel::build(|| {
        section("Link 'link_2'");
        let q = var("q", 0);
        Kernel::new("other", "Another (3.11).")
            .input("q", 1, "position")
            .output("y", vec![q * q, q.cos()], "values")
    });
    reset();
    let counts = kernel_counts(&k);
    assert_eq!(counts.sin, 1);
    assert_eq!(kernel_counts(&k2).cos, 1);
    let src = emit_robot(&model, &[k.clone(), k2]).unwrap();
    syn::parse_file(&src).unwrap();
    assert!(src.starts_with("// Generated by aerovdc-codegen from "));
    assert!(src.contains("thesis_sim_octo_arm2.urdf — do not edit."));
    assert!(src.contains("// Robot: thesis_sim_octo_arm2"));
    assert!(src.contains("n = 2 arm joints, m = 8 rotors, N_d = 6 + n + m = 16"));
    assert!(counts.fused > 0);
    let note = counts.fused_note().unwrap();
    assert!(
        src.contains(&format!("// - sample\n//     {counts}\n//     ({note})\n")),
        "{src}"
    );
    assert!(src.contains("//     A test kernel (3.9)."));
    assert!(src.contains("// - other\n"));
    assert!(src.contains("pub const N_DOF: usize = 16;"));
    assert!(src.contains("pub const N_JOINTS: usize = N_ARM + N_ROTORS;"));
    assert!(src.contains("pub const JOINT_NAMES: [&str; N_JOINTS] = ["));
    assert!(
        src.contains(&format!("(\"sample\", {})", counts.total())),
        "{src}"
    );
    assert!(src.contains("// ---- Link 'link_2' ----"));
    assert_eq!(src.matches("fn sign(").count(), 1);
    assert!(
        !src.contains("#!"),
        "no inner attributes: the file is include!d"
    );
}

#[test]
fn bad_kernels_are_rejected_with_context() {
    reset();
    let q = var("q", 3);
    let ok = |name: &str, input: &str, len: usize| {
        Kernel::new(name, "")
            .input(input, len, "")
            .output("out", vec![q.sin()], "")
    };
    assert!(check_kernel(&ok("f", "q", 4)).is_ok());
    assert!(matches!(
        check_kernel(&ok("f", "q", 3)),
        Err(EmitError::IndexOutOfRange {
            index: 3,
            len: 3,
            ..
        })
    ));
    assert!(matches!(
        check_kernel(&ok("f", "x", 4)),
        Err(EmitError::UnknownInput { .. })
    ));
    for bad in ["fn", "1x", "a-b", "sign", "v12", "NAME"] {
        assert!(
            matches!(
                check_kernel(&ok(bad, "q", 4)),
                Err(EmitError::BadIdentifier { .. })
            ),
            "{bad}"
        );
    }
    let inf = Kernel::new("g", "").output("out", vec![constant(1.0) / 0.0], "");
    let e = check_kernel(&inf).unwrap_err();
    assert!(e.to_string().contains("non-finite"), "{e}");
    let dup = ok("f", "out", 4);
    assert!(matches!(
        check_kernel(&dup),
        Err(EmitError::DuplicateArgument { .. })
    ));
    let err = emit_robot(&model(), &[ok("f", "q", 4), ok("f", "q", 4)]).unwrap_err();
    assert_eq!(err, EmitError::DuplicateKernel("f".into()));
}

#[test]
fn one_assignment_and_one_declaration_per_scheduled_node() {
    let k = sample();
    let src = emit_kernel_source(&k).unwrap();
    // A product fused into a multiply-add is no value of its own.
    let fused = crate::sym::fused_products(&k.all_outputs()).len();
    assert!(fused > 0);
    assert_eq!(src.matches("M::mul_add(").count(), fused, "{src}");
    let scheduled = crate::sym::schedule(&k.all_outputs()).len() - fused;
    let assignments = src
        .lines()
        .filter(|l| {
            let t = l.trim_start();
            t.starts_with('v') && t.split_once(" = ").is_some_and(|(n, _)| is_node_name(n))
        })
        .count();
    // A sin/cos pair is one statement `(vS, vC) = M::sin_cos(x);`.
    let pairs = src.matches("= M::sin_cos(").count();
    assert_eq!(assignments + 2 * pairs, scheduled, "{src}");
    // One block per section run: two here, declaring every value once.
    assert!(src.contains("let [v"), "{src}");
    let declared: usize = src
        .lines()
        .filter_map(|l| {
            l.trim()
                .strip_prefix("let [")
                .and_then(|r| r.split_once("]: [f64; "))
        })
        .map(|(names, _)| names.split(", ").count())
        .sum();
    assert_eq!(declared, scheduled, "{src}");
    assert_eq!(src.matches("let ").count(), 2, "{src}");
}

#[test]
fn long_declarations_are_wrapped() {
    let names: Vec<String> = (1000..1100).map(|i| format!("v{i}")).collect();
    let d = declaration("    ", &names, "f64");
    assert!(d.starts_with("    let [\n        v1000, v1001,"), "{d}");
    assert!(d.ends_with("\n    ]: [f64; 100];\n"), "{d}");
    assert!(d.lines().all(|l| l.len() <= 100), "{d}");
    let f = format!("fn f() {{\n{d}}}");
    syn::parse_file(&f).unwrap();
    assert_eq!(
        declaration("", &names[..2], "f64"),
        "let [v1000, v1001]: [f64; 2];\n"
    );
}

#[test]
fn index_lists_and_includes_every_robot() {
    assert!(is_module_name("thesis_sim_octo_arm2") && is_module_name("_x1"));
    for bad in ["fn", "2robot", "quad-arm", "ALL", "", "a.b"] {
        assert!(!is_module_name(bad), "{bad}");
    }
    let s = emit_index(&["a_robot", "b"]);
    syn::parse_file(&s).unwrap();
    assert!(s.contains("pub mod a_robot {"));
    assert!(s.contains(r#"include!(concat!(env!("OUT_DIR"), "/aerovdc/b.rs"));"#));
    assert!(s.contains(r#"pub const ALL: &[&str] = &["a_robot", "b"];"#));
}

#[test]
fn robot_file_has_a_dispatcher() {
    let k = sample();
    let src = emit_robot(&model(), &[k]).unwrap();
    assert!(
        src.contains(
            "pub fn run_kernel(name: &str, inputs: &[&[f64]], outputs: &mut [&mut [f64]]) -> bool"
        ),
        "{src}"
    );
    assert!(src.contains("let [in_q, in_dq] = inputs else {"), "{src}");
    assert!(
        src.contains("\"sample\" => Some(slices_sample as KernelFn),"),
        "{src}"
    );
    assert!(src.contains("(\"sample\", &[2, 1], &[5])"), "{src}");
    let index = emit_index(&["x"]);
    assert!(index.contains("kernel_fn: x::kernel_fn,"), "{index}");
}

#[test]
fn long_lines_are_wrapped() {
    let w = function::wrap("- `q` (2): one two three four five six", 16);
    assert_eq!(w, ["- `q` (2): one", "  two three four", "  five six"]);
    assert_eq!(function::wrap("a\n\nb", 10), ["a", "", "b"]);
    assert_eq!(
        function::wrap("averyveryverylongword x", 5),
        ["averyveryverylongword", "x"]
    );
}

/// The batched form: the same statements on lanes `L`, arrays of `[f64; 4]`, its two entries,
/// and nothing of it for a kernel that did not ask for one.
#[test]
fn batched_form_is_the_scalar_code_on_lanes() {
    let plain = emit_kernel_source(&sample()).unwrap();
    assert!(!plain.contains("_x4"), "{plain}");
    let src = emit_kernel_source(&sample().batched()).unwrap();
    syn::parse_file(&src).unwrap();
    assert!(
        src.contains("// Batched form `sample_x4`: 4 states per call"),
        "{src}"
    );
    assert!(
        src.contains(
            "pub fn sample_x4(q: &[[f64; 4]; 2], dq: &[[f64; 4]; 1], out: &mut [[f64; 4]; 5])"
        ),
        "{src}"
    );
    assert!(
        src.contains("unsafe fn sample_x4_body<L: math::Lanes>("),
        "{src}"
    );
    assert!(
        src.contains("sample_x4_body::<math::Avx4>(q, dq, out)"),
        "{src}"
    );
    assert!(
        src.contains("sample_x4_body::<math::PortableX4>(q, dq, out)"),
        "{src}"
    );
    assert!(
        src.contains("return unsafe { sample_x4_avx2(q, dq, out) };"),
        "{src}"
    );
    // Values of L, inputs loaded, constants as literals on the right or splat elsewhere.
    assert!(src.contains("]: [L; "), "{src}");
    assert!(src.contains("L::sin_cos(L::load(q[0]))"), "{src}");
    assert!(
        src.contains("L::sqrt(") && src.contains("L::abs(L::load(dq[0]))"),
        "{src}"
    );
    assert!(src.contains("L::map(L::load(dq[0]), sign)"), "{src}");
    assert!(src.contains("= v3 * 1e-300;"), "{src}");
    assert!(
        src.contains("L::mul_add(L::splat(-2.5), L::load(q[1]), v5)"),
        "{src}"
    );
    assert!(src.contains(" - 3.0;"), "{src}");
    assert!(
        src.contains("out[3] = [-2.0; 4];") && src.contains("out[4] = q[1];"),
        "{src}"
    );
    assert!(src.contains("out[0] = L::store(v"), "{src}");
    // As many statements as the scalar body: one per value.
    let count = |s: &str, from: &str| {
        let body = &s[s.find(from).unwrap()..];
        let body = &body[..body.find("\n}\n").unwrap()];
        body.lines()
            .filter(|l| l.trim_start().starts_with('v'))
            .count()
    };
    assert_eq!(
        count(&src, "fn sample_x4_body"),
        count(&src, "fn sample_body"),
        "{src}"
    );
}

/// Input angles batched into one `sin_cos_all`: the lanes of each angle, no padding.
#[test]
fn batched_form_takes_the_input_angles_in_one_call() {
    reset();
    let (a, b, c) = (var("q", 0), var("q", 1), var("q", 2));
    let k = Kernel::new("angles", "Three angles.")
        .input("q", 3, "angles (rad)")
        .output("out", vec![a.sin() * b.cos() + c.sin()], "a value")
        .batched();
    let src = emit_kernel_source(&k).unwrap();
    assert!(
        src.contains("let (sin, cos): ([[f64; 4]; 3], [[f64; 4]; 3]) = L::sin_cos_all("),
        "{src}"
    );
    assert!(src.contains("= L::load(sin[0]);"), "{src}");
}
