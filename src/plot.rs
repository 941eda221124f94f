//! PNG plots of simulation results, laid out like the thesis figures: time-series panels
//! stacked vertically on a shared time axis ([`write_png`]) and XY plots with equal axis
//! scaling ([`write_xy_png`]).
//!
//! Text (title, axis labels, tick labels, legends, marker labels) is drawn with a TrueType font
//! found at run time: the file named by the `AEROVDC_FONT` environment variable if it is set,
//! otherwise the first of [`FONT_PATHS`] that loads. Without a usable font the plots are drawn
//! without any text, which [`PlotReport::text`] reports. Plotting never panics: bad data is
//! skipped and drawing failures are returned as [`PlotError`].

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{register_font, FontStyle};

/// One line of a panel: `y[i]` at time `t[i]` (extra samples of the longer vector are ignored).
pub struct Series {
    /// The legend entry.
    pub name: String,
    /// Sample times.
    pub t: Vec<f64>,
    /// Sample values.
    pub y: Vec<f64>,
}

/// One chart: shared time axis, its own y label, several series, optional horizontal reference
/// lines (e.g. ±tolerance, drawn dashed/grey).
pub struct Panel {
    /// The y axis label, e.g. `"e_x [m]"`.
    pub y_label: String,
    /// The lines, in distinct colours; a legend is drawn when there are two or more.
    pub series: Vec<Series>,
    /// Horizontal reference lines at these y values (always inside the y range).
    pub bands: Vec<f64>,
}

/// A PNG with panels stacked vertically (thesis-style figures), optional vertical markers (e.g.
/// phase boundaries / the grasp at 6 s) drawn on every panel.
///
/// The image is [`WIDTH`] × (`70 + 250·panels`) pixels: a 40 px title band, 250 px per panel and
/// 30 px for the time axis label under the bottom panel.
pub struct Figure {
    /// The file written in the output directory; `.png` is appended unless it ends so.
    pub file_name: String,
    /// Drawn centred above the panels.
    pub title: String,
    /// The time axis label, drawn under the bottom panel, e.g. `"t [s]"`.
    pub x_label: String,
    /// The charts, top to bottom; at least one.
    pub panels: Vec<Panel>,
    /// Vertical dashed lines at these times on every panel, labelled on the top panel.
    pub markers: Vec<(f64, String)>,
}

/// What a plot call wrote.
pub struct PlotReport {
    /// The PNG file.
    pub path: PathBuf,
    /// Whether text was drawn (false: no usable font was found).
    pub text: bool,
}

/// Why a plot could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The file name is empty or is not a plain file name (it has a directory part).
    #[error("invalid plot file name {0:?}")]
    FileName(String),
    /// A [`Figure`] without panels.
    #[error("figure {0:?} has no panels")]
    NoPanels(String),
    /// The output directory could not be created.
    #[error("cannot create plot directory {dir}: {source}")]
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Drawing or encoding the PNG failed.
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The PNG file.
        path: PathBuf,
        /// The plotters error.
        message: String,
    },
}

/// Width of every image, in pixels.
pub const WIDTH: u32 = 1000;
/// Height of one panel of a [`Figure`], in pixels.
pub const PANEL_HEIGHT: u32 = 250;
/// Height of the title band of every image, in pixels.
const TITLE_HEIGHT: u32 = 40;
/// Extra height under the bottom panel of a [`Figure`] for the time axis label, in pixels.
const X_DESC_HEIGHT: u32 = 30;
/// Height of an XY image (square, title included), in pixels.
const XY_HEIGHT: u32 = WIDTH;

/// Font files tried in order when `AEROVDC_FONT` is not set.
pub const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/Library/Fonts/Arial.ttf",
    r"C:\Windows\Fonts\arial.ttf",
];

/// Values larger than this in magnitude are skipped like non-finite ones (plotters' tick
/// computation does not terminate on infinite ranges).
const MAX_ABS: f64 = 1e100;

/// Line colours (matplotlib's `tab10`), cycled.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
/// Reference lines (bands).
const BAND_COLOR: RGBColor = RGBColor(150, 150, 150);
/// Vertical markers.
const MARKER_COLOR: RGBColor = RGBColor(90, 90, 90);
/// Grid lines.
const GRID_COLOR: RGBColor = RGBColor(225, 225, 225);

