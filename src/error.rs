//! The library's error type. Each layer has its own typed error (for example
//! [`crate::dsp::DspError`]); this enum gathers them for callers that span layers,
//! and adds the file context that only the caller knows.

use std::path::PathBuf;

/// Any error the library returns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A filter design, filtering, integration or spectrum error.
    #[error(transparent)]
    Dsp(#[from] crate::dsp::DspError),
    /// A motion reconstruction error.
    #[error(transparent)]
    Motion(#[from] crate::motion::MotionError),
    /// A platform file, pose, trajectory or platform mechanics error.
    #[error(transparent)]
    Platform(#[from] crate::platform::PlatformError),
    /// A synthetic-campaign parameter or output error.
    #[error(transparent)]
    Synth(#[from] crate::synth::SynthError),
    /// A washout spec, cueing or fitting error.
    #[error(transparent)]
    Washout(#[from] crate::washout::WashoutError),
    /// A figure, PDF or HTML report error.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A file was read but its content is not valid (a spec, a table, a log).
    #[error("{path}: {message}")]
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the key, column or row.
        message: String,
    },
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// An [`Error::Input`] for `path`.
    pub fn input(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Input {
            path: path.into(),
            message: message.into(),
        }
    }
}
