//! SVG figures in the layout of the paper (Figures 6 and 10–15), drawn with `plotters`.
//!
//! Text is emitted as SVG `<text>` elements with `font-family="sans-serif"`; the viewer chooses the
//! face. Without a font feature, `plotters` estimates label widths crudely (its "naive" font), which
//! only affects layout. Every figure is written atomically: to a temporary file beside it
//! (`output::temporary_beside`), then renamed.
//! Non-finite values are dropped, so the SVG never holds `NaN`; empty input gives empty axes.

use std::io;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use deictic_experiments::records::{Estimate, SummaryRow, CLASS_NAMES};

/// Series with more points than this are drawn as a centred moving average (Figures 11–15).
pub const SMOOTH_ABOVE: usize = 300;

/// Window of that moving average, in consecutive points (trials).
pub const SMOOTH_WINDOW: usize = 10;

/// Highest trial of the focused panels "b)" of Figures 12 and 13.
pub const FOCUS_TRIALS: u32 = 200;

/// One line of a chart, optionally with a shaded band (e.g. a 95 % confidence interval) behind it.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// The line's points `(x, y)`, in any order (they are sorted by x); non-finite ones are dropped.
    pub points: Vec<(f64, f64)>,
    /// Optional band `(x, low, high)`, drawn as a light shaded area in the line's colour.
    pub band: Option<Vec<(f64, f64, f64)>>,
}

/// One panel of a [`multi_panel`] figure.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Panel {
    /// Caption above the panel (e.g. "a) trials 0–1000").
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The lines, in legend order; each gets its own colour.
    pub series: Vec<Series>,
    /// Fixed y range `(low, high)`; `None` fits the data. Values outside are clamped to it.
    pub y_range: Option<(f64, f64)>,
}

/// Line colours, in the order series are given (classes easiest first: blue, green, orange, red).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(0, 0, 0),
    RGBColor(127, 127, 127),
];

/// Size of a single chart.
const CHART_SIZE: (u32, u32) = (820, 540);
/// Width of one panel of a multi-panel figure, and the figure's height.
const PANEL_SIZE: (u32, u32) = (580, 520);
/// Height of the figure title strip of a multi-panel figure.
const TITLE_HEIGHT: u32 = 40;

fn to_io<E: std::fmt::Display>(e: E) -> io::Error {
    io::Error::other(format!("plotting failed: {e}"))
}

/// Writes `bytes` to a temporary file beside `path`, syncs it and renames it to `path` (creating the parent
/// directory): the one atomic write of the crate, [`deictic_experiments::output::write_atomic_creating`].
fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    deictic_experiments::output::write_atomic_creating(path, bytes)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Renders into an in-memory SVG of `size`, then writes it atomically to `path`.
fn render(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> io::Result<()>,
) -> io::Result<()> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(to_io)?;
        draw(&root)?;
        root.present().map_err(to_io)?;
    }
    write_atomic(path, buf.as_bytes())
}

/// Draws a single chart: title, axis labels, one coloured line per series (with its band, if any;
/// eight distinct colours, then they repeat)
/// and a legend. `y_range` fixes the y axis; `None` fits the data.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    y_range: Option<(f64, f64)>,
) -> io::Result<()> {
    let panel = Panel {
        title: title.to_string(),
        x_label: x_label.to_string(),
        y_label: y_label.to_string(),
        series: series.to_vec(),
        y_range,
    };
    render(path, CHART_SIZE, |root| draw_panel(root, &panel, 22, 2))
}

/// Draws panels side by side under a common figure title (Figures 6, 12, 13 and 15).
pub fn multi_panel(path: &Path, title: &str, panels: &[Panel]) -> io::Result<()> {
    multi_panel_grid(path, title, panels, panels.len())
}

