//! Drawing series into a PNG or SVG chart, written atomically.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::{Metric, PlotError, Series};

/// The bundled font (DejaVu Sans, Bitstream Vera licence; see `assets/README.md`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Colours of successive curves (Tableau 10, without the grey).
const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Output format, chosen by the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `.png`
    Png,
    /// `.svg`
    Svg,
}

impl Format {
    /// The format of `path` by its extension (case-insensitive), if it is `.png` or `.svg`.
    pub fn of(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(Format::Png),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }
}

/// The shaded band around each mean line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Band {
    /// Mean ± population standard deviation over runs.
    #[default]
    Std,
    /// From the smallest to the largest value over runs.
    MinMax,
    /// No band, the mean line only.
    None,
}

impl Band {
    /// The band at `p`. The ± std band is clipped to the runs' own range [min, max]: a mean
    /// ± std can leave the values' range (below 0 for returns that never are), and a band
    /// there would show returns no run had.
    pub fn bounds(self, p: &crate::BandPoint) -> (f64, f64) {
        match self {
            Band::Std => ((p.mean - p.std).max(p.min), (p.mean + p.std).min(p.max)),
            Band::MinMax => (p.min, p.max),
            Band::None => (p.mean, p.mean),
        }
    }

    /// How the band is described in the chart's note.
    fn note(self) -> &'static str {
        match self {
            Band::Std => {
                "thick line: mean over runs; band: mean ± std over runs, within their min and max"
            }
            Band::MinMax => "thick line: mean over runs; band: min to max over runs",
            Band::None => "thick line: mean over runs",
        }
    }
}

/// Everything about a chart except its data.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartOptions {
    /// Title above the plot.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Width in pixels (at least 300).
    pub width: u32,
    /// Height in pixels (at least 200).
    pub height: u32,
    /// The band drawn around each mean line.
    pub band: Band,
    /// Also draw each run's own curve as a thin, light line.
    pub show_runs: bool,
}

impl ChartOptions {
    /// 900×540, mean ± std, "env steps" against the metric's label, and a default title.
    pub fn for_metric(metric: Metric) -> ChartOptions {
        ChartOptions {
            title: match metric {
                Metric::Eval => "Greedy evaluation return".into(),
                Metric::Train => "Training episode return (binned by step)".into(),
                Metric::TrainDiscounted => {
                    "Training episode discounted return (binned by step)".into()
                }
            },
            x_label: "env steps".into(),
            y_label: metric.y_label().into(),
            width: 900,
            height: 540,
            band: Band::Std,
            show_runs: false,
        }
    }
}

fn ensure_font() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err("the bundled font could not be loaded".into())
    }
}

/// Draws `series` (one line and band each, distinct colours, with a legend) to `out`, a `.png`
/// or `.svg` file. The file is written to a temporary file in the same folder and renamed into
/// place, so a reader never sees a half-written chart. Series without points are left out of
/// the chart (and its legend); if none has a point, nothing is written and the error is
/// [`PlotError::NoData`] with `metric` as given.
pub fn draw_chart(
    series: &[Series],
    options: &ChartOptions,
    metric: Metric,
    out: &Path,
) -> Result<(), PlotError> {
    let opt_err = |message: String| PlotError::Options {
        path: out.to_path_buf(),
        message,
    };
    let format =
        Format::of(out).ok_or_else(|| opt_err("the file must end in .png or .svg".into()))?;
    if options.width < 300 || options.height < 200 || options.width > 8000 || options.height > 8000
    {
        return Err(opt_err(format!(
            "size {}x{} is outside 300x200 to 8000x8000",
            options.width, options.height
        )));
    }
    // Colours follow the position in `series`, so a curve keeps its colour across charts even
    // when another curve has no data for one of them.
    let drawn: Vec<(RGBColor, &Series)> = series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.points.is_empty())
        .map(|(i, s)| (PALETTE[i % PALETTE.len()], s))
        .collect();
    if drawn.is_empty() {
        return Err(PlotError::NoData {
            path: out.to_path_buf(),
            metric: metric.name(),
        });
    }
    let draw_err = |message: String| PlotError::Draw {
        path: out.to_path_buf(),
        message,
    };
    ensure_font().map_err(draw_err)?;
    let size = (options.width, options.height);
    let bytes = match format {
        Format::Png => {
            // Drawn in memory and encoded here, so that writing the file fails as a file does
            // (with the OS's reason), not as a drawing backend.
            let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
                render(root, &drawn, options).map_err(draw_err)?;
            }
            encode_png(&pixels, size).map_err(draw_err)?
        }
        Format::Svg => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
                render(root, &drawn, options).map_err(draw_err)?;
            }
            text.into_bytes()
        }
    };
    // Under a temporary name in the same folder, then renamed: never half a chart.
    let tmp = temp_path(out, format);
    let result = fs::write(&tmp, &bytes)
        .map_err(|source| PlotError::Io {
            path: out.to_path_buf(),
            action: "cannot write",
            source,
        })
        .and_then(|()| {
            fs::rename(&tmp, out).map_err(|source| PlotError::Io {
                path: out.to_path_buf(),
                action: "cannot rename the temporary chart into place",
                source,
            })
        });
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// RGB pixels, rows top first, as a PNG file's bytes.
fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(bytes)
}

