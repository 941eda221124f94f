//! The campaign file of `aerovdc sweep SPEC.toml` (docs/campaigns.md) and its expansion into an
//! ordered list of runs, each with a stable id.
//!
//! ```toml
//! name = "thesis-11.1-payload"
//! [defaults]                  # one value per parameter, for every run
//! robot = "thesis_sim_octo_arm2"
//! mission = "thesis-11.1"
//! [[grid]]                    # a cartesian product; the campaign is the union of its blocks
//! controller = ["I"]
//! adaptation = [true, false]
//! payload_kg = { from = 0.0, to = 1.0, steps = 6 }
//! [[grid]]
//! controller = ["pid"]
//! payload_kg = { from = 0.0, to = 1.0, steps = 6 }
//! [random]                    # `draws` draws for every grid point (the same draws for each)
//! draws = 4
//! seed = 7
//! [random.params]
//! mass_scale = { uniform = [0.8, 1.2] }
//! ```
//!
//! The runs are, in id order: for each grid block in file order, for each point of its product
//! (keys in alphabetical order, the last fastest), for each random draw. The draws come from
//! ChaCha8 seeded with `random.seed` (portable: the same numbers on every machine), drawn once
//! for the whole campaign, parameter by parameter in alphabetical order within a draw.

use super::params::{Kind, Param, Value};
use anyhow::{anyhow, bail, Result};
use rand::{Rng, SeedableRng};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Spanned;

type Table = BTreeMap<String, Spanned<toml::Value>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    name: Option<String>,
    /// A controller configuration instead of `robots/NAME.toml`, relative to the spec file.
    config: Option<PathBuf>,
    #[serde(default)]
    defaults: Table,
    #[serde(default)]
    grid: Vec<Table>,
    random: Option<RandomFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RandomFile {
    draws: usize,
    seed: u64,
    params: Table,
}

/// How a random parameter is drawn.
#[derive(Clone, Debug, PartialEq)]
enum Distribution {
    Uniform(f64, f64),
    Normal(f64, f64),
    UniformInt(i64, i64),
    Choice(Vec<Value>),
}

/// One simulation of a campaign: its id (its index in the campaign) and its parameters, in the
/// order of the [`Param`] variants.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    pub id: usize,
    pub values: Vec<(Param, Value)>,
}

impl Run {
    pub fn get(&self, p: &Param) -> Option<&Value> {
        self.values.iter().find(|(q, _)| q == p).map(|(_, v)| v)
    }
}

/// A campaign, expanded.
#[derive(Clone, Debug)]
pub struct Spec {
    pub name: String,
    /// The directory of the spec file (relative paths in it are relative to it).
    pub dir: PathBuf,
    pub config: Option<PathBuf>,
    /// Every parameter that some run sets, in the order of the [`Param`] variants: the table's columns.
    pub params: Vec<Param>,
    /// The parameters drawn at random.
    pub random: Vec<Param>,
    pub runs: Vec<Run>,
}

/// `file:line: ` of a byte offset.
fn at(file: &str, text: &str, offset: usize) -> String {
    let line = text[..offset.min(text.len())].matches('\n').count() + 1;
    format!("{file}:{line}")
}

