//! Bar figures: one value per category in one or more groups (e.g. each run's peak
//! roll beside its peak pitch), with limit lines. For campaign summaries.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::Color as _;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

use super::ReportError;
use super::figure::{Axis, Color, HLine};
use super::style::{self, Medium, TICK_PX};

/// Grouped vertical bars.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Bars {
    /// The figure title.
    pub title: String,
    /// The value axis.
    pub y_axis: Axis,
    /// Category names along the bottom (e.g. run ids).
    pub categories: Vec<String>,
    /// The groups; each has one value per category.
    pub groups: Vec<BarGroup>,
    /// Horizontal limits, drawn dashed red.
    #[serde(default)]
    pub limits: Vec<HLine>,
}

/// One group of bars: a value per category.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BarGroup {
    /// Legend text.
    pub name: String,
    /// One value per category (non-finite values draw no bar).
    pub values: Vec<f64>,
    /// The colour; the palette's next one when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<Color>,
}

/// The share of a category's width the bars fill; the rest separates categories.
const FILL: f64 = 0.8;
/// Space above the tallest bar, as a share of the value span, for the legend.
const HEADROOM: f64 = 0.4;
/// Above this many categories, their names are written vertically.
const MAX_FLAT_LABELS: usize = 10;

impl Bars {
    pub(crate) fn check(&self) -> Result<(), ReportError> {
        for g in &self.groups {
            if g.values.len() != self.categories.len() {
                return Err(ReportError::LengthMismatch {
                    figure: self.title.clone(),
                    series: g.name.clone(),
                    x_len: self.categories.len(),
                    y_len: g.values.len(),
                });
            }
        }
        Ok(())
    }
}

type R<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

pub(crate) fn draw<DB: DrawingBackend>(
    f: &Bars,
    root: &DrawingArea<DB, Shift>,
    m: Medium,
) -> R<DB> {
    let body = style::titled(root, &f.title)?;
    let n = f.categories.len().max(1);
    let y_range = f.value_range();
    let vertical = f.categories.len() > MAX_FLAT_LABELS;
    let label_area = f.label_area(vertical);

    let mut chart = style::chart_on(&body, label_area, 90)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, y_range.0..y_range.1)?;
    style::mesh(&mut chart)
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(f.y_axis.text())
        .y_label_formatter(&|v| style::tick_on(*v, y_range))
        .draw()?;

    let groups = f.groups.len().max(1) as f64;
    let w = FILL / groups;
    for (g, group) in f.groups.iter().enumerate() {
        let c = style::color(group.color, g);
        let left = |i: usize| i as f64 - FILL / 2.0 + g as f64 * w;
        let bars = group
            .values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(|(i, &v)| Rectangle::new([(left(i), 0.0), (left(i) + w, v)], c.filled()));
        let anno = chart.draw_series(bars)?;
        if !group.name.is_empty() {
            anno.label(&group.name)
                .legend(move |p| style::Swatch::filled(p, c.filled()));
        }
    }
    let limits = style::draw_limits(&mut chart, m, &f.limits, (-0.5, n as f64 - 0.5))?;
    draw_categories(root, &chart, f, y_range.0, vertical)?;
    if !f.groups.is_empty() || limits > 0 {
        style::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}

impl Bars {
    /// The value axis: from zero when no value is negative, with [`HEADROOM`] above the
    /// tallest bar for the legend; padded both ways otherwise.
    fn value_range(&self) -> (f64, f64) {
        let values = self.groups.iter().flat_map(|g| &g.values);
        let y_ext = style::union(style::extent(values), Some((0.0, 0.0)));
        let y_ext = style::union(y_ext, style::extent(self.limits.iter().map(|l| &l.y)));
        let (lo, hi) = style::padded(y_ext, 0.06);
        match y_ext {
            Some((a, b)) if a >= 0.0 => (0.0, b + (b - a).max(f64::EPSILON) * HEADROOM),
            _ => (lo, hi),
        }
    }

    /// The height under the plot for the category names, px: room for the longest
    /// written vertically (`vertical`), else one line.
    fn label_area(&self, vertical: bool) -> u32 {
        let longest = self
            .categories
            .iter()
            .map(|c| c.chars().count())
            .max()
            .unwrap_or(0);
        if vertical {
            30 + 12 * longest.min(24) as u32
        } else {
            50
        }
    }
}

/// Category names under the axis, in the root area (plotters' own labels would sit at
/// "nice" numbers rather than at each category); written vertically when `vertical`.
fn draw_categories<'a, DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &style::LinearChart<'a, DB>,
    f: &Bars,
    y_bottom: f64,
    vertical: bool,
) -> R<DB> {
    let font = style::font(TICK_PX);
    for (i, name) in f.categories.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(i as f64, y_bottom));
        let text = if vertical {
            Text::new(
                name.clone(),
                (px - 10, py + 8),
                font.clone().transform(FontTransform::Rotate90),
            )
        } else {
            Text::new(
                name.clone(),
                (px, py + 8),
                font.clone().pos(Pos::new(HPos::Center, VPos::Top)),
            )
        };
        root.draw(&text)?;
    }
    Ok(())
}
