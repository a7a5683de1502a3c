//! `rpl plot DIR`: the paper's figures, drawn from the `trajectory.csv` files found under DIR.
//!
//! Next to every `trajectory.csv`:
//! * `velocities` — the independent end-effector linear velocities `ee{k}_vx`, `ee{k}_vy` (Fig. 2);
//! * `zeta` — the ζ̇ (dζ/dt) columns and the dependent end-effector angular velocities `ee{k}_rate`;
//! * `base_rate` — ω0 (at round-off, ~1e-17 rad/s: drawn in units of a power of ten, which its
//!   axis label names);
//! * `energy` — `ke` and the cumulative actuator `energy`;
//! * `power` — Σ τ_i θ̇_i;
//! * `joints` — two panels, q and dq;
//! * `robot` (Fig. 1) — when a `scenario.toml` is found in the CSV's folder or a folder above it up
//!   to DIR: the base square, each arm at t = 0 and t = T, the end-effector paths, the target
//!   centre and the grapple points. For a spatial plan the same in three orthogonal projections
//!   side by side (x–y, x–z, y–z, one scale for all axes), the base as its equivalent-inertia box
//!   with its frame's axes ([`spatial_pose`], [`inertia_box`]). Without a `scenario.toml` it is
//!   skipped with a note.
//!
//! In every folder with two or more subfolders holding a `trajectory.csv` (the planners of a
//! `plan --planner all` run): `compare_ke`, `compare_power`, `compare_energy`, one curve per planner.
//!
//! Each `trajectory.csv` is read once, sample by sample ([`TrajectoryRows`]): a plan of up to
//! [`FULL_SAMPLES`] samples is kept and drawn from every sample, a longer one is reduced as it is
//! read to an [`Envelope`] per curve and per end-effector path, plus its first and last sample
//! (docs/outputs.md, "Long plans"), so memory does not grow with the sample count.
//!
//! Files are `.svg` or `.png` (`--format`). Everything is drawn in memory first and then written
//! as one atomic batch. Rendering is pure Rust: plotters' SVG and bitmap backends, text
//! through ab_glyph with the DejaVu Sans font compiled in (no fontconfig / freetype), PNG encoded by
//! the `png` crate.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::config::PlotFormat;
use crate::error::{Error, Result};
use crate::model::spatial::algebra::{IDENTITY, Mat3, add, mat_vec};
use crate::model::spatial::{SpatialBody, SpatialKinematics, SpatialModel};
use crate::model::{Kinematics, Model, Robot as RobotKind};
use crate::output::atomic::{Batch, write};
use crate::output::csv_io::TrajectoryRows;
use crate::plan::PlannerKind;
use crate::scenario::Scenario;
use crate::trajectory::{Sample, Space, Trajectory};

const FONT: &str = "sans-serif";

/// Ten distinguishable colours (matplotlib's tab10).
const COLORS: [RGBColor; 10] = [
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

fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// Registers the bundled DejaVu Sans as plotters' `sans-serif` (once per process).
fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok { Ok(()) } else { Err(plot_error("the bundled DejaVu Sans font could not be loaded")) }
}

fn plot_error(message: impl Into<String>) -> Error {
    Error::Failed { status: "plot_error".into(), message: message.into() }
}

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> Error {
    plot_error(format!("drawing failed: {e}"))
}

impl PlotFormat {
    /// The file extension, `svg` or `png`.
    pub fn extension(self) -> &'static str {
        match self {
            PlotFormat::Svg => "svg",
            PlotFormat::Png => "png",
        }
    }
}

/// One curve of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// the legend entry (the CSV column, or the planner)
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// One chart: a caption, axis labels with units, and its curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub caption: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// A figure ready to be written: where, the legend names of its curves, and the encoded bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub path: PathBuf,
    pub series: Vec<String>,
    pub bytes: Vec<u8>,
}

/// What `plot_dir` wrote, and the notes it has for stderr (skipped figures).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotReport {
    pub written: Vec<PathBuf>,
    pub notes: Vec<String>,
}

/// Something that draws itself on a canvas of any backend.
trait Painter {
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Stacked chart panels, and how their curves are stroked.
struct Panels<'a>(&'a [Panel], Stroke);

impl Painter for Panels<'_> {
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_panels(root, self.0, self.1)
    }
}

/// How a chart's curves are stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stroke {
    /// one polyline per curve, the joins left to the renderer (SVG: a viewer bevels sharp ones)
    Polyline,
    /// each segment on its own (PNG): plotters' bitmap backend fills a wide polyline as one
    /// polygon with unlimited inner mitres, so a curve that zigzags at round-off (`base_rate`)
    /// would throw spikes across the chart
    Segments,
}

impl Stroke {
    fn of(fmt: PlotFormat) -> Stroke {
        match fmt {
            PlotFormat::Svg => Stroke::Polyline,
            PlotFormat::Png => Stroke::Segments,
        }
    }
}

/// The robot picture with its title.
struct Robot<'a>(&'a str, &'a RobotDrawing);

impl Painter for Robot<'_> {
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_robot(root, self.0, self.1)
    }
}

/// Renders `painter` on a white canvas of `size` pixels and encodes it as SVG text or PNG.
fn render(fmt: PlotFormat, size: (u32, u32), painter: &impl Painter) -> Result<Vec<u8>> {
    ensure_font()?;
    match fmt {
        PlotFormat::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                root.fill(&WHITE).map_err(draw_err)?;
                painter.paint(&root)?;
                root.present().map_err(draw_err)?;
            }
            Ok(text.into_bytes())
        }
        PlotFormat::Png => {
            let (w, h) = size;
            let mut buf = vec![255u8; (w as usize) * (h as usize) * 3];
            {
                let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
                root.fill(&WHITE).map_err(draw_err)?;
                painter.paint(&root)?;
                root.present().map_err(draw_err)?;
            }
            let mut out = Vec::new();
            {
                let mut enc = png::Encoder::new(&mut out, w, h);
                enc.set_color(png::ColorType::Rgb);
                enc.set_depth(png::BitDepth::Eight);
                let mut wr = enc
                    .write_header()
                    .map_err(|e| plot_error(format!("PNG encoding failed: {e}")))?;
                wr.write_image_data(&buf)
                    .map_err(|e| plot_error(format!("PNG encoding failed: {e}")))?;
            }
            Ok(out)
        }
    }
}

