//! Filters as data: the TOML files of `filters/` that name a design (family, order, band
//! type, edges in Hz, ripple or attenuation). The sample rate comes from the data, so a
//! spec becomes a design only with `fs`. Designing is [`super::design`]'s job.
//!
//! ```
//! use seakeep::dsp::spec::FilterSpec;
//! let spec: FilterSpec = toml::from_str(r#"
//!     family = "cheby1"
//!     order = 2
//!     btype = "highpass"
//!     cutoff_hz = [0.5]
//!     ripple_db = 0.5
//! "#).unwrap();
//! assert_eq!(spec.to_iir().unwrap().order, 2);
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::DspError;
use super::design::{BandType, FamilyKind, IirSpec};

/// One filter file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterSpec {
    /// Short name (defaults to the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// What the filter is for and where its parameters come from.
    #[serde(default)]
    pub description: Option<String>,
    /// `butter`, `cheby1` or `cheby2`.
    pub family: FamilyKind,
    /// Order N (band designs have 2N poles).
    pub order: usize,
    /// Band type.
    pub btype: BandType,
    /// Critical frequencies, Hz.
    pub cutoff_hz: Vec<f64>,
    /// Pass-band ripple, dB (cheby1 only).
    #[serde(default)]
    pub ripple_db: Option<f64>,
    /// Stop-band attenuation, dB (cheby2 only).
    #[serde(default)]
    pub stopband_db: Option<f64>,
}

impl FilterSpec {
    /// Reads and checks a filter file.
    ///
    /// # Errors
    /// The file cannot be read, is not valid TOML, has an unknown key or a wrong type, or
    /// describes an invalid design: [`DspError::File`], whose message names the file.
    pub fn from_path(path: &Path) -> Result<Self, DspError> {
        let text = std::fs::read_to_string(path).map_err(|e| DspError::file(path, e))?;
        let mut spec: FilterSpec = toml::from_str(&text)
            .map_err(|e| DspError::file(path, crate::toml_error::one_line(&e, Some(&text))))?;
        if spec.name.is_none() {
            spec.name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        }
        spec.to_iir().map_err(|e| DspError::file(path, e))?;
        Ok(spec)
    }

    /// Finds `NAME.toml` in `dir` and reads it. A name is one file name (letters, digits,
    /// '.', '_', '-', not starting with '.'): `../x/evil` or `/etc/passwd` would read a
    /// file outside `dir`.
    ///
    /// # Errors
    /// A name that is not a plain file name; otherwise as [`FilterSpec::from_path`].
    pub fn by_name(dir: &Path, name: &str) -> Result<Self, DspError> {
        if !crate::ingest::trial::is_valid_id(name) {
            return Err(DspError::file(
                dir,
                format!(
                    "filter name `{name}` is not a file name in this folder (letters, digits, '.', '_' and '-', not starting with '.')"
                ),
            ));
        }
        let path: PathBuf = dir.join(format!("{name}.toml"));
        Self::from_path(&path)
    }

    /// The design request, with the family's ripple parameter checked.
    ///
    /// # Errors
    /// A missing ripple or attenuation.
    pub fn to_iir(&self) -> Result<IirSpec, DspError> {
        let family = self.family.with(self.ripple_db, self.stopband_db)?;
        Ok(IirSpec::new(
            family,
            self.order,
            self.btype,
            &self.cutoff_hz,
        ))
    }
}