/// Writes `fig` as `dir/fig.file_name` (creating `dir` if missing).
pub fn write_png(fig: &Figure, dir: &Path) -> Result<PlotReport, PlotError> {
    if fig.panels.is_empty() {
        return Err(PlotError::NoPanels(fig.title.clone()));
    }
    let path = png_path(dir, &fig.file_name)?;
    let font = find_font();
    let font = font.as_deref();
    let n = u32::try_from(fig.panels.len()).unwrap_or(u32::MAX);
    let height = n
        .saturating_mul(PANEL_HEIGHT)
        .saturating_add(TITLE_HEIGHT + X_DESC_HEIGHT);
    let size = (WIDTH, height);
    let t_range = padded_range(
        fig.panels
            .iter()
            .flat_map(|p| &p.series)
            .flat_map(|s| points(&s.t, &s.y).map(|(t, _)| t)),
        false,
    );
    let draw = || -> Result<(), String> {
        let root = BitMapBackend::new(&path, size).into_drawing_area();
        root.fill(&WHITE).map_err(msg)?;
        let (title_area, rest) = root.split_vertically(TITLE_HEIGHT);
        draw_title(&title_area, &fig.title, font)?;
        let mut rest = rest;
        for (i, panel) in fig.panels.iter().enumerate() {
            // The bottom panel takes what is left: its height plus the time axis label.
            let last = i + 1 == fig.panels.len();
            let area = if last {
                rest.clone()
            } else {
                let (area, below) = rest.split_vertically(PANEL_HEIGHT);
                rest = below;
                area
            };
            let x_label = last.then_some(fig.x_label.as_str());
            draw_panel(
                &area,
                panel,
                t_range.clone(),
                x_label,
                &fig.markers,
                i == 0,
                font,
            )?;
        }
        root.present().map_err(msg)
    };
    let drawn = draw();
    report(path, font.is_some(), drawn)
}

/// An XY plot (e.g. the base XY drift: x vs y), one or more series, equal axis scaling.
///
/// Each series is `(name, x, y)`; the image is [`WIDTH`] × [`WIDTH`] pixels, written as
/// `dir/file_name` (creating `dir` if missing; `.png` is appended unless it ends so).
pub fn write_xy_png(
    file_name: &str,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
    dir: &Path,
) -> Result<PlotReport, PlotError> {
    let path = png_path(dir, file_name)?;
    let font = find_font();
    let font = font.as_deref();
    let all = || series.iter().flat_map(|(_, x, y)| points(x, y));
    let x_range = padded_range(all().map(|(x, _)| x), true);
    let y_range = padded_range(all().map(|(_, y)| y), true);
    let draw = || -> Result<(), String> {
        let root = BitMapBackend::new(&path, (WIDTH, XY_HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(msg)?;
        let (title_area, area) = root.split_vertically(TITLE_HEIGHT);
        draw_title(&title_area, title, font)?;
        let mut builder = chart_builder(&area, font.is_some(), true);
        // Measure the plotting area, then widen one range so that a metre is as long on both axes.
        let (w, h) = builder
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(msg)?
            .plotting_area()
            .dim_in_pixel();
        let (x_range, y_range) = equal_scale(x_range.clone(), y_range.clone(), (w, h));
        let mut chart = builder.build_cartesian_2d(x_range, y_range).map_err(msg)?;
        draw_mesh(&mut chart, Some(x_label), y_label, font)?;
        for (i, (name, x, y)) in series.iter().enumerate() {
            draw_series(&mut chart, name, x, y, PALETTE[i % PALETTE.len()])?;
        }
        finish_chart(&mut chart, series.len(), font)?;
        root.present().map_err(msg)
    };
    let drawn = draw();
    report(path, font.is_some(), drawn)
}

/// The outcome of drawing `path`: the report, or the drawing error naming the file.
fn report(path: PathBuf, text: bool, drawn: Result<(), String>) -> Result<PlotReport, PlotError> {
    match drawn {
        Ok(()) => Ok(PlotReport { path, text }),
        Err(message) => Err(PlotError::Draw { path, message }),
    }
}

/// The chart type every panel and XY plot draws on.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws one panel of a [`Figure`] on `area`; `x_label` is given for the bottom panel only and
/// the markers are labelled on the top panel only.
fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    panel: &Panel,
    t_range: Range<f64>,
    x_label: Option<&str>,
    markers: &[(f64, String)],
    label_markers: bool,
    font: Option<&str>,
) -> Result<(), String> {
    let y_values = panel
        .series
        .iter()
        .flat_map(|s| points(&s.t, &s.y).map(|(_, y)| y))
        .chain(panel.bands.iter().copied().filter(|&b| plottable(b)));
    let y_range = padded_range(y_values, true);
    let mut builder = chart_builder(area, font.is_some(), x_label.is_some());
    let mut chart = builder
        .build_cartesian_2d(t_range.clone(), y_range.clone())
        .map_err(msg)?;
    draw_mesh(&mut chart, x_label, &panel.y_label, font)?;
    for &b in panel.bands.iter().filter(|&&b| plottable(b)) {
        let line = vec![(t_range.start, b), (t_range.end, b)];
        chart
            .draw_series(DashedLineSeries::new(
                line,
                8,
                5,
                BAND_COLOR.stroke_width(1),
            ))
            .map_err(msg)?;
    }
    for (t, label) in markers.iter().filter(|(t, _)| t_range.contains(t)) {
        let line = vec![(*t, y_range.start), (*t, y_range.end)];
        chart
            .draw_series(DashedLineSeries::new(
                line,
                6,
                4,
                MARKER_COLOR.stroke_width(1),
            ))
            .map_err(msg)?;
        if let (true, Some(family)) = (label_markers, font) {
            let style = TextStyle::from((family, 14)).color(&MARKER_COLOR);
            let text =
                EmptyElement::at((*t, y_range.end)) + Text::new(label.clone(), (4, 4), style);
            chart.draw_series(std::iter::once(text)).map_err(msg)?;
        }
    }
    for (i, s) in panel.series.iter().enumerate() {
        draw_series(&mut chart, &s.name, &s.t, &s.y, PALETTE[i % PALETTE.len()])?;
    }
    finish_chart(&mut chart, panel.series.len(), font)
}

/// A chart builder on `area` with room for tick labels and axis labels when text is drawn.
fn chart_builder<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    text: bool,
    x_desc: bool,
) -> ChartBuilder<'a, 'b, BitMapBackend<'b>> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(8)
        .margin_bottom(8)
        .margin_left(10)
        .margin_right(35);
    if text {
        let x_area = if x_desc { 30 + X_DESC_HEIGHT } else { 30 };
        builder.x_label_area_size(x_area).y_label_area_size(90);
    } else {
        // Without text there are no label areas (plotters would need a font to lay them out).
        builder.margin_left(20);
    }
    builder
}