/// The finite extent of `values`, padded by 5 %; a degenerate extent is widened.
fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-300 * lo.abs().max(hi.abs()).max(1e-300) || span == 0.0 {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// The finite extent of `values` without margin (widened only when degenerate).
fn tight(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo < hi { (lo, hi) } else { extent([lo, hi].into_iter()) }
}

/// A chart draws values whose largest magnitude is below the first or at least the second of
/// these in units of a power of ten ([`unit_exponent`]): plotters places the ticks of an f64 axis
/// with absolute round-off tests, so an axis spanning ~1e-16 (a base rate at round-off) would get a
/// single tick, and one spanning more than f64::MAX none at all.
const UNIT_RANGE: (f64, f64) = (1e-6, 1e9);

/// The power of ten `k` a chart draws `values` in (values / 10^k): none for values within
/// [`UNIT_RANGE`], all zero, or none finite.
fn unit_exponent(values: impl Iterator<Item = f64>) -> Option<i32> {
    let mag = values.filter(|v| v.is_finite()).fold(0.0f64, |m, v| m.max(v.abs()));
    (mag > 0.0 && !(UNIT_RANGE.0..UNIT_RANGE.1).contains(&mag)).then(|| mag.log10().floor() as i32)
}

/// The factor values are divided by, and the axis label, of an axis drawn in units of 10^k.
fn unit(k: Option<i32>, label: &str) -> (f64, String) {
    match k {
        Some(k) => (10f64.powi(k), scaled_label(label, k)),
        None => (1.0, label.to_string()),
    }
}

/// `label` with its unit in units of 10^k: `base rate (rad/s)` → `base rate (1e-17 rad/s)`; a label
/// without a `(unit)` gets `(1e-17)`.
fn scaled_label(label: &str, k: i32) -> String {
    match label.strip_suffix(')').and_then(|l| l.rsplit_once(" (")) {
        Some((name, unit)) => format!("{name} (1e{k} {unit})"),
        None => format!("{label} (1e{k})"),
    }
}

/// A tick formatter for an axis spanning `lo..hi`: scientific when the values are tiny or huge,
/// otherwise as many decimals as the span needs.
fn ticks(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let mag = lo.abs().max(hi.abs());
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let sci = !(1e-3..1e5).contains(&mag);
    let decimals = (2.0 - span.log10().floor()).clamp(0.0, 8.0) as usize;
    move |v: &f64| {
        if v.abs() <= 1e-9 * span {
            "0".to_string()
        } else if sci {
            format!("{v:.2e}")
        } else {
            crate::output::csv_io::format_trimmed(*v, decimals)
        }
    }
}

/// Draws one panel (caption, labelled axes, curves, legend) on `area`, its curves stroked as
/// `stroke` says. Tiny or huge values are drawn in units of a power of ten ([`unit_exponent`]),
/// which the axis label names.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    stroke: Stroke,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let xs = || p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0));
    let ys = || p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1));
    let (x_unit, x_label) = unit(unit_exponent(xs()), &p.x_label);
    let (y_unit, y_label) = unit(unit_exponent(ys()), &p.y_label);
    // Time axes run exactly over the samples; values get a 5 % margin.
    let (x0, x1) = tight(xs().map(|x| x / x_unit));
    let (y0, y1) = extent(ys().map(|y| y / y_unit));
    let (fx, fy) = (ticks(x0, x1), ticks(y0, y1));
    let mut chart = ChartBuilder::on(area)
        .caption(&p.caption, (FONT, 22))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(x_label.as_str())
        .y_desc(y_label.as_str())
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    for (i, s) in p.series.iter().enumerate() {
        let style = color(i).stroke_width(2);
        let points = s
            .points
            .iter()
            .filter(|q| q.0.is_finite() && q.1.is_finite())
            .map(|&(t, v)| (t / x_unit, v / y_unit));
        let drawn = match stroke {
            Stroke::Polyline => chart.draw_series(LineSeries::new(points, style)),
            Stroke::Segments => {
                let points: Vec<(f64, f64)> = points.collect();
                let segments = points.windows(2).map(|w| PathElement::new(vec![w[0], w[1]], style));
                chart.draw_series(segments)
            }
        };
        drawn
            .map_err(draw_err)?
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panels: &[Panel],
    stroke: Stroke,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, p) in areas.iter().zip(panels) {
        draw_panel(area, p, stroke)?;
    }
    Ok(())
}

/// Renders `panels` stacked vertically as one figure at `path`.
pub fn chart_figure(path: PathBuf, panels: Vec<Panel>, fmt: PlotFormat) -> Result<Figure> {
    let size = (1000, 520 * panels.len().max(1) as u32);
    let bytes = render(fmt, size, &Panels(&panels, Stroke::of(fmt)))?;
    let series = panels.iter().flat_map(|p| p.series.iter().map(|s| s.name.clone())).collect();
    Ok(Figure { path, series, bytes })
}

fn series(t: &Trajectory, name: String, f: impl Fn(&Sample) -> f64) -> Series {
    Series { name, points: t.samples.iter().map(|s| (s.t, f(s))).collect() }
}

fn panel(caption: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel { caption: caption.into(), x_label: "t (s)".into(), y_label: y_label.into(), series }
}

/// A plotted quantity of a sample: a column, or a value derived from the sample.
type Value = Box<dyn Fn(&Sample) -> f64>;

/// One panel of a per-trajectory figure before it has points: caption, y label, and the legend
/// name and value of each curve.
struct PanelSpec {
    caption: &'static str,
    y_label: &'static str,
    curves: Vec<(String, Value)>,
}

/// The per-trajectory figures of a plan of n joints and A arms in `space`, by file stem, in the
/// order they are written: what each panel plots, as a function of one sample.
fn panel_specs(n: usize, a: usize, space: Space) -> Vec<(&'static str, Vec<PanelSpec>)> {
    let columns = space.frame_columns();
    // the frame columns named `names` (those of the layout), with their indices
    let pick = |names: &[&'static str]| -> Vec<(usize, &'static str)> {
        names.iter().filter_map(|&c| columns.iter().position(|&x| x == c).map(|j| (j, c))).collect()
    };
    let (linear, angular) = (pick(&["vx", "vy", "vz"]), pick(&["rate", "wx", "wy", "wz"]));
    let ee = |k: usize, j: usize, name: String| -> (String, Value) {
        (name, Box::new(move |s: &Sample| s.ees().nth(k).map_or(f64::NAN, |e| e[j])))
    };
    let mut vel = Vec::new();
    for k in 0..a {
        vel.extend(linear.iter().map(|&(j, c)| ee(k, j, format!("ee{}_{c}", k + 1))));
    }
    let mut zeta: Vec<(String, Value)> = (0..a * space.zeta_per_arm())
        .map(|k| -> (String, Value) {
            (
                format!("zeta{}", k + 1),
                Box::new(move |s: &Sample| s.zeta().get(k).copied().unwrap_or(f64::NAN)),
            )
        })
        .collect();
    for k in 0..a {
        zeta.extend(angular.iter().map(|&(j, c)| ee(k, j, format!("ee{}_{c}", k + 1))));
    }
    let base_rate: Vec<(String, Value)> = angular
        .iter()
        .map(|&(j, c)| -> (String, Value) {
            (
                format!("base_{c}"),
                Box::new(move |s: &Sample| s.base().get(j).copied().unwrap_or(f64::NAN)),
            )
        })
        .collect();
    let joint = |prefix: &str, f: fn(&Sample) -> &[f64]| -> Vec<(String, Value)> {
        (0..n)
            .map(|i| -> (String, Value) {
                (
                    format!("{prefix}{}", i + 1),
                    Box::new(move |s: &Sample| f(s).get(i).copied().unwrap_or(f64::NAN)),
                )
            })
            .collect()
    };
    let spec = |caption, y_label, curves| PanelSpec { caption, y_label, curves };
    let column =
        |name: &str, f: fn(&Sample) -> f64| -> (String, Value) { (name.into(), Box::new(f)) };
    vec![
        (
            "velocities",
            vec![spec("End-effector linear velocities (independent)", "velocity (m/s)", vel)],
        ),
        (
            "zeta",
            vec![spec(
                "dζ/dt and end-effector angular velocities (dependent)",
                "rate (rad/s)",
                zeta,
            )],
        ),
        ("base_rate", vec![spec("Base angular velocity ω0", "base rate (rad/s)", base_rate)]),
        (
            "energy",
            vec![spec(
                "Kinetic energy and cumulative actuator energy",
                "energy (J)",
                vec![column("ke", |s| s.ke), column("energy", |s| s.energy)],
            )],
        ),
        (
            "power",
            vec![spec(
                "Joint power P = Σ τ_i·dθ_i/dt",
                "power (W)",
                vec![column("power", |s| s.power)],
            )],
        ),
        (
            "joints",
            vec![
                spec("Joint angles", "joint angle (rad)", joint("q", |s| s.q())),
                spec("Joint rates", "joint rate (rad/s)", joint("dq", |s| s.dq())),
            ],
        ),
    ]
}

