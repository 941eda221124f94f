//! The results table of a campaign: CSV, one row per run, sorted by run id. Its columns are
//! `run`, the parameters as `param.NAME` ([`super::params::Param`] order) and the fields of
//! `summary.json` ([`crate::sim::Summary`]) flattened: `max_abs_error.altitude_m`,
//! `max_abs_error.joints_rad.1` (joint 1), `phases.6-8s.max_abs_error.ee_position_m` (a phase
//! by its name, spaces removed), … A list of lists (the ground's `gear_points`) is one JSON
//! cell; `null` an empty cell. `run.config_toml` and `run.mission_file` (the texts the spec
//! already holds) are left out.
//!
//! The summary columns come from a template [`Summary`] of each (robot, mission) of the
//! campaign, in the order the runs first meet them, so the header depends on the spec alone:
//! the tables of the shards of one campaign have the same header, and [`merge`] gives the
//! unsharded table byte for byte. A run that could not fly (an error before the simulation
//! stopped) has `diverged = true`, its `failure`, and empty cells elsewhere.

use crate::sim::{Errors, GroundReport, Phase, Summary};
use anyhow::{anyhow, bail, Context, Result};
use serde_json::Value as Json;
use std::path::Path;

/// What one run produced.
#[derive(Clone, Debug)]
pub struct Row {
    pub id: usize,
    /// The cells of the `param.*` columns.
    pub params: Vec<String>,
    pub outcome: std::result::Result<Summary, String>,
}

/// What a table's summary columns are built from: one (robot, mission) of the campaign.
#[derive(Clone, Debug)]
pub struct Template {
    pub robot: String,
    pub n_arm: usize,
    pub mission: String,
    pub duration: f64,
    pub ground: bool,
}

impl Template {
    /// A [`Summary`] with every field of such a run (values irrelevant).
    fn summary(&self) -> Summary {
        let errors = Errors {
            joints_rad: vec![0.0; self.n_arm],
            ..Default::default()
        };
        Summary {
            schema_version: 0,
            version: String::new(),
            seed: 0,
            log: Default::default(),
            run: Default::default(),
            thesis_figures: (self.mission == "thesis-11.1").then(Default::default),
            robot: self.robot.clone(),
            mission: self.mission.clone(),
            controller: String::new(),
            rotor_dynamics: false,
            sensors: Default::default(),
            esc: Default::default(),
            control_rate_hz: 0.0,
            duration_s: self.duration,
            flown_s: 0.0,
            diverged: false,
            failure: None,
            max_abs_error: errors.clone(),
            phases: crate::sim::phases_of(&self.mission, self.duration)
                .into_iter()
                .map(|(name, start_s, end_s)| Phase {
                    name,
                    start_s,
                    end_s,
                    max_abs_error: errors.clone(),
                })
                .collect(),
            ground: self.ground.then(|| GroundReport {
                gear: String::new(),
                gear_points: vec![],
                takeoff_s: None,
                touchdown_s: None,
                touchdown_speed_m_s: None,
                landing_start_s: 0.0,
                ground_contact_s: None,
                maybe_landed_s: None,
                landed_s: None,
                disarm_s: None,
                landed_in_air: false,
                min_airborne_pulse_us: 0.0,
                min_airborne_thrust_fraction: 0.0,
                max_pulse_after_disarm_us: 0.0,
                final_height_m: 0.0,
            }),
        }
    }
}

/// `summary.json` as (column, cell) pairs, in its field order (module doc).
pub fn flatten(s: &Summary) -> Vec<(String, String)> {
    fn walk(prefix: &str, v: &Json, out: &mut Vec<(String, String)>) {
        let key = |k: &str| {
            if prefix.is_empty() {
                k.to_string()
            } else {
                format!("{prefix}.{k}")
            }
        };
        match v {
            Json::Object(map) => {
                for (k, v) in map {
                    walk(&key(k), v, out);
                }
            }
            Json::Array(items) if !items.is_empty() && items.iter().all(Json::is_object) => {
                for (i, item) in items.iter().enumerate() {
                    let name = item
                        .get("name")
                        .and_then(Json::as_str)
                        .map_or_else(|| (i + 1).to_string(), |n| n.replace(' ', ""));
                    let mut rest = item.clone();
                    if let Some(m) = rest.as_object_mut() {
                        m.remove("name");
                    }
                    walk(&key(&name), &rest, out);
                }
            }
            Json::Array(items) if !items.is_empty() && items.iter().all(Json::is_number) => {
                for (i, item) in items.iter().enumerate() {
                    walk(&key(&(i + 1).to_string()), item, out);
                }
            }
            Json::Array(_) => out.push((prefix.to_string(), v.to_string())),
            Json::Null => out.push((prefix.to_string(), String::new())),
            Json::String(s) => out.push((prefix.to_string(), s.clone())),
            other => out.push((prefix.to_string(), other.to_string())),
        }
    }
    let mut out = Vec::new();
    let json = serde_json::to_value(s).expect("a Summary serializes");
    walk("", &json, &mut out);
    // The texts of the configuration and the mission file are the spec's; a table cell each
    // would repeat them on every row.
    out.retain(|(k, _)| !matches!(k.as_str(), "run.config_toml" | "run.mission_file"));
    out
}

/// The header: `run`, the parameters, the summary columns of `templates` (module doc).
pub fn header(params: &[String], templates: &[Template]) -> Vec<String> {
    let mut h = vec!["run".to_string()];
    h.extend(params.iter().map(|p| format!("param.{p}")));
    let first = h.len();
    for t in templates {
        for (k, _) in flatten(&t.summary()) {
            if !h[first..].contains(&k) {
                h.push(k);
            }
        }
    }
    h
}