/// Grid, axes, tick labels and axis labels (the latter two only with a font), and a frame.
fn draw_mesh(
    chart: &mut Chart<'_, '_>,
    x_label: Option<&str>,
    y_label: &str,
    font: Option<&str>,
) -> Result<(), String> {
    // A tick label at the right end of the x axis would be cut in half by the label area.
    let x = chart.x_range();
    let x_format = |v: &f64| match *v > x.end - 0.025 * (x.end - x.start) {
        true => String::new(),
        false => RangedCoordf64::format(v),
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&x_format)
        .y_labels(7)
        .max_light_lines(0)
        .bold_line_style(GRID_COLOR)
        .axis_style(BLACK);
    if let Some(family) = font {
        mesh.label_style((family, 15))
            .axis_desc_style((family, 17))
            .y_desc(y_label);
        if let Some(x_label) = x_label {
            mesh.x_desc(x_label);
        }
    }
    mesh.draw().map_err(msg)?;
    let frame = chart.plotting_area().strip_coord_spec();
    let (w, h) = frame.dim_in_pixel();
    let corners = [(0, 0), (w as i32 - 1, h as i32 - 1)];
    frame
        .draw(&Rectangle::new(corners, BLACK.stroke_width(1)))
        .map_err(msg)
}

/// Draws one series as lines through its finite samples (broken at skipped samples; an isolated
/// sample is a dot) and registers its legend entry.
fn draw_series(
    chart: &mut Chart<'_, '_>,
    name: &str,
    x: &[f64],
    y: &[f64],
    color: RGBColor,
) -> Result<(), String> {
    let style = color.stroke_width(2);
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (x, y) in x.iter().zip(y) {
        let run = runs
            .last_mut()
            .expect("runs starts non-empty and only grows");
        if plottable(*x) && plottable(*y) {
            run.push((*x, *y));
        } else if !run.is_empty() {
            runs.push(Vec::new());
        }
    }
    for (i, run) in runs.into_iter().enumerate() {
        if run.len() == 1 {
            chart
                .draw_series(std::iter::once(Circle::new(run[0], 2, color.filled())))
                .map_err(msg)?;
        }
        let anno = chart
            .draw_series(LineSeries::new(run, style))
            .map_err(msg)?;
        if i == 0 {
            anno.label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
    }
    Ok(())
}

/// The legend, when there is text and two or more series.
fn finish_chart<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    n_series: usize,
    font: Option<&str>,
) -> Result<(), String> {
    match font {
        Some(family) if n_series >= 2 => chart
            .configure_series_labels()
            .label_font((family, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(msg),
        _ => Ok(()),
    }
}

/// The title, centred in its band (nothing without a font).
fn draw_title(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    title: &str,
    font: Option<&str>,
) -> Result<(), String> {
    let Some(family) = font else { return Ok(()) };
    let style = TextStyle::from((family, 22)).pos(Pos::new(HPos::Center, VPos::Center));
    let center = (area.dim_in_pixel().0 as i32 / 2, TITLE_HEIGHT as i32 / 2);
    area.draw(&Text::new(title, center, style)).map_err(msg)
}

/// `dir/file_name` with a `.png` extension, creating `dir`.
fn png_path(dir: &Path, file_name: &str) -> Result<PathBuf, PlotError> {
    let plain = Path::new(file_name)
        .file_name()
        .is_some_and(|f| f == file_name);
    if !plain {
        return Err(PlotError::FileName(file_name.to_string()));
    }
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    })?;
    let mut name = file_name.to_string();
    if !name.to_ascii_lowercase().ends_with(".png") {
        name.push_str(".png");
    }
    Ok(dir.join(name))
}