/// The panels of the per-trajectory figures, by file stem, in the order they are written.
pub fn trajectory_panels(t: &Trajectory) -> Vec<(&'static str, Vec<Panel>)> {
    panel_specs(t.n_joints, t.n_arms, t.space)
        .into_iter()
        .map(|(stem, specs)| {
            let panels = specs
                .into_iter()
                .map(|p| {
                    let curves = p.curves.into_iter().map(|(name, f)| series(t, name, f));
                    panel(p.caption, p.y_label, curves.collect())
                })
                .collect();
            (stem, panels)
        })
        .collect()
}

/// The per-trajectory figures of `t`, to be written in `dir`.
pub fn trajectory_figures(t: &Trajectory, dir: &Path, fmt: PlotFormat) -> Result<Vec<Figure>> {
    trajectory_panels(t)
        .into_iter()
        .map(|(stem, panels)| {
            chart_figure(dir.join(format!("{stem}.{}", fmt.extension())), panels, fmt)
        })
        .collect()
}

/// The comparison figures: file stem, caption, y label, and the value plotted.
type ComparisonSpec = (&'static str, &'static str, &'static str, fn(&Sample) -> f64);

const COMPARISONS: [ComparisonSpec; 3] = [
    ("compare_ke", "Kinetic energy by planner", "kinetic energy (J)", |s| s.ke),
    ("compare_power", "Joint power by planner", "power (W)", |s| s.power),
    ("compare_energy", "Cumulative actuator energy by planner", "actuator energy (J)", |s| {
        s.energy
    }),
];

/// `compare_ke`, `compare_power` and `compare_energy` in `dir`, one curve per named run.
pub fn comparison_figures(
    runs: &[(String, &Trajectory)],
    dir: &Path,
    fmt: PlotFormat,
) -> Result<Vec<Figure>> {
    let runs: Vec<(String, View)> =
        runs.iter().map(|(name, t)| (name.clone(), View::Full(t))).collect();
    drawn_comparison_figures(&runs, dir, fmt)
}

/// [`comparison_figures`] of plans as drawn.
fn drawn_comparison_figures(
    runs: &[(String, View)],
    dir: &Path,
    fmt: PlotFormat,
) -> Result<Vec<Figure>> {
    COMPARISONS
        .iter()
        .enumerate()
        .map(|(i, (stem, caption, y, f))| {
            let series = runs
                .iter()
                .map(|(name, d)| match d {
                    View::Full(t) => series(t, name.clone(), f),
                    View::Reduced(r) => Series { name: name.clone(), points: r.compare[i].clone() },
                })
                .collect();
            chart_figure(
                dir.join(format!("{stem}.{}", fmt.extension())),
                vec![panel(caption, y, series)],
                fmt,
            )
        })
        .collect()
}

fn rot(a: f64, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = a.sin_cos();
    [c * p[0] - s * p[1], s * p[0] + c * p[1]]
}

/// The joint chain of every arm at one sample, from the model's forward kinematics
/// ([`Kinematics`], docs/model.md §1) placed at the sample's base position: joint 1 at
/// r0 + R(φ0)·mount, then each link's tip, the absolute link angle being φ0 + β + θ1 + … + θj.
/// Arm k's list has `links + 1` points, the last one the end-effector. Joints missing from
/// `sample.q` are taken at 0.
pub fn joint_positions(model: &Model, sample: &Sample) -> Vec<Vec<[f64; 2]>> {
    let (r0, phi0) = ([sample.base()[0], sample.base()[1]], sample.base()[2]);
    let q = |j: usize| sample.q().get(j).copied().unwrap_or(0.0);
    let theta: Vec<f64> = (0..model.n_joints()).map(q).collect();
    let kin = Kinematics::new(model, phi0, &theta);
    let at = |p: [f64; 2]| [r0[0] + p[0], r0[1] + p[1]];
    model
        .arms
        .iter()
        .enumerate()
        .map(|(k, arm)| {
            let first = model.offset(k);
            let joints = kin.joint[first..first + arm.links.len()].iter().copied();
            joints.chain([kin.ee[k]]).map(at).collect()
        })
        .collect()
}

/// The corners of the 1 m base square at one sample, closed (5 points).
fn base_square(sample: &Sample) -> Vec<(f64, f64)> {
    [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5]]
        .iter()
        .map(|c| {
            let r = rot(sample.base()[2], *c);
            (sample.base()[0] + r[0], sample.base()[1] + r[1])
        })
        .collect()
}

/// A polyline of the robot figure: legend name, points, colour, stroke width.
type Line = (String, Vec<(f64, f64)>, RGBColor, u32);
/// A marker set of the robot figure: legend name, points, colour, cross (else dot).
type Markers = (String, Vec<(f64, f64)>, RGBColor, bool);

/// What the robot figure draws: polylines and marker sets, each with its legend name.
struct RobotDrawing {
    lines: Vec<Line>,
    markers: Vec<Markers>,
}

impl RobotDrawing {
    /// Every point drawn: the lines', then the markers'.
    fn points(&self) -> impl Iterator<Item = &(f64, f64)> {
        let lines = self.lines.iter().flat_map(|l| l.1.iter());
        lines.chain(self.markers.iter().flat_map(|m| m.1.iter()))
    }
}

/// A scenario's robot of `n_joints` joints on `n_arms` arms must be the trajectory's.
fn check_dims(n_joints: usize, n_arms: usize, traj: View) -> Result<()> {
    let (traj_joints, traj_arms, _) = traj.dims();
    if traj_joints != n_joints || traj_arms != n_arms {
        return Err(Error::invalid(
            "scenario.toml",
            format!(
                "describes {n_joints} joints on {n_arms} arms, but the trajectory has {} joints \
                 and {} arms",
                traj_joints, traj_arms
            ),
        ));
    }
    Ok(())
}

fn robot_drawing(model: &Model, scenario: &Scenario, traj: View) -> Result<RobotDrawing> {
    check_dims(model.n_joints(), model.n_arms(), traj)?;
    let Some((first, last)) = traj.ends() else {
        return Err(Error::invalid("trajectory", "has no samples"));
    };
    let tuples = |v: Vec<[f64; 2]>| v.into_iter().map(|p| (p[0], p[1])).collect::<Vec<_>>();
    let mut lines = vec![
        ("base t=0".to_string(), base_square(first), RGBColor(160, 160, 160), 2),
        (format!("base t={}", last.t), base_square(last), RGBColor(60, 60, 60), 2),
    ];
    let mut markers = Vec::new();
    let (start, end) = (joint_positions(model, first), joint_positions(model, last));
    for (k, (a, b)) in start.into_iter().zip(end).enumerate() {
        let name = &model.arms[k].name;
        let c = color(k);
        let (a, b) = (tuples(a), tuples(b));
        markers.push((format!("{name} joints"), a.iter().chain(&b).copied().collect(), c, false));
        lines.push((format!("{name} t=0"), a, light(c), 3));
        lines.push((format!("{name} t={}", last.t), b, c, 3));
    }
    for (k, path) in traj.paths().into_iter().enumerate() {
        let path = path.into_iter().map(|p| (p[0], p[1])).collect();
        lines.push((format!("ee{} path", k + 1), path, color(k + 2), 1));
    }
    let target = &scenario.target;
    markers.push((
        "target centre".into(),
        vec![(target.center[0], target.center[1])],
        RGBColor(0, 0, 0),
        true,
    ));
    markers.push((
        "grapple points".into(),
        target.grapple.iter().map(|g| (g[0], g[1])).collect(),
        RGBColor(214, 39, 40),
        true,
    ));
    Ok(RobotDrawing { lines, markers })
}