/// [`multi_panel`] with at most `columns` panels a row, the rows one under another (the
/// four-class `fig14-truth` in two rows, which in one row was 2320 px wide).
pub fn multi_panel_grid(
    path: &Path,
    title: &str,
    panels: &[Panel],
    columns: usize,
) -> io::Result<()> {
    let cols = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().max(1).div_ceil(cols);
    let size = (
        PANEL_SIZE.0 * cols as u32,
        PANEL_SIZE.1 * rows as u32 + TITLE_HEIGHT,
    );
    render(path, size, |root| {
        let (top, body) = root.split_vertically(TITLE_HEIGHT);
        top.draw(&Text::new(
            title.to_string(),
            ((size.0 / 2) as i32, 10),
            ("sans-serif", 26)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(to_io)?;
        for (area, panel) in body.split_evenly((rows, cols)).iter().zip(panels) {
            draw_panel(area, panel, 20, 2)?;
        }
        Ok(())
    })
}

/// A line's points and its band points, cleaned (see [`clean`]).
type Cleaned = (Vec<(f64, f64)>, Vec<(f64, f64, f64)>);

/// A series with its non-finite values dropped, sorted by x, and clamped to `y` if given.
fn clean(series: &Series, y: Option<(f64, f64)>) -> Cleaned {
    let clamp = |v: f64| y.map_or(v, |(lo, hi)| v.clamp(lo, hi));
    let mut points: Vec<(f64, f64)> = series
        .points
        .iter()
        .filter(|(x, v)| x.is_finite() && v.is_finite())
        .map(|&(x, v)| (x, clamp(v)))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut band: Vec<(f64, f64, f64)> = series
        .band
        .iter()
        .flatten()
        .filter(|(x, l, h)| x.is_finite() && l.is_finite() && h.is_finite())
        .map(|&(x, l, h)| (x, clamp(l.min(h)), clamp(l.max(h))))
        .collect();
    band.sort_by(|a, b| a.0.total_cmp(&b.0));
    (points, band)
}

/// Min and max of finite values; `None` if there are none.
fn extent(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Widens a degenerate or missing range to something drawable.
fn widen(range: Option<(f64, f64)>) -> (f64, f64) {
    match range {
        None => (0.0, 1.0),
        Some((lo, hi)) if hi - lo > 1e-12 * (lo.abs() + hi.abs()).max(1.0) => (lo, hi),
        // A single value: a unit range around it, not below 0 if it is not negative.
        Some((lo, _)) if lo >= 0.0 => ((lo - 0.5).max(0.0), (lo - 0.5).max(0.0) + 1.0),
        Some((lo, _)) => (lo - 0.5, lo + 0.5),
    }
}

/// The y range of a panel: the given one if valid, else the data's padded by 5 % (not below 0
/// when the data is non-negative).
fn y_range_of(given: Option<(f64, f64)>, data: Option<(f64, f64)>) -> (f64, f64) {
    if let Some((lo, hi)) = given {
        if lo.is_finite() && hi.is_finite() && hi > lo {
            return (lo, hi);
        }
    }
    let (lo, hi) = widen(data);
    let pad = 0.05 * (hi - lo);
    let low = if lo >= 0.0 {
        (lo - pad).max(0.0)
    } else {
        lo - pad
    };
    (low, hi + pad)
}

/// Tick label: integers without decimals, other values with up to three significant decimals.
fn tick(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-9 * v.abs().max(1.0) {
        format!("{:.0}", v.round())
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Where the legend goes: of eight places along the plot's edges, the one whose (estimated)
/// legend box covers the fewest line samples, then the fewest band points; upper right on ties.
/// `frac` is the legend box size (with its margin) as a fraction of the plot's width and height.
fn legend_position(
    lines: &[Cleaned],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    (bw, bh): (f64, f64),
) -> SeriesLabelPosition {
    use SeriesLabelPosition as P;
    let (bw, bh) = (bw.clamp(0.0, 1.0), bh.clamp(0.0, 1.0));
    let norm = |x: f64, y: f64| ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0));
    let left = |u: f64| u <= bw;
    let right = |u: f64| u >= 1.0 - bw;
    let centre_u = |u: f64| (u - 0.5).abs() <= bw / 2.0;
    let top = |v: f64| v >= 1.0 - bh;
    let bottom = |v: f64| v <= bh;
    let centre_v = |v: f64| (v - 0.5).abs() <= bh / 2.0;
    type Test<'a> = &'a dyn Fn(f64) -> bool;
    let places: [(P, Test, Test); 8] = [
        (P::UpperRight, &right, &top),
        (P::LowerRight, &right, &bottom),
        (P::UpperLeft, &left, &top),
        (P::LowerLeft, &left, &bottom),
        (P::MiddleRight, &right, &centre_v),
        (P::UpperMiddle, &centre_u, &top),
        (P::LowerMiddle, &centre_u, &bottom),
        (P::MiddleLeft, &left, &centre_v),
    ];
    // Lines are sampled densely along their segments, so that sparse lines count too.
    let mut samples: Vec<(f64, f64)> = Vec::new();
    for (points, _) in lines {
        let uv: Vec<(f64, f64)> = points.iter().map(|&(x, y)| norm(x, y)).collect();
        samples.extend(uv.first());
        for w in uv.windows(2) {
            let (a, b) = (w[0], w[1]);
            let k =
                (((b.0 - a.0).abs().max((b.1 - a.1).abs()) * 100.0).ceil() as usize).clamp(1, 100);
            samples.extend((1..=k).map(|j| {
                let t = j as f64 / k as f64;
                (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
            }));
        }
    }
    let band: Vec<(f64, f64)> = lines
        .iter()
        .flat_map(|(_, b)| b.iter().flat_map(|&(x, l, h)| [norm(x, l), norm(x, h)]))
        .collect();
    let hits = |pts: &[(f64, f64)], fu: Test, fv: Test| {
        pts.iter().filter(|&&(u, v)| fu(u) && fv(v)).count()
    };
    places
        .into_iter()
        .map(|(p, fu, fv)| (p, (hits(&samples, fu, fv), hits(&band, fu, fv))))
        .fold(None::<(P, (usize, usize))>, |best, (p, key)| match best {
            Some((_, k)) if k <= key => best,
            _ => Some((p, key)),
        })
        .map_or(P::UpperRight, |(p, _)| p)
}

/// Draws one panel (caption, axes, bands, lines, legend) into `area`.
/// Lines are `stroke` pixels wide.
fn draw_panel(area: &Area<'_>, panel: &Panel, caption_size: u32, stroke: u32) -> io::Result<()> {
    let given = panel
        .y_range
        .filter(|(lo, hi)| lo.is_finite() && hi.is_finite() && hi > lo);
    let lines: Vec<_> = panel.series.iter().map(|s| clean(s, given)).collect();
    let xs = lines.iter().flat_map(|(p, b)| {
        p.iter()
            .map(|&(x, _)| x)
            .chain(b.iter().map(|&(x, _, _)| x))
    });
    let (x0, x1) = widen(extent(xs));
    let ys = lines.iter().flat_map(|(p, b)| {
        p.iter()
            .map(|&(_, y)| y)
            .chain(b.iter().flat_map(|&(_, l, h)| [l, h]))
    });
    let (y0, y1) = y_range_of(given, extent(ys));

    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", caption_size))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(to_io)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(to_io)?;

    // Estimated legend box (15 px labels: ~7.5 px a character, 19 px a row) plus its margin.
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let chars = panel
        .series
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0);
    let legend_box = (
        (chars as f64 * 7.5 + 70.0) / f64::from(pw.max(1)),
        (panel.series.len() as f64 * 19.0 + 35.0) / f64::from(ph.max(1)),
    );

    // Bands first, so that every line is drawn over every band.
    for (i, (_, band)) in lines.iter().enumerate() {
        if band.len() < 2 {
            continue;
        }
        let color = PALETTE[i % PALETTE.len()];
        let outline: Vec<(f64, f64)> = band
            .iter()
            .map(|&(x, l, _)| (x, l))
            .chain(band.iter().rev().map(|&(x, _, h)| (x, h)))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                color.mix(0.18).filled(),
            )))
            .map_err(to_io)?;
    }
    for (i, ((points, _), series)) in lines.iter().zip(&panel.series).enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let style = color.stroke_width(stroke);
        if let [only] = points.as_slice() {
            // A line of one point is invisible: mark it.
            chart
                .draw_series(std::iter::once(Circle::new(*only, 4, color.filled())))
                .map_err(to_io)?;
        }
        chart
            .draw_series(LineSeries::new(points.iter().copied(), style))
            .map_err(to_io)?
            .label(series.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    if !panel.series.is_empty() {
        chart
            .configure_series_labels()
            .position(legend_position(&lines, (x0, x1), (y0, y1), legend_box))
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(to_io)?;
    }
    Ok(())
}

/// Centred moving average over `window` consecutive values (shorter at the ends).
fn moving_average(values: &[f64], window: usize) -> Vec<f64> {
    let window = window.max(1);
    let mut prefix = Vec::with_capacity(values.len() + 1);
    prefix.push(0.0);
    for v in values {
        prefix.push(prefix.last().copied().unwrap_or(0.0) + v);
    }
    (0..values.len())
        .map(|i| {
            let lo = i.saturating_sub(window / 2);
            let hi = (i + window - window / 2).min(values.len());
            (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// The series as drawn: unchanged up to [`SMOOTH_ABOVE`] points, else its line and band replaced
/// by their centred moving average of [`SMOOTH_WINDOW`] points (the band: the average of each
/// point's bounds, wider than the interval of a window's mean), and the legend saying so.
pub fn smoothed(series: Series) -> Series {
    let (points, band) = clean(&series, None);
    if points.len() <= SMOOTH_ABOVE {
        return series;
    }
    let ys: Vec<f64> = points.iter().map(|p| p.1).collect();
    let avg = moving_average(&ys, SMOOTH_WINDOW);
    let band = series.band.as_ref().map(|_| {
        let lo: Vec<f64> = band.iter().map(|b| b.1).collect();
        let hi: Vec<f64> = band.iter().map(|b| b.2).collect();
        let (lo, hi) = (
            moving_average(&lo, SMOOTH_WINDOW),
            moving_average(&hi, SMOOTH_WINDOW),
        );
        band.iter()
            .zip(lo.iter().zip(&hi))
            .map(|(b, (&l, &h))| (b.0, l, h))
            .collect()
    });
    Series {
        name: format!("{} ({SMOOTH_WINDOW}-trial avg.)", series.name),
        points: points.iter().zip(&avg).map(|(p, &y)| (p.0, y)).collect(),
        band,
    }
}

/// What a class series plots from a summary row.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Metric {
    Steps,
    Success,
    Overestimation,
}

/// A series of one metric from the rows of one group, up to `max_trial` if given. Rows without
/// data (no run in the group at that trial; for overestimation, no updates) are left out.
fn group_series(
    rows: &[SummaryRow],
    group: &str,
    name: &str,
    metric: Metric,
    max_trial: Option<u32>,
) -> Series {
    let rows: Vec<&SummaryRow> = rows
        .iter()
        .filter(|r| r.group == group && max_trial.is_none_or(|m| r.trial <= m))
        .filter(|r| match metric {
            Metric::Overestimation => r.updates > 0,
            _ => r.n > 0,
        })
        .collect();
    let value = |r: &SummaryRow| match metric {
        Metric::Steps => Estimate {
            mean: r.steps_mean,
            ci95: r.steps_ci95,
            n: r.n,
        },
        Metric::Success => Estimate {
            mean: r.success_mean,
            ci95: r.success_ci95,
            n: r.n,
        },
        Metric::Overestimation => Estimate {
            mean: r.overestimation,
            ci95: 0.0,
            n: r.n,
        },
    };
    let points = rows
        .iter()
        .map(|r| (r.trial as f64, value(r).mean))
        .collect();
    let band = (metric != Metric::Overestimation).then(|| {
        rows.iter()
            .map(|r| {
                let e = value(r);
                (r.trial as f64, e.low(), e.high())
            })
            .collect()
    });
    Series {
        name: name.to_string(),
        points,
        band,
    }
}

/// One series per difficulty class, easiest first, smoothed when long.
fn class_series(rows: &[SummaryRow], metric: Metric, max_trial: Option<u32>) -> Vec<Series> {
    CLASS_NAMES
        .iter()
        .map(|c| {
            let s = group_series(rows, c, &c.replace('_', " "), metric, max_trial);
            smoothed(s)
        })
        .collect()
}

/// `(0, top)` with `top` 5 % above the highest finite value of the series (at least `min_top`).
fn zero_based(series: &[Series], min_top: f64) -> (f64, f64) {
    let top = extent(series.iter().flat_map(|s| {
        s.points
            .iter()
            .map(|p| p.1)
            .chain(s.band.iter().flatten().flat_map(|&(_, l, h)| [l, h]))
    }))
    .map_or(0.0, |(_, hi)| hi * 1.05);
    (0.0, top.max(min_top))
}

/// Largest number of runs over the `all` rows (for titles), 0 if none.
fn runs_of(rows: &[SummaryRow]) -> u32 {
    rows.iter()
        .filter(|r| r.group == "all")
        .map(|r| r.n)
        .max()
        .unwrap_or(0)
}

/// " (N runs; bands: 95 % CI of each trial's mean)" or "" without runs. A class's line is the
/// mean over the runs whose pile at that trial is of the class (about a quarter of them), which
/// the report says beside the figures.
fn runs_note(rows: &[SummaryRow]) -> String {
    match runs_of(rows) {
        0 => String::new(),
        1 => " (1 run)".to_string(),
        n => format!(" ({n} runs; bands: 95% CI of each trial's mean)"),
    }
}

/// The last trial of the rows, for panel captions.
fn last_trial(rows: &[SummaryRow]) -> u32 {
    rows.iter().map(|r| r.trial).max().unwrap_or(0)
}

/// Figure 6: utility versus time along the optimal trajectory of the chain. Panel a) the true
/// utility `v_star[t]` = V*_E(x_t); panel b) the utility estimated for the perceived problem,
/// `v_i[t]` = V_I(x_t), with its 95 % CI band over runs. y from 0 to 5500 (or the data's top).
/// `policy` says, after the title, how the policy was set (e.g. "policy held at a_r").
pub fn figure6(path: &Path, v_star: &[f64], v_i: &[Estimate], policy: &str) -> io::Result<()> {
    let a = Series {
        name: "V*_E(x_t)".to_string(),
        points: v_star
            .iter()
            .enumerate()
            .map(|(t, &v)| (t as f64, v))
            .collect(),
        band: None,
    };
    let b = Series {
        name: "V_I(x_t), mean and 95% CI".to_string(),
        points: v_i
            .iter()
            .enumerate()
            .map(|(t, e)| (t as f64, e.mean))
            .collect(),
        band: Some(
            v_i.iter()
                .enumerate()
                .map(|(t, e)| (t as f64, e.low(), e.high()))
                .collect(),
        ),
    };
    let y = zero_based(&[a.clone(), b.clone()], 5500.0);
    let panel = |title: &str, s: Series| Panel {
        title: title.to_string(),
        x_label: "t (steps along the optimal trajectory)".to_string(),
        y_label: "utility".to_string(),
        series: vec![s],
        y_range: Some(y),
    };
    multi_panel(
        path,
        &format!("Figure 6. Utility versus time along the optimal trajectory ({policy})"),
        &[
            panel("a) actual decision problem, V*_E", a),
            panel("b) perceived decision problem, V_I", b),
        ],
    )
}

/// Figure 10: overt steps per trial of one run, run 0 (the paper shows "a typical experimental
/// run"; run 0 is not chosen), unsmoothed, y from 0.
pub fn figure10(path: &Path, steps: &[u32]) -> io::Result<()> {
    let s = Series {
        name: "steps".to_string(),
        points: steps
            .iter()
            .enumerate()
            .map(|(t, &v)| (t as f64, v as f64))
            .collect(),
        band: None,
    };
    let panel = Panel {
        title: "Figure 10. Steps per trial, one run (run 0)".to_string(),
        x_label: "trial".to_string(),
        y_label: "steps".to_string(),
        y_range: Some(zero_based(std::slice::from_ref(&s), 1.0)),
        series: vec![s],
    };
    // One point per trial, unsmoothed: a thin line keeps the noise readable.
    render(path, CHART_SIZE, |root| draw_panel(root, &panel, 22, 1))
}

/// Figure 11: mean steps per trial of the experiment's agent (`all` rows of `lion`, named `agent`
/// in the legend: the lion, or whichever learner the experiment runs), the mean optimal steps of
/// the same instances, and the random agent (`all` rows of `random`, cut at the experiment's last
/// trial; no rows, no series), with 95 % CI bands. A random baseline of fewer trials says how
/// many. Series longer than [`SMOOTH_ABOVE`] points are drawn as moving averages.
pub fn figure11(
    path: &Path,
    agent: &str,
    lion: &[SummaryRow],
    random: &[SummaryRow],
) -> io::Result<()> {
    let lion_steps = group_series(lion, "all", agent, Metric::Steps, None);
    let optimal = Series {
        name: "optimal".to_string(),
        points: lion
            .iter()
            .filter(|r| r.group == "all" && r.n > 0)
            .map(|r| (r.trial as f64, r.optimal_mean))
            .collect(),
        band: None,
    };
    let last = last_trial(lion);
    let random_name = if last_trial(random) < last {
        format!("random (trials 0–{})", last_trial(random))
    } else {
        "random".to_string()
    };
    let random_steps = group_series(random, "all", &random_name, Metric::Steps, Some(last));
    let series: Vec<Series> = [lion_steps, optimal]
        .into_iter()
        .chain((!random_steps.points.is_empty()).then_some(random_steps))
        .map(smoothed)
        .collect();
    let y = zero_based(&series, 1.0);
    line_chart(
        path,
        &format!("Figure 11. Mean steps per trial{}", runs_note(lion)),
        "trial",
        "steps",
        &series,
        Some(y),
    )
}

/// Two panels of one class metric: a) all trials, b) trials 0–[`FOCUS_TRIALS`].
fn all_and_focus(
    rows: &[SummaryRow],
    metric: Metric,
    y_label: &str,
    fixed: Option<(f64, f64)>,
) -> [Panel; 2] {
    let full = class_series(rows, metric, None);
    let focus = class_series(rows, metric, Some(FOCUS_TRIALS));
    let y = |s: &[Series]| fixed.unwrap_or_else(|| zero_based(s, 1.0));
    [
        Panel {
            title: format!("a) trials 0–{}", last_trial(rows)),
            x_label: "trial".to_string(),
            y_label: y_label.to_string(),
            y_range: Some(y(&full)),
            series: full,
        },
        Panel {
            title: format!("b) trials 0–{}", last_trial(rows).min(FOCUS_TRIALS)),
            x_label: "trial".to_string(),
            y_label: y_label.to_string(),
            y_range: Some(y(&focus)),
            series: focus,
        },
    ]
}

/// Figure 12: mean steps per trial by class of instance; a) all trials, b) trials 0–200.
pub fn figure12(path: &Path, rows: &[SummaryRow]) -> io::Result<()> {
    let panels = all_and_focus(rows, Metric::Steps, "steps", None);
    multi_panel(
        path,
        &format!(
            "Figure 12. Mean steps per trial by class{}",
            runs_note(rows)
        ),
        &panels,
    )
}

/// Figure 13: success rate by class of instance; a) all trials, b) trials 0–200; y from 0 to 1.
pub fn figure13(path: &Path, rows: &[SummaryRow]) -> io::Result<()> {
    let panels = all_and_focus(rows, Metric::Success, "fraction solved", Some((0.0, 1.0)));
    multi_panel(
        path,
        &format!("Figure 13. Success rate by class{}", runs_note(rows)),
        &panels,
    )
}

/// Figure 14: fraction of lion updates that overestimated, by class of the world state updated,
/// versus trial; y from 0 to 1.
pub fn figure14(path: &Path, rows: &[SummaryRow]) -> io::Result<()> {
    let series = class_series(rows, Metric::Overestimation, None);
    line_chart(
        path,
        "Figure 14. Fraction of updates that overestimated, by class of state",
        "trial",
        "fraction overestimated",
        &series,
        Some((0.0, 1.0)),
    )
}

/// The ground truth beside Figure 14: per class of world state, the fraction of lion updates that
/// overestimated (what the paper could measure) and the fraction whose lion was truly inconsistent
/// by the exact analysis of Section 3, each as a centred moving average of [`SMOOTH_WINDOW`]
/// trials.
pub fn figure14_truth(path: &Path, rows: &[SummaryRow]) -> io::Result<()> {
    let panels: Vec<Panel> = CLASS_NAMES
        .iter()
        .map(|class| {
            let sel: Vec<&SummaryRow> = rows
                .iter()
                .filter(|r| r.group == *class && r.updates > 0)
                .collect();
            let xs: Vec<f64> = sel.iter().map(|r| r.trial as f64).collect();
            let line = |name: &str, ys: Vec<f64>| Series {
                name: format!("{name} ({SMOOTH_WINDOW}-trial avg.)"),
                points: xs
                    .iter()
                    .copied()
                    .zip(moving_average(&ys, SMOOTH_WINDOW))
                    .collect(),
                band: None,
            };
            Panel {
                title: class.replace('_', " "),
                x_label: "trial".into(),
                y_label: "fraction of lion updates".into(),
                series: vec![
                    line(
                        "overestimated",
                        sel.iter().map(|r| r.overestimation).collect(),
                    ),
                    line(
                        "truly inconsistent lion",
                        sel.iter().map(|r| r.inconsistency).collect(),
                    ),
                ],
                y_range: Some((0.0, 1.0)),
            }
        })
        .collect();
    multi_panel_grid(
        path,
        "Overestimation (Figure 14) vs true inconsistency of the lion, by class of world state",
        &panels,
        2,
    )
}

/// Figure 15 (the experiment with outlying blocks): a) mean steps by class, b) success rate by
/// class, c) overestimation fraction by class of state, all trials.
pub fn figure15(path: &Path, rows: &[SummaryRow]) -> io::Result<()> {
    let steps = class_series(rows, Metric::Steps, None);
    let panel = |title: &str, y_label: &str, series: Vec<Series>, y: (f64, f64)| Panel {
        title: title.to_string(),
        x_label: "trial".to_string(),
        y_label: y_label.to_string(),
        series,
        y_range: Some(y),
    };
    let panels = [
        panel(
            "a) mean steps per trial",
            "steps",
            steps.clone(),
            zero_based(&steps, 1.0),
        ),
        panel(
            "b) success rate",
            "fraction solved",
            class_series(rows, Metric::Success, None),
            (0.0, 1.0),
        ),
        panel(
            "c) overestimation",
            "fraction overestimated",
            class_series(rows, Metric::Overestimation, None),
            (0.0, 1.0),
        ),
    ];
    multi_panel(
        path,
        &format!(
            "Figure 15. With outlying blocks: performance by class{}",
            runs_note(rows)
        ),
        &panels,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// A fresh directory for one test, removed when dropped unless the test failed or
    /// `DEICTIC_KEEP_PLOTS` is set (to look at the figures).
    struct TempDir(PathBuf);

    impl TempDir {
        fn join(&self, name: impl AsRef<Path>) -> PathBuf {
            self.0.join(name)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            if !std::thread::panicking() && std::env::var_os("DEICTIC_KEEP_PLOTS").is_none() {
                let _ = std::fs::remove_dir_all(&self.0);
            }
        }
    }

    fn dir(name: &str) -> TempDir {
        let d = std::env::temp_dir().join(format!(
            "deictic-plots-{}-{}-{name}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos())
        ));
        std::fs::create_dir_all(&d).unwrap();
        TempDir(d)
    }

    /// Synthetic summary rows of `n_trials` trials: steps fall, success and overestimation
    /// change with the class, like a learning curve.
    fn rows(n_trials: u32) -> Vec<SummaryRow> {
        let mut out = Vec::new();
        for t in 0..n_trials {
            let progress = 1.0 - (-(t as f64) / 150.0).exp();
            for (g, group) in ["all"].iter().chain(CLASS_NAMES.iter()).enumerate() {
                let c = g as f64;
                let noise = ((t * 7 + g as u32 * 13) % 11) as f64 / 11.0;
                out.push(SummaryRow {
                    trial: t,
                    group: group.to_string(),
                    n: 200,
                    steps_mean: 30.0 - progress * (25.0 - 3.0 * c) + noise,
                    steps_ci95: 1.5,
                    success_mean: (0.1 + 0.85 * progress - 0.05 * c).clamp(0.0, 1.0),
                    success_ci95: 0.06,
                    optimal_mean: 2.0 + 2.5 * c.max(1.5),
                    perceptual_mean: 80.0,
                    updates: 1000,
                    overestimation: 0.8 - progress * (0.7 - 0.1 * c),
                    suppression: 0.1,
                    inconsistency: 0.0,
                });
            }
        }
        out
    }

    fn read(path: &Path) -> String {
        let svg = std::fs::read_to_string(path).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(80)]);
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(
            !svg.contains("NaN") && !svg.contains("inf"),
            "non-finite value"
        );
        let tmp = deictic_experiments::output::temporary_beside(path);
        assert!(!tmp.exists(), "temporary file left behind");
        svg
    }

    fn stroke(i: usize) -> String {
        let RGBColor(r, g, b) = PALETTE[i];
        format!("stroke=\"#{r:02X}{g:02X}{b:02X}\"")
    }

    /// Polylines drawn in the colour of series `i` (its line and its legend sample).
    fn polylines_of(svg: &str, i: usize) -> usize {
        let s = stroke(i);
        svg.lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(&s))
            .count()
    }

    /// Number of points of a `<polyline>` element.
    fn point_count(line: &str) -> usize {
        let pts = line.split("points=\"").nth(1).unwrap_or("");
        pts.split('"')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .count()
    }

    fn texts(svg: &str) -> usize {
        svg.matches("<text").count()
    }

    #[test]
    fn line_chart_draws_title_labels_lines_bands_and_legend() {
        let d = dir("line");
        let path = d.join("chart.svg");
        let series = vec![
            Series {
                name: "first line".into(),
                points: vec![(0.0, 1.0), (1.0, 3.0), (2.0, 2.0)],
                band: Some(vec![(0.0, 0.5, 1.5), (1.0, 2.0, 4.0), (2.0, 1.0, 3.0)]),
            },
            Series {
                name: "second line".into(),
                points: vec![(0.0, 2.0), (2.0, 0.5)],
                band: None,
            },
        ];
        line_chart(&path, "A <test> title", "the x", "the y", &series, None).unwrap();
        let svg = read(&path);
        assert!(svg.contains("A &lt;test&gt; title"));
        for label in ["the x", "the y", "first line", "second line"] {
            assert!(svg.contains(label), "missing {label}");
        }
        for i in 0..2 {
            assert!(polylines_of(&svg, i) >= 2, "series {i}: line and legend");
        }
        assert_eq!(svg.matches("<polygon").count(), 1, "one band");
        // The line of the first series holds its three points.
        let line = svg
            .lines()
            .find(|l| l.starts_with("<polyline") && l.contains(&stroke(0)))
            .unwrap();
        assert_eq!(point_count(line), 3, "{line}");
    }

    #[test]
    fn text_is_rendered_as_svg_text() {
        let d = dir("text");
        let path = d.join("t.svg");
        line_chart(&path, "Title here", "x", "y", &[], Some((0.0, 1.0))).unwrap();
        let svg = read(&path);
        assert!(svg.contains("<text"));
        assert!(svg.contains(">\nTitle here\n</text>") || svg.contains(">Title here</text>"));
        // Tick labels too.
        assert!(texts(&svg) > 5, "{}", texts(&svg));
    }

    #[test]
    fn robust_to_empty_single_and_non_finite_input() {
        let d = dir("robust");
        let weird = Series {
            name: "weird".into(),
            points: vec![(f64::NAN, 1.0), (1.0, f64::INFINITY), (2.0, 5.0)],
            band: Some(vec![(2.0, f64::NAN, 1.0), (2.0, 6.0, 4.0)]),
        };
        line_chart(&d.join("w.svg"), "weird", "x", "y", &[weird], None).unwrap();
        let svg = read(&d.join("w.svg"));
        assert!(polylines_of(&svg, 0) >= 1);
        line_chart(&d.join("e.svg"), "empty", "x", "y", &[], None).unwrap();
        assert!(read(&d.join("e.svg")).contains("empty"));
        // Degenerate y range falls back to the data.
        let flat = Series {
            name: "flat".into(),
            points: vec![(3.0, 2.0)],
            band: None,
        };
        line_chart(
            &d.join("f.svg"),
            "flat",
            "x",
            "y",
            &[flat],
            Some((1.0, 1.0)),
        )
        .unwrap();
        read(&d.join("f.svg"));
        multi_panel(&d.join("m.svg"), "no panels", &[]).unwrap();
        assert!(read(&d.join("m.svg")).contains("no panels"));

        for (name, r) in [("zero", rows(0)), ("one", rows(1))] {
            let p = |f: &str| d.join(format!("{name}-{f}.svg"));
            figure6(&p("6"), &[], &[], "policy held").unwrap();
            figure10(&p("10"), &[]).unwrap();
            figure11(&p("11"), "lion", &r, &r).unwrap();
            figure12(&p("12"), &r).unwrap();
            figure13(&p("13"), &r).unwrap();
            figure14(&p("14"), &r).unwrap();
            figure15(&p("15"), &r).unwrap();
            for f in ["6", "10", "11", "12", "13", "14", "15"] {
                assert!(read(&p(f)).contains(&format!("Figure {f}.")));
            }
        }
        // Class rows without runs or updates are left out, not drawn as zeros.
        let mut r = rows(3);
        for row in r.iter_mut().filter(|r| r.group == "easy") {
            row.n = 0;
            row.updates = 0;
        }
        let s = group_series(&r, "easy", "easy", Metric::Steps, None);
        assert!(s.points.is_empty());
        assert_eq!(
            group_series(&r, "intermediate", "i", Metric::Steps, None)
                .points
                .len(),
            3
        );
    }

    #[test]
    fn figure6_has_two_panels_with_the_utilities() {
        let d = dir("f6");
        let path = d.join("figure6.svg");
        let v_star: Vec<f64> = (0..8).map(|t| 5000.0 * 0.8f64.powi(7 - t)).collect();
        let v_i: Vec<Estimate> = v_star
            .iter()
            .map(|&v| Estimate {
                mean: v * 0.9,
                ci95: 100.0,
                n: 20,
            })
            .collect();
        figure6(&path, &v_star, &v_i, "policy held at a_r").unwrap();
        let svg = read(&path);
        assert!(svg.contains(
            "Figure 6. Utility versus time along the optimal trajectory (policy held at a_r)"
        ));
        assert!(svg.contains("a) actual decision problem"));
        assert!(svg.contains("b) perceived decision problem"));
        // One series per panel, both in the first colour: 2 lines + 2 legend samples.
        assert!(polylines_of(&svg, 0) >= 4);
        assert_eq!(svg.matches("<polygon").count(), 1, "the CI band of b)");
        assert!(
            svg.contains(">\n5000\n<") || svg.contains(">5000<"),
            "y ticks up to 5500"
        );
    }

    #[test]
    fn figure10_plots_one_run() {
        let d = dir("f10");
        let path = d.join("figure10.svg");
        let steps: Vec<u32> = (0..1000).map(|t| if t % 3 == 0 { 30 } else { 8 }).collect();
        figure10(&path, &steps).unwrap();
        let svg = read(&path);
        assert!(svg.contains("Figure 10. Steps per trial, one run (run 0)"));
        assert!(polylines_of(&svg, 0) >= 2);
        let line = svg
            .lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(&stroke(0)))
            .map(point_count)
            .max()
            .unwrap();
        assert_eq!(line, 1000, "unsmoothed, one point per trial");
    }

    #[test]
    fn figure11_smooths_long_series_and_says_so() {
        let d = dir("f11");
        let lion = rows(1000);
        let mut random = rows(1000);
        for r in &mut random {
            r.steps_mean = 29.0;
        }
        figure11(&d.join("long.svg"), "lion", &lion, &random).unwrap();
        let svg = read(&d.join("long.svg"));
        assert!(svg.contains(
            "Figure 11. Mean steps per trial (200 runs; bands: 95% CI of each trial&apos;s mean)"
        ) || svg.contains(
            "Figure 11. Mean steps per trial (200 runs; bands: 95% CI of each trial's mean)"
        ));
        assert!(svg.contains("lion (10-trial avg.)"));
        assert!(svg.contains("random (10-trial avg.)"));
        for i in 0..3 {
            assert!(polylines_of(&svg, i) >= 2, "series {i}");
        }
        assert_eq!(
            svg.matches("<polygon").count(),
            2,
            "bands of lion and random"
        );

        figure11(&d.join("short.svg"), "lion", &rows(200), &rows(200)).unwrap();
        let svg = read(&d.join("short.svg"));
        assert!(svg.contains("lion") && !svg.contains("avg."));
        // The legend names the experiment's own learner, and a shorter baseline its trials.
        figure11(&d.join("q.svg"), "plain-q", &lion, &rows(400)).unwrap();
        let svg = read(&d.join("q.svg"));
        assert!(svg.contains("\nplain-q (10-trial avg.)") && !svg.contains("\nlion ("));
        assert!(
            svg.contains("\nrandom (trials 0–399) (10-trial avg.)"),
            "{svg}"
        );
        // A longer baseline is cut at the experiment's last trial and named plainly.
        figure11(&d.join("cut.svg"), "lion", &rows(400), &lion).unwrap();
        let svg = read(&d.join("cut.svg"));
        assert!(svg.contains("\nrandom (10-trial avg.)"), "{svg}");
        let longest = |svg: &str, i: usize| {
            svg.lines()
                .filter(|l| l.starts_with("<polyline") && l.contains(&stroke(i)))
                .map(point_count)
                .max()
                .unwrap()
        };
        assert_eq!(
            longest(&svg, 2),
            400,
            "the baseline stops where the experiment does"
        );
        // No baseline (the random agent's own figure): no third series, no empty legend entry.
        figure11(&d.join("own.svg"), "random", &lion, &[]).unwrap();
        let svg = read(&d.join("own.svg"));
        assert_eq!(svg.matches("\nrandom").count(), 1, "{svg}");
        assert_eq!(polylines_of(&svg, 2), 0);
    }

    #[test]
    fn class_figures_have_one_line_per_class_and_panel() {
        let d = dir("class");
        let r = rows(1000);
        figure12(&d.join("12.svg"), &r).unwrap();
        figure13(&d.join("13.svg"), &r).unwrap();
        figure14(&d.join("14.svg"), &r).unwrap();
        figure15(&d.join("15.svg"), &r).unwrap();
        // The ground truth's four class panels: two rows of two, not one row of four.
        figure14_truth(&d.join("14t.svg"), &r).unwrap();
        let truth = read(&d.join("14t.svg"));
        let (w, h) = (2 * PANEL_SIZE.0, 2 * PANEL_SIZE.1 + TITLE_HEIGHT);
        assert!(
            truth.starts_with(&format!("<svg width=\"{w}\" height=\"{h}\"")),
            "{}",
            &truth[..80]
        );
        for (f, title, panels, bands) in [
            ("12", "Figure 12. Mean steps per trial by class", 2, 8),
            ("13", "Figure 13. Success rate by class", 2, 8),
            (
                "14",
                "Figure 14. Fraction of updates that overestimated",
                1,
                0,
            ),
            ("15", "Figure 15. With outlying blocks", 3, 8),
        ] {
            let svg = read(&d.join(format!("{f}.svg")));
            assert!(svg.contains(title), "{f}");
            for i in 0..4 {
                assert!(polylines_of(&svg, i) >= 2 * panels, "figure {f}, class {i}");
            }
            assert_eq!(svg.matches("<polygon").count(), bands, "figure {f}");
            assert!(svg.contains("most difficult"));
        }
        let svg = read(&d.join("12.svg"));
        assert!(svg.contains("a) trials 0–999") && svg.contains("b) trials 0–200"));
        assert!(svg.contains("easy (10-trial avg.)"), "panel a smoothed");
    }

    #[test]
    fn focus_panels_stop_at_trial_200() {
        let r = rows(1000);
        let s = class_series(&r, Metric::Success, Some(FOCUS_TRIALS));
        assert_eq!(s.len(), 4);
        for series in &s {
            assert_eq!(series.points.len(), 201);
            assert_eq!(series.points.last().unwrap().0, 200.0);
            assert!(!series.name.contains("avg."));
        }
    }

    #[test]
    fn legend_goes_where_the_lines_are_not() {
        let line = |f: &dyn Fn(f64) -> f64| {
            let p: Vec<(f64, f64)> = (0..=100).map(|i| (i as f64, f(i as f64))).collect();
            (p, Vec::new()) as Cleaned
        };
        let b = (0.35, 0.2);
        let (x, y) = ((0.0, 100.0), (0.0, 1.0));
        // Falling curves leave the upper right free.
        let falling = [line(&|t| (-t / 10.0).exp())];
        assert_eq!(
            legend_position(&falling, x, y, b),
            SeriesLabelPosition::UpperRight
        );
        // Rising curves (success rates) leave the lower right free.
        let rising = [line(&|t| 1.0 - (-t / 10.0).exp())];
        assert_eq!(
            legend_position(&rising, x, y, b),
            SeriesLabelPosition::LowerRight
        );
        // Figure 11: a high flat line and a falling one, only the middle right is free.
        let fig11 = [line(&|_| 0.9), line(&|t| 0.9 * (-t / 15.0).exp() + 0.05)];
        assert_eq!(
            legend_position(&fig11, x, y, b),
            SeriesLabelPosition::MiddleRight
        );
        // Two sparse points: the segment between them counts, not only its ends.
        let diagonal = [(vec![(0.0, 0.0), (100.0, 1.0)], Vec::new())];
        let p = legend_position(&diagonal, x, y, b);
        assert!(
            p == SeriesLabelPosition::LowerRight || p == SeriesLabelPosition::UpperLeft,
            "{p:?}"
        );
    }

    #[test]
    fn moving_average_is_centred_and_keeps_length() {
        let v: Vec<f64> = (0..20).map(f64::from).collect();
        let m = moving_average(&v, 10);
        assert_eq!(m.len(), 20);
        // Interior: mean of v[i-5..i+5] = i - 0.5.
        assert!((m[10] - 9.5).abs() < 1e-12);
        // Start: mean of v[0..5] = 2.
        assert!((m[0] - 2.0).abs() < 1e-12);
        // End: mean of v[14..20] = 16.5.
        assert!((m[19] - 16.5).abs() < 1e-12);
        assert_eq!(moving_average(&[], 10), Vec::<f64>::new());
        let long = Series {
            name: "x".into(),
            points: (0..301).map(|i| (i as f64, (i % 2) as f64)).collect(),
            band: Some((0..301).map(|i| (i as f64, 0.0, 1.0)).collect()),
        };
        let s = smoothed(long);
        assert_eq!(s.points.len(), 301);
        assert!((s.points[150].1 - 0.5).abs() < 1e-12);
        assert_eq!(s.band.unwrap()[150], (150.0, 0.0, 1.0));
    }
}
