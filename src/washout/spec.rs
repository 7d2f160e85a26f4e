//! Washout specs as data: the TOML files `filters/washout-*.toml` that set the classical
//! washout's scale, limiter, high-pass and low-pass designs, tilt-rate limit, the rider's
//! head, the fidelity band and the fitting search. Reading and checking only; the cueing
//! is [`super::cueing`]'s job.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::WashoutError;
use crate::dsp::design::{BandType, Family, FamilyKind, IirSpec};

/// One washout file. Every key is required except `name` and `description`; unknown keys
/// are errors naming the key and the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WashoutSpec {
    /// Short name (defaults to the file stem).
    #[serde(default)]
    pub name: Option<String>,
    /// What the spec is for and which values are assumptions.
    #[serde(default)]
    pub description: Option<String>,
    /// Cue scale `k` applied to every channel's input (1 = full motion), in (0, 1]; with
    /// the two cut-offs, what [`super::run_spec`] uses and [`super::analyse`]'s search replaces.
    pub scale: f64,
    /// The rider's head in the cabin frame {M}, from the universal-joint centre P, m.
    pub head_position_m: [f64; 3],
    /// The heave (translational) channel.
    pub heave: HeaveSpec,
    /// The roll and pitch (rotational) channels.
    pub rotation: ChannelSpec,
    /// Tilt coordination of the low-frequency surge and sway acceleration.
    pub tilt: TiltSpec,
    /// How cue fidelity is measured.
    pub fidelity: FidelitySpec,
    /// The fitting search of [`super::fit`].
    pub fit: FitSpec,
}

/// A high-pass washout filter: a design of the DSP layer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// `butter` or `cheby1` (a washout needs zeros at DC, which `cheby2` lacks).
    pub family: FamilyKind,
    /// Filter order.
    pub order: usize,
    /// Cut-off frequency, Hz.
    pub cutoff_hz: f64,
    /// Pass-band ripple, dB (cheby1 only).
    #[serde(default)]
    pub ripple_db: Option<f64>,
}

/// The heave channel: a high-pass on the scaled, limited acceleration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeaveSpec {
    /// `butter` or `cheby1`.
    pub family: FamilyKind,
    /// Filter order, at least 2 (the position is the acceleration integrated twice).
    pub order: usize,
    /// Cut-off frequency, Hz.
    pub cutoff_hz: f64,
    /// Pass-band ripple, dB (cheby1 only).
    #[serde(default)]
    pub ripple_db: Option<f64>,
    /// The scaled acceleration is clamped to `±limit_mps2` before the high-pass, m/s².
    pub limit_mps2: f64,
}

/// Tilt coordination: surge/sway acceleration low-passed, turned into a tilt of the cabin
/// whose gravity component gives the same specific force, rate limited below perception.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TiltSpec {
    /// Low-pass family, `butter` or `cheby1`.
    pub family: FamilyKind,
    /// Low-pass order.
    pub order: usize,
    /// Low-pass cut-off, Hz.
    pub cutoff_hz: f64,
    /// Pass-band ripple, dB (cheby1 only).
    #[serde(default)]
    pub ripple_db: Option<f64>,
    /// Largest tilt rate, deg/s (below the rider's rotation threshold).
    pub rate_limit_deg_s: f64,
    /// Largest tilt angle, deg.
    pub max_angle_deg: f64,
    /// Gain of the tracker that pulls the rate-limited tilt back onto its target, 1/s.
    pub tracking_gain_per_s: f64,
}

/// The perception band in which cues are compared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FidelitySpec {
    /// `[low, high]`, Hz: a Butterworth band-pass (order 2, zero phase) of both cues.
    pub band_hz: [f64; 2],
}