fn draw_robot<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    d: &RobotDrawing,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let area = root.titled(title, (FONT, 22)).map_err(draw_err)?;
    let (x0, x1) = extent(d.points().map(|p| p.0));
    let (y0, y1) = extent(d.points().map(|p| p.1));
    let build = |xr: std::ops::Range<f64>, yr: std::ops::Range<f64>| {
        ChartBuilder::on(&area)
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(xr, yr)
            .map_err(draw_err)
    };
    // Equal scale on both axes: measure the plotting area, then widen the shorter span.
    let (w, h) = build(x0..x1, y0..y1)?.plotting_area().dim_in_pixel();
    let scale = ((x1 - x0) / w.max(1) as f64).max((y1 - y0) / h.max(1) as f64);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (hx, hy) = (scale * w as f64 / 2.0, scale * h as f64 / 2.0);
    let (xr, yr) = ((cx - hx)..(cx + hx), (cy - hy)..(cy + hy));
    let (fx, fy) = (ticks(xr.start, xr.end), ticks(yr.start, yr.end));
    let mut chart = build(xr, yr)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(draw_err)?;
    for (name, pts, c, width) in &d.lines {
        let style = c.stroke_width(*width);
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), style))
            .map_err(draw_err)?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    for (name, pts, c, cross) in &d.markers {
        let c = *c;
        if *cross {
            chart
                .draw_series(pts.iter().map(|p| Cross::new(*p, 7, c.stroke_width(3))))
                .map_err(draw_err)?
                .label(name.as_str())
                .legend(move |(x, y)| Cross::new((x + 12, y), 6, c.stroke_width(3)));
        } else {
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))
                .map_err(draw_err)?
                .label(name.as_str())
                .legend(move |(x, y)| Circle::new((x + 12, y), 4, c.filled()));
        }
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

/// The robot figure (the paper's Fig. 1) as a [`Figure`] to be written at `path`: the planar
/// picture for a planar robot and trajectory, the three projections of the spatial one for a
/// spatial robot and trajectory. A scenario whose robot is not the trajectory's kind, or has
/// other joint or arm counts, is bad input.
pub fn robot_figure_bytes(
    scenario: &Scenario,
    traj: &Trajectory,
    path: PathBuf,
    fmt: PlotFormat,
) -> Result<Figure> {
    view_robot_figure(scenario, View::Full(traj), path, fmt)
}

/// [`robot_figure_bytes`] of a plan as drawn.
fn view_robot_figure(
    scenario: &Scenario,
    traj: View,
    path: PathBuf,
    fmt: PlotFormat,
) -> Result<Figure> {
    let model = match (&scenario.robot, traj.dims().2) {
        (RobotKind::Planar(model), Space::Planar) => model,
        (RobotKind::Spatial(model), Space::Spatial) => {
            return spatial_robot_figure(scenario, model, traj, path, fmt);
        }
        (robot, space) => {
            let kind = |planar: bool| if planar { "planar" } else { "spatial" };
            return Err(Error::invalid(
                "scenario.toml",
                format!(
                    "describes a {} robot, but the trajectory has the columns of a {} one",
                    kind(robot.planar().is_some()),
                    kind(space == Space::Planar)
                ),
            ));
        }
    };
    let d = robot_drawing(model, scenario, traj)?;
    within_reach(&path, d.points().flat_map(|p| [p.0, p.1]))?;
    let title = format!("Robot and target: {}", scenario.name);
    let bytes = render(fmt, (900, 900), &Robot(&title, &d))?;
    let series =
        d.lines.iter().map(|l| l.0.clone()).chain(d.markers.iter().map(|m| m.0.clone())).collect();
    Ok(Figure { path, series, bytes })
}

/// m, the farthest from the origin a robot figure draws anything: beyond it the positions are not
/// a robot's, and the figure's one scale for both axes would overflow.
const ROBOT_REACH: f64 = 1e15;

/// Bad input (the trajectory.csv beside the robot figure at `figure`) when a coordinate drawn is
/// not finite or farther than [`ROBOT_REACH`] from the origin.
fn within_reach(figure: &Path, coords: impl Iterator<Item = f64>) -> Result<()> {
    let far =
        coords.fold(0.0f64, |m, v| if v.is_finite() { m.max(v.abs()) } else { f64::INFINITY });
    if far <= ROBOT_REACH {
        return Ok(());
    }
    let csv = figure.with_file_name("trajectory.csv");
    Err(Error::Syntax {
        path: csv,
        message: format!(
            "the robot figure would draw a point {far:.1e} m from the origin (more than {ROBOT_REACH:.0e} m): \
             its positions are not a robot's"
        ),
    })
}

/// Draws the robot figure (Fig. 1) at `path`. Planar: the base square (1 m side, centred on
/// base_x/base_y, rotated by base_angle) and each arm's links at t = 0 and t = T
/// ([`joint_positions`] of the scenario's model at the trajectory's base pose and q), the
/// end-effector paths, the target centre and the grapple points. Spatial: the same in the x–y,
/// x–z and y–z projections side by side at one scale, the base as its [`inertia_box`] with its
/// frame's axes at t = T, each arm the polyline of its joint origins to its grasp point
/// ([`spatial_pose`]). A scenario that does not match the trajectory is bad input.
pub fn robot_figure(
    scenario: &Scenario,
    traj: &Trajectory,
    path: &Path,
    fmt: PlotFormat,
) -> Result<()> {
    let fig = robot_figure_bytes(scenario, traj, path.to_path_buf(), fmt)?;
    write(&fig.path, fig.bytes)
}

/// The robot of a spatial plan at one sample, in inertial coordinates (m).
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialPose {
    /// the root link frame's origin: the sample's base `x, y, z`
    pub origin: [f64; 3],
    /// the base attitude (base frame → inertial): the sample's base quaternion `qw, qx, qy, qz`
    pub rotation: Mat3,
    /// per arm: the origin p_j of each of its joints, root to tip, then its grasp point
    /// (`len + 1` points)
    pub arms: Vec<Vec<[f64; 3]>>,
}

/// The rotation of the quaternion [w, x, y, z] after normalizing it; the identity when it has no
/// finite, non-zero norm.
fn rotation_of_quaternion(q: [f64; 4]) -> Mat3 {
    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return IDENTITY;
    }
    crate::model::spatial::algebra::rotation_of(q.map(|x| x / norm))
}

/// The spatial robot at one sample, from the model's forward kinematics
/// ([`SpatialKinematics`], positions relative to the root link frame's origin) at the sample's
/// base attitude and joint angles, placed at the sample's root frame origin. The grasp point is
/// then the sample's end-effector `x, y, z` (both are r_c − ρ_c plus the kinematic position,
/// docs/outputs.md). Base values or joints missing from the sample are taken at 0 (the identity
/// attitude).
pub fn spatial_pose(model: &SpatialModel, sample: &Sample) -> SpatialPose {
    let base = |i: usize| sample.base().get(i).copied().unwrap_or(0.0);
    let origin = [base(0), base(1), base(2)];
    let quaternion = if sample.base().len() >= 7 {
        [base(3), base(4), base(5), base(6)]
    } else {
        [1.0, 0.0, 0.0, 0.0]
    };
    let rotation = rotation_of_quaternion(quaternion);
    let theta: Vec<f64> =
        (0..model.n_joints()).map(|j| sample.q().get(j).copied().unwrap_or(0.0)).collect();
    let kin = SpatialKinematics::<f64>::new(model, &rotation, &theta);
    let arms = model
        .arms
        .iter()
        .enumerate()
        .map(|(k, arm)| {
            let joints = kin.joint[arm.offset..arm.offset + arm.len].iter().copied();
            joints.chain([kin.ee[k]]).map(|p| add(origin, p)).collect()
        })
        .collect();
    SpatialPose { origin, rotation, arms }
}

/// The base's box: the uniform box centred on the base body's CoM, with its sides along the base
/// frame's axes, that has the base body's mass and the diagonal of its inertia tensor about the
/// CoM. Its side along axis i is a_i = √(6 (I_jj + I_kk − I_ii) / m): a uniform box has
/// I_ii = m (a_j² + a_k²) / 12, and for any body I_jj + I_kk − I_ii = 2 ∫ x_i² dm ≥ 0, so the box
/// has the body's second moments ∫ x_i² dm along the frame's axes.
#[derive(Debug, Clone, PartialEq)]
pub struct InertiaBox {
    /// m, the box centre (the base body's CoM) in the base frame
    pub center: [f64; 3],
    /// m, the side lengths along the base frame's x, y and z axes
    pub sides: [f64; 3],
}

