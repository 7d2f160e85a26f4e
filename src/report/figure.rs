//! Figure specifications as plain data (serde), and their rendering to PNG and SVG with
//! the same look. What a figure shows is the caller's choice; how each kind is drawn
//! lives in its own file ([`super::timeseries`], [`super::spectrum`], …).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

use super::style::Medium;
use super::{ReportError, bars, bode, envelope, spectrum, timeseries};

pub use super::bars::{BarGroup, Bars};
pub use super::bode::{Bode, Response};
pub use super::envelope::{Envelope, Requirement};
pub use super::spectrum::{Spectrum, SpectrumBand};
pub use super::timeseries::{Panel, Span, TimeSeries};

/// An axis: what is measured and its unit, drawn as `label [unit]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Axis {
    /// What the axis measures, e.g. `heave acceleration`.
    pub label: String,
    /// The unit, e.g. `m/s²`; empty for a dimensionless quantity.
    #[serde(default)]
    pub unit: String,
}

impl Axis {
    /// An axis with a label and a unit.
    pub fn new(label: impl Into<String>, unit: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            unit: unit.into(),
        }
    }

    /// The axis text as drawn: `label [unit]`, or `label` alone without a unit.
    pub fn text(&self) -> String {
        if self.unit.is_empty() {
            self.label.clone()
        } else {
            format!("{} [{}]", self.label, self.unit)
        }
    }
}

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LineStyle {
    /// A continuous line.
    #[default]
    Solid,
    /// A dashed line (e.g. an analog reference beside a digital response).
    Dashed,
}

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Color(pub u8, pub u8, pub u8);

/// A named series of (x, y) samples: a signal against time, a spectrum, a polygon's
/// vertices or a cloud of points, depending on the figure.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Series {
    /// The name shown in the legend; empty for none.
    pub name: String,
    /// Abscissae (time in s, frequency in Hz, roll in degrees, …).
    pub x: Vec<f64>,
    /// Ordinates, as many as `x`.
    pub y: Vec<f64>,
    /// The colour; the palette's next one when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<Color>,
    /// Solid or dashed.
    #[serde(default)]
    pub style: LineStyle,
}

impl Series {
    /// A solid series in the palette's next colour.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            name: name.into(),
            x,
            y,
            color: None,
            style: LineStyle::Solid,
        }
    }

    /// The same series, dashed.
    pub fn dashed(mut self) -> Self {
        self.style = LineStyle::Dashed;
        self
    }

    /// The same series in `color`.
    pub fn with_color(mut self, color: Color) -> Self {
        self.color = Some(color);
        self
    }

    pub(crate) fn check(&self, figure: &str) -> Result<(), ReportError> {
        if self.x.len() == self.y.len() {
            Ok(())
        } else {
            Err(ReportError::LengthMismatch {
                figure: figure.to_owned(),
                series: self.name.clone(),
                x_len: self.x.len(),
                y_len: self.y.len(),
            })
        }
    }
}

/// A horizontal reference line: a limit, a requirement, a threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HLine {
    /// The legend text (lines sharing a label share one legend entry).
    pub label: String,
    /// The ordinate, in the axis unit.
    pub y: f64,
}

/// A figure of any kind; serialised with a `kind` tag (`"kind": "time_series"`, …).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Figure {
    /// Signals against time, in one or more stacked panels.
    TimeSeries(TimeSeries),
    /// Power spectral densities, log-log, with a frequency band marked.
    Spectrum(Spectrum),
    /// Magnitude and phase against log frequency for one or more responses.
    Bode(Bode),
    /// Roll against pitch: reachable envelopes, trial points, a requirement box.
    Envelope(Envelope),
    /// Grouped bars per category (e.g. a peak per run against its limit).
    Bars(Bars),
}

/// A raster size in pixels; the SVG uses the same numbers as its user units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Size {
    /// Width, px.
    pub width_px: u32,
    /// Height, px.
    pub height_px: u32,
}

/// The largest side accepted, px (a 16k raster is already 800 MB of RGB).
pub const MAX_SIDE_PX: u32 = 8192;

/// The width every default size uses, px. Fonts are sized for it so that a figure
/// scaled to an A4 text width (about 170 mm) reads at 8–12 pt.
pub const DEFAULT_WIDTH_PX: u32 = 1000;

/// The files [`Figure::write`] made.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigureFiles {
    /// The PNG raster.
    pub png: PathBuf,
    /// The SVG vector figure.
    pub svg: PathBuf,
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

impl Figure {
    /// The figure's title.
    pub fn title(&self) -> &str {
        match self {
            Figure::TimeSeries(f) => &f.title,
            Figure::Spectrum(f) => &f.title,
            Figure::Bode(f) => &f.title,
            Figure::Envelope(f) => &f.title,
            Figure::Bars(f) => &f.title,
        }
    }

    /// The size the figure is drawn at unless told otherwise: 1000 px wide, taller for
    /// stacked panels, squarer for an envelope.
    pub fn default_size(&self) -> Size {
        let height_px = match self {
            Figure::TimeSeries(f) => 120 + 300 * f.panels.len().clamp(1, 6) as u32,
            Figure::Bode(_) => 760,
            Figure::Envelope(_) => 860,
            Figure::Spectrum(_) | Figure::Bars(_) => 600,
        };
        Size {
            width_px: DEFAULT_WIDTH_PX,
            height_px,
        }
    }