impl Spec {
    /// Reads and expands a campaign file.
    pub fn load(path: &Path) -> Result<Spec> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow!("cannot read the campaign {}: {e}", path.display()))?;
        let dir = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        Spec::parse(&text, &path.display().to_string(), dir)
    }

    /// Parses and expands campaign `text` (`file` names it in errors).
    pub fn parse(text: &str, file: &str, dir: PathBuf) -> Result<Spec> {
        let f: SpecFile = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|s| at(file, text, s.start));
            anyhow!(
                "{}: {}",
                line.unwrap_or_else(|| file.to_string()),
                e.message()
            )
        })?;
        let err = |what: &str, sp: &Spanned<toml::Value>, why: String| {
            anyhow!("{}: {what}: {why}", at(file, text, sp.span().start))
        };
        let param = |table: &str, key: &str, sp: &Spanned<toml::Value>| {
            Param::parse(key).map_err(|why| err(&format!("{table}.{key}"), sp, why))
        };

        let mut defaults = Vec::new();
        for (k, v) in &f.defaults {
            let p = param("defaults", k, v)?;
            let value = p
                .value(v.get_ref())
                .map_err(|why| err(&format!("defaults.{k}"), v, why))?;
            defaults.push((p, value));
        }

        // Each grid block: its axes (parameter, values), in key order.
        let mut blocks: Vec<Vec<(Param, Vec<Value>)>> = Vec::new();
        for (b, table) in f.grid.iter().enumerate() {
            let mut axes = Vec::new();
            for (k, v) in table {
                let what = format!("grid[{b}].{k}");
                let p = param(&format!("grid[{b}]"), k, v)?;
                let values = axis(&p, v.get_ref()).map_err(|why| err(&what, v, why))?;
                if values.is_empty() {
                    return Err(err(&what, v, "an empty range: no value to run".into()));
                }
                axes.push((p, values));
            }
            blocks.push(axes);
        }
        if blocks.is_empty() {
            blocks.push(Vec::new());
        }

        let mut random = Vec::new();
        let mut draws: Vec<Vec<(Param, Value)>> = vec![Vec::new()];
        if let Some(r) = &f.random {
            if r.draws == 0 {
                bail!("{file}: random.draws = 0: no run to make (omit [random] instead)");
            }
            let mut dists = Vec::new();
            for (k, v) in &r.params {
                let what = format!("random.params.{k}");
                let p = param("random.params", k, v)?;
                let d = distribution(&p, v.get_ref()).map_err(|why| err(&what, v, why))?;
                if blocks.iter().flatten().any(|(q, _)| *q == p) {
                    return Err(err(
                        &what,
                        v,
                        "also a grid axis: a parameter is either a grid axis or drawn".into(),
                    ));
                }
                dists.push((p, d));
            }
            if dists.is_empty() {
                bail!("{file}: [random.params] is empty: nothing to draw");
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(r.seed);
            draws = (0..r.draws)
                .map(|_| {
                    dists
                        .iter()
                        .map(|(p, d)| (p.clone(), sample(d, &mut rng)))
                        .collect()
                })
                .collect();
            random = dists.into_iter().map(|(p, _)| p).collect();
        }

        let mut runs = Vec::new();
        for axes in &blocks {
            let points: usize = axes.iter().map(|(_, v)| v.len()).product();
            for k in 0..points {
                // Mixed radix, the last axis fastest.
                let mut rest = k;
                let mut point = vec![Value::Int(0); axes.len()];
                for (i, (_, values)) in axes.iter().enumerate().rev() {
                    point[i] = values[rest % values.len()].clone();
                    rest /= values.len();
                }
                for draw in &draws {
                    let mut values: Vec<(Param, Value)> = defaults.clone();
                    let set = |values: &mut Vec<(Param, Value)>, p: &Param, v: &Value| match values
                        .iter_mut()
                        .find(|(q, _)| q == p)
                    {
                        Some(slot) => slot.1 = v.clone(),
                        None => values.push((p.clone(), v.clone())),
                    };
                    for ((p, _), v) in axes.iter().zip(&point) {
                        set(&mut values, p, v);
                    }
                    for (p, v) in draw {
                        set(&mut values, p, v);
                    }
                    values.sort_by(|a, b| a.0.cmp(&b.0));
                    runs.push(Run {
                        id: runs.len(),
                        values,
                    });
                }
            }
        }
        let mut params: Vec<Param> = runs
            .iter()
            .flat_map(|r| r.values.iter().map(|(p, _)| p.clone()))
            .collect();
        params.sort();
        params.dedup();
        let spec = Spec {
            name: f.name.unwrap_or_else(|| {
                Path::new(file)
                    .file_stem()
                    .map_or("campaign".into(), |s| s.to_string_lossy().into_owned())
            }),
            config: f.config.map(|c| dir.join(c)),
            dir,
            params,
            random,
            runs,
        };
        spec.check(file)?;
        Ok(spec)
    }

    /// The rules that hold across parameters.
    fn check(&self, file: &str) -> Result<()> {
        for p in [Param::Robot, Param::Mission] {
            if let Some(r) = self.runs.iter().find(|r| r.get(&p).is_none()) {
                bail!(
                    "{file}: run {} has no {}: give it in [defaults] or a [[grid]] block",
                    r.id,
                    p.name()
                );
            }
        }
        for r in &self.runs {
            let pid = matches!(r.get(&Param::Controller), Some(Value::Str(c)) if c.eq_ignore_ascii_case("pid"));
            if pid {
                if let Some((p, _)) = r
                    .values
                    .iter()
                    .find(|(p, _)| *p == Param::Adaptation || matches!(p, Param::Gain(_)))
                {
                    bail!(
                        "{file}: run {} flies the PID with {} set: the PID's gains are designed \
                         from the model and it adapts nothing; set {} in a [[grid]] block of \
                         the VDC runs only",
                        r.id,
                        p.name(),
                        p.name()
                    );
                }
            }
            let perfect = !matches!(r.get(&Param::Sensors), Some(Value::Str(s)) if s != "perfect");
            if perfect && r.get(&Param::Seed).is_some() && self.varies(&Param::Seed) {
                bail!(
                    "{file}: seed varies but run {} has sensors = perfect, where every seed \
                     flies the same: set sensors = \"noisy\" (or \"sampled\") for it",
                    r.id
                );
            }
        }
        Ok(())
    }

    /// Whether `p` takes more than one value across the runs.
    pub fn varies(&self, p: &Param) -> bool {
        let mut it = self.runs.iter().map(|r| r.get(p));
        let first = it.next().flatten();
        it.any(|v| v != first)
    }
}