/// The equivalent-inertia box of `body` ([`InertiaBox`]).
pub fn inertia_box(body: &SpatialBody) -> InertiaBox {
    let diagonal = [0, 1, 2].map(|i| body.inertia[i][i]);
    let sides = [0, 1, 2].map(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let square = 6.0 * (diagonal[j] + diagonal[k] - diagonal[i]) / body.mass;
        if square.is_finite() { square.max(0.0).sqrt() } else { 0.0 }
    });
    InertiaBox { center: body.com, sides }
}

/// The base's box at `pose`: its 12 edges, each a segment between two of its corners in
/// inertial coordinates.
fn box_edges(b: &InertiaBox, pose: &SpatialPose) -> Vec<Vec<[f64; 3]>> {
    // corner i has the sign of bit a of i along axis a
    let corner = |i: usize| {
        let local = [0, 1, 2].map(|a| if i >> a & 1 == 1 { 0.5 } else { -0.5 } * b.sides[a]);
        add(pose.origin, mat_vec(&pose.rotation, add(b.center, local)))
    };
    // the edges join corners that differ in one bit
    (0..8usize)
        .flat_map(|i| (0..3).map(move |a| (i, i | 1 << a)))
        .filter(|(i, j)| i != j)
        .map(|(i, j)| vec![corner(i), corner(j)])
        .collect()
}

/// A line of the spatial robot figure: legend name, its polylines of 3-D points (each stroked
/// separately), colour, stroke width.
type Line3 = (String, Vec<Vec<[f64; 3]>>, RGBColor, u32);
/// A marker set of the spatial robot figure: legend name, 3-D points, colour, cross (else dot).
type Markers3 = (String, Vec<[f64; 3]>, RGBColor, bool);

/// What the spatial robot figure draws in each of its projections.
struct SpatialDrawing {
    lines: Vec<Line3>,
    markers: Vec<Markers3>,
}

impl SpatialDrawing {
    /// Every point drawn: the lines', then the markers'.
    fn points(&self) -> impl Iterator<Item = &[f64; 3]> {
        let lines = self.lines.iter().flat_map(|l| l.1.iter().flatten());
        lines.chain(self.markers.iter().flat_map(|m| m.1.iter()))
    }
}

/// The three projections: caption, the two coordinates drawn (horizontal, vertical), their labels.
const PROJECTIONS: [(&str, [usize; 2], [&str; 2]); 3] = [
    ("x–y (along −z)", [0, 1], ["x (m)", "y (m)"]),
    ("x–z (along +y)", [0, 2], ["x (m)", "z (m)"]),
    ("y–z (along −x)", [1, 2], ["y (m)", "z (m)"]),
];

fn light(c: RGBColor) -> RGBColor {
    RGBColor(c.0 / 2 + 128, c.1 / 2 + 128, c.2 / 2 + 128)
}

fn spatial_drawing(
    scenario: &Scenario,
    model: &SpatialModel,
    traj: View,
) -> Result<SpatialDrawing> {
    check_dims(model.n_joints(), model.n_arms(), traj)?;
    let Some((first, last)) = traj.ends() else {
        return Err(Error::invalid("trajectory", "has no samples"));
    };
    let (start, end) = (spatial_pose(model, first), spatial_pose(model, last));
    let base_box = inertia_box(&model.bodies[0]);
    let mut lines = vec![
        ("base t=0".to_string(), box_edges(&base_box, &start), RGBColor(170, 170, 170), 2),
        (format!("base t={}", last.t), box_edges(&base_box, &end), RGBColor(60, 60, 60), 2),
    ];
    // the base frame's axes at capture, as long as 3/4 of the box's longest side
    let length = 0.75 * base_box.sides.iter().copied().fold(0.0, f64::max);
    let length = if length > 0.0 { length } else { 0.5 };
    let axis_colors = [RGBColor(200, 0, 0), RGBColor(0, 150, 0), RGBColor(0, 0, 200)];
    for (a, (name, c)) in ["x", "y", "z"].iter().zip(axis_colors).enumerate() {
        let mut unit = [0.0; 3];
        unit[a] = length;
        let tip = add(end.origin, mat_vec(&end.rotation, unit));
        lines.push((format!("base {name} axis"), vec![vec![end.origin, tip]], c, 2));
    }
    let mut markers = vec![(
        "base origin".to_string(),
        vec![start.origin, end.origin],
        RGBColor(60, 60, 60),
        false,
    )];
    for (k, (a, b)) in start.arms.into_iter().zip(end.arms).enumerate() {
        let name = format!("arm{}", k + 1);
        let c = color(k);
        markers.push((format!("{name} joints"), a.iter().chain(&b).copied().collect(), c, false));
        lines.push((format!("{name} t=0"), vec![a], light(c), 3));
        lines.push((format!("{name} t={}", last.t), vec![b], c, 3));
    }
    let paths = traj.paths();
    let n_arms = paths.len();
    for (k, path) in paths.into_iter().enumerate() {
        lines.push((format!("ee{} path", k + 1), vec![path], color(n_arms + k), 1));
    }
    let target = &scenario.target;
    markers.push(("target centre".into(), vec![target.center], RGBColor(0, 0, 0), true));
    markers.push(("grapple points".into(), target.grapple.clone(), RGBColor(214, 39, 40), true));
    Ok(SpatialDrawing { lines, markers })
}

/// The spatial robot picture with its title.
struct SpatialRobot<'a>(&'a str, &'a SpatialDrawing);

impl Painter for SpatialRobot<'_> {
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_spatial_robot(root, self.0, self.1)
    }
}

/// One legend entry's sample: a line of this colour and width, a dot, or a cross.
#[derive(Clone, Copy)]
enum Swatch {
    Line(RGBColor, u32),
    Dot(RGBColor),
    Cross(RGBColor),
}

/// Where each legend entry goes in a strip `width` pixels wide (entries in rows, each a swatch
/// and its name), and the number of rows.
fn legend_layout(entries: &[(String, Swatch)], width: u32) -> Result<(Vec<(i32, i32)>, u32)> {
    let font = (FONT, 14).into_font();
    let (mut x, mut y, mut rows) = (20i32, 14i32, 1u32);
    let mut at = Vec::with_capacity(entries.len());
    for (name, _) in entries {
        let (w, _) = font.box_size(name).map_err(|e| plot_error(format!("legend text: {e}")))?;
        let advance = 36 + w as i32 + 24;
        if x > 20 && x + advance > width as i32 - 20 {
            x = 20;
            y += LEGEND_ROW as i32;
            rows += 1;
        }
        at.push((x, y));
        x += advance;
    }
    Ok((at, rows))
}

/// Draws the legend of `entries` across `area` ([`legend_layout`]).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Swatch)],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let style = TextStyle::from((FONT, 14).into_font()).color(&BLACK);
    let (at, _) = legend_layout(entries, area.dim_in_pixel().0)?;
    for ((name, swatch), (x, y)) in entries.iter().zip(at) {
        match *swatch {
            Swatch::Line(c, wd) => area
                .draw(&PathElement::new(vec![(x, y), (x + 26, y)], c.stroke_width(wd)))
                .map_err(draw_err)?,
            Swatch::Dot(c) => {
                area.draw(&Circle::new((x + 13, y), 4, c.filled())).map_err(draw_err)?
            }
            Swatch::Cross(c) => {
                area.draw(&Cross::new((x + 13, y), 6, c.stroke_width(3))).map_err(draw_err)?
            }
        }
        area.draw(&Text::new(name.clone(), (x + 34, y - 8), style.clone())).map_err(draw_err)?;
    }
    Ok(())
}

