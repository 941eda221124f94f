//! The figures of a campaign, drawn from its results table ([`super::table`]) with
//! [`crate::plot`]: the maximum errors against the payload mass (the robustness claim of §11.1:
//! an unknown payload), and their spread across the sensor-noise seeds and random draws.
//!
//! The x axis is `param.payload_kg` when it varies, else `param.seed`. One line per group: the
//! runs that share every other varying parameter, except those aggregated over (the seed and
//! the parameters drawn at random), whose runs give a mean (`error_vs_payload.png`) and a
//! min–max band (`spread_vs_payload.png`). Diverged runs are left out of both and counted in
//! the legend.

use super::table::Parsed;
use crate::plot::{self, Figure, Panel, Series};
use anyhow::{anyhow, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A line of a panel: its name suffix and the statistic of the runs at a point.
type Statistic<'a> = (&'a str, &'a dyn Fn(&[f64]) -> f64);

/// The metrics plotted: a panel label and the columns whose maximum it is. The end-effector
/// error is that of the hold after the grasp (6–8 s, §11.1.2, Fig. 11.7, as `aerovdc sim`'s
/// table) on a mission with that phase, else the whole mission's.
fn metrics(t: &Parsed) -> Vec<(&'static str, Vec<usize>)> {
    let cols = |pred: &dyn Fn(&str) -> bool| -> Vec<usize> {
        t.header
            .iter()
            .enumerate()
            .filter(|(_, h)| pred(h))
            .map(|(i, _)| i)
            .collect()
    };
    vec![
        (
            "max |altitude error| (m)",
            cols(&|h| h == "max_abs_error.altitude_m"),
        ),
        (
            "max |roll, pitch, yaw error| (rad)",
            cols(&|h| {
                ["roll_rad", "pitch_rad", "yaw_rad"]
                    .iter()
                    .any(|k| h == format!("max_abs_error.{k}"))
            }),
        ),
        (
            "max |joint error| (rad)",
            cols(&|h| h.starts_with("max_abs_error.joints_rad")),
        ),
        match t.column("phases.6-8s.max_abs_error.ee_position_m") {
            Some(c) => ("max |ee position error| 6–8 s (m)", vec![c]),
            None => (
                "max |ee position error| (m)",
                cols(&|h| h == "max_abs_error.ee_position_m"),
            ),
        },
    ]
}

/// Writes the figures into `dir`; returns the files written (none when neither the payload nor
/// the seed varies). `aggregate`: the parameters averaged over (without `param.`).
pub fn write(t: &Parsed, aggregate: &[String], title: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    let params: Vec<(usize, String)> = t
        .header
        .iter()
        .enumerate()
        .filter_map(|(i, h)| h.strip_prefix("param.").map(|n| (i, n.to_string())))
        .collect();
    let varies = |i: usize| t.rows.iter().any(|r| r[i] != t.rows[0][i]);
    let x = ["payload_kg", "seed"]
        .into_iter()
        .find_map(|n| params.iter().find(|(i, p)| p == n && varies(*i)).cloned());
    let Some((x_col, x_name)) = x else {
        return Ok(vec![]);
    };
    let aggregated =
        |p: &str| aggregate.iter().any(|a| a == p) || (p == "seed" && x_name != "seed");
    // The runs on the x axis (a run of another grid block may have no payload).
    let rows: Vec<&Vec<String>> = t
        .rows
        .iter()
        .filter(|r| r[x_col].parse::<f64>().is_ok())
        .collect();
    let group_cols: Vec<(usize, String)> = params
        .iter()
        .filter(|(i, p)| *i != x_col && !aggregated(p) && rows.iter().any(|r| r[*i] != rows[0][*i]))
        .cloned()
        .collect();
    let diverged = t.column("diverged");
    let metrics = metrics(t);
    // group label → x → per metric the values of its runs; and the diverged runs per group.
    type Points = BTreeMap<i64, (f64, Vec<Vec<f64>>)>;
    let mut groups: BTreeMap<String, (Points, usize)> = BTreeMap::new();
    let mut samples_per_point = 0usize;
    for r in rows {
        let label = group_cols
            .iter()
            .filter(|(i, _)| !r[*i].is_empty())
            .map(|(i, p)| format!("{p}={}", r[*i]))
            .collect::<Vec<_>>()
            .join(" ");
        let label = if label.is_empty() {
            "all".into()
        } else {
            label
        };
        let entry = groups.entry(label).or_default();
        let Ok(xv) = r[x_col].parse::<f64>() else {
            continue;
        };
        if diverged.is_some_and(|d| r[d] == "true") {
            entry.1 += 1;
            continue;
        }
        let values: Vec<f64> = metrics
            .iter()
            .map(|(_, cols)| {
                cols.iter()
                    .filter_map(|c| r[*c].parse::<f64>().ok())
                    .fold(f64::NAN, f64::max)
            })
            .collect();
        // Keyed by x in µ-units so that the points sort by x.
        let point = entry
            .0
            .entry((xv * 1e6).round() as i64)
            .or_insert((xv, vec![vec![]; metrics.len()]));
        for (k, v) in values.into_iter().enumerate() {
            point.1[k].push(v);
        }
        samples_per_point = samples_per_point.max(point.1[0].len());
    }
    let name = |g: &str, n: usize| {
        if n > 0 {
            format!("{g} ({n} diverged)")
        } else {
            g.to_string()
        }
    };
    let stat = |vals: &[f64], f: &dyn Fn(&[f64]) -> f64| {
        if vals.is_empty() {
            f64::NAN
        } else {
            f(vals)
        }
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let panel = |k: usize, label: &str, lines: &[Statistic]| Panel {
        y_label: label.to_string(),
        series: groups
            .iter()
            .flat_map(|(g, (points, div))| {
                lines.iter().map(move |(suffix, f)| Series {
                    name: name(&format!("{g}{suffix}"), *div),
                    t: points.values().map(|p| p.0).collect(),
                    y: points.values().map(|p| stat(&p.1[k], *f)).collect(),
                })
            })
            .collect(),
        bands: vec![],
    };
    let mut written = Vec::new();
    let mut figure = |file: &str, what: &str, lines: &[Statistic]| {
        let fig = Figure {
            file_name: file.into(),
            title: format!("{what} — {title}"),
            x_label: match x_name.as_str() {
                "payload_kg" => "payload mass (kg)".into(),
                other => other.to_string(),
            },
            panels: metrics
                .iter()
                .enumerate()
                .map(|(k, (label, _))| panel(k, label, lines))
                .collect(),
            markers: vec![],
        };
        plot::write_png(&fig, dir)
            .map(|r| written.push(r.path))
            .map_err(|e| anyhow!("plot {file}: {e}"))
    };
    let of = if x_name == "payload_kg" {
        "payload"
    } else {
        "seed"
    };
    let averaged = if samples_per_point > 1 {
        " (mean over seeds and draws)"
    } else {
        ""
    };
    figure(
        &format!("error_vs_{of}.png"),
        &format!("Maximum errors against the {of}{averaged}"),
        &[("", &mean)],
    )?;
    if samples_per_point > 1 {
        figure(
            &format!("spread_vs_{of}.png"),
            &format!("Spread across {samples_per_point} seeds/draws (min, max)"),
            &[(" min", &min), (" max", &max)],
        )?;
    }
    Ok(written)
}
