//! Signal processing: filter design, filtering, frequency response, integration and
//! spectra, with the semantics of scipy.signal. Reading logs is `ingest`'s job;
//! deciding which filter and integrator a trial uses is `motion`'s.
//!
//! - [`design`]: Butterworth and Chebyshev I/II, digital and analog, as zeros/poles/gain
//!   and second-order sections.
//! - [`sos`]: causal filtering with state, `sosfilt_zi`, zero-phase `sosfiltfilt`.
//! - [`response`]: complex response, magnitude, phase, group delay.
//! - [`integrate`]: trapezoid, detrend, the paper's chain, the FFT band integrator.
//! - [`spectral`]: Welch PSD and dominant frequency.
//! - [`spec`]: filter files (`filters/*.toml`).
//!
//! No maintained crate designs Chebyshev filters or matches `sosfiltfilt` (see
//! `../shared/spec/dependencies.md`), so design and filtering are written here and tested
//! against scipy's golden vectors in `tests/golden/`; the FFTs are rustfft's.
//!
//! ```
//! use seakeep::dsp::{design::{cheby1, BandType}, sos::sosfiltfilt};
//! let sos = cheby1(2, 0.5, &[0.5, 5.0], BandType::Bandpass, 200.0).unwrap();
//! let x: Vec<f64> = (0..2000).map(|i| (i as f64 * 0.1).sin()).collect();
//! let y = sosfiltfilt(&sos, &x).unwrap();
//! assert_eq!(y.len(), x.len());
//! ```

pub mod design;
pub mod integrate;
pub mod response;
pub mod sos;
mod sos_block;
pub mod spec;
pub mod spectral;

pub use design::{BandType, Family, FamilyKind, IirSpec, Zpk, butter, cheby1, cheby2};
pub use integrate::{FftIntegrator, Phase, cumulative_trapezoid, integrate_chain};
pub use sos::{Sos, SosFilter, sosfilt, sosfilt_zi, sosfiltfilt};
pub use spectral::{Psd, dominant_frequency, welch};

/// Errors of the DSP layer: the message names the parameter, its value and the valid range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DspError {
    /// A parameter or signal is outside what the operation accepts.
    #[error("{0}")]
    Invalid(String),
    /// A filter file cannot be read, or does not describe a valid filter.
    #[error("{}: {message}", path.display())]
    File {
        /// The file (or, for a bad filter name, the folder).
        path: std::path::PathBuf,
        /// What is wrong: the operating system's error, the TOML error with its line, or
        /// the invalid design.
        message: String,
    },
}

impl DspError {
    pub(crate) fn invalid(msg: impl Into<String>) -> Self {
        DspError::Invalid(msg.into())
    }

    /// A [`DspError::File`] of `path`.
    pub(crate) fn file(path: &std::path::Path, message: impl ToString) -> Self {
        DspError::File {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}
