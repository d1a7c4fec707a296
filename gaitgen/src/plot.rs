//! Line charts as SVG text, for plotting gait cycles.
//!
//! A [`Chart`] is a set of curves ([`Series`]) over one shared x axis (typically % of the
//! gait cycle), with optional vertical [`Marker`]s (gait events such as toe-off) and shaded
//! bands (e.g. a normative mean ± 1 SD). [`Chart::to_svg`] draws one chart; [`stacked_svg`]
//! stacks several charts of the same width in one document, e.g. the three components of
//! the ground reaction force.
//!
//! Drawing uses the SVG backend of `plotters` without its font features: text is written
//! as SVG `<text>` elements in the generic `sans-serif` family, and the viewer picks the
//! font, so no font files are needed here. Text widths (legend box, marker label spacing)
//! are estimated from the number of characters.
//!
//! Everything is checked before anything is drawn: bad input gives a [`PlotError`], never
//! a panic, and the same input always gives the same bytes.

use std::fmt;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// One curve of a chart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Series<'a> {
    /// The name shown in the legend and in error messages; may be empty (then the curve has
    /// no legend entry).
    pub label: &'a str,
    /// One value per x value of the chart.
    pub y: &'a [f64],
}

/// A vertical line across the plot area, e.g. a gait event, with a short label.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker<'a> {
    /// Where the line is, in x units. A marker outside the x range of the chart is not drawn.
    pub x: f64,
    /// The text written above the line, at the top of the plot area.
    pub label: &'a str,
}

/// A line chart: several series over one x axis, with markers and shaded bands.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart<'a> {
    /// The caption above the plot.
    pub title: &'a str,
    /// The name of the x axis, e.g. `"gait cycle (%)"`.
    pub x_label: &'a str,
    /// The name of the y axis, e.g. `"hip flexion (deg)"`.
    pub y_label: &'a str,
    /// The x values shared by every series; need not be sorted (the curves follow this order).
    pub x: &'a [f64],
    /// The curves, drawn in order, coloured from a palette of eight colours in turn.
    pub series: Vec<Series<'a>>,
    /// Vertical lines, drawn dashed and grey.
    pub markers: Vec<Marker<'a>>,
    /// Optional shaded band per series index (e.g. normative mean ± 1 SD): (series index, lower, upper); may be empty.
    ///
    /// The band is filled in a light shade of that series' colour, under every curve; `lower`
    /// and `upper` have one value per x value.
    pub bands: Vec<(usize, &'a [f64], &'a [f64])>,
}

/// Why a chart could not be drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    /// The chart has no x values or no series (or [`stacked_svg`] got no chart).
    Empty,
    /// A series (or band) does not have one value per x value.
    LengthMismatch {
        /// The series' label, `"<label> band lower"` / `"<label> band upper"` for a band
        /// (`"series N"` stands for an unlabelled series, N counted from 0).
        series: String,
        /// The number of x values.
        expected: usize,
        /// The number of values the series has.
        found: usize,
    },
    /// A value is NaN or infinite.
    NonFinite {
        /// The series' label as in [`PlotError::LengthMismatch`], or `"x"` for the x values,
        /// or `"markers"` for a marker position.
        series: String,
        /// The index of the first bad value (for `"markers"`, of the marker).
        index: usize,
    },
    /// A finite value too large in magnitude to lay out an axis for (beyond ±1e300).
    OutOfRange {
        /// Named as in [`PlotError::NonFinite`].
        series: String,
        /// The index of the first such value.
        index: usize,
    },
    /// A band refers to a series index that the chart does not have.
    NoSuchSeries {
        /// The position of the band in [`Chart::bands`].
        band: usize,
        /// The series index the band gives.
        series: usize,
        /// How many series the chart has.
        count: usize,
    },
    /// The requested picture is too small to hold a chart, or unreasonably large.
    Size {
        /// The requested width in pixels.
        width: u32,
        /// The requested height in pixels (all panels together for [`stacked_svg`]).
        height: u32,
    },
    /// The drawing library failed.
    Backend(String),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::Empty => {
                f.write_str("nothing to plot: the chart has no x values or no series")
            }
            PlotError::LengthMismatch {
                series,
                expected,
                found,
            } => write!(
                f,
                "series \"{series}\" has {found} values, but there are {expected} x values"
            ),
            PlotError::NonFinite { series, index } if series == "x" => {
                write!(f, "x value {index} is not finite (NaN or infinite)")
            }
            PlotError::NonFinite { series, index } if series == "markers" => {
                write!(
                    f,
                    "the position of marker {index} is not finite (NaN or infinite)"
                )
            }
            PlotError::NonFinite { series, index } => write!(
                f,
                "series \"{series}\": value {index} is not finite (NaN or infinite)"
            ),
            PlotError::OutOfRange { series, index } => write!(
                f,
                "\"{series}\": value {index} is too large to plot (beyond ±{MAX_ABS:e})"
            ),
            PlotError::NoSuchSeries {
                band,
                series,
                count,
            } => write!(
                f,
                "band {band} is for series {series}, but the chart has {count} series"
            ),
            PlotError::Size { width, height } => write!(
                f,
                "a picture of {width}×{height} pixels cannot hold the chart \
                 (at least {MIN_WIDTH}×{MIN_PANEL_HEIGHT} per chart, at most {MAX_SIDE} a side)"
            ),
            PlotError::Backend(message) => write!(f, "drawing failed: {message}"),
        }
    }
}