    /// Checks the figure: every series has as many x as y values.
    ///
    /// # Errors
    /// [`ReportError::LengthMismatch`] naming the figure and the series.
    pub fn validate(&self) -> Result<(), ReportError> {
        let t = self.title();
        match self {
            Figure::TimeSeries(f) => f
                .panels
                .iter()
                .flat_map(|p| &p.series)
                .try_for_each(|s| s.check(t)),
            Figure::Spectrum(f) => f.series.iter().try_for_each(|s| s.check(t)),
            Figure::Bode(f) => f.responses.iter().try_for_each(|r| r.check(t)),
            Figure::Envelope(f) => f
                .polygons
                .iter()
                .chain(&f.points)
                .try_for_each(|s| s.check(t)),
            Figure::Bars(f) => f.check(),
        }
    }

    /// The figure as an SVG document (text as `<text>` in the `sans-serif` family).
    ///
    /// # Errors
    /// An invalid figure ([`Figure::validate`]), a size of zero or above
    /// [`MAX_SIDE_PX`], or a drawing failure.
    pub fn to_svg(&self, size: Size) -> Result<String, ReportError> {
        self.prepare(size)?;
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, (size.width_px, size.height_px))
                .into_drawing_area();
            self.draw(&root, Medium::Vector)
                .map_err(|e| self.draw_error(e))?;
            root.present().map_err(|e| self.draw_error(e))?;
        }
        Ok(match_raster_font_size(&out))
    }

    /// The figure as 8-bit RGB pixels, row-major, `3 × width × height` bytes.
    ///
    /// # Errors
    /// As [`Figure::to_svg`].
    pub fn to_rgb(&self, size: Size) -> Result<Vec<u8>, ReportError> {
        self.prepare(size)?;
        let mut buf = vec![255u8; 3 * size.width_px as usize * size.height_px as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (size.width_px, size.height_px))
                .into_drawing_area();
            self.draw(&root, Medium::Raster)
                .map_err(|e| self.draw_error(e))?;
            root.present().map_err(|e| self.draw_error(e))?;
        }
        Ok(buf)
    }

    /// The figure as a PNG file's bytes (8-bit RGB).
    ///
    /// # Errors
    /// As [`Figure::to_svg`], or a PNG encoder failure.
    pub fn to_png(&self, size: Size) -> Result<Vec<u8>, ReportError> {
        let rgb = self.to_rgb(size)?;
        encode_png(&rgb, size).map_err(|e| ReportError::Png {
            figure: self.title().to_owned(),
            message: e.to_string(),
        })
    }

    /// Writes `dir/stem.png` and `dir/stem.svg` at the [default size](Self::default_size),
    /// creating `dir` if needed.
    ///
    /// # Errors
    /// As [`Figure::to_png`], or [`ReportError::Io`] naming the file.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<FigureFiles, ReportError> {
        let size = self.default_size();
        std::fs::create_dir_all(dir).map_err(|e| ReportError::io(dir, e))?;
        let files = FigureFiles {
            png: dir.join(format!("{stem}.png")),
            svg: dir.join(format!("{stem}.svg")),
        };
        let svg = self.to_svg(size)?;
        std::fs::write(&files.svg, svg).map_err(|e| ReportError::io(&files.svg, e))?;
        let png = self.to_png(size)?;
        std::fs::write(&files.png, png).map_err(|e| ReportError::io(&files.png, e))?;
        Ok(files)
    }

    fn prepare(&self, size: Size) -> Result<(), ReportError> {
        let ok = |s: u32| (1..=MAX_SIDE_PX).contains(&s);
        if !ok(size.width_px) || !ok(size.height_px) {
            return Err(ReportError::BadSize {
                figure: self.title().to_owned(),
                width_px: size.width_px,
                height_px: size.height_px,
            });
        }
        self.validate()?;
        super::fonts::register_plotters();
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, m: Medium) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        match self {
            Figure::TimeSeries(f) => timeseries::draw(f, root, m),
            Figure::Spectrum(f) => spectrum::draw(f, root, m),
            Figure::Bode(f) => bode::draw(f, root, m),
            Figure::Envelope(f) => envelope::draw(f, root, m),
            Figure::Bars(f) => bars::draw(f, root, m),
        }
    }

    fn draw_error<E: std::error::Error + Send + Sync>(
        &self,
        e: DrawingAreaErrorKind<E>,
    ) -> ReportError {
        ReportError::Draw {
            figure: self.title().to_owned(),
            message: e.to_string(),
        }
    }
}

/// Rescales every `font-size="…"` so SVG text is as large as the PNG's. plotters writes
/// `size / 1.24` as the SVG em size, while its raster text (ab_glyph) takes `size` as
/// the font's ascent-to-descent height, which for DejaVu Sans is 1.164 em; left alone,
/// SVG and PDF text would be 6 % smaller than the PNG's and laid out for the larger size.
fn match_raster_font_size(svg: &str) -> String {
    const KEY: &str = "font-size=\"";
    let factor = 1.24 / super::fonts::Metrics::get().height_em();
    let mut out = String::with_capacity(svg.len() + 256);
    let mut rest = svg;
    while let Some(i) = rest.find(KEY) {
        let (head, tail) = rest.split_at(i + KEY.len());
        out.push_str(head);
        let end = tail.find('"').unwrap_or(0);
        match tail[..end].parse::<f64>() {
            Ok(v) => out.push_str(&format!("{:.2}", v * factor)),
            Err(_) => out.push_str(&tail[..end]),
        }
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

/// Encodes RGB pixels as PNG; fast deflate, since figures are mostly flat colour.
fn encode_png(rgb: &[u8], size: Size) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::with_capacity(rgb.len() / 20);
    let mut enc = png::Encoder::new(&mut out, size.width_px, size.height_px);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    let mut w = enc.write_header()?;
    w.write_image_data(rgb)?;
    w.finish()?;
    Ok(out)
}