/// The fitting search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSpec {
    /// Fraction of each limit's range kept free (e.g. 0.05: 5 % of the stroke range at
    /// each end, 95 % of the velocity limit).
    pub margin: f64,
    /// Heave high-pass cut-offs tried, Hz.
    pub heave_cutoff_grid_hz: Vec<f64>,
    /// Roll/pitch high-pass cut-offs tried, Hz.
    pub rotation_cutoff_grid_hz: Vec<f64>,
    /// Smallest scale tried; below it the trial is reported as not fitting.
    pub scale_min: f64,
    /// The scale is bisected to this absolute resolution.
    pub scale_tol: f64,
    /// Optional rate, Hz, at which the grid is searched: a run sampled faster is decimated
    /// (every k-th sample, `k = floor(fs / search_rate_hz)`) for the search, and the
    /// choice is then checked at the full rate (the scale lowered if needed). Unset: the
    /// search runs at the full rate.
    #[serde(default)]
    pub search_rate_hz: Option<f64>,
}

impl WashoutSpec {
    /// Reads and checks a washout file.
    ///
    /// # Errors
    /// [`WashoutError::Io`]; [`WashoutError::SpecParse`] for a missing, unknown or mistyped
    /// key; [`WashoutError::Spec`] naming the key and value that are invalid.
    pub fn from_path(path: &Path) -> Result<Self, WashoutError> {
        let text = std::fs::read_to_string(path).map_err(|source| WashoutError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut spec = Self::from_toml_str(&text, path)?;
        if spec.name.is_none() {
            spec.name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        }
        Ok(spec)
    }

    /// Parses and checks a washout file's text; `path` only names it in errors.
    ///
    /// # Errors
    /// As [`WashoutSpec::from_path`], I/O excepted.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, WashoutError> {
        let spec: WashoutSpec = toml::from_str(text).map_err(|e| WashoutError::SpecParse {
            path: path.to_path_buf(),
            message: crate::toml_error::one_line(&e, Some(text)),
        })?;
        spec.validate(path)?;
        Ok(spec)
    }

    /// Checks every value; `path` names the file in errors.
    ///
    /// # Errors
    /// [`WashoutError::Spec`] naming the first invalid key.
    pub fn validate(&self, path: &Path) -> Result<(), WashoutError> {
        let bad = |key: &str, value: String, hint: &str| WashoutError::Spec {
            path: PathBuf::from(path),
            key: key.to_string(),
            value,
            hint: hint.to_string(),
        };
        let positive = |key: &str, x: f64, hint: &str| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(bad(key, x.to_string(), hint))
            }
        };
        if !(self.scale > 0.0 && self.scale <= 1.0) {
            return Err(bad("scale", self.scale.to_string(), "must be in (0, 1]"));
        }
        if let Some(x) = self.head_position_m.iter().find(|x| !x.is_finite()) {
            return Err(bad("head_position_m", x.to_string(), "must be finite, m"));
        }
        self.heave_design(self.heave.cutoff_hz)
            .map_err(|e| bad("heave", self.heave.family.to_string(), &e))?;
        if self.heave.order < 2 {
            return Err(bad(
                "heave.order",
                self.heave.order.to_string(),
                "the heave high-pass needs order >= 2 (its output is integrated twice to a position)",
            ));
        }
        positive(
            "heave.limit_mps2",
            self.heave.limit_mps2,
            "must be a positive acceleration, m/s^2",
        )?;
        self.rotation_design(self.rotation.cutoff_hz)
            .map_err(|e| bad("rotation", self.rotation.family.to_string(), &e))?;
        self.tilt_design()
            .map_err(|e| bad("tilt", self.tilt.family.to_string(), &e))?;
        let t = &self.tilt;
        positive(
            "tilt.rate_limit_deg_s",
            t.rate_limit_deg_s,
            "must be > 0, deg/s",
        )?;
        if !(t.max_angle_deg > 0.0 && t.max_angle_deg < 90.0) {
            return Err(bad(
                "tilt.max_angle_deg",
                t.max_angle_deg.to_string(),
                "must be in (0, 90) deg",
            ));
        }
        positive(
            "tilt.tracking_gain_per_s",
            t.tracking_gain_per_s,
            "must be > 0, 1/s",
        )?;
        let [lo, hi] = self.fidelity.band_hz;
        if !(lo > 0.0 && hi > lo && hi.is_finite()) {
            return Err(bad(
                "fidelity.band_hz",
                format!("[{lo}, {hi}]"),
                "must be two increasing positive frequencies, Hz",
            ));
        }
        self.fit.validate(&bad)
    }

    /// The heave high-pass with cut-off `cutoff_hz`.
    pub(crate) fn heave_design(&self, cutoff_hz: f64) -> Result<IirSpec, String> {
        let h = &self.heave;
        washout_design(
            h.family,
            h.order,
            cutoff_hz,
            h.ripple_db,
            BandType::Highpass,
        )
    }

    /// The roll/pitch high-pass with cut-off `cutoff_hz`.
    pub(crate) fn rotation_design(&self, cutoff_hz: f64) -> Result<IirSpec, String> {
        let r = &self.rotation;
        washout_design(
            r.family,
            r.order,
            cutoff_hz,
            r.ripple_db,
            BandType::Highpass,
        )
    }

    /// The tilt-coordination low-pass.
    pub(crate) fn tilt_design(&self) -> Result<IirSpec, String> {
        let t = &self.tilt;
        washout_design(
            t.family,
            t.order,
            t.cutoff_hz,
            t.ripple_db,
            BandType::Lowpass,
        )
    }
}