/// Whether a value can be drawn (finite and at most [`MAX_ABS`] in magnitude).
fn plottable(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_ABS
}

/// The drawable `(x, y)` samples.
fn points<'a>(x: &'a [f64], y: &'a [f64]) -> impl Iterator<Item = (f64, f64)> + 'a {
    x.iter()
        .zip(y)
        .map(|(x, y)| (*x, *y))
        .filter(|(x, y)| plottable(*x) && plottable(*y))
}

/// The axis range of `values` (drawable ones only): min to max, widened by 5% on each side when
/// `margin`; a flat set gets ±5% of its magnitude (±1 around 0), no values give 0 to 1.
fn padded_range(values: impl Iterator<Item = f64>, margin: bool) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| plottable(*v))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return 0.0..1.0;
    }
    let (span, scale) = (hi - lo, lo.abs().max(hi.abs()));
    if span <= 1e-9 * scale {
        let half = if scale > 0.0 { 0.05 * scale } else { 1.0 };
        return lo - half..hi + half;
    }
    let pad = if margin { 0.05 * span } else { 0.0 };
    lo - pad..hi + pad
}

/// Widens the range that is shorter per pixel so that both axes have the same scale on a
/// plotting area of `(w, h)` pixels.
fn equal_scale(x: Range<f64>, y: Range<f64>, (w, h): (u32, u32)) -> (Range<f64>, Range<f64>) {
    let (w, h) = (f64::from(w.max(1)), f64::from(h.max(1)));
    let per_px = ((x.end - x.start) / w).max((y.end - y.start) / h);
    let widen = |r: Range<f64>, px: f64| {
        let (mid, half) = ((r.start + r.end) / 2.0, per_px * px / 2.0);
        mid - half..mid + half
    };
    (widen(x, w), widen(y, h))
}

/// The font family to draw text with, or `None` for plots without text: the `AEROVDC_FONT`
/// file if that variable is set (and nothing else), otherwise the first of [`FONT_PATHS`] that
/// loads. Each file is read and registered with plotters once, under its path as family name.
fn find_font() -> Option<String> {
    static LOADED: Mutex<BTreeMap<PathBuf, bool>> = Mutex::new(BTreeMap::new());
    let candidates: Vec<PathBuf> = match std::env::var_os("AEROVDC_FONT") {
        Some(path) if !path.is_empty() => vec![PathBuf::from(path)],
        _ => FONT_PATHS.iter().map(PathBuf::from).collect(),
    };
    let mut loaded = LOADED.lock().unwrap_or_else(PoisonError::into_inner);
    candidates.into_iter().find_map(|path| {
        let family = format!("aerovdc:{}", path.display());
        let ok = match loaded.get(&path) {
            Some(&ok) => ok,
            None => {
                // A missing file is not remembered: it may appear later.
                let bytes = std::fs::read(&path).ok()?;
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                let ok = register_font(&family, FontStyle::Normal, bytes).is_ok();
                loaded.insert(path, ok);
                ok
            }
        };
        ok.then_some(family)
    })
}

/// A plotters error as text.
fn msg(e: impl std::fmt::Display) -> String {
    e.to_string()
}
