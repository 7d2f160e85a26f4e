//! Time-series figures: named signals on a shared time axis, in one or more stacked
//! panels (e.g. raw above filtered), with limit lines and shaded exceedance spans.
//! Long signals are decimated per pixel column ([`super::decimate`]).

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::decimate::min_max_per_column;
use super::figure::{Axis, HLine, Series};
use super::style::{self, LABEL_PX, LIMIT, Medium};

/// The right margin of a time-series panel, px: 5 px less than the other figures'
/// ([`style::MARGIN_RIGHT_PX`]), as the panels have always been drawn (their figures are
/// compared byte for byte between versions).
const TIMESERIES_MARGIN_RIGHT_PX: u32 = 25;

/// Signals against time in stacked panels that share the time axis.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TimeSeries {
    /// The figure title (e.g. `run-07: heave acceleration`).
    pub title: String,
    /// The shared abscissa, normally `Axis::new("time", "s")`.
    pub x_axis: Axis,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

/// One panel: its own y axis, series, limit lines and exceedance spans.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Panel {
    /// A caption above the panel (e.g. `raw`, `filtered`); empty for none.
    #[serde(default)]
    pub title: String,
    /// The ordinate with its unit.
    pub y_axis: Axis,
    /// The signals; x is time in the x axis' unit.
    pub series: Vec<Series>,
    /// Horizontal limits, drawn dashed red.
    #[serde(default)]
    pub limits: Vec<HLine>,
    /// Time spans shaded red (where a limit is exceeded).
    #[serde(default)]
    pub spans: Vec<Span>,
    /// Time spans shaded grey, labelled with `invalid_label` (where the data is not
    /// valid: filter transients at the ends, input faults, poses out of reach).
    #[serde(default)]
    pub invalid: Vec<Span>,
    /// The legend entry of the grey spans.
    #[serde(default)]
    pub invalid_label: String,
}

/// A shaded time span `[t0, t1]`, in the x axis' unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Span {
    /// Start.
    pub t0: f64,
    /// End.
    pub t1: f64,
}

impl TimeSeries {
    /// A single-panel figure over time in seconds.
    pub fn single(title: impl Into<String>, y_axis: Axis, series: Vec<Series>) -> Self {
        TimeSeries {
            title: title.into(),
            x_axis: Axis::new("time", "s"),
            panels: vec![Panel {
                y_axis,
                series,
                ..Panel::default()
            }],
        }
    }
}

type R<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

pub(crate) fn draw<DB: DrawingBackend>(
    f: &TimeSeries,
    root: &DrawingArea<DB, Shift>,
    m: Medium,
) -> R<DB> {
    let body = style::titled(root, &f.title)?;
    let x_extent = f
        .panels
        .iter()
        .flat_map(|p| p.series.iter())
        .fold(None, |acc, s| style::union(acc, style::extent(&s.x)));
    let x_range = style::padded(x_extent, 0.0);
    let panels = if f.panels.is_empty() {
        vec![Panel::default()]
    } else {
        f.panels.clone()
    };
    let areas = body.split_evenly((panels.len(), 1));
    for (i, (panel, area)) in panels.iter().zip(&areas).enumerate() {
        let x_label = if i + 1 == panels.len() {
            f.x_axis.text()
        } else {
            String::new()
        };
        draw_panel(panel, area, x_range, &x_label, m)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    p: &Panel,
    area: &DrawingArea<DB, Shift>,
    x_range: (f64, f64),
    x_label: &str,
    m: Medium,
) -> R<DB> {
    // Decimate first: the y range then comes from what is drawn, which holds every peak.
    let columns = area.dim_in_pixel().0 as usize;
    let lines: Vec<(Vec<f64>, Vec<f64>)> = p
        .series
        .iter()
        .map(|s| min_max_per_column(&s.x, &s.y, x_range, columns))
        .collect();
    let y_extent = lines
        .iter()
        .fold(None, |acc, (_, y)| style::union(acc, style::extent(y)));
    let y_extent = style::union(y_extent, style::extent(p.limits.iter().map(|l| &l.y)));
    let y_range = style::padded(y_extent, 0.06);

    let mut builder = style::chart_on(area, if x_label.is_empty() { 40 } else { 70 }, 90);
    builder.margin_right(TIMESERIES_MARGIN_RIGHT_PX);
    if !p.title.is_empty() {
        builder.caption(&p.title, style::font(LABEL_PX));
    }
    let mut chart = builder.build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)?;
    style::mesh(&mut chart)
        .x_desc(x_label)
        .y_desc(p.y_axis.text())
        .x_label_formatter(&|v| style::tick_on(*v, x_range))
        .y_label_formatter(&|v| style::tick_on(*v, y_range))
        .x_labels(10)
        .y_labels(7)
        .draw()?;

    draw_shading(&mut chart, p, y_range)?;
    for (i, (s, (x, y))) in p.series.iter().zip(lines).enumerate() {
        let c = style::color(s.color, i);
        let points = x.into_iter().zip(y).collect();
        style::draw_line(&mut chart, m, points, style::stroke(c), s.style, &s.name)?;
    }
    let limits = style::draw_limits(&mut chart, m, &p.limits, x_range)?;
    let labelled = p.series.iter().any(|s| !s.name.is_empty())
        || limits > 0
        || !p.spans.is_empty()
        || !p.invalid.is_empty();
    if labelled {
        style::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}

/// The panel's shaded spans over the whole height: invalid samples grey, exceedances
/// light red; the first of each kind in the legend.
fn draw_shading<'a, DB: DrawingBackend + 'a>(
    chart: &mut style::LinearChart<'a, DB>,
    p: &Panel,
    y_range: (f64, f64),
) -> R<DB> {
    let grey = plotters::style::RGBColor(128, 128, 128).mix(0.22).filled();
    for (k, s) in p.invalid.iter().enumerate() {
        let anno = chart.draw_series(std::iter::once(Rectangle::new(
            [(s.t0, y_range.0), (s.t1, y_range.1)],
            grey,
        )))?;
        if k == 0 && !p.invalid_label.is_empty() {
            anno.label(p.invalid_label.as_str())
                .legend(move |p| style::Swatch::filled(p, grey));
        }
    }
    let shade = LIMIT.mix(0.18).filled();
    for (k, s) in p.spans.iter().enumerate() {
        let anno = chart.draw_series(std::iter::once(Rectangle::new(
            [(s.t0, y_range.0), (s.t1, y_range.1)],
            shade,
        )))?;
        if k == 0 {
            anno.label("exceedance")
                .legend(move |p| style::Swatch::filled(p, shade));
        }
    }
    Ok(())
}