/// The values of one grid axis: a list, or `{ from, to, steps }` (inclusive, evenly spaced), or
/// for an integer `{ from, to }` (inclusive, step 1).
fn axis(p: &Param, v: &toml::Value) -> Result<Vec<Value>, String> {
    match v {
        toml::Value::Array(items) => items.iter().map(|x| p.value(x)).collect(),
        toml::Value::Table(t) => {
            let keys: Vec<&str> = t.keys().map(String::as_str).collect();
            let num = |k: &str| match t.get(k) {
                Some(toml::Value::Float(x)) => Ok(*x),
                Some(toml::Value::Integer(i)) => Ok(*i as f64),
                Some(other) => Err(format!("`{k}` must be a number, got {other}")),
                None => Err(format!("a range needs `{k}`")),
            };
            if let Some(bad) = keys.iter().find(|k| !["from", "to", "steps"].contains(k)) {
                return Err(format!(
                    "unknown key `{bad}` in a range; expected from, to, steps"
                ));
            }
            match p.kind() {
                Kind::Int if !t.contains_key("steps") => {
                    let (a, b) = (num("from")? as i64, num("to")? as i64);
                    Ok((a..=b).map(Value::Int).collect())
                }
                Kind::Float => {
                    let (a, b, n) = (num("from")?, num("to")?, num("steps")?);
                    if !(a.is_finite() && b.is_finite()) {
                        return Err("from and to must be finite".into());
                    }
                    if n.fract() != 0.0 || n < 0.0 {
                        return Err(format!("steps = {n} must be a whole number ≥ 0"));
                    }
                    let n = n as usize;
                    Ok((0..n)
                        .map(|k| {
                            let x = if n == 1 {
                                a
                            } else {
                                a + (b - a) * k as f64 / (n - 1) as f64
                            };
                            Value::Float(tidy(x))
                        })
                        .collect())
                }
                _ => Err(format!(
                    "a {{ from, to{} }} range is for a number; give a list",
                    if p.kind() == Kind::Int { "" } else { ", steps" }
                )),
            }
        }
        single => Err(format!(
            "a grid axis is a list or a range {{ from, to, steps }}, got {single} (one value \
             for every run goes in [defaults])"
        )),
    }
}

