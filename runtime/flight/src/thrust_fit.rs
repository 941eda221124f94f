//! Identification of the thrust → PWM map (11.1) from measured samples (§11.2.1: "a
//! least-squares problem was solved to find a set of γ1, γ2, and γ3 which fits best").
//!
//! (11.1) is linear in γ: each sample (F_k, D_k) gives one row `[F_k, √F_k, 1]·γ = D_k`, and γ
//! is the linear least-squares solution (SVD, with the columns scaled to unit norm first so the
//! three bases are weighed alike). The residual RMS is in µs.
//!
//! The CSV read by [`identify_from_csv`] (`aerovdc identify-thrust CSV`) has a header line
//! naming the columns `thrust_n` (N) and `pwm_us` (µs), in any order and among others; blank
//! lines and lines starting with `#` are skipped. A bad line is reported with its line number.

use aerovdc_core::actuation::thrust_pwm::{PwmMapError, ThrustPwm};
use nalgebra::{DMatrix, DVector};
use std::fmt;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why (11.1) could not be fitted.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FitError {
    #[error("{got} samples; the fit of (11.1) needs at least 3")]
    TooFewSamples { got: usize },
    #[error("sample {index} ({thrust}, {pwm}) is not finite")]
    NonFiniteSample { index: usize, thrust: f64, pwm: f64 },
    #[error("sample {index} has negative thrust {thrust} N")]
    NegativeThrust { index: usize, thrust: f64 },
    #[error("the samples span fewer than 3 distinct thrusts: γ1, γ2, γ3 cannot be told apart")]
    Degenerate,
    #[error("the fitted map is not usable: {0}")]
    BadMap(#[from] PwmMapError),
}

/// Fits γ of (11.1) to `(thrust N, pwm µs)` samples by linear least squares.
pub fn fit_thrust_pwm(samples: &[(f64, f64)]) -> Result<ThrustPwm, FitError> {
    if samples.len() < 3 {
        return Err(FitError::TooFewSamples { got: samples.len() });
    }
    for (index, &(thrust, pwm)) in samples.iter().enumerate() {
        if !(thrust.is_finite() && pwm.is_finite()) {
            return Err(FitError::NonFiniteSample { index, thrust, pwm });
        }
        if thrust < 0.0 {
            return Err(FitError::NegativeThrust { index, thrust });
        }
    }
    let n = samples.len();
    let mut a = DMatrix::from_fn(n, 3, |k, j| {
        let f = samples[k].0;
        match j {
            0 => f,
            1 => f.sqrt(),
            _ => 1.0,
        }
    });
    let b = DVector::from_fn(n, |k, _| samples[k].1);
    let mut scale = [1.0; 3];
    for (j, s) in scale.iter_mut().enumerate() {
        let norm = a.column(j).norm();
        if norm == 0.0 {
            return Err(FitError::Degenerate);
        }
        *s = norm;
        a.column_mut(j).unscale_mut(norm);
    }
    let svd = a.svd(true, true);
    let smax = svd.singular_values.max();
    if svd.rank(1e-10 * smax) < 3 {
        return Err(FitError::Degenerate);
    }
    let x = svd.solve(&b, 0.0).map_err(|_| FitError::Degenerate)?;
    Ok(ThrustPwm::new(
        x[0] / scale[0],
        x[1] / scale[1],
        x[2] / scale[2],
    )?)
}

/// The RMS and largest absolute residual `D_k − (11.1)(F_k)` (µs) of `map` over `samples`.
/// Non-finite samples are skipped.
pub fn residuals(map: &ThrustPwm, samples: &[(f64, f64)]) -> (f64, f64) {
    let [g1, g2, g3] = map.gamma();
    let mut sum_sq = 0.0;
    let mut max_abs: f64 = 0.0;
    let mut count = 0usize;
    for &(thrust, pwm) in samples {
        if !(thrust.is_finite() && pwm.is_finite()) || thrust < 0.0 {
            continue;
        }
        // The raw polynomial (no clamp at the parabola top), the quantity least squares fits.
        let r = pwm - (g1 * thrust + g2 * thrust.sqrt() + g3);
        sum_sq += r * r;
        max_abs = max_abs.max(r.abs());
        count += 1;
    }
    let rms = if count == 0 {
        0.0
    } else {
        (sum_sq / count as f64).sqrt()
    };
    (rms, max_abs)
}

/// Why `identify-thrust` failed; each names the file, and the line when it is about one.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IdentifyError {
    #[error("{}: cannot read: {message}", path.display())]
    Io { path: PathBuf, message: String },
    #[error("{}: no header line (expected columns thrust_n,pwm_us)", path.display())]
    Empty { path: PathBuf },
    #[error("{}:{line}: header has no column `{column}` (expected columns thrust_n,pwm_us)", path.display())]
    MissingColumn {
        path: PathBuf,
        line: usize,
        column: &'static str,
    },
    #[error("{}:{line}: {message}", path.display())]
    BadLine {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{}: {source}", path.display())]
    Fit { path: PathBuf, source: FitError },
}

/// Reads `(thrust_n, pwm_us)` samples from a CSV file (format in the module doc).
pub fn read_thrust_csv(path: impl AsRef<Path>) -> Result<Vec<(f64, f64)>, IdentifyError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| IdentifyError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse_thrust_csv(&text, path)
}