fn legend_entries(d: &SpatialDrawing) -> Vec<(String, Swatch)> {
    let lines = d.lines.iter().map(|l| (l.0.clone(), Swatch::Line(l.2, l.3)));
    let markers = d
        .markers
        .iter()
        .map(|m| (m.0.clone(), if m.3 { Swatch::Cross(m.2) } else { Swatch::Dot(m.2) }));
    lines.chain(markers).collect()
}

/// px: the spatial robot figure's width, the height of its row of panels (with the title), and
/// the height of one legend row.
const SPATIAL_WIDTH: u32 = 1800;
const SPATIAL_PANEL_HEIGHT: u32 = 680;
const LEGEND_ROW: u32 = 24;

/// px, the height of the legend strip of `entries` across the spatial robot figure.
fn legend_height(entries: &[(String, Swatch)]) -> Result<u32> {
    Ok(LEGEND_ROW * legend_layout(entries, SPATIAL_WIDTH)?.1 + 8)
}

fn draw_spatial_robot<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    d: &SpatialDrawing,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let entries = legend_entries(d);
    let (_, height) = root.dim_in_pixel();
    let (top, legend) = root.split_vertically(height.saturating_sub(legend_height(&entries)?));
    let charts = top.titled(title, (FONT, 22)).map_err(draw_err)?;
    let panels = charts.split_evenly((1, PROJECTIONS.len()));
    let build = |area: &DrawingArea<DB, Shift>,
                 caption: &str,
                 xr: std::ops::Range<f64>,
                 yr: std::ops::Range<f64>| {
        ChartBuilder::on(area)
            .caption(caption, (FONT, 18))
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(xr, yr)
            .map_err(draw_err)
    };
    // the finite extent of coordinate i over everything drawn
    let extents: Vec<[(f64, f64); 2]> = PROJECTIONS
        .iter()
        .map(|(_, [i, j], _)| {
            [extent(d.points().map(|p| p[*i])), extent(d.points().map(|p| p[*j]))]
        })
        .collect();
    // One scale (m per pixel) for both axes of every panel: the largest any panel needs.
    let mut scale = 0.0f64;
    let mut dims = Vec::with_capacity(PROJECTIONS.len());
    for ((panel, (caption, _, _)), [(x0, x1), (y0, y1)]) in
        panels.iter().zip(&PROJECTIONS).zip(&extents)
    {
        let (w, h) = build(panel, caption, *x0..*x1, *y0..*y1)?.plotting_area().dim_in_pixel();
        let (w, h) = (w.max(1) as f64, h.max(1) as f64);
        scale = scale.max((x1 - x0) / w).max((y1 - y0) / h);
        dims.push((w, h));
    }
    for (((panel, (caption, [i, j], labels)), [(x0, x1), (y0, y1)]), (w, h)) in
        panels.iter().zip(&PROJECTIONS).zip(&extents).zip(dims)
    {
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let (hx, hy) = (scale * w / 2.0, scale * h / 2.0);
        let (xr, yr) = ((cx - hx)..(cx + hx), (cy - hy)..(cy + hy));
        let (fx, fy) = (ticks(xr.start, xr.end), ticks(yr.start, yr.end));
        let mut chart = build(panel, caption, xr, yr)?;
        chart
            .configure_mesh()
            .x_desc(labels[0])
            .y_desc(labels[1])
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .map_err(draw_err)?;
        let project = |p: &[f64; 3]| (p[*i], p[*j]);
        for (_, polylines, c, width) in &d.lines {
            for pts in polylines {
                for piece in polyline_pieces(pts.iter().map(project), 0.5 * scale) {
                    let style = c.stroke_width(*width);
                    chart.draw_series(LineSeries::new(piece, style)).map_err(draw_err)?;
                }
            }
        }
        for (_, pts, c, cross) in &d.markers {
            let c = *c;
            if *cross {
                chart
                    .draw_series(pts.iter().map(|p| Cross::new(project(p), 7, c.stroke_width(3))))
                    .map_err(draw_err)?;
            } else {
                chart
                    .draw_series(pts.iter().map(|p| Circle::new(project(p), 4, c.filled())))
                    .map_err(draw_err)?;
            }
        }
    }
    draw_legend(&legend, &entries)
}

/// A projected polyline as the pieces to stroke: non-finite points and points closer than `gap`
/// to the previous one are left out, the line is split where it turns back on itself (by more
/// than 170°, which a projection can make of a fold in 3-D), and pieces of fewer than two points
/// are dropped (an edge along the viewing direction). The bitmap backend fills a wide stroke as
/// one polygon, which a line traced back over itself cancels.
fn polyline_pieces(points: impl Iterator<Item = (f64, f64)>, gap: f64) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for q in points.filter(|q| q.0.is_finite() && q.1.is_finite()) {
        let Some(piece) = pieces.last_mut() else { break };
        let n = piece.len();
        if let Some(&l) = piece.last() {
            if (q.0 - l.0).abs().max((q.1 - l.1).abs()) < gap {
                continue;
            }
            if n >= 2 {
                let p = piece[n - 2];
                let (a, b) = ((l.0 - p.0, l.1 - p.1), (q.0 - l.0, q.1 - l.1));
                let dot = a.0 * b.0 + a.1 * b.1;
                let lengths = a.0.hypot(a.1) * b.0.hypot(b.1);
                if dot < -(170f64.to_radians().cos().abs()) * lengths {
                    pieces.push(vec![l, q]);
                    continue;
                }
            }
        }
        piece.push(q);
    }
    pieces.retain(|p| p.len() >= 2);
    pieces
}

/// The spatial robot figure: [`spatial_drawing`] in three projections, with its legend.
fn spatial_robot_figure(
    scenario: &Scenario,
    model: &SpatialModel,
    traj: View,
    path: PathBuf,
    fmt: PlotFormat,
) -> Result<Figure> {
    let d = spatial_drawing(scenario, model, traj)?;
    within_reach(&path, d.points().flatten().copied())?;
    let title = format!("Robot and target: {}", scenario.name);
    let entries = legend_entries(&d);
    let height = SPATIAL_PANEL_HEIGHT + legend_height(&entries)?;
    let bytes = render(fmt, (SPATIAL_WIDTH, height), &SpatialRobot(&title, &d))?;
    let series = entries.into_iter().map(|e| e.0).collect();
    Ok(Figure { path, series, bytes })
}

fn read_dir_sorted(dir: &Path) -> Result<Vec<PathBuf>> {
    let err = |source| Error::Read { path: dir.to_path_buf(), source };
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).map_err(err)? {
        v.push(e.map_err(err)?.path());
    }
    v.sort();
    Ok(v)
}

/// Every `trajectory.csv` under `dir` (itself included), recursively, sorted.
pub fn find_trajectories(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for p in read_dir_sorted(&d)? {
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n == "trajectory.csv") {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// The planners in `--planner all` order first, then the other names alphabetically.
fn planner_rank(name: &str) -> (usize, String) {
    let rank = PlannerKind::parse(name).map_or(PlannerKind::ALL.len(), PlannerKind::rank);
    (rank, name.to_string())
}

/// The `scenario.toml` for a trajectory in `folder`: in that folder or one above it, up to `root`.
fn find_scenario(folder: &Path, root: &Path) -> Option<PathBuf> {
    let mut d = Some(folder);
    while let Some(f) = d {
        let p = f.join("scenario.toml");
        if p.is_file() {
            return Some(p);
        }
        if f == root {
            break;
        }
        d = f.parent();
    }
    None
}

fn load_scenario(path: &Path) -> Result<Scenario> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| Error::Read { path: path.to_path_buf(), source })?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    crate::scenario::from_str(&text, &stem, path, &[])
}