/// `x` rounded to 12 significant digits (0.30000000000000004 → 0.3 in the table).
fn tidy(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// `{ uniform = [a, b] }`, `{ normal = [mean, sigma] }`, `{ uniform_int = [a, b] }` (inclusive)
/// or `{ choice = [...] }`.
fn distribution(p: &Param, v: &toml::Value) -> Result<Distribution, String> {
    let toml::Value::Table(t) = v else {
        return Err(format!(
            "expected {{ uniform = [a, b] }}, {{ normal = [mean, sigma] }}, {{ uniform_int = \
             [a, b] }} or {{ choice = [...] }}, got {v}"
        ));
    };
    if t.len() != 1 {
        return Err("one distribution: uniform, normal, uniform_int or choice".into());
    }
    let (name, arg) = t.iter().next().expect("one entry");
    let pair = || -> Result<(f64, f64), String> {
        match arg.as_array().map(Vec::as_slice) {
            Some([a, b]) => {
                let f = |x: &toml::Value| {
                    x.as_float()
                        .or(x.as_integer().map(|i| i as f64))
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| format!("{name}: {x} is not a finite number"))
                };
                Ok((f(a)?, f(b)?))
            }
            _ => Err(format!("{name} takes two numbers, got {arg}")),
        }
    };
    let d = match name.as_str() {
        "uniform" => {
            let (a, b) = pair()?;
            if a > b {
                return Err(format!("uniform = [{a}, {b}]: an empty range"));
            }
            Distribution::Uniform(a, b)
        }
        "normal" => {
            let (m, s) = pair()?;
            if s < 0.0 {
                return Err(format!("normal = [{m}, {s}]: sigma must be ≥ 0"));
            }
            Distribution::Normal(m, s)
        }
        "uniform_int" => {
            let (a, b) = pair()?;
            if a > b || a.fract() != 0.0 || b.fract() != 0.0 {
                return Err(format!(
                    "uniform_int = [{a}, {b}]: two whole numbers, a ≤ b"
                ));
            }
            Distribution::UniformInt(a as i64, b as i64)
        }
        "choice" => {
            let items = arg
                .as_array()
                .ok_or_else(|| format!("choice takes a list, got {arg}"))?;
            if items.is_empty() {
                return Err("choice = []: an empty list".into());
            }
            Distribution::Choice(items.iter().map(|x| p.value(x)).collect::<Result<_, _>>()?)
        }
        other => {
            return Err(format!(
                "unknown distribution `{other}`; expected uniform, normal, uniform_int or choice"
            ))
        }
    };
    let kind_ok = match &d {
        Distribution::Uniform(..) | Distribution::Normal(..) => p.kind() == Kind::Float,
        Distribution::UniformInt(..) => p.kind() == Kind::Int,
        Distribution::Choice(_) => true,
    };
    if !kind_ok {
        return Err(format!(
            "{} is {}: this distribution does not fit it",
            p.name(),
            p.kind().describe()
        ));
    }
    Ok(d)
}

