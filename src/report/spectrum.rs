//! Spectrum figures: power spectral densities on log-log axes, with a frequency band
//! `[f1, f2]` shaded (the band the filters keep). Computing the PSD is `dsp`'s job.

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::decimate::min_max_per_column;
use super::figure::{Axis, LineStyle, Series};
use super::style::{self, BAND, Medium};

/// One or more PSDs against frequency, log-log.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Spectrum {
    /// The figure title.
    pub title: String,
    /// Frequency axis, normally `Axis::new("frequency", "Hz")`.
    pub x_axis: Axis,
    /// Density axis, e.g. `Axis::new("PSD", "(m/s²)²/Hz")`.
    pub y_axis: Axis,
    /// The spectra; x in Hz. Points with x ≤ 0 or y ≤ 0 cannot be drawn on log axes and
    /// are left out (the DC bin, an exact zero).
    pub series: Vec<Series>,
    /// The band to mark, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<SpectrumBand>,
}

/// A frequency band `[f1_hz, f2_hz]` shaded on a spectrum (not a band choice of the
/// motion's, `motion::Band`, nor a trial's, `ingest::trial::Band`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpectrumBand {
    /// Lower edge, Hz.
    pub f1_hz: f64,
    /// Upper edge, Hz.
    pub f2_hz: f64,
    /// Legend text; `f1–f2 Hz` when empty.
    #[serde(default)]
    pub label: String,
}

type R<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// The points a log-log axis can show.
fn positive(s: &Series) -> (Vec<f64>, Vec<f64>) {
    s.x.iter()
        .zip(&s.y)
        .filter(|(x, y)| **x > 0.0 && **y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .unzip()
}

pub(crate) fn draw<DB: DrawingBackend>(
    f: &Spectrum,
    root: &DrawingArea<DB, Shift>,
    m: Medium,
) -> R<DB> {
    let body = style::titled(root, &f.title)?;
    let kept: Vec<(Vec<f64>, Vec<f64>)> = f.series.iter().map(positive).collect();
    let x_ext = kept
        .iter()
        .fold(None, |a, (x, _)| style::union(a, style::extent(x)));
    let x_ext = match (&f.band, x_ext) {
        (Some(b), None) if b.f1_hz > 0.0 && b.f2_hz > b.f1_hz => Some((b.f1_hz, b.f2_hz)),
        (_, e) => e,
    };
    let y_ext = kept
        .iter()
        .fold(None, |a, (_, y)| style::union(a, style::extent(y)));
    let x_range = style::log_padded(x_ext, 1.0);
    let y_range = style::log_padded(y_ext, 2.0);

    let mut chart = style::chart_on(&body, 70, 100).build_cartesian_2d(
        (x_range.0..x_range.1).log_scale(),
        (y_range.0..y_range.1).log_scale(),
    )?;
    style::mesh(&mut chart)
        .x_desc(f.x_axis.text())
        .y_desc(f.y_axis.text())
        .x_label_formatter(&|v| style::tick(*v))
        .y_label_formatter(&|v| style::tick(*v))
        .draw()?;

    if let Some(b) = &f.band {
        let (lo, hi) = (b.f1_hz.max(x_range.0), b.f2_hz.min(x_range.1));
        if lo < hi {
            let shade = BAND.mix(0.12).filled();
            let label = if b.label.is_empty() {
                format!("band {}–{} Hz", style::tick(b.f1_hz), style::tick(b.f2_hz))
            } else {
                b.label.clone()
            };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(lo, y_range.0), (hi, y_range.1)],
                    shade,
                )))?
                .label(label)
                .legend(move |p| style::Swatch::filled(p, shade));
            for edge in [lo, hi] {
                let line = vec![(edge, y_range.0), (edge, y_range.1)];
                style::draw_line(
                    &mut chart,
                    m,
                    line,
                    BAND.stroke_width(2),
                    LineStyle::Dashed,
                    "",
                )?;
            }
        }
    }
    let columns = body.dim_in_pixel().0 as usize;
    let log_range = (x_range.0.ln(), x_range.1.ln());
    for (i, (s, (x, y))) in f.series.iter().zip(kept).enumerate() {
        // Decimate in log frequency, the axis the pixels are spread over.
        let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
        let (lx, y) = min_max_per_column(&lx, &y, log_range, columns);
        let points = lx.into_iter().map(f64::exp).zip(y).collect();
        let c = style::color(s.color, i);
        style::draw_line(&mut chart, m, points, style::stroke(c), s.style, &s.name)?;
    }
    if f.band.is_some() || f.series.iter().any(|s| !s.name.is_empty()) {
        style::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}
