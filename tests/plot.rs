//! The PNG plots of `aerovdc::plot`: valid files of the documented size, robust to bad data,
//! and drawn without text when no font can be loaded.

use std::path::{Path, PathBuf};

use aerovdc::plot::{write_png, write_xy_png, Figure, Panel, PlotError, Series, FONT_PATHS};

/// A fresh directory for one test (removed by [`done`] unless `AEROVDC_KEEP_PLOTS` is set).
fn test_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aerovdc-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn done(dir: &Path) {
    if std::env::var_os("AEROVDC_KEEP_PLOTS").is_some() {
        eprintln!("plots kept in {}", dir.display());
    } else {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// Checks the PNG signature and returns the IHDR width and height.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).expect("PNG written");
    assert!(bytes.len() > 24, "{} is too short", path.display());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

fn series(name: &str, t: &[f64], f: impl Fn(f64) -> f64) -> Series {
    Series {
        name: name.into(),
        t: t.to_vec(),
        y: t.iter().map(|&t| f(t)).collect(),
    }
}

/// A thesis-like tracking figure: 3 panels, tolerance bands and the grasp marker at 6 s.
fn tracking_figure(file_name: &str) -> Figure {
    let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.01).collect();
    let decay = |t: f64| (-0.8 * t).exp();
    Figure {
        file_name: file_name.into(),
        title: "Tracking errors (grasp at 6 s)".into(),
        x_label: "t [s]".into(),
        panels: vec![
            Panel {
                y_label: "base position error [m]".into(),
                series: vec![
                    series("e_x", &t, |t| 0.05 * decay(t) * (3.0 * t).cos()),
                    series("e_y", &t, |t| -0.03 * decay(t)),
                    series("e_z", &t, |t| 0.02 * decay(t) * (2.0 * t).sin()),
                ],
                bands: vec![-0.01, 0.01],
            },
            Panel {
                y_label: "joint error [rad]".into(),
                series: vec![
                    series("q1", &t, |t| 0.1 * decay(t)),
                    series("q2", &t, |t| -0.05 * decay(t)),
                ],
                bands: vec![],
            },
            Panel {
                y_label: "rotor speed [rad/s]".into(),
                series: vec![series("w1", &t, |t| {
                    600.0 + if t > 6.0 { 40.0 } else { 0.0 }
                })],
                bands: vec![],
            },
        ],
        markers: vec![(6.0, "grasp".into())],
    }
}

#[test]
fn figure_has_the_documented_size() {
    let root = test_dir("figure");
    let dir = root.join("missing/sub");
    let report = write_png(&tracking_figure("tracking"), &dir).expect("figure written");
    assert_eq!(report.path, dir.join("tracking.png"));
    assert_eq!(png_size(&report.path), (1000, 70 + 3 * 250));
    done(&root);
}

#[test]
fn bad_data_never_panics() {
    let dir = test_dir("bad-data");
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    let panel = |series: Vec<Series>, bands: Vec<f64>| Panel {
        y_label: "y".into(),
        series,
        bands,
    };
    let s = |name: &str, t: Vec<f64>, y: Vec<f64>| Series {
        name: name.into(),
        t,
        y,
    };
    let fig = Figure {
        file_name: "bad.png".into(),
        title: "bad data".into(),
        x_label: "t".into(),
        panels: vec![
            panel(
                vec![
                    s(
                        "nan/inf",
                        vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
                        vec![1.0, nan, 2.0, inf, -inf, 3.0],
                    ),
                    s("empty", vec![], vec![]),
                    s("lengths differ", vec![0.0, 1.0, 2.0], vec![1.0]),
                ],
                vec![nan, inf, 0.5],
            ),
            panel(
                vec![
                    s("flat", vec![0.0, 5.0], vec![2.0, 2.0]),
                    s("zero", vec![0.0, 5.0], vec![0.0, 0.0]),
                ],
                vec![],
            ),
            panel(
                vec![s("huge", vec![0.0, 1.0, 2.0], vec![1e300, -1e300, 1.0])],
                vec![],
            ),
            panel(
                vec![s("tiny", vec![0.0, 1.0], vec![1e-300, 2e-300])],
                vec![],
            ),
            panel(vec![], vec![]),
            panel(
                vec![s("only nan", vec![nan, 1.0], vec![0.0, nan])],
                vec![nan],
            ),
        ],
        markers: vec![
            (nan, "nan".into()),
            (2.5, "mid".into()),
            (99.0, "outside".into()),
        ],
    };
    let report = write_png(&fig, &dir).expect("bad data still plotted");
    assert_eq!(png_size(&report.path), (1000, 70 + 6 * 250));

    let all_bad = Figure {
        file_name: "all-bad".into(),
        panels: vec![panel(vec![], vec![])],
        markers: vec![],
        ..fig
    };
    let report = write_png(&all_bad, &dir).expect("an empty panel is plotted");
    assert_eq!(report.path, dir.join("all-bad.png"));

    let xy = [
        ("nan".to_string(), vec![nan, 1.0, inf], vec![0.0, 2.0, 1.0]),
        ("empty".to_string(), vec![], vec![]),
    ];
    write_xy_png("xy-bad", "xy", "x", "y", &xy, &dir).expect("bad XY data still plotted");
    write_xy_png("xy-none", "xy", "x", "y", &[], &dir).expect("an XY plot without series");
    done(&dir);
}

#[test]
fn invalid_requests_are_errors() {
    let dir = test_dir("invalid");
    let mut fig = tracking_figure("x");
    fig.panels.clear();
    assert!(matches!(write_png(&fig, &dir), Err(PlotError::NoPanels(_))));
    for name in ["", "a/b.png", ".."] {
        let fig = tracking_figure(name);
        assert!(
            matches!(write_png(&fig, &dir), Err(PlotError::FileName(_))),
            "{name:?}"
        );
    }
    done(&dir);
}

#[test]
fn xy_plot_is_square() {
    let dir = test_dir("xy");
    let t: Vec<f64> = (0..=600).map(|i| i as f64 * 0.01).collect();
    let drift = [
        (
            "base".to_string(),
            t.iter().map(|t| 0.02 * t).collect(),
            t.iter().map(|t| 0.005 * t.sin()).collect(),
        ),
        ("reference".to_string(), vec![0.0, 0.12], vec![0.0, 0.0]),
    ];
    let report = write_xy_png("base_xy", "Base XY drift", "x [m]", "y [m]", &drift, &dir)
        .expect("XY written");
    assert_eq!(report.path, dir.join("base_xy.png"));
    assert_eq!(png_size(&report.path), (1000, 1000));
    done(&dir);
}

/// The only test that sets `AEROVDC_FONT` (the other tests do not depend on text).
#[test]
fn missing_font_falls_back_to_no_text() {
    let dir = test_dir("font");
    std::env::set_var("AEROVDC_FONT", dir.join("no-such-font.ttf"));
    let without = write_png(&tracking_figure("without"), &dir);
    let xy_without = write_xy_png(
        "xy-without",
        "t",
        "x",
        "y",
        &[("a".into(), vec![0.0, 1.0], vec![0.0, 1.0])],
        &dir,
    );
    std::env::remove_var("AEROVDC_FONT");
    let without = without.expect("plotted without a font");
    assert!(!without.text && !xy_without.expect("XY plotted without a font").text);
    assert_eq!(png_size(&without.path), (1000, 70 + 3 * 250));

    let with = write_png(&tracking_figure("with"), &dir).expect("plotted with the default fonts");
    assert_eq!(with.text, FONT_PATHS.iter().any(|p| Path::new(p).is_file()));
    assert_eq!(png_size(&with.path), (1000, 70 + 3 * 250));
    if with.text {
        let bytes = |p: &Path| std::fs::read(p).unwrap();
        assert_ne!(
            bytes(&with.path),
            bytes(&without.path),
            "text changes the image"
        );
    }
    done(&dir);
}