/// `DIR/.NAME.tmp-PID-N.EXT`: hidden, unique within the process, with the real extension.
fn temp_path(out: &Path, format: Format) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = match format {
        Format::Png => "png",
        Format::Svg => "svg",
    };
    out.with_file_name(format!(".{name}.tmp-{}-{n}.{ext}", std::process::id()))
}

/// Tick labels for env steps: 0, 500, 250k, 1.5M.
fn format_steps(x: f64) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    let ax = x.abs();
    if ax >= 1e6 {
        format!("{}M", trim(format!("{:.2}", x / 1e6)))
    } else if ax >= 1e3 {
        format!("{}k", trim(format!("{:.1}", x / 1e3)))
    } else {
        trim(format!("{x:.0}"))
    }
}

/// Which corner of the plot the mean lines leave most free, for the legend.
fn legend_corner(series: &[(RGBColor, &Series)], x_max: f64, y: (f64, f64)) -> SeriesLabelPosition {
    let corners = [
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let (y_lo, y_hi) = y;
    let count = |right: bool, upper: bool| {
        series
            .iter()
            .flat_map(|(_, s)| s.points.iter())
            .filter(|p| {
                let fx = p.step / x_max;
                let fy = (p.mean - y_lo) / (y_hi - y_lo);
                let in_x = if right { fx >= 0.55 } else { fx <= 0.45 };
                let in_y = if upper { fy >= 0.6 } else { fy <= 0.4 };
                in_x && in_y
            })
            .count()
    };
    corners
        .iter()
        .min_by_key(|(_, right, upper)| count(*right, *upper))
        .map(|c| c.0.clone())
        .unwrap_or(SeriesLabelPosition::UpperLeft)
}

fn render<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    series: &[(RGBColor, &Series)],
    options: &ChartOptions,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    let x_max = series
        .iter()
        .flat_map(|(_, s)| s.points.iter().map(|p| p.step))
        .fold(0.0f64, f64::max)
        .max(1.0);
    let (mut y_lo, mut y_hi) = (0.0f64, 0.0f64);
    for p in series.iter().flat_map(|(_, s)| s.points.iter()) {
        let (lo, hi) = options.band.bounds(p);
        y_lo = y_lo.min(lo.min(p.mean));
        y_hi = y_hi.max(hi.max(p.mean));
    }
    if options.show_runs {
        for &(_, v) in series.iter().flat_map(|(_, s)| s.per_run.iter().flatten()) {
            y_lo = y_lo.min(v);
            y_hi = y_hi.max(v);
        }
    }
    if y_hi - y_lo < 1e-9 {
        y_hi = y_lo + 1.0;
    }
    let pad = 0.05 * (y_hi - y_lo);
    let (y_lo, y_hi) = (y_lo - if y_lo < 0.0 { pad } else { 0.0 }, y_hi + pad);

    root.fill(&WHITE).map_err(e)?;
    let (root, foot) = root.split_vertically(options.height.saturating_sub(22));
    let note = if options.show_runs {
        format!("{}; thin lines: single runs", options.band.note())
    } else {
        options.band.note().to_string()
    };
    foot.draw(&Text::new(
        note,
        (12, 2),
        (FAMILY, 13).into_font().color(&BLACK.mix(0.6)),
    ))
    .map_err(e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&options.title, (FAMILY, 22))
        .margin(14)
        .x_label_area_size(46)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..x_max * 1.01, y_lo..y_hi)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(&options.x_label)
        .y_desc(&options.y_label)
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&|x| format_steps(*x))
        .y_label_formatter(&|y| format!("{y:.2}"))
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .light_line_style(BLACK.mix(0.04))
        .bold_line_style(BLACK.mix(0.12))
        .draw()
        .map_err(e)?;

    for &(color, s) in series {
        if options.band != Band::None {
            let mut outline: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|p| (p.step, options.band.bounds(p).1))
                .collect();
            outline.extend(
                s.points
                    .iter()
                    .rev()
                    .map(|p| (p.step, options.band.bounds(p).0)),
            );
            chart
                .draw_series(std::iter::once(Polygon::new(
                    outline,
                    color.mix(0.18).filled(),
                )))
                .map_err(e)?;
        }
    }
    if options.show_runs {
        for &(color, s) in series {
            for own in s.per_run.iter().filter(|r| !r.is_empty()) {
                chart
                    .draw_series(LineSeries::new(
                        own.iter().copied(),
                        color.mix(0.45).stroke_width(1),
                    ))
                    .map_err(e)?;
            }
        }
    }
    for &(color, s) in series {
        let runs = if s.runs == 1 { "run" } else { "runs" };
        chart
            .draw_series(LineSeries::new(
                s.points.iter().map(|p| (p.step, p.mean)),
                color.stroke_width(2),
            ))
            .map_err(e)?
            .label(format!("{} ({} {runs})", s.label, s.runs))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .position(legend_corner(series, x_max * 1.01, (y_lo, y_hi)))
        .margin(12)
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.35))
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}
