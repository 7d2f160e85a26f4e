//! Bar figures: one value per category in one or more groups (e.g. each run's peak
//! roll beside its peak pitch), with limit lines. For campaign summaries.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::Color as _;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

use super::ReportError;
use super::figure::{Axis, Color, HLine, LineStyle};
use super::style::{self, GRID, LABEL_PX, LIMIT, Medium, TICK_PX};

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
    let values = f.groups.iter().flat_map(|g| &g.values);
    let y_ext = style::union(style::extent(values), Some((0.0, 0.0)));
    let y_ext = style::union(y_ext, style::extent(f.limits.iter().map(|l| &l.y)));
    // Bars grow from zero: the axis starts there when no value is negative, and the top
    // leaves room for the legend above the tallest bar.
    let (lo, hi) = style::padded(y_ext, 0.06);
    let (lo, hi) = match y_ext {
        Some((a, b)) if a >= 0.0 => (0.0, b + (b - a).max(f64::EPSILON) * HEADROOM),
        _ => (lo, hi),
    };
    let y_range = (lo, hi);
    let vertical = f.categories.len() > MAX_FLAT_LABELS;
    let longest = f
        .categories
        .iter()
        .map(|c| c.chars().count())
        .max()
        .unwrap_or(0);
    let label_area = if vertical {
        30 + 12 * longest.min(24) as u32
    } else {
        50
    };

    let mut chart = ChartBuilder::on(&body)
        .margin_left(10)
        .margin_right(30)
        .margin_top(8)
        .x_label_area_size(label_area)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, y_range.0..y_range.1)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(f.y_axis.text())
        .y_label_formatter(&|v| style::tick_on(*v, y_range))
        .label_style(style::font(TICK_PX))
        .axis_desc_style(style::font(LABEL_PX))
        .light_line_style(GRID.mix(0.0))
        .bold_line_style(GRID)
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
    let mut seen: Vec<&str> = Vec::new();
    for l in &f.limits {
        let label = if seen.contains(&l.label.as_str()) {
            ""
        } else {
            seen.push(&l.label);
            &l.label
        };
        let line = vec![(-0.5, l.y), (n as f64 - 0.5, l.y)];
        style::draw_line(
            &mut chart,
            m,
            line,
            LIMIT.stroke_width(2),
            LineStyle::Dashed,
            label,
        )?;
    }
    // Category names under the axis, in the root area (plotters' own labels would sit
    // at "nice" numbers rather than at each category).
    let font = style::font(TICK_PX);
    for (i, name) in f.categories.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(i as f64, y_range.0));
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
    if !f.groups.is_empty() || !seen.is_empty() {
        style::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}