impl std::error::Error for PlotError {}

/// Values beyond this magnitude are refused, so that every axis span stays finite.
const MAX_ABS: f64 = 1e300;
/// The smallest picture width that holds the margins, the y labels and a plot area.
const MIN_WIDTH: u32 = 240;
/// The smallest height of one chart: caption, marker labels, x labels and a plot area.
const MIN_PANEL_HEIGHT: u32 = 180;
/// The largest width or (total) height.
const MAX_SIDE: u32 = 32_768;

/// Eight colours that are easy to tell apart (Okabe–Ito, with black replaced by grey-blue).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(230, 159, 0),   // orange
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(120, 94, 60),   // brown
    RGBColor(90, 90, 140),   // grey-blue
];
const MARKER_COLOUR: RGBColor = RGBColor(128, 128, 128);
const BOLD_GRID: RGBColor = RGBColor(215, 215, 215);
const LIGHT_GRID: RGBColor = RGBColor(240, 240, 240);

const FONT: &str = "sans-serif";
const TITLE_SIZE: u32 = 18;
const AXIS_DESC_SIZE: u32 = 14;
const TICK_SIZE: u32 = 12;
const LEGEND_SIZE: u32 = 12;
const MARKER_SIZE: u32 = 11;
/// Rows of marker labels above the plot area (a label that would overlap the one before it
/// in a row moves up a row).
const MARKER_ROWS: u32 = 2;
const MARKER_ROW_HEIGHT: u32 = 13;

impl Chart<'_> {
    /// Draws the chart as an SVG document of `width` × `height` pixels.
    ///
    /// The y range covers every series and band with a 5% margin (a constant series gets a
    /// range around its value); the x range is that of [`Chart::x`].
    pub fn to_svg(&self, width: u32, height: u32) -> Result<String, PlotError> {
        check_size(width, height, 1)?;
        let layout = self.validate()?;
        render(width, height, |root| draw_chart(self, &layout, root))
    }

    /// Checks the input and computes the axis ranges.
    fn validate(&self) -> Result<Layout, PlotError> {
        if self.x.is_empty() || self.series.is_empty() {
            return Err(PlotError::Empty);
        }
        let n = self.x.len();
        let x_range = finite_range("x".to_string(), self.x)?;
        let mut y_range: Option<(f64, f64)> = None;
        let mut widen = |(lo, hi): (f64, f64)| {
            y_range = Some(match y_range {
                None => (lo, hi),
                Some((a, b)) => (a.min(lo), b.max(hi)),
            });
        };
        for (i, series) in self.series.iter().enumerate() {
            let name = series_name(i, series.label);
            check_len(&name, n, series.y)?;
            widen(finite_range(name, series.y)?);
        }
        for (b, &(index, lower, upper)) in self.bands.iter().enumerate() {
            let Some(series) = self.series.get(index) else {
                return Err(PlotError::NoSuchSeries {
                    band: b,
                    series: index,
                    count: self.series.len(),
                });
            };
            let name = series_name(index, series.label);
            for (side, values) in [("lower", lower), ("upper", upper)] {
                let name = format!("{name} band {side}");
                check_len(&name, n, values)?;
                widen(finite_range(name, values)?);
            }
        }
        for (i, marker) in self.markers.iter().enumerate() {
            check_value("markers", i, marker.x)?;
        }
        let (y_lo, y_hi) = y_range.ok_or(PlotError::Empty)?;
        Ok(Layout {
            x: widen_if_flat(x_range.0, x_range.1, 0.0),
            y: widen_if_flat(y_lo, y_hi, 0.05),
        })
    }
}