/// Draws every figure of the plans under `dir` (module docs) and writes them all at once.
/// No `trajectory.csv` under `dir`, or an unreadable CSV or scenario, is bad input.
pub fn plot_dir(dir: &Path, fmt: PlotFormat) -> Result<PlotReport> {
    if !dir.is_dir() {
        return Err(Error::Argument(format!("{} is not a folder", dir.display())));
    }
    let csvs = find_trajectories(dir)?;
    if csvs.is_empty() {
        return Err(Error::Argument(format!("{} holds no trajectory.csv", dir.display())));
    }
    let mut runs = Vec::with_capacity(csvs.len());
    for p in &csvs {
        runs.push((p.parent().unwrap_or(dir).to_path_buf(), read_drawn(p)?));
    }
    let mut report = PlotReport::default();
    let mut figures = Vec::new();
    for (folder, d) in &runs {
        figures.extend(match d {
            Drawn::Full(t) => trajectory_figures(t, folder, fmt)?,
            Drawn::Reduced(r) => r
                .panels
                .iter()
                .map(|(stem, panels)| {
                    let path = folder.join(format!("{stem}.{}", fmt.extension()));
                    chart_figure(path, panels.clone(), fmt)
                })
                .collect::<Result<Vec<_>>>()?,
        });
        match find_scenario(folder, dir) {
            Some(sp) => {
                let sc = load_scenario(&sp)?;
                let path = folder.join(format!("robot.{}", fmt.extension()));
                figures.push(view_robot_figure(&sc, d.view(), path, fmt)?);
            }
            None => report.notes.push(format!(
                "no scenario.toml in {} or above it: robot.{} skipped",
                folder.display(),
                fmt.extension()
            )),
        }
    }
    // Comparison figures in every folder with two or more planner subfolders.
    let mut parents: Vec<PathBuf> =
        runs.iter().filter_map(|(f, _)| f.parent().map(Path::to_path_buf)).collect();
    parents.sort();
    parents.dedup();
    for parent in parents {
        if !parent.starts_with(dir) {
            continue;
        }
        let mut group: Vec<(String, View)> = runs
            .iter()
            .filter(|(f, _)| f.parent() == Some(parent.as_path()))
            .map(|(f, d)| {
                let name = f.file_name().map(|n| n.to_string_lossy().into_owned());
                (name.unwrap_or_default(), d.view())
            })
            .collect();
        if group.len() >= 2 {
            group.sort_by_key(|(name, _)| planner_rank(name));
            figures.extend(drawn_comparison_figures(&group, &parent, fmt)?);
        }
    }
    let mut batch = Batch::new();
    for f in figures {
        report.written.push(f.path.clone());
        batch.add(f.path, f.bytes);
    }
    batch.commit()?;
    Ok(report)
}

/// Plans with up to this many samples are drawn from every sample; longer ones are reduced to
/// an [`Envelope`] per curve (docs/outputs.md#figures-rpl-plot-dir---format-svgpng).
pub const FULL_SAMPLES: usize = 4096;

/// At most this many buckets per curve: a reduced curve ends with more than half as many, at
/// least one per pixel of a chart's plotting area (1000 px wide less margins and labels, about
/// 890 px).
pub const BUCKETS: usize = 2048;

/// A plan as `rpl plot` holds it: every sample, or the reduction of a long one.
enum Drawn {
    Full(Trajectory),
    Reduced(Box<Reduced>),
}

impl Drawn {
    fn view(&self) -> View<'_> {
        match self {
            Drawn::Full(t) => View::Full(t),
            Drawn::Reduced(r) => View::Reduced(r),
        }
    }
}

/// A plan to draw, by reference.
#[derive(Clone, Copy)]
enum View<'a> {
    Full(&'a Trajectory),
    Reduced(&'a Reduced),
}

impl<'a> View<'a> {
    /// Joints, arms and robot kind.
    fn dims(self) -> (usize, usize, Space) {
        match self {
            View::Full(t) => (t.n_joints, t.n_arms, t.space),
            View::Reduced(r) => (r.n_joints, r.n_arms, r.space),
        }
    }

    /// The first and the last sample.
    fn ends(self) -> Option<(&'a Sample, &'a Sample)> {
        match self {
            View::Full(t) => t.samples.first().zip(t.samples.last()),
            View::Reduced(r) => Some((&r.first, &r.last)),
        }
    }

    /// Each arm's end-effector path ([`ee_point`]): every sample, or the reduced path.
    fn paths(self) -> Vec<Vec<[f64; 3]>> {
        match self {
            View::Full(t) => {
                (0..t.n_arms).map(|k| t.samples.iter().map(|s| ee_point(s, k)).collect()).collect()
            }
            View::Reduced(r) => r.paths.clone(),
        }
    }
}

/// Arm k's end-effector position at `s`: x, y and, for a spatial plan, z (NaN where missing; a
/// planar frame's third value is its angle, which the planar figure does not draw).
fn ee_point(s: &Sample, k: usize) -> [f64; 3] {
    let p = |i: usize| s.ees().nth(k).and_then(|e| e.get(i)).copied().unwrap_or(f64::NAN);
    [p(0), p(1), p(2)]
}

/// A long plan reduced for drawing: the panels' curves and the comparison curves as envelopes
/// ([`Envelope`]), the first and the last sample (the robot at t = 0 and t = T) and each
/// end-effector path as an envelope of its coordinates.
struct Reduced {
    n_joints: usize,
    n_arms: usize,
    space: Space,
    first: Sample,
    last: Sample,
    panels: Vec<(&'static str, Vec<Panel>)>,
    /// the points of [`COMPARISONS`]' curves
    compare: Vec<Vec<(f64, f64)>>,
    paths: Vec<Vec<[f64; 3]>>,
}

/// The samples of a trajectory.csv in order, refusing a time that does not increase (a chart's
/// time axis, and the reduction of a long plan into consecutive buckets, assume it), the line
/// named as the CSV reader names lines.
struct Increasing<'a> {
    rows: &'a mut TrajectoryRows,
    path: &'a Path,
    last: Option<f64>,
    line: usize,
}

impl Increasing<'_> {
    fn next_sample(&mut self) -> Result<Option<Sample>> {
        let Some(s) = self.rows.next_sample()? else { return Ok(None) };
        self.line += 1;
        if self.last.is_some_and(|t| !(s.t > t)) {
            let t = crate::output::csv_io::format_f64(s.t);
            return Err(Error::Syntax {
                path: self.path.to_path_buf(),
                message: format!("line {}: times must increase strictly (t = {t})", self.line),
            });
        }
        self.last = Some(s.t);
        Ok(Some(s))
    }
}

