//! The look shared by every figure: fonts, palette, line widths, ranges, the title, the
//! mesh and the legend. Each figure kind only decides what goes where.

use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::{Color as _, FontStyle};
use plotters_backend::DrawingErrorKind;

use super::figure::{Color, LineStyle};
use super::fonts::FAMILY;

/// Font sizes in plotters units (≈ 1.16 px per em for DejaVu), tuned for a 1000 px wide
/// figure shown at an A4 text width: title ≈ 12 pt, axis text ≈ 9 pt, ticks ≈ 8 pt.
pub(crate) const TITLE_PX: f64 = 30.0;
pub(crate) const LABEL_PX: f64 = 23.0;
pub(crate) const TICK_PX: f64 = 20.0;
pub(crate) const LEGEND_PX: f64 = 19.0;
/// Data lines: 2 px stays visible when the figure is scaled to half size.
pub(crate) const LINE_PX: u32 = 2;

/// The Okabe–Ito palette (distinguishable with the common colour-vision deficiencies).
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

/// Limits and exceedances: one red for both, so a reader links them at a glance.
pub(crate) const LIMIT: RGBColor = RGBColor(200, 30, 30);
pub(crate) const GRID: RGBColor = RGBColor(225, 225, 225);
pub(crate) const BAND: RGBColor = RGBColor(0, 150, 90);

/// The colour of the `i`-th series: its own, or the palette's `i`-th.
pub(crate) fn color(own: Option<Color>, i: usize) -> RGBColor {
    own.map_or(PALETTE[i % PALETTE.len()], |Color(r, g, b)| {
        RGBColor(r, g, b)
    })
}

pub(crate) fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

pub(crate) fn bold(size: f64) -> TextStyle<'static> {
    (FAMILY, size, FontStyle::Bold).into_font().color(&BLACK)
}

/// Draws the title across the top and returns the area below it.
pub(crate) fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    if title.is_empty() {
        return Ok(root.clone());
    }
    let area = root.margin(10, 0, 0, 0);
    area.titled(title, bold(TITLE_PX))
}

/// The finite (min, max) over values, or `None` when there is none.
pub(crate) fn extent<'a>(values: impl IntoIterator<Item = &'a f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, &v| match acc {
            None => Some((v, v)),
            Some((a, b)) => Some((a.min(v), b.max(v))),
        })
}

/// Joins two optional extents.
pub(crate) fn union(a: Option<(f64, f64)>, b: Option<(f64, f64)>) -> Option<(f64, f64)> {
    match (a, b) {
        (Some((a0, a1)), Some((b0, b1))) => Some((a0.min(b0), a1.max(b1))),
        (x, None) | (None, x) => x,
    }
}

/// A linear axis range with `pad` (a fraction of the span) each side; never empty.
pub(crate) fn padded(e: Option<(f64, f64)>, pad: f64) -> (f64, f64) {
    match e {
        None => (0.0, 1.0),
        Some((a, b)) if b - a <= f64::EPSILON * a.abs().max(b.abs()).max(1.0) => {
            let h = a.abs().max(1.0) * 0.1;
            (a - h, b + h)
        }
        Some((a, b)) => {
            let p = (b - a) * pad;
            (a - p, b + p)
        }
    }
}

/// A log axis range over positive values widened by `factor` each side; never empty.
pub(crate) fn log_padded(e: Option<(f64, f64)>, factor: f64) -> (f64, f64) {
    match e {
        None => (0.1, 10.0),
        Some((a, b)) if b <= a * 1.000_001 => (a / 10.0, b * 10.0),
        Some((a, b)) => (a / factor, b * factor),
    }
}

/// A tick label on an axis spanning `range`: a value within a billionth of the span of
/// zero is the zero tick, whatever rounding the tick placement left (`5.6e-17`).
pub(crate) fn tick_on(v: f64, range: (f64, f64)) -> String {
    let span = (range.1 - range.0).abs();
    if v.abs() <= 1e-9 * span {
        return "0".into();
    }
    tick(v)
}