/// Several charts stacked in one SVG (a panel per chart, same width), for e.g. the three GRF components.
///
/// Each panel is `width` × `panel_height` pixels and is laid out as by [`Chart::to_svg`].
/// In errors the series of a titled chart are named `"<title>: <series>"`.
pub fn stacked_svg(
    charts: &[Chart<'_>],
    width: u32,
    panel_height: u32,
) -> Result<String, PlotError> {
    if charts.is_empty() {
        return Err(PlotError::Empty);
    }
    let count = u32::try_from(charts.len()).unwrap_or(u32::MAX);
    let height = panel_height.saturating_mul(count);
    check_size(width, height, count)?;
    let layouts = charts
        .iter()
        .map(|chart| chart.validate().map_err(|e| in_panel(chart.title, e)))
        .collect::<Result<Vec<_>, _>>()?;
    render(width, height, |root| {
        let panels = root.split_evenly((charts.len(), 1));
        for ((chart, layout), panel) in charts.iter().zip(&layouts).zip(&panels) {
            draw_chart(chart, layout, panel)?;
        }
        Ok(())
    })
}

/// The axis ranges of a checked chart.
struct Layout {
    x: (f64, f64),
    y: (f64, f64),
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

fn backend_error(error: impl fmt::Display) -> PlotError {
    PlotError::Backend(error.to_string())
}

/// Runs `draw` on a fresh SVG document and returns the finished text.
fn render(
    width: u32,
    height: u32,
    draw: impl FnOnce(&Area<'_>) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(backend_error)?;
        draw(&root)?;
        root.present().map_err(backend_error)?;
    }
    Ok(svg)
}

fn draw_chart(chart: &Chart<'_>, layout: &Layout, area: &Area<'_>) -> Result<(), PlotError> {
    let title = clean_text(chart.title);
    let (x0, x1) = layout.x;
    let (y0, y1) = layout.y;
    // The caption goes first, so that the strip for the marker labels lies between it and
    // the plot area.
    let outer = area.margin(6, 10, 10, 24);
    let below_title = if title.is_empty() {
        outer
    } else {
        outer
            .titled(&title, (FONT, TITLE_SIZE))
            .map_err(backend_error)?
    };
    let mut ctx = ChartBuilder::on(&below_title)
        .margin_top(4 + MARKER_ROWS * MARKER_ROW_HEIGHT)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(backend_error)?;
    // About one tick label per 50 pixels across and 22 pixels up, at most twelve.
    let (plot_w, plot_h) = ctx.plotting_area().dim_in_pixel();
    let ticks = |pixels: u32, per: u32| usize::try_from((pixels / per).clamp(2, 12)).unwrap_or(2);
    ctx.configure_mesh()
        .x_labels(ticks(plot_w, 50))
        .y_labels(ticks(plot_h, 22))
        .x_desc(clean_text(chart.x_label))
        .y_desc(clean_text(chart.y_label))
        .axis_desc_style((FONT, AXIS_DESC_SIZE))
        .label_style((FONT, TICK_SIZE))
        .bold_line_style(BOLD_GRID)
        .light_line_style(LIGHT_GRID)
        .max_light_lines(4)
        .draw()
        .map_err(backend_error)?;

    for &(index, lower, upper) in &chart.bands {
        let colour = PALETTE[index % PALETTE.len()].mix(0.2).filled();
        let outline: Vec<(f64, f64)> = chart
            .x
            .iter()
            .copied()
            .zip(lower.iter().copied())
            .chain(chart.x.iter().copied().zip(upper.iter().copied()).rev())
            .collect();
        ctx.draw_series(std::iter::once(Polygon::new(outline, colour)))
            .map_err(backend_error)?;
    }

    let marker_style = ShapeStyle {
        color: MARKER_COLOUR.to_rgba(),
        filled: false,
        stroke_width: 1,
    };
    let mut marker_labels = Vec::new();
    for marker in &chart.markers {
        if marker.x < x0 || marker.x > x1 {
            continue;
        }
        ctx.draw_series(DashedLineSeries::new(
            [(marker.x, y0), (marker.x, y1)],
            6,
            4,
            marker_style,
        ))
        .map_err(backend_error)?;
        let label = clean_text(marker.label);
        if !label.is_empty() {
            marker_labels.push((ctx.backend_coord(&(marker.x, y1)), label));
        }
    }

    let mut any_label = false;
    for (i, series) in chart.series.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let style = colour.stroke_width(2);
        let drawn = ctx
            .draw_series(LineSeries::new(
                chart.x.iter().copied().zip(series.y.iter().copied()),
                style,
            ))
            .map_err(backend_error)?;
        let label = clean_text(series.label);
        if !label.is_empty() {
            any_label = true;
            drawn
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
        }
    }
    if any_label {
        ctx.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, LEGEND_SIZE))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(backend_error)?;
    }

    draw_marker_labels(area, marker_labels)
}