/// The cells of `row` under `header`.
fn cells(header: &[String], row: &Row) -> Vec<String> {
    let mut out = vec![String::new(); header.len()];
    out[0] = row.id.to_string();
    for (i, p) in row.params.iter().enumerate() {
        out[1 + i] = p.clone();
    }
    let summary: Vec<(String, String)> = match &row.outcome {
        Ok(s) => flatten(s),
        Err(why) => vec![
            ("diverged".into(), "true".into()),
            ("failure".into(), why.clone()),
        ],
    };
    let first = 1 + row.params.len();
    for (k, v) in summary {
        match header[first..].iter().position(|h| *h == k) {
            Some(i) => out[first + i] = v,
            None => debug_assert!(false, "summary column {k} is not in the header"),
        }
    }
    out
}

/// One CSV field (RFC 4180 quoting).
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn line(cells: &[String]) -> String {
    let mut l = cells.iter().map(|c| field(c)).collect::<Vec<_>>().join(",");
    l.push('\n');
    l
}

/// The CSV of `rows` (sorted here by run id).
pub fn to_csv(header: &[String], rows: &[Row]) -> String {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by_key(|r| r.id);
    let mut s = line(header);
    for r in sorted {
        s.push_str(&line(&cells(header, r)));
    }
    s
}

/// Parses a CSV (RFC 4180: quoted fields may hold commas, quotes and newlines).
pub fn parse_csv(text: &str) -> Result<Vec<Vec<String>>> {
    let mut records = Vec::new();
    let (mut record, mut cell) = (Vec::new(), String::new());
    let mut chars = text.chars().peekable();
    let mut quoted = false;
    let mut any = false;
    while let Some(c) = chars.next() {
        any = true;
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => cell.push(c),
            (false, '"') if cell.is_empty() => quoted = true,
            (false, ',') => record.push(std::mem::take(&mut cell)),
            (false, '\r') => {}
            (false, '\n') => {
                record.push(std::mem::take(&mut cell));
                records.push(std::mem::take(&mut record));
                any = false;
            }
            (false, c) => cell.push(c),
        }
    }
    if quoted {
        bail!("an unterminated quoted field");
    }
    if any {
        record.push(cell);
        records.push(record);
    }
    Ok(records)
}

/// A table read back: its header and rows (cells by column), in file order.
pub struct Parsed {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Parsed {
    pub fn read(path: &Path) -> Result<Parsed> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let mut records = parse_csv(&text).with_context(|| format!("{}", path.display()))?;
        if records.is_empty() {
            bail!("{}: empty, not a results table", path.display());
        }
        let header = records.remove(0);
        if header.first().map(String::as_str) != Some("run") {
            bail!(
                "{}: not a results table of `aerovdc sweep` (no `run` column first)",
                path.display()
            );
        }
        if let Some((i, r)) = records
            .iter()
            .enumerate()
            .find(|(_, r)| r.len() != header.len())
        {
            bail!(
                "{}: row {} has {} cells, the header {}",
                path.display(),
                i + 1,
                r.len(),
                header.len()
            );
        }
        Ok(Parsed {
            header,
            rows: records,
        })
    }

    /// The column `name`'s index.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// Joins the tables of a campaign's shards: the same header, every run once, sorted by run id,
/// no run missing (ids 0..N). The result is the unsharded table, byte for byte.
pub fn merge(tables: &[(String, Parsed)]) -> Result<String> {
    let Some((first_name, first)) = tables.first() else {
        bail!("sweep merge: no table given");
    };
    let mut rows: Vec<(usize, &Vec<String>)> = Vec::new();
    for (name, t) in tables {
        if t.header != first.header {
            bail!("{name}: its columns differ from {first_name}'s: not shards of one campaign");
        }
        for r in &t.rows {
            let id: usize = r[0]
                .parse()
                .map_err(|_| anyhow!("{name}: run id `{}` is not a whole number", r[0]))?;
            rows.push((id, r));
        }
    }
    rows.sort_by_key(|(id, _)| *id);
    if let Some(w) = rows.windows(2).find(|w| w[0].0 == w[1].0) {
        bail!("run {} is in two tables: a shard given twice?", w[0].0);
    }
    let missing: Vec<usize> = rows
        .iter()
        .enumerate()
        .filter(|(i, (id, _))| *i != *id)
        .map(|(i, _)| i)
        .take(1)
        .collect();
    if let Some(m) = missing.first() {
        bail!(
            "run {m} is in no table: a shard is missing ({} runs given)",
            rows.len()
        );
    }
    let mut s = line(&first.header);
    for (_, r) in rows {
        s.push_str(&line(r));
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_quotes_commas_and_newlines() {
        let cells: Vec<String> = ["1", "a,b", "say \"hi\"", "two\nlines", ""]
            .map(String::from)
            .to_vec();
        let text = line(&cells) + &line(&cells);
        assert_eq!(parse_csv(&text).unwrap(), vec![cells.clone(), cells]);
    }

    #[test]
    fn the_header_names_phases_and_joints() {
        let t = Template {
            robot: "r".into(),
            n_arm: 2,
            mission: "thesis-11.1".into(),
            duration: 10.0,
            ground: false,
        };
        let h = header(&["payload_kg".into()], &[t]);
        for k in [
            "run",
            "param.payload_kg",
            "diverged",
            "failure",
            "max_abs_error.joints_rad.2",
            "phases.6-8s.max_abs_error.ee_position_m",
        ] {
            assert!(h.contains(&k.to_string()), "{k} not in {h:?}");
        }
        assert!(!h.iter().any(|k| k.contains("ground")));
    }
}
