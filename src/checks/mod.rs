//! Checks: statistics of the reconstructed motion ([`stats`]) and requirement sets with
//! their verdicts ([`requirements`]). Reconstructing the motion is `motion`'s job; sizing
//! the platform is `platform`'s.
//!
//! ```
//! use seakeep::checks::requirements::RequirementSet;
//! let t = [0.0, 0.1, 0.2];
//! let roll = [0.0, 0.1, 0.3]; // rad; 0.3 rad = 17.2° > 15°
//! let zero = [0.0; 3];
//! let r = RequirementSet::paper()
//!     .check(&t, |c| Some(if c == "roll" { &roll[..] } else { &zero[..] }))
//!     .unwrap();
//! assert!(!r[0].pass && r[1].pass && r[2].pass);
//! ```

pub mod requirements;
pub mod stats;

use std::path::{Path, PathBuf};

pub use requirements::{ChannelValidity, CheckResult, RequirementSet, Status};
pub use stats::{ChannelStats, ImpactStats, channel_stats, impact_stats};

/// Errors of the checks layer: a requirement file that cannot be read or is not valid,
/// naming the file (checking a motion against a set reports its problems as text).
#[derive(Debug, thiserror::Error)]
pub enum ChecksError {
    /// A requirement file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A requirement file is not valid TOML or not a valid set.
    #[error("{}: {message}", path.display())]
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the line, the limit or the key.
        message: String,
    },
}

impl ChecksError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        ChecksError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn input(path: &Path, message: impl Into<String>) -> Self {
        ChecksError::Input {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}