/// Writes the marker labels above the plot area, centred on their lines; a label that would
/// run into the previous one in its row goes to the next row.
fn draw_marker_labels(
    area: &Area<'_>,
    mut labels: Vec<((i32, i32), String)>,
) -> Result<(), PlotError> {
    labels.sort_by_key(|&((x, _), _)| x);
    let (base_x, base_y) = area.get_base_pixel();
    let style = TextStyle::from((FONT, MARKER_SIZE).into_font())
        .color(&MARKER_COLOUR)
        .pos(Pos::new(HPos::Center, VPos::Bottom));
    let mut row_ends = [i64::MIN; MARKER_ROWS as usize];
    for ((x, top), label) in labels {
        let half = text_width(&label, MARKER_SIZE) / 2 + 2;
        let (x, top) = (i64::from(x), i64::from(top));
        // The lowest row with room, else the row whose last label ends first.
        let row = (0..row_ends.len())
            .find(|&r| row_ends[r] <= x - half)
            .or_else(|| (0..row_ends.len()).min_by_key(|&r| row_ends[r]))
            .unwrap_or(0);
        row_ends[row] = x + half;
        let row = i64::try_from(row).unwrap_or(0);
        let y = top - 3 - row * i64::from(MARKER_ROW_HEIGHT);
        let at = (to_i32(x - i64::from(base_x)), to_i32(y - i64::from(base_y)));
        area.draw(&Text::new(label, at, style.clone()))
            .map_err(backend_error)?;
    }
    Ok(())
}

fn to_i32(v: i64) -> i32 {
    i32::try_from(v).unwrap_or(if v < 0 { i32::MIN } else { i32::MAX })
}

/// A rough width in pixels of `text` in a font of `size` pixels.
fn text_width(text: &str, size: u32) -> i64 {
    let chars = i64::try_from(text.chars().count()).unwrap_or(i64::MAX / 2);
    chars.saturating_mul(i64::from(size)).saturating_mul(6) / 10
}

fn check_size(width: u32, height: u32, panels: u32) -> Result<(), PlotError> {
    let too_small = width < MIN_WIDTH || height < MIN_PANEL_HEIGHT.saturating_mul(panels.max(1));
    if too_small || width > MAX_SIDE || height > MAX_SIDE {
        return Err(PlotError::Size { width, height });
    }
    Ok(())
}

fn series_name(index: usize, label: &str) -> String {
    if label.is_empty() {
        format!("series {index}")
    } else {
        label.to_string()
    }
}