/// Reads the plan at `path` for drawing: the whole [`Trajectory`] when it has at most
/// [`FULL_SAMPLES`] samples, else, reading on sample by sample, its [`Reduced`] form (memory
/// then does not grow with the number of samples). The errors are those of
/// [`read_trajectory`](crate::output::csv_io::read_trajectory) ([`TrajectoryRows`]).
fn read_drawn(path: &Path) -> Result<Drawn> {
    let mut reader = TrajectoryRows::open(path)?;
    let mut rows = Increasing { rows: &mut reader, path, last: None, line: 1 };
    let (n, a, space) = {
        let l = rows.rows.layout();
        (l.n_joints, l.n_arms, l.space)
    };
    let mut samples = Vec::new();
    while samples.len() <= FULL_SAMPLES {
        match rows.next_sample()? {
            Some(s) => samples.push(s),
            None => {
                return Ok(Drawn::Full(Trajectory { n_joints: n, n_arms: a, space, samples }));
            }
        }
    }
    let specs = panel_specs(n, a, space);
    let mut curves: Vec<Vec<Vec<Envelope<2>>>> = specs
        .iter()
        .map(|(_, panels)| {
            panels.iter().map(|p| p.curves.iter().map(|_| Envelope::new()).collect()).collect()
        })
        .collect();
    let mut compare: Vec<Envelope<2>> = COMPARISONS.iter().map(|_| Envelope::new()).collect();
    let mut paths: Vec<Envelope<3>> = (0..a).map(|_| Envelope::new()).collect();
    let mut add = |s: &Sample| {
        for ((_, panels), envs) in specs.iter().zip(&mut curves) {
            for (p, envs) in panels.iter().zip(envs) {
                for ((_, f), env) in p.curves.iter().zip(envs) {
                    env.push([s.t, f(s)]);
                }
            }
        }
        for ((_, _, _, f), env) in COMPARISONS.iter().zip(&mut compare) {
            env.push([s.t, f(s)]);
        }
        for (k, env) in paths.iter_mut().enumerate() {
            env.push(ee_point(s, k));
        }
    };
    samples.iter().for_each(&mut add);
    let (Some(first), Some(mut last)) = (samples.first().cloned(), samples.last().cloned()) else {
        return Err(Error::invalid("trajectory", "has no samples"));
    };
    drop(samples);
    while let Some(s) = rows.next_sample()? {
        add(&s);
        last = s;
    }
    let pairs = |env: &Envelope<2>| env.points().into_iter().map(|[t, y]| (t, y)).collect();
    let panels = specs
        .into_iter()
        .zip(&curves)
        .map(|((stem, specs), envs)| {
            let panels = specs
                .into_iter()
                .zip(envs)
                .map(|(p, envs)| {
                    let series = p
                        .curves
                        .into_iter()
                        .zip(envs)
                        .map(|((name, _), env)| Series { name, points: pairs(env) })
                        .collect();
                    panel(p.caption, p.y_label, series)
                })
                .collect();
            (stem, panels)
        })
        .collect();
    Ok(Drawn::Reduced(Box::new(Reduced {
        n_joints: n,
        n_arms: a,
        space,
        first,
        last,
        panels,
        compare: compare.iter().map(pairs).collect(),
        paths: paths.iter().map(Envelope::points).collect(),
    })))
}

/// One point of a curve and its sample's index in the file.
#[derive(Debug, Clone, Copy, PartialEq)]
struct At<const D: usize> {
    row: u64,
    point: [f64; D],
}

/// What a bucket of consecutive samples keeps of a curve: its first and last point, and for each
/// coordinate the points where it is least and greatest (the earliest on a tie).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bucket<const D: usize> {
    first: At<D>,
    last: At<D>,
    lo: [At<D>; D],
    hi: [At<D>; D],
}

impl<const D: usize> Bucket<D> {
    fn new(at: At<D>) -> Bucket<D> {
        Bucket { first: at, last: at, lo: [at; D], hi: [at; D] }
    }

    /// `later`'s points after this bucket's.
    fn merge(mut self, later: &Bucket<D>) -> Bucket<D> {
        self.last = later.last;
        for c in 0..D {
            if later.lo[c].point[c] < self.lo[c].point[c] {
                self.lo[c] = later.lo[c];
            }
            if later.hi[c].point[c] > self.hi[c].point[c] {
                self.hi[c] = later.hi[c];
            }
        }
        self
    }
}

/// A curve of points with D coordinates (t and a value; or an end-effector's x, y, z) reduced
/// in bounded memory as its points arrive: the points, in order, are cut into buckets of
/// consecutive points, at most [`BUCKETS`] of them, each [`Bucket`] keeping its first and last
/// point and the extremes of every coordinate. A bucket starts as one point; when the next point
/// would need bucket [`BUCKETS`], neighbouring buckets are merged two by two, so buckets hold
/// 1, 2, 4, … points and end between half of [`BUCKETS`] and [`BUCKETS`]. The curve drawn
/// through the kept points, in their order, reaches every bucket's least and greatest value of
/// every coordinate and never goes beyond them: a narrow peak stays as high as it is. A point
/// with a coordinate that is not finite is left out (the charts do not draw it either).
#[derive(Debug, Clone)]
struct Envelope<const D: usize> {
    /// points per bucket
    span: u64,
    /// points pushed so far
    rows: u64,
    buckets: Vec<Option<Bucket<D>>>,
}

impl<const D: usize> Envelope<D> {
    fn new() -> Envelope<D> {
        Envelope { span: 1, rows: 0, buckets: Vec::new() }
    }

    fn push(&mut self, point: [f64; D]) {
        let row = self.rows;
        self.rows += 1;
        if !point.iter().all(|x| x.is_finite()) {
            return;
        }
        let at = At { row, point };
        while row / self.span >= BUCKETS as u64 {
            self.buckets = self
                .buckets
                .chunks(2)
                .map(|pair| match pair {
                    [Some(a), Some(b)] => Some(a.merge(b)),
                    [a, b] => a.or(*b),
                    [a] => *a,
                    _ => None,
                })
                .collect();
            self.span *= 2;
        }
        let i = (row / self.span) as usize;
        if self.buckets.len() <= i {
            self.buckets.resize(i + 1, None);
        }
        match &mut self.buckets[i] {
            Some(b) => {
                b.last = at;
                for c in 0..D {
                    if point[c] < b.lo[c].point[c] {
                        b.lo[c] = at;
                    }
                    if point[c] > b.hi[c].point[c] {
                        b.hi[c] = at;
                    }
                }
            }
            slot => *slot = Some(Bucket::new(at)),
        }
    }

    /// The kept points in their order, each once.
    fn points(&self) -> Vec<[f64; D]> {
        let mut out = Vec::new();
        let mut kept: Vec<At<D>> = Vec::with_capacity(2 * D + 2);
        for b in self.buckets.iter().flatten() {
            kept.clear();
            kept.push(b.first);
            kept.extend(b.lo.iter().chain(&b.hi).copied());
            kept.push(b.last);
            kept.sort_by_key(|at| at.row);
            kept.dedup_by_key(|at| at.row);
            out.extend(kept.iter().map(|at| at.point));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_envelope_keeps_every_buckets_extremes_in_order() {
        let mut e = Envelope::<2>::new();
        let n = 10 * BUCKETS as u64 + 3;
        // a flat curve with one narrow spike up and one down
        for i in 0..n {
            let y = match i {
                5000 => 7.0,
                12345 => -3.0,
                _ => 1.0,
            };
            e.push([i as f64, y]);
        }
        // 10·BUCKETS points need buckets of 16 (8 would make more than BUCKETS): ⌈n / 16⌉
        assert_eq!(e.span, 16);
        assert_eq!(e.buckets.len(), n.div_ceil(16) as usize);
        let p = e.points();
        assert_eq!(p.first(), Some(&[0.0, 1.0]));
        assert_eq!(p.last(), Some(&[(n - 1) as f64, 1.0]));
        assert!(p.contains(&[5000.0, 7.0]) && p.contains(&[12345.0, -3.0]));
        assert!(p.windows(2).all(|w| w[0][0] < w[1][0]), "in order, each once");
        // a flat bucket keeps its first and last point; the spikes' buckets one more each
        assert_eq!(p.len(), 2 * e.buckets.len() + 2);
    }

    #[test]
    fn an_envelope_keeps_a_paths_extremes_of_every_coordinate() {
        let mut e = Envelope::<3>::new();
        for i in 0..(4 * BUCKETS) {
            let a = i as f64 * 0.001;
            e.push([a.cos(), a.sin(), if i == 777 { 9.0 } else { 0.0 }]);
        }
        e.push([f64::NAN, 0.0, 0.0]);
        let p = e.points();
        assert!(p.contains(&[(0.777f64).cos(), (0.777f64).sin(), 9.0]));
        assert!(p.iter().all(|q| q.iter().all(|x| x.is_finite())));
        let max_x = p.iter().map(|q| q[0]).fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(max_x, 1.0);
        assert!(p.len() <= 8 * BUCKETS);
    }
}