/// Tick labels with up to 4 significant digits, no trailing zeros, no `-0`.
pub(crate) fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        return s.replace(".0e", "e");
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    };
    if s == "-0" { "0".into() } else { s }
}

/// The stroke of a data line.
pub(crate) fn stroke(c: RGBColor) -> ShapeStyle {
    c.stroke_width(LINE_PX)
}

/// Dash length and gap, px.
pub(crate) const DASH_PX: (u32, u32) = (10, 6);

/// What a figure is drawn for: plotters' raster backend fills a wide polyline as one
/// polygon, which self-overlaps into streaks where a dense signal zig-zags, so rasters
/// draw wide lines segment by segment; vectors keep one path (smaller SVG, real joins).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Medium {
    Raster,
    Vector,
}

/// A 2-D chart over two f64 axes, linear or logarithmic.
pub(crate) type Chart<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

/// A [`Chart`] with two linear axes.
pub(crate) type LinearChart<'a, DB> =
    Chart<'a, DB, plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>;

/// Pixels left of the plot area (the y label area holds ticks and the axis text).
const MARGIN_LEFT_PX: u32 = 10;
/// Pixels right of the plot area, so that the last x tick label is not cut.
pub(crate) const MARGIN_RIGHT_PX: u32 = 30;
/// Pixels above the plot area, below the title.
const MARGIN_TOP_PX: u32 = 8;

/// The chart frame every figure shares: its margins, and label areas of `x_label_px`
/// under and `y_label_px` left of the plot (what differs between figures). Build the
/// coordinates on it with `build_cartesian_2d`.
pub(crate) fn chart_on<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x_label_px: u32,
    y_label_px: u32,
) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_left(MARGIN_LEFT_PX)
        .margin_right(MARGIN_RIGHT_PX)
        .margin_top(MARGIN_TOP_PX)
        .x_label_area_size(x_label_px)
        .y_label_area_size(y_label_px);
    builder
}

/// The mesh every figure shares: tick and axis-text fonts, a light grid at the major
/// ticks and none at the minor ones. Add the axis texts and tick formats, then `draw`.
pub(crate) fn mesh<'a, 'c, DB, X, Y>(
    chart: &'c mut Chart<'a, DB, X, Y>,
) -> plotters::chart::MeshStyle<'a, 'c, X, Y, DB>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let mut mesh = chart.configure_mesh();
    mesh.label_style(font(TICK_PX))
        .axis_desc_style(font(LABEL_PX))
        .light_line_style(GRID.mix(0.0))
        .bold_line_style(GRID);
    mesh
}

/// Horizontal limit lines from `x.0` to `x.1`, dashed red, each label in the legend once;
/// returns how many labels went to the legend (0: no line drawn).
pub(crate) fn draw_limits<'a, DB, X, Y>(
    chart: &mut Chart<'a, DB, X, Y>,
    m: Medium,
    limits: &[super::figure::HLine],
    x: (f64, f64),
) -> Result<usize, DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let mut seen: Vec<&str> = Vec::new();
    for l in limits {
        let label = if seen.contains(&l.label.as_str()) {
            ""
        } else {
            seen.push(&l.label);
            &l.label
        };
        let line = vec![(x.0, l.y), (x.1, l.y)];
        draw_line(
            chart,
            m,
            line,
            LIMIT.stroke_width(2),
            LineStyle::Dashed,
            label,
        )?;
    }
    Ok(seen.len())
}