/// Prefixes the series named in an error with the chart's title.
fn in_panel(title: &str, error: PlotError) -> PlotError {
    if title.is_empty() {
        return error;
    }
    let named = |series: String| format!("{title}: {series}");
    match error {
        PlotError::LengthMismatch {
            series,
            expected,
            found,
        } => PlotError::LengthMismatch {
            series: named(series),
            expected,
            found,
        },
        PlotError::NonFinite { series, index } => PlotError::NonFinite {
            series: named(series),
            index,
        },
        PlotError::OutOfRange { series, index } => PlotError::OutOfRange {
            series: named(series),
            index,
        },
        other => other,
    }
}

fn check_len(name: &str, expected: usize, values: &[f64]) -> Result<(), PlotError> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(PlotError::LengthMismatch {
            series: name.to_string(),
            expected,
            found: values.len(),
        })
    }
}

fn check_value(name: &str, index: usize, v: f64) -> Result<(), PlotError> {
    if !v.is_finite() {
        Err(PlotError::NonFinite {
            series: name.to_string(),
            index,
        })
    } else if v.abs() > MAX_ABS {
        Err(PlotError::OutOfRange {
            series: name.to_string(),
            index,
        })
    } else {
        Ok(())
    }
}

/// The smallest and largest of `values`, which must be non-empty, finite and in range.
fn finite_range(name: String, values: &[f64]) -> Result<(f64, f64), PlotError> {
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, &v) in values.iter().enumerate() {
        check_value(&name, i, v)?;
        range = (range.0.min(v), range.1.max(v));
    }
    Ok(range)
}

/// Pads `lo..hi` by `margin` of its span on each side. A span that is zero or lost in
/// rounding (below a millionth of the magnitude) becomes ±5% around the middle, or ±1 when
/// the values are (nearly) zero, so that the axis always has ticks to show.
fn widen_if_flat(lo: f64, hi: f64, margin: f64) -> (f64, f64) {
    let magnitude = lo.abs().max(hi.abs());
    if hi - lo > magnitude * 1e-6 {
        let pad = (hi - lo) * margin;
        return (lo - pad, hi + pad);
    }
    let middle = lo / 2.0 + hi / 2.0;
    let half = magnitude * 0.05;
    let half = if half >= 1e-12 { half } else { 1.0 };
    (middle - half, middle + half)
}

