//! Bode figures: magnitude (dB) above phase (degrees) against log frequency for one or
//! more responses, e.g. a digital filter beside its analog prototype. Computing the
//! responses is `dsp`'s job.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::Color as _;
use serde::{Deserialize, Serialize};

use super::ReportError;
use super::figure::{Color, LineStyle};
use super::style::{self, Medium};

/// Frequency responses drawn as magnitude and phase panels.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Bode {
    /// The figure title.
    pub title: String,
    /// The responses.
    pub responses: Vec<Response>,
    /// Frequencies to mark with a vertical dotted line (cutoffs), Hz.
    #[serde(default)]
    pub marks_hz: Vec<f64>,
    /// The magnitude axis' depth below the highest magnitude, dB; values below are
    /// drawn on the axis floor. [`DEFAULT_MAGNITUDE_DEPTH_DB`] when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub magnitude_depth_db: Option<f64>,
}

/// How far below the peak magnitude the axis reaches by default: 80 dB shows a
/// second-order filter's roll-off over two decades without squashing the pass band.
pub const DEFAULT_MAGNITUDE_DEPTH_DB: f64 = 80.0;

/// One frequency response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Response {
    /// Legend text, e.g. `digital (fs = 200 Hz)`.
    pub name: String,
    /// Frequencies, Hz (positive).
    pub f_hz: Vec<f64>,
    /// Magnitude, dB.
    pub magnitude_db: Vec<f64>,
    /// Phase, degrees.
    pub phase_deg: Vec<f64>,
    /// The colour; the palette's next one when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<Color>,
    /// Solid or dashed (e.g. dashed for the analog prototype).
    #[serde(default)]
    pub style: LineStyle,
}

impl Response {
    pub(crate) fn check(&self, figure: &str) -> Result<(), ReportError> {
        let n = self.f_hz.len();
        for (what, len) in [
            ("magnitude_db", self.magnitude_db.len()),
            ("phase_deg", self.phase_deg.len()),
        ] {
            if len != n {
                return Err(ReportError::LengthMismatch {
                    figure: figure.to_owned(),
                    series: format!("{} ({what})", self.name),
                    x_len: n,
                    y_len: len,
                });
            }
        }
        Ok(())
    }
}

type R<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

pub(crate) fn draw<DB: DrawingBackend>(
    f: &Bode,
    root: &DrawingArea<DB, Shift>,
    m: Medium,
) -> R<DB> {
    let body = style::titled(root, &f.title)?;
    let (x_range, m_range, p_range) = f.ranges();

    let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 / 2);
    let pick = |r: &Response, which: usize| -> Vec<(f64, f64)> {
        let v = if which == 0 {
            &r.magnitude_db
        } else {
            &r.phase_deg
        };
        r.f_hz
            .iter()
            .zip(v)
            .filter(|(x, y)| **x > 0.0 && x.is_finite() && y.is_finite())
            .map(|(x, y)| (*x, if which == 0 { y.max(m_range.0) } else { *y }))
            .collect()
    };
    for (which, area) in [(0, &top), (1, &bottom)] {
        let (y_range, y_desc, x_desc) = if which == 0 {
            (m_range, "magnitude [dB]", "")
        } else {
            (p_range, "phase [°]", "frequency [Hz]")
        };
        let mut chart = style::chart_on(area, if which == 0 { 40 } else { 70 }, 90)
            .build_cartesian_2d((x_range.0..x_range.1).log_scale(), y_range.0..y_range.1)?;
        style::mesh(&mut chart)
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_label_formatter(&|v| style::tick(*v))
            .y_label_formatter(&|v| style::tick_on(*v, y_range))
            .draw()?;
        for &m in f
            .marks_hz
            .iter()
            .filter(|m| **m > x_range.0 && **m < x_range.1)
        {
            chart.draw_series(DashedLineSeries::new(
                vec![(m, y_range.0), (m, y_range.1)],
                3,
                5,
                RGBColor(110, 110, 110).stroke_width(2),
            ))?;
        }
        for (i, r) in f.responses.iter().enumerate() {
            let c = style::color(r.color, i);
            let label = if which == 0 { r.name.as_str() } else { "" };
            style::draw_line(
                &mut chart,
                m,
                pick(r, which),
                style::stroke(c),
                r.style,
                label,
            )?;
        }
        if which == 0 && f.responses.iter().any(|r| !r.name.is_empty()) {
            style::legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        }
    }
    Ok(())
}

impl Bode {
    /// The frequency range (log, over the positive frequencies), the magnitude range (at
    /// most the depth below the peak) and the phase range.
    fn ranges(&self) -> ((f64, f64), (f64, f64), (f64, f64)) {
        let f_ext = self.responses.iter().fold(None, |a, r| {
            style::union(a, style::extent(r.f_hz.iter().filter(|v| **v > 0.0)))
        });
        let x_range = style::log_padded(f_ext, 1.0);
        let m_ext = self
            .responses
            .iter()
            .fold(None, |a, r| style::union(a, style::extent(&r.magnitude_db)));
        let depth = self
            .magnitude_depth_db
            .unwrap_or(DEFAULT_MAGNITUDE_DEPTH_DB)
            .abs()
            .max(1.0);
        let m_ext = m_ext.map(|(lo, hi)| (lo.max(hi - depth), hi));
        let m_range = style::padded(m_ext, 0.06);
        let p_ext = self
            .responses
            .iter()
            .fold(None, |a, r| style::union(a, style::extent(&r.phase_deg)));
        (x_range, m_range, style::padded(p_ext, 0.06))
    }
}