fn sample(d: &Distribution, rng: &mut impl Rng) -> Value {
    match d {
        Distribution::Uniform(a, b) => Value::Float(a + (b - a) * rng.random::<f64>()),
        Distribution::Normal(m, s) => {
            // Box–Muller: portable, no extra crate.
            let u1: f64 = 1.0 - rng.random::<f64>();
            let u2: f64 = rng.random::<f64>();
            let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            Value::Float(m + s * z)
        }
        Distribution::UniformInt(a, b) => Value::Int(rng.random_range(*a..=*b)),
        Distribution::Choice(items) => items[rng.random_range(0..items.len())].clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Spec> {
        Spec::parse(text, "t.toml", PathBuf::new())
    }

    const BASE: &str = "[defaults]\nrobot = \"thesis_sim_octo_arm2\"\nmission = \"thesis-11.1\"\n";

    #[test]
    fn grid_blocks_expand_in_order() {
        let s = parse(&format!(
            "{BASE}[[grid]]\ncontroller = [\"I\"]\nadaptation = [true, false]\n\
             payload_kg = {{ from = 0.0, to = 1.0, steps = 11 }}\n\
             [[grid]]\ncontroller = [\"pid\"]\npayload_kg = [0.0, 0.5]\n"
        ))
        .unwrap();
        assert_eq!(s.runs.len(), 2 * 11 + 2);
        // Keys in alphabetical order, the last fastest, values in the file's order.
        assert_eq!(s.runs[0].get(&Param::Adaptation), Some(&Value::Bool(true)));
        assert_eq!(s.runs[3].get(&Param::PayloadKg), Some(&Value::Float(0.3)));
        assert_eq!(
            s.runs[11].get(&Param::Adaptation),
            Some(&Value::Bool(false))
        );
        assert_eq!(s.runs[23].get(&Param::Adaptation), None);
        assert!(s.runs.iter().enumerate().all(|(i, r)| r.id == i));
        assert!(s.varies(&Param::PayloadKg) && !s.varies(&Param::Robot));
    }

    #[test]
    fn random_draws_are_seeded_and_shared_by_the_grid_points() {
        let text = format!(
            "{BASE}[[grid]]\ncontroller = [\"I\", \"II\"]\n[random]\ndraws = 3\nseed = 7\n\
             [random.params]\nmass_scale = {{ uniform = [0.8, 1.2] }}\n"
        );
        let (a, b) = (parse(&text).unwrap(), parse(&text).unwrap());
        assert_eq!(a.runs, b.runs);
        assert_eq!(a.runs.len(), 6);
        let m = |i: usize| a.runs[i].get(&Param::MassScale).cloned();
        assert_eq!(m(0), m(3));
        assert_ne!(m(0), m(1));
        let Some(Value::Float(x)) = m(0) else {
            panic!()
        };
        assert!((0.8..=1.2).contains(&x));
    }

    #[test]
    fn bad_specs_say_where_and_why() {
        let e = |t: &str| format!("{:#}", parse(t).unwrap_err());
        let unknown = e(&format!("{BASE}[[grid]]\npayload = [0.5]\n"));
        assert!(unknown.contains("t.toml:5") && unknown.contains("unknown parameter `payload`"));
        assert!(unknown.contains("payload_kg"), "{unknown}");
        let empty = e(&format!(
            "{BASE}[[grid]]\npayload_kg = {{ from = 0, to = 1, steps = 0 }}\n"
        ));
        assert!(
            empty.contains("t.toml:5") && empty.contains("empty range"),
            "{empty}"
        );
        let top = e("robots = 1\n");
        assert!(top.contains("t.toml:1") && top.contains("robots"), "{top}");
        let typ = e(&format!("{BASE}[[grid]]\nadaptation = [1]\n"));
        assert!(typ.contains("true or false"), "{typ}");
        let ctl = e(&format!("{BASE}[[grid]]\ncontroller = [\"V\"]\n"));
        assert!(ctl.contains("I, II, III, IV or pid"), "{ctl}");
        let pid = e(&format!(
            "{BASE}[[grid]]\ncontroller = [\"pid\"]\nadaptation = [false]\n"
        ));
        assert!(pid.contains("PID"), "{pid}");
        let seed = e(&format!("{BASE}[[grid]]\nseed = {{ from = 1, to = 3 }}\n"));
        assert!(seed.contains("sensors"), "{seed}");
        let no_robot = e("[[grid]]\nmission = [\"thesis-11.1\"]\n");
        assert!(no_robot.contains("no robot"), "{no_robot}");
        let gain = e(&format!("{BASE}[defaults]\n"));
        assert!(gain.contains("defaults"), "{gain}");
        let g = e(&format!("{BASE}[[grid]]\n\"gains.lambda_w\" = [1.0]\n"));
        assert!(g.contains("gains.lambda_z"), "{g}");
    }
}