/// Draws a polyline, solid or dashed, with a legend entry when `label` is not empty.
pub(crate) fn draw_line<'a, DB, X, Y>(
    chart: &mut Chart<'a, DB, X, Y>,
    medium: Medium,
    points: Vec<(f64, f64)>,
    style: ShapeStyle,
    line: LineStyle,
    label: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    // Consecutive points on one pixel make a zero-length segment, which plotters' wide
    // line rasteriser turns into spikes (its direction vector is 0/0): drop them.
    let mut last = None;
    let points: Vec<(f64, f64)> = points
        .into_iter()
        .filter(|p| {
            let px = chart.backend_coord(p);
            last.replace(px) != Some(px)
        })
        .collect();
    let anno = match line {
        LineStyle::Solid if medium == Medium::Raster && style.stroke_width > 1 => {
            let segments = points
                .windows(2)
                .map(|w| PathElement::new(vec![w[0], w[1]], style));
            chart.draw_series(segments)?
        }
        LineStyle::Solid => chart.draw_series(LineSeries::new(points, style))?,
        LineStyle::Dashed => {
            chart.draw_series(DashedLineSeries::new(points, DASH_PX.0, DASH_PX.1, style))?
        }
    };
    if !label.is_empty() {
        anno.label(label)
            .legend(move |p| Swatch::line(p, style, line));
    }
    Ok(())
}

/// Draws the legend in the upper right corner when any series has a label.
pub(crate) fn legend<'a, DB, X, Y>(
    chart: &mut Chart<'a, DB, X, Y>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(position)
        .margin(10)
        .legend_area_size(34)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(font(LEGEND_PX))
        .draw()
}

/// A legend swatch: a short line (solid or dashed), a filled box or a dot, 28 px wide.
/// (plotters' composed elements cannot be boxed for legends without `'static` backends.)
pub(crate) struct Swatch {
    at: (i32, i32),
    kind: SwatchKind,
    style: ShapeStyle,
}

#[derive(Clone, Copy)]
enum SwatchKind {
    Line,
    Dashed,
    Box,
    Dot,
}

impl Swatch {
    pub(crate) fn line((x, y): (i32, i32), style: ShapeStyle, line: LineStyle) -> Self {
        let kind = match line {
            LineStyle::Solid => SwatchKind::Line,
            LineStyle::Dashed => SwatchKind::Dashed,
        };
        Swatch {
            at: (x, y),
            kind,
            style,
        }
    }

    pub(crate) fn filled((x, y): (i32, i32), style: ShapeStyle) -> Self {
        Swatch {
            at: (x, y),
            kind: SwatchKind::Box,
            style,
        }
    }

    pub(crate) fn dot((x, y): (i32, i32), style: ShapeStyle) -> Self {
        Swatch {
            at: (x, y),
            kind: SwatchKind::Dot,
            style,
        }
    }
}

impl<'a> PointCollection<'a, (i32, i32)> for &'a Swatch {
    type Point = &'a (i32, i32);
    type IntoIter = std::iter::Once<&'a (i32, i32)>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<DB: DrawingBackend> Drawable<DB> for Swatch {
    fn draw<I: Iterator<Item = (i32, i32)>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let s = &self.style;
        match self.kind {
            SwatchKind::Line => backend.draw_line((x, y), (x + 28, y), s),
            SwatchKind::Dashed => {
                backend.draw_line((x, y), (x + 10, y), s)?;
                backend.draw_line((x + 17, y), (x + 28, y), s)
            }
            SwatchKind::Box => backend.draw_rect((x, y - 8), (x + 28, y + 8), s, true),
            SwatchKind::Dot => backend.draw_circle((x + 14, y), 5, s, true),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{tick, tick_on};

    #[test]
    fn rounding_residue_at_zero_is_the_zero_tick_but_small_axes_keep_their_values() {
        assert_eq!(tick_on(5.551115123125783e-17, (-0.4, 0.4)), "0");
        assert_eq!(tick_on(-5.6e-17, (-0.3, 0.3)), "0");
        assert_eq!(tick_on(0.2, (-0.4, 0.4)), "0.2");
        // An axis whose whole span is 1e-10: 2e-11 is a real tick, not zero.
        assert_eq!(tick_on(2e-11, (0.0, 1e-10)), tick(2e-11));
        assert_ne!(tick_on(2e-11, (0.0, 1e-10)), "0");
    }
}