/// Parses CSV text; `path` only names the source in errors.
pub fn parse_thrust_csv(text: &str, path: &Path) -> Result<Vec<(f64, f64)>, IdentifyError> {
    let bad_line = |line: usize, message: String| IdentifyError::BadLine {
        path: path.to_path_buf(),
        line,
        message,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));

    let (header_line, header) = lines.next().ok_or_else(|| IdentifyError::Empty {
        path: path.to_path_buf(),
    })?;
    let names: Vec<String> = header
        .split(',')
        .map(|h| h.trim().to_ascii_lowercase())
        .collect();
    let column = |name: &'static str| {
        names
            .iter()
            .position(|h| h == name)
            .ok_or(IdentifyError::MissingColumn {
                path: path.to_path_buf(),
                line: header_line,
                column: name,
            })
    };
    let thrust_col = column("thrust_n")?;
    let pwm_col = column("pwm_us")?;

    let mut samples = Vec::new();
    for (line, content) in lines {
        let fields: Vec<&str> = content.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(bad_line(
                line,
                format!(
                    "{} columns, the header has {}: `{content}`",
                    fields.len(),
                    names.len()
                ),
            ));
        }
        let value = |col: usize, name: &str| -> Result<f64, IdentifyError> {
            let field = fields[col];
            match field.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(bad_line(line, format!("{name} `{field}` is not finite"))),
                Err(_) => Err(bad_line(line, format!("{name} `{field}` is not a number"))),
            }
        };
        let thrust = value(thrust_col, "thrust_n")?;
        let pwm = value(pwm_col, "pwm_us")?;
        if thrust < 0.0 {
            return Err(bad_line(
                line,
                format!("thrust_n {thrust} is negative (rotors only push)"),
            ));
        }
        samples.push((thrust, pwm));
    }
    Ok(samples)
}

/// The result of `aerovdc identify-thrust`: fitted γ of (11.1) and the fit quality.
#[derive(Clone, Debug, PartialEq)]
pub struct ThrustIdentification {
    pub source: PathBuf,
    pub map: ThrustPwm,
    pub n_samples: usize,
    /// Residual RMS (µs).
    pub rms_us: f64,
    /// Largest absolute residual (µs).
    pub max_abs_us: f64,
}

impl fmt::Display for ThrustIdentification {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [g1, g2, g3] = self.map.gamma();
        writeln!(
            f,
            "thrust-PWM map (11.1) D = γ1·F + γ2·√F + γ3, fitted to {} samples of {}",
            self.n_samples,
            self.source.display()
        )?;
        writeln!(f, "  γ1 = {g1:.4} µs/N")?;
        writeln!(f, "  γ2 = {g2:.4} µs/√N")?;
        writeln!(f, "  γ3 = {g3:.4} µs")?;
        write!(
            f,
            "  residual RMS = {:.3} µs, max |residual| = {:.3} µs",
            self.rms_us, self.max_abs_us
        )
    }
}

/// Reads the CSV at `path`, fits (11.1) and reports γ with the residuals.
pub fn identify_from_csv(path: impl AsRef<Path>) -> Result<ThrustIdentification, IdentifyError> {
    let path = path.as_ref();
    let samples = read_thrust_csv(path)?;
    let map = fit_thrust_pwm(&samples).map_err(|source| IdentifyError::Fit {
        path: path.to_path_buf(),
        source,
    })?;
    let (rms_us, max_abs_us) = residuals(&map, &samples);
    Ok(ThrustIdentification {
        source: path.to_path_buf(),
        map,
        n_samples: samples.len(),
        rms_us,
        max_abs_us,
    })
}
