//! Envelope figures: roll against pitch (or any two angles), with the platform's
//! reachable envelope polygon(s), the trial's points and the requirement box. Computing
//! the envelope is `platform`'s job; the requirement is `checks`'.

use std::collections::HashSet;

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::figure::{Axis, LineStyle, Series};
use super::style::{self, LIMIT, Medium};

/// A 2-D envelope plot with equal scales on both axes.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Envelope {
    /// The figure title.
    pub title: String,
    /// Abscissa, e.g. `Axis::new("roll", "°")`.
    pub x_axis: Axis,
    /// Ordinate, e.g. `Axis::new("pitch", "°")`.
    pub y_axis: Axis,
    /// Closed polygons (vertices in order; the last joins the first), drawn as lightly
    /// filled outlines: the platform's reachable set.
    #[serde(default)]
    pub polygons: Vec<Series>,
    /// Point clouds, drawn as dots: the trial's (roll, pitch) samples.
    #[serde(default)]
    pub points: Vec<Series>,
    /// The box the trial requires, drawn dashed red.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub requirement: Option<Requirement>,
}

/// An axis-aligned requirement box `[x_min, x_max] × [y_min, y_max]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Requirement {
    /// Legend text, e.g. `requirement ±15°`.
    pub label: String,
    /// Abscissa span.
    pub x: [f64; 2],
    /// Ordinate span.
    pub y: [f64; 2],
}

/// Radius of a trial point, px.
const DOT_PX: i32 = 2;
/// One dot per cell of this many px: cells narrower than a dot leave no visible gap.
const CELL_PX: i32 = 3;

type R<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

pub(crate) fn draw<DB: DrawingBackend>(
    f: &Envelope,
    root: &DrawingArea<DB, Shift>,
    m: Medium,
) -> R<DB> {
    let body = style::titled(root, &f.title)?;
    let (xc, yc, half) = f.square();

    let mut chart = style::chart_on(&body, 70, 90)
        .build_cartesian_2d(xc - half..xc + half, yc - half..yc + half)?;
    style::mesh(&mut chart)
        .x_desc(f.x_axis.text())
        .y_desc(f.y_axis.text())
        .x_label_formatter(&|v| style::tick_on(*v, (xc - half, xc + half)))
        .y_label_formatter(&|v| style::tick_on(*v, (yc - half, yc + half)))
        .draw()?;

    for (i, s) in f.polygons.iter().enumerate() {
        let c = style::color(s.color, i + 2);
        let mut pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| (*x, *y))
                .collect();
        chart.draw_series(std::iter::once(Polygon::new(
            pts.clone(),
            c.mix(0.12).filled(),
        )))?;
        if let Some(&first) = pts.first() {
            pts.push(first);
        }
        style::draw_line(&mut chart, m, pts, style::stroke(c), s.style, &s.name)?;
    }
    draw_points(&mut chart, f)?;
    if let Some(r) = &f.requirement {
        let (x0, x1, y0, y1) = (r.x[0], r.x[1], r.y[0], r.y[1]);
        let outline = vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)];
        style::draw_line(
            &mut chart,
            m,
            outline,
            LIMIT.stroke_width(3),
            LineStyle::Dashed,
            &r.label,
        )?;
    }
    style::legend(&mut chart, SeriesLabelPosition::UpperRight)
}

impl Envelope {
    /// The plot square: centre `(xc, yc)` and half-width of both axes, over every
    /// polygon, point and the requirement, padded.
    fn square(&self) -> (f64, f64, f64) {
        let f = self;
        let all = f.polygons.iter().chain(&f.points);
        let x_ext = all
            .clone()
            .fold(None, |a, s| style::union(a, style::extent(&s.x)));
        let y_ext = all.fold(None, |a, s| style::union(a, style::extent(&s.y)));
        let (x_ext, y_ext) = match &f.requirement {
            Some(r) => (
                style::union(x_ext, style::extent(&r.x)),
                style::union(y_ext, style::extent(&r.y)),
            ),
            None => (x_ext, y_ext),
        };
        // One scale for both axes: the same angle is the same length either way.
        let (xr, yr) = (style::padded(x_ext, 0.08), style::padded(y_ext, 0.08));
        let half = ((xr.1 - xr.0).max(yr.1 - yr.0)) / 2.0;
        let (xc, yc) = ((xr.0 + xr.1) / 2.0, (yr.0 + yr.1) / 2.0);
        (xc, yc, half)
    }
}

/// The points as dots, at most one per cell of [`CELL_PX`].
fn draw_points<'a, DB: DrawingBackend + 'a>(
    chart: &mut style::LinearChart<'a, DB>,
    f: &Envelope,
) -> R<DB> {
    let area = chart.plotting_area().clone();
    for (i, s) in f.points.iter().enumerate() {
        let c = style::color(s.color, i);
        // One dot per cell is enough (the dots are wider): a long trial has 1e5 samples
        // on a few 1e3 cells, and the SVG stays small.
        let mut seen = HashSet::new();
        let cell = |(x, y): (i32, i32)| (x / CELL_PX, y / CELL_PX);
        let dots: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| (*x, *y))
                .filter(|p| seen.insert(cell(area.map_coordinate(p))))
                .collect();
        let anno =
            chart.draw_series(dots.into_iter().map(|p| Circle::new(p, DOT_PX, c.filled())))?;
        if !s.name.is_empty() {
            anno.label(&s.name)
                .legend(move |p| style::Swatch::dot(p, c.filled()));
        }
    }
    Ok(())
}