/// Makes text safe for an XML document: characters that XML 1.0 does not allow (most control
/// characters) are dropped, and line breaks and tabs become spaces since SVG text is one line.
/// (`<`, `&` and quotes are escaped by the SVG backend itself.)
fn clean_text(text: &str) -> String {
    text.chars()
        .filter_map(|c| match c {
            '\t' | '\n' | '\r' => Some(' '),
            '\u{0}'..='\u{1f}' | '\u{7f}' | '\u{fffe}' | '\u{ffff}' => None,
            c => Some(c),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn percent(n: usize) -> Vec<f64> {
        (0..n).map(|i| i as f64 * 100.0 / (n - 1) as f64).collect()
    }

    fn sine(x: &[f64], phase: f64) -> Vec<f64> {
        x.iter()
            .map(|x| (x / 100.0 * std::f64::consts::TAU + phase).sin() * 30.0)
            .collect()
    }

    fn chart<'a>(title: &'a str, x: &'a [f64], series: Vec<Series<'a>>) -> Chart<'a> {
        Chart {
            title,
            x_label: "gait cycle (%)",
            y_label: "angle (deg)",
            x,
            series,
            markers: vec![],
            bands: vec![],
        }
    }

    #[test]
    fn sine_chart_has_title_labels_and_markers() {
        let x = percent(101);
        let hip = sine(&x, 0.0);
        let knee = sine(&x, 1.0);
        let lower: Vec<f64> = hip.iter().map(|v| v - 5.0).collect();
        let upper: Vec<f64> = hip.iter().map(|v| v + 5.0).collect();
        let mut c = chart(
            "Sagittal joint angles",
            &x,
            vec![
                Series {
                    label: "hip flexion",
                    y: &hip,
                },
                Series {
                    label: "knee flexion",
                    y: &knee,
                },
            ],
        );
        c.markers = vec![
            Marker {
                x: 0.0,
                label: "heel strike",
            },
            Marker {
                x: 10.0,
                label: "opposite toe-off",
            },
            Marker {
                x: 60.0,
                label: "toe-off",
            },
        ];
        c.bands = vec![(0, &lower, &upper)];
        let svg = c.to_svg(800, 400).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..40]);
        assert!(svg.trim_end().ends_with("</svg>"));
        for text in [
            "Sagittal joint angles",
            "gait cycle (%)",
            "angle (deg)",
            "hip flexion",
            "knee flexion",
            "heel strike",
            "opposite toe-off",
            "toe-off",
        ] {
            assert!(svg.contains(&format!("{text}\n</text>")), "{text} missing");
        }
        assert!(svg.contains("<polygon"), "band not drawn");
    }

    #[test]
    fn special_characters_in_labels_are_escaped() {
        let x = percent(11);
        let y = sine(&x, 0.0);
        let mut c = chart(
            "<GRF> & \"moments\"",
            &x,
            vec![Series {
                label: "Fz < 0 & 'up'\u{1}\n",
                y: &y,
            }],
        );
        c.markers = vec![Marker {
            x: 50.0,
            label: "a<b",
        }];
        let svg = c.to_svg(600, 300).unwrap();
        assert!(svg.contains("&lt;GRF&gt; &amp; &quot;moments&quot;"));
        assert!(svg.contains("Fz &lt; 0 &amp; &apos;up&apos; \n</text>"));
        assert!(svg.contains("a&lt;b"));
        assert!(!svg.contains('\u{1}'));
        assert!(!svg.contains("<GRF>") && !svg.contains("a<b"));
    }

    #[test]
    fn length_mismatch_names_the_series() {
        let x = percent(11);
        let y = vec![0.0; 10];
        let err = chart(
            "t",
            &x,
            vec![Series {
                label: "knee",
                y: &y,
            }],
        )
        .to_svg(600, 300)
        .unwrap_err();
        assert_eq!(
            err,
            PlotError::LengthMismatch {
                series: "knee".into(),
                expected: 11,
                found: 10
            }
        );
        assert!(err.to_string().contains("\"knee\""), "{err}");
    }

    #[test]
    fn nan_and_infinity_are_errors() {
        let x = percent(11);
        let mut y = sine(&x, 0.0);
        y[4] = f64::NAN;
        let err = chart(
            "t",
            &x,
            vec![Series {
                label: "hip",
                y: &y,
            }],
        )
        .to_svg(600, 300)
        .unwrap_err();
        assert_eq!(
            err,
            PlotError::NonFinite {
                series: "hip".into(),
                index: 4
            }
        );
        assert!(err.to_string().contains("hip"), "{err}");

        let mut bad_x = x.clone();
        bad_x[2] = f64::INFINITY;
        let y = sine(&x, 0.0);
        let err = chart(
            "t",
            &bad_x,
            vec![Series {
                label: "hip",
                y: &y,
            }],
        )
        .to_svg(600, 300)
        .unwrap_err();
        assert_eq!(
            err,
            PlotError::NonFinite {
                series: "x".into(),
                index: 2
            }
        );

        let mut c = chart(
            "t",
            &x,
            vec![Series {
                label: "hip",
                y: &y,
            }],
        );
        c.markers = vec![Marker {
            x: f64::NAN,
            label: "toe-off",
        }];
        assert!(matches!(
            c.to_svg(600, 300),
            Err(PlotError::NonFinite { .. })
        ));
    }

    #[test]
    fn empty_input_is_empty() {
        let y: Vec<f64> = vec![];
        let err = chart(
            "t",
            &[],
            vec![Series {
                label: "hip",
                y: &y,
            }],
        )
        .to_svg(600, 300)
        .unwrap_err();
        assert_eq!(err, PlotError::Empty);
        let x = percent(11);
        assert_eq!(
            chart("t", &x, vec![]).to_svg(600, 300),
            Err(PlotError::Empty)
        );
        assert_eq!(stacked_svg(&[], 600, 300), Err(PlotError::Empty));
    }

    #[test]
    fn bad_bands_and_sizes_are_errors() {
        let x = percent(11);
        let y = sine(&x, 0.0);
        let mut c = chart(
            "t",
            &x,
            vec![Series {
                label: "hip",
                y: &y,
            }],
        );
        c.bands = vec![(3, &y, &y)];
        assert_eq!(
            c.to_svg(600, 300),
            Err(PlotError::NoSuchSeries {
                band: 0,
                series: 3,
                count: 1
            })
        );
        c.bands = vec![(0, &y, &y[1..])];
        assert!(matches!(
            c.to_svg(600, 300),
            Err(PlotError::LengthMismatch { series, .. }) if series == "hip band upper"
        ));
        c.bands = vec![];
        for (w, h) in [
            (0, 0),
            (10, 300),
            (600, 10),
            (u32::MAX, 300),
            (600, u32::MAX),
        ] {
            assert_eq!(
                c.to_svg(w, h),
                Err(PlotError::Size {
                    width: w,
                    height: h
                })
            );
        }
    }

    #[test]
    fn constant_and_extreme_series_do_not_error() {
        let x = percent(11);
        for v in [0.0, 1.0, -750.0, 1e-300, 5e-324, 1e300, -1e300] {
            let y = vec![v; x.len()];
            let svg = chart(
                "flat",
                &x,
                vec![Series {
                    label: "flat",
                    y: &y,
                }],
            )
            .to_svg(600, 300)
            .unwrap();
            assert!(svg.contains("flat"));
        }
        let wide = [-1e300, 1e300, 0.0];
        let nearly_flat = [1e10, 1e10 + 1e-6, 1e10];
        let one = [42.0];
        for (x, y) in [
            (&wide[..], &wide[..]),
            (&x[..3], &nearly_flat[..]),
            (&nearly_flat[..], &wide[..]),
            (&one[..], &one[..]),
        ] {
            chart("t", x, vec![Series { label: "s", y }])
                .to_svg(MIN_WIDTH, MIN_PANEL_HEIGHT)
                .unwrap();
        }
        let too_big = vec![1e301; x.len()];
        assert!(matches!(
            chart(
                "t",
                &x,
                vec![Series {
                    label: "s",
                    y: &too_big
                }]
            )
            .to_svg(600, 300),
            Err(PlotError::OutOfRange { .. })
        ));
    }

    #[test]
    fn output_is_deterministic() {
        let x = percent(101);
        let a = sine(&x, 0.0);
        let b = sine(&x, 2.0);
        let series: Vec<Series<'_>> = (0..10)
            .map(|i| Series {
                label: ["a", "b"][i % 2],
                y: if i % 2 == 0 { &a } else { &b },
            })
            .collect();
        let mut c = chart("many", &x, series);
        c.markers = vec![
            Marker {
                x: 62.0,
                label: "TO",
            },
            Marker {
                x: 61.0,
                label: "OHS",
            },
        ];
        let first = c.to_svg(640, 480).unwrap();
        let second = c.to_svg(640, 480).unwrap();
        assert_eq!(first, second);
    }

    #[test]
    fn stacked_panels_hold_every_title() {
        let x = percent(101);
        let fx = sine(&x, 0.0);
        let fy = sine(&x, 1.0);
        let fz = sine(&x, 2.0);
        let charts = [
            chart(
                "GRF anterior-posterior",
                &x,
                vec![Series {
                    label: "Fx",
                    y: &fx,
                }],
            ),
            chart(
                "GRF vertical",
                &x,
                vec![Series {
                    label: "Fy",
                    y: &fy,
                }],
            ),
            chart(
                "GRF medio-lateral",
                &x,
                vec![Series {
                    label: "Fz",
                    y: &fz,
                }],
            ),
        ];
        let svg = stacked_svg(&charts, 700, 250).unwrap();
        assert!(
            svg.starts_with("<svg width=\"700\" height=\"750\""),
            "{}",
            &svg[..60]
        );
        for title in [
            "GRF anterior-posterior",
            "GRF vertical",
            "GRF medio-lateral",
        ] {
            assert!(svg.contains(title), "{title} missing");
        }
        assert_eq!(svg, stacked_svg(&charts, 700, 250).unwrap());

        let short = [1.0];
        let mut bad = charts.clone();
        bad[1].series[0].y = &short;
        assert!(matches!(
            stacked_svg(&bad, 700, 250),
            Err(PlotError::LengthMismatch { series, .. }) if series == "GRF vertical: Fy"
        ));
        assert!(matches!(
            stacked_svg(&charts, 700, 100),
            Err(PlotError::Size { .. })
        ));
    }
}
