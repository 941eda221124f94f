//! `aerovdc gen`: prints exactly what `build.rs` compiled, a table of op counts on stderr, and a
//! clear error for a bad URDF or an unknown kernel.

mod common;
use common::{aerovdc, text};

#[test]
fn gen_prints_what_the_build_compiled() {
    for name in aerovdc::robots::ALL {
        let urdf = format!("robots/{name}.urdf");
        let out = aerovdc(&["gen", &urdf, "--math", "super::math"]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let built = std::fs::read_to_string(format!("{}/aerovdc/{name}.rs", env!("OUT_DIR")))
            .expect("build.rs output");
        assert!(
            text(&out.stdout) == built,
            "{name}: `aerovdc gen` differs from build.rs"
        );
        let table = text(&out.stderr);
        assert!(
            table.contains("kernel") && table.contains("total"),
            "{table}"
        );
        assert!(table.contains("inverse_dynamics"), "{table}");
    }
}

#[test]
fn gen_one_kernel() {
    let out = aerovdc(&[
        "gen",
        "robots/thesis_sim_octo_arm2.urdf",
        "--kernel",
        "transforms",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let src = text(&out.stdout);
    assert!(src.contains("pub fn transforms("), "{src}");
    assert!(!src.contains("pub fn inverse_dynamics("));
    assert_eq!(
        text(&out.stderr).lines().count(),
        4,
        "title, header, one row and the note on fused pairs"
    );
}

/// A kernel with a batched form: its source follows, and the table has its row (the same
/// counts, as 4-lane ops) and the note saying so.
#[test]
fn gen_shows_the_batched_form_and_its_counts() {
    let out = aerovdc(&[
        "gen",
        "robots/thesis_sim_octo_arm2.urdf",
        "--kernel",
        "forward_dynamics",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let src = text(&out.stdout);
    assert!(src.contains("pub fn forward_dynamics_x4("), "{src}");
    assert!(
        src.contains("// Batched form `forward_dynamics_x4`"),
        "{src}"
    );
    let table = text(&out.stderr);
    let row = |name: &str| {
        table
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .map(|l| l.split_whitespace().skip(1).collect::<Vec<_>>())
            .unwrap_or_else(|| panic!("no row {name}: {table}"))
    };
    assert_eq!(
        row("forward_dynamics"),
        row("forward_dynamics_x4"),
        "{table}"
    );
    assert!(table.contains("(NAME_x4: the batched form"), "{table}");
}

#[test]
fn gen_errors_are_clear() {
    let out = aerovdc(&[
        "gen",
        "robots/thesis_sim_octo_arm2.urdf",
        "--kernel",
        "nope",
    ]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("no kernel named `nope`") && err.contains("inverse_dynamics"),
        "{err}"
    );

    let dir = std::env::temp_dir().join(format!("aerovdc-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.urdf");
    let good = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/thesis_sim_octo_arm2.urdf"
    ))
    .unwrap();
    std::fs::write(
        &bad,
        good.replacen("<mass value=\"2.93\"/>", "<mass value=\"-1\"/>", 1),
    )
    .unwrap();
    let out = aerovdc(&["gen", bad.to_str().unwrap()]);
    std::fs::remove_dir_all(&dir).ok();
    assert!(!out.status.success());
    assert!(out.stdout.is_empty());
    let err = text(&out.stderr);
    assert!(
        err.contains("bad.urdf") && err.contains("mass -1 is not positive"),
        "{err}"
    );
}
