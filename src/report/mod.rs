//! The report layer: figures (PNG and SVG with the same look), a multi-page A4 PDF and
//! a static offline HTML page, all from plain data. It knows nothing of trials, runs or
//! platforms: batch turns results into [`Figure`]s and a [`Document`], this module
//! draws them. Fonts are embedded ([`fonts`]), so nothing depends on the machine.
//!
//! ```
//! use seakeep::report::{Axis, Figure, Series, TimeSeries};
//! let t: Vec<f64> = (0..2000).map(|i| i as f64 / 200.0).collect();
//! let heave = t.iter().map(|t| 0.2 * (t * 2.0).sin()).collect();
//! let fig = Figure::TimeSeries(TimeSeries::single(
//!     "run-01: heave",
//!     Axis::new("heave", "m"),
//!     vec![Series::new("heave", t, heave)],
//! ));
//! let svg = fig.to_svg(fig.default_size()).unwrap();
//! assert!(svg.contains("run-01: heave"));
//! ```

mod bars;
mod bode;
pub mod decimate;
mod doc;
mod envelope;
mod figure;
pub mod fonts;
pub mod html;
pub mod pdf;
pub mod replay;
mod spectrum;
mod style;
mod timeseries;

use std::path::PathBuf;

pub use doc::{Block, Cell, DocTable, Document, FigureBlock, Tone};
pub use figure::{
    Axis, BarGroup, Bars, Bode, Color, DEFAULT_WIDTH_PX, Envelope, Figure, FigureFiles, HLine,
    LineStyle, MAX_SIDE_PX, Panel, Requirement, Response, Series, Size, Span, Spectrum,
    SpectrumBand, TimeSeries,
};

/// Errors of the report layer; each names the figure, table or file at fault.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A series whose x and y lengths differ.
    #[error("figure '{figure}': series '{series}' has {x_len} x values but {y_len} y values")]
    LengthMismatch {
        /// The figure's title.
        figure: String,
        /// The series' name.
        series: String,
        /// Number of abscissae (or categories).
        x_len: usize,
        /// Number of ordinates (or values).
        y_len: usize,
    },
    /// A figure size of zero or above [`MAX_SIDE_PX`].
    #[error("figure '{figure}': size {width_px}×{height_px} px is outside 1..={max} px per side", max = MAX_SIDE_PX)]
    BadSize {
        /// The figure's title.
        figure: String,
        /// Requested width.
        width_px: u32,
        /// Requested height.
        height_px: u32,
    },
    /// plotters failed to draw.
    #[error("figure '{figure}': drawing failed: {message}")]
    Draw {
        /// The figure's title.
        figure: String,
        /// What plotters said.
        message: String,
    },
    /// The PNG encoder failed.
    #[error("figure '{figure}': PNG encoding failed: {message}")]
    Png {
        /// The figure's title.
        figure: String,
        /// What the encoder said.
        message: String,
    },
    /// A table row with a different number of cells than the header.
    #[error("table '{table}': row {row} has {cells} cells but the header has {header}")]
    RowWidth {
        /// The table's caption.
        table: String,
        /// Row number, from 1.
        row: usize,
        /// Cells in that row.
        cells: usize,
        /// Cells in the header.
        header: usize,
    },
    /// An SVG figure given to the PDF could not be parsed.
    #[error("figure '{figure}': SVG does not parse: {message}")]
    Svg {
        /// The figure's caption.
        figure: String,
        /// What usvg said.
        message: String,
    },
    /// The PDF writer failed.
    #[error("PDF '{title}': {message}")]
    Pdf {
        /// The document's title.
        title: String,
        /// What krilla said.
        message: String,
    },
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
}

impl ReportError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ReportError::Io {
            path: path.into(),
            source,
        }
    }
}
