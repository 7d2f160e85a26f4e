//! Signal processing: filter design, filtering, frequency response, integration and
//! spectra, with the semantics of scipy.signal. Reading logs is `ingest`'s job;
//! deciding which filter a trial uses is `motion`'s.

/// Errors of the DSP layer.
#[derive(Debug, thiserror::Error)]
pub enum DspError {
    /// A parameter is out of its valid range.
    #[error("{0}")]
    Invalid(String),
}