impl FitSpec {
    fn validate(
        &self,
        bad: &impl Fn(&str, String, &str) -> WashoutError,
    ) -> Result<(), WashoutError> {
        if !(self.margin >= 0.0 && self.margin < 0.5) {
            return Err(bad(
                "fit.margin",
                self.margin.to_string(),
                "must be in [0, 0.5): the fraction of each limit's range kept free",
            ));
        }
        for (key, grid) in [
            ("fit.heave_cutoff_grid_hz", &self.heave_cutoff_grid_hz),
            ("fit.rotation_cutoff_grid_hz", &self.rotation_cutoff_grid_hz),
        ] {
            if grid.is_empty() || grid.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
                return Err(bad(
                    key,
                    format!("{grid:?}"),
                    "must list at least one positive cut-off, Hz",
                ));
            }
        }
        if !(self.scale_min > 0.0 && self.scale_min <= 1.0) {
            return Err(bad(
                "fit.scale_min",
                self.scale_min.to_string(),
                "must be in (0, 1]",
            ));
        }
        if !(self.scale_tol > 0.0 && self.scale_tol < 0.5) {
            return Err(bad(
                "fit.scale_tol",
                self.scale_tol.to_string(),
                "must be in (0, 0.5)",
            ));
        }
        if let Some(r) = self.search_rate_hz
            && !(r.is_finite() && r > 0.0)
        {
            return Err(bad(
                "fit.search_rate_hz",
                r.to_string(),
                "must be a positive rate, Hz",
            ));
        }
        Ok(())
    }
}

/// A washout design of the DSP layer; `cheby2` is refused because it has no zeros at DC
/// (a high-pass) or a non-zero gain at Nyquist (a low-pass), which a washout cannot use.
fn washout_design(
    kind: FamilyKind,
    order: usize,
    cutoff_hz: f64,
    ripple_db: Option<f64>,
    btype: BandType,
) -> Result<IirSpec, String> {
    if kind == FamilyKind::Cheby2 {
        return Err("a washout filter must be butter or cheby1".into());
    }
    let family = kind.with(ripple_db, None).map_err(|e| e.to_string())?;
    if family == Family::Butter && ripple_db.is_some() {
        return Err("ripple_db is only for cheby1".into());
    }
    let spec = IirSpec::new(family, order, btype, &[cutoff_hz]);
    spec.analog_zpk().map_err(|e| e.to_string())?;
    Ok(spec)
}
