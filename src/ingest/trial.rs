//! Trial descriptions (`trials/FORMAT.md`): the TOML schema, its validation, and the
//! helpers campaign manifests share. The `[[source]]` tables are `source`'s; campaigns are
//! `campaign`'s; reading the logs a trial names is `load`'s.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::IngestError;
use super::source::SourceSpec;

/// One trial: where its logs are, how to map them onto the canonical channels, and the
/// processing choices later stages read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialSpec {
    /// Unique id, `[A-Za-z0-9._-]+`.
    pub id: String,
    /// ISO date (`2026-06-01`) or RFC 3339 date-time of the run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub date: Option<String>,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Sea and run conditions.
    #[serde(default)]
    pub conditions: Conditions,
    /// The reference point sensor positions are measured from.
    #[serde(default)]
    pub reference: Reference,
    /// The log files (`[[source]]`), at least one.
    #[serde(
        rename = "source",
        deserialize_with = "super::source::sources_by_index"
    )]
    pub sources: Vec<SourceSpec>,
    /// Choices for the dsp and motion stages.
    #[serde(default)]
    pub processing: Processing,
    /// Thresholds of the quality checks.
    #[serde(default)]
    pub quality: QualitySettings,
    /// The IMU's data-sheet error terms, for the aided INS (`processing.motion = "ins"`);
    /// absent: the INS's MEMS defaults.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<Sensors>,
    /// The file this trial was read from (set by the reader, not written in TOML).
    #[serde(skip)]
    pub file: Option<PathBuf>,
}

/// Sea and run conditions (every key optional).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Conditions {
    /// WMO sea state code, 0..=9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sea_state: Option<u8>,
    /// Significant wave height, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hs_m: Option<f64>,
    /// Peak period, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tp_s: Option<f64>,
    /// Boat speed through water, knots.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_kn: Option<f64>,
    /// Heading relative to the waves.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<WaveHeading>,
    /// Relative wave heading, deg (180 = head seas).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wave_heading_deg: Option<f64>,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
}

impl Conditions {
    /// Sea states 0..=9, a wave height and a speed >= 0, a peak period > 0, a finite
    /// heading.
    fn validate(&self, path: &Path) -> Result<(), IngestError> {
        let bad = |key: &str, v: f64, hint: &str| {
            spec_error(path, &format!("conditions.{key}"), v, "out of range", hint)
        };
        if let Some(s) = self.sea_state.filter(|s| *s > 9) {
            return Err(bad("sea_state", f64::from(s), "a WMO sea state is 0..=9"));
        }
        for (key, v, ok, hint) in [
            (
                "hs_m",
                self.hs_m,
                0.0 <= self.hs_m.unwrap_or(0.0),
                "a wave height is >= 0 m",
            ),
            (
                "tp_s",
                self.tp_s,
                0.0 < self.tp_s.unwrap_or(1.0),
                "a peak period is > 0 s",
            ),
            (
                "speed_kn",
                self.speed_kn,
                0.0 <= self.speed_kn.unwrap_or(0.0),
                "a speed is >= 0 kn",
            ),
            (
                "wave_heading_deg",
                self.wave_heading_deg,
                true,
                "a heading is a finite angle in deg",
            ),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && ok)
            {
                return Err(bad(key, v, hint));
            }
        }
        Ok(())
    }
}

/// Heading relative to the waves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[allow(missing_docs)]
pub enum WaveHeading {
    Head,
    Bow,
    Beam,
    Quartering,
    Following,
}

impl WaveHeading {
    /// The relative wave heading μ of the named heading, deg (180 head seas, 0 following;
    /// ITTC 7.5-04-01-01.1), used when a trial gives no `wave_heading_deg`.
    pub fn wave_heading_deg(self) -> f64 {
        match self {
            WaveHeading::Head => 180.0,
            WaveHeading::Bow => 135.0,
            WaveHeading::Beam => 90.0,
            WaveHeading::Quartering => 45.0,
            WaveHeading::Following => 0.0,
        }
    }
}

/// The reference point (for example the pilot's seat, where the paper's gyro sat).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Name of the point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

/// Choices that later stages read; ingest only stores and validates them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Processing {
    /// Names of the heave filters (`filters/NAME.toml`).
    #[serde(default = "default_heave_filters")]
    pub heave_filters: Vec<String>,
    /// Name of the angle filter.
    #[serde(default = "default_angle_filter")]
    pub angle_filter: String,
    /// Integration method.
    #[serde(default)]
    pub integration: Integration,
    /// Motion band: `"auto"` or `[low_hz, high_hz]`.
    #[serde(default)]
    pub band_hz: Band,
    /// Attitude (and, with RTK-class GNSS, heave) estimator.
    #[serde(default)]
    pub motion: MotionEstimator,
}

/// The estimator of roll and pitch (`[processing] motion`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MotionEstimator {
    /// The aided INS when the trial's GNSS gives an RTK-class height (there it is the
    /// better on the built-in campaign: heave and verdicts), else the complementary
    /// filter (better on the level without such a height).
    #[default]
    Auto,
    /// Complementary fusion of the accelerometer's tilt and the gyro.
    Complementary,
    /// The paper's gyro integration.
    Gyro,
    /// The aided INS (Kalman filter and smoother; GNSS-aided when the trial has GNSS).
    Ins,
}

/// The `[sensors]` table: an IMU's data-sheet error terms, SI units, every key optional
/// (absent keys take the INS's MEMS defaults).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// Accelerometer white-noise density (velocity random walk), m/s²/√Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_noise_density: Option<f64>,
    /// Accelerometer bias instability, m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_bias_instability: Option<f64>,
    /// Correlation time of the accelerometer bias, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_bias_corr_s: Option<f64>,
    /// Accelerometer turn-on bias (1σ), m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_turn_on_bias: Option<f64>,
    /// Accelerometer bias random walk, m/s²/√s (0 for none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_bias_random_walk: Option<f64>,
    /// Gyro white-noise density (angle random walk), rad/s/√Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro_noise_density: Option<f64>,
    /// Gyro bias instability, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro_bias_instability: Option<f64>,
    /// Correlation time of the gyro bias, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro_bias_corr_s: Option<f64>,
    /// Gyro turn-on bias (1σ), rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro_turn_on_bias: Option<f64>,
    /// Gyro bias (rate) random walk, rad/s/√s (0 for none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro_bias_random_walk: Option<f64>,
    /// Accelerometer axis misalignment (1σ of each small angle), rad (0 for none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_misalignment: Option<f64>,
}

/// The `[sensors]` keys that may be 0 (a data sheet without that term); the others must
/// be positive.
const SENSORS_MAY_BE_ZERO: [&str; 3] = [
    "accel_bias_random_walk",
    "gyro_bias_random_walk",
    "accel_misalignment",
];

impl Sensors {
    /// The keys with their values, for validation and merging.
    pub fn entries(&self) -> [(&'static str, Option<f64>); 11] {
        [
            ("accel_noise_density", self.accel_noise_density),
            ("accel_bias_instability", self.accel_bias_instability),
            ("accel_bias_corr_s", self.accel_bias_corr_s),
            ("accel_turn_on_bias", self.accel_turn_on_bias),
            ("accel_bias_random_walk", self.accel_bias_random_walk),
            ("gyro_noise_density", self.gyro_noise_density),
            ("gyro_bias_instability", self.gyro_bias_instability),
            ("gyro_bias_corr_s", self.gyro_bias_corr_s),
            ("gyro_turn_on_bias", self.gyro_turn_on_bias),
            ("gyro_bias_random_walk", self.gyro_bias_random_walk),
            ("accel_misalignment", self.accel_misalignment),
        ]
    }
}

fn default_heave_filters() -> Vec<String> {
    vec!["heave-highpass".into(), "heave-lowpass".into()]
}

fn default_angle_filter() -> String {
    "angle-highpass".into()
}

impl Default for Processing {
    fn default() -> Self {
        Processing {
            heave_filters: default_heave_filters(),
            angle_filter: default_angle_filter(),
            integration: Integration::default(),
            band_hz: Band::default(),
            motion: MotionEstimator::default(),
        }
    }
}

/// Integration method for heave (read by the motion stage).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integration {
    /// Frequency-domain double integration.
    #[default]
    Fft,
    /// Filter, integrate, filter, integrate (the paper's chain), zero-phase.
    Chain,
    /// The same chain with causal filters.
    ChainCausal,
}

/// Motion band.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum Band {
    /// Chosen by the motion stage from the spectrum.
    #[default]
    Auto,
    /// `[low_hz, high_hz]`.
    Range([f64; 2]),
}

#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum BandRepr {
    Name(String),
    Range([f64; 2]),
}

impl Serialize for Band {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Band::Auto => BandRepr::Name("auto".into()).serialize(s),
            Band::Range(r) => BandRepr::Range(*r).serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Band {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match BandRepr::deserialize(d).map_err(|_| {
            serde::de::Error::custom("band_hz must be \"auto\" or [low_hz, high_hz]")
        })? {
            BandRepr::Name(n) if n == "auto" => Ok(Band::Auto),
            BandRepr::Name(n) => Err(serde::de::Error::custom(format!(
                "band_hz = \"{n}\": expected \"auto\" or [low_hz, high_hz]"
            ))),
            BandRepr::Range(r) => Ok(Band::Range(r)),
        }
    }
}

/// Thresholds of the quality checks (`[quality]`, every key optional).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct QualitySettings {
    /// Largest timestamp deviation from a uniform grid, as a fraction of the sample period,
    /// under which samples are kept as they are; above it the IMU is resampled.
    pub jitter_tolerance: f64,
    /// An interval longer than this many nominal periods is a gap.
    pub gap_factor: f64,
    /// Robust z-score above which a sample is a spike.
    pub spike_z: f64,
    /// Samples in the rolling median/MAD window of the spike test (odd).
    pub spike_window: usize,
    /// Identical samples at a series' extreme that make a clipping run.
    pub clip_min_run: usize,
    /// A GPS position unchanged for this long while moving is stuck, s.
    pub stuck_min_s: f64,
    /// Speed over ground above which an unchanged position is stuck, m/s.
    pub stuck_sog_mps: f64,
}

/// Default [`QualitySettings::jitter_tolerance`]: 5 % of a period keeps a 200 Hz logger's
/// ±0.25 ms scheduling noise as it is, and resamples a logger that drifts by a sample.
pub const DEFAULT_JITTER_TOLERANCE: f64 = 0.05;
/// Default [`QualitySettings::gap_factor`] (1.5 periods: one missed sample is a gap).
pub const DEFAULT_GAP_FACTOR: f64 = 1.5;
/// Default [`QualitySettings::spike_z`]: 8 robust sigmas; Gaussian noise exceeds it with
/// probability 1e-15, so what passes is not noise.
pub const DEFAULT_SPIKE_Z: f64 = 8.0;
/// Default [`QualitySettings::spike_window`]: 15 samples, short enough to follow motion
/// (75 ms at 200 Hz against the paper's 5 Hz upper band edge).
pub const DEFAULT_SPIKE_WINDOW: usize = 15;
/// Default [`QualitySettings::clip_min_run`]: three equal samples at the extreme.
pub const DEFAULT_CLIP_MIN_RUN: usize = 3;
/// Default [`QualitySettings::stuck_min_s`].
pub const DEFAULT_STUCK_MIN_S: f64 = 2.0;
/// Default [`QualitySettings::stuck_sog_mps`] (1 m/s ≈ 2 knots, above GNSS speed noise).
pub const DEFAULT_STUCK_SOG_MPS: f64 = 1.0;

impl Default for QualitySettings {
    fn default() -> Self {
        QualitySettings {
            jitter_tolerance: DEFAULT_JITTER_TOLERANCE,
            gap_factor: DEFAULT_GAP_FACTOR,
            spike_z: DEFAULT_SPIKE_Z,
            spike_window: DEFAULT_SPIKE_WINDOW,
            clip_min_run: DEFAULT_CLIP_MIN_RUN,
            stuck_min_s: DEFAULT_STUCK_MIN_S,
            stuck_sog_mps: DEFAULT_STUCK_SOG_MPS,
        }
    }
}

pub(crate) fn read_table(path: &Path) -> Result<toml::Table, IngestError> {
    let text = std::fs::read_to_string(path).map_err(|error| IngestError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    text.parse::<toml::Table>().map_err(|e| IngestError::Toml {
        path: path.to_path_buf(),
        message: crate::toml_error::one_line(&e, Some(&text)),
    })
}

pub(crate) fn base_dir(path: &Path) -> PathBuf {
    path.parent().map(Path::to_path_buf).unwrap_or_default()
}

/// Joins every relative `source[].path` of a raw trial table onto `dir`, so that paths
/// are resolved once, against the file that wrote them.
pub(crate) fn resolve_source_paths(table: &mut toml::Table, dir: &Path) {
    if let Some(toml::Value::Array(sources)) = table.get_mut("source") {
        for source in sources {
            if let Some(toml::Value::String(p)) = source.get_mut("path") {
                let joined = dir.join(&*p);
                *p = joined.to_string_lossy().into_owned();
            }
        }
    }
}

/// Whether `id` may name a run (and its output directory): letters, digits, '.', '_' and
/// '-', not starting with '.' (".", ".." and hidden names would write into or beside the
/// campaign's directory).
pub fn is_valid_id(id: &str) -> bool {
    !id.is_empty()
        && !id.starts_with('.')
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'))
}

/// A source's error already names it (`source[1]: mcap source: ...`): the key toml adds
/// on the way out (`in `source``) says it twice.
fn source_message(message: String) -> String {
    match message.strip_suffix(" in `source`") {
        Some(m) if message.starts_with("source[") => m.to_string(),
        _ => message,
    }
}

pub(crate) fn spec_error(
    path: &Path,
    key: &str,
    value: impl std::fmt::Display,
    problem: &str,
    hint: &str,
) -> IngestError {
    IngestError::Spec {
        path: path.to_path_buf(),
        key: key.to_string(),
        value: value.to_string(),
        problem: problem.to_string(),
        hint: hint.to_string(),
    }
}

impl TrialSpec {
    /// Reads and validates a trial file; source paths are resolved against its directory.
    ///
    /// # Errors
    /// [`IngestError::Io`] when unreadable; [`IngestError::Toml`] for bad TOML, an unknown
    /// key or a wrong type (the message names the key and line); [`IngestError::Spec`] for
    /// a value that parses but is invalid (unknown unit, missing time column, ...).
    pub fn from_path(path: impl AsRef<Path>) -> Result<TrialSpec, IngestError> {
        let path = path.as_ref();
        let mut table = read_table(path)?;
        resolve_source_paths(&mut table, &base_dir(path));
        TrialSpec::from_table(table, path)
    }

    /// Deserializes and validates a raw table whose source paths are already resolved;
    /// `path` names the file in errors.
    pub(crate) fn from_table(table: toml::Table, path: &Path) -> Result<TrialSpec, IngestError> {
        let mut spec: TrialSpec =
            toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| IngestError::Toml {
                    path: path.to_path_buf(),
                    message: source_message(crate::toml_error::one_line(&e, None)),
                })?;
        spec.file = Some(path.to_path_buf());
        spec.validate(path)?;
        Ok(spec)
    }

    /// Checks the values serde cannot: ids, dates, units, per-format keys, thresholds.
    /// An id must pass [`is_valid_id`].
    ///
    /// # Errors
    /// [`IngestError::Spec`] naming the key, its value and what would be valid.
    pub fn validate(&self, path: &Path) -> Result<(), IngestError> {
        // An id names the run's output directory: it may not start with '.' (".", ".."
        // and hidden names would write into or beside the campaign's directory).
        if !is_valid_id(&self.id) {
            return Err(spec_error(
                path,
                "id",
                &self.id,
                "not a valid id",
                "use letters, digits, '.', '_' and '-', not starting with '.'",
            ));
        }
        self.conditions.validate(path)?;
        if let Some(date) = &self.date {
            let ok = chrono::NaiveDate::parse_from_str(date, "%Y-%m-%d").is_ok()
                || chrono::DateTime::parse_from_rfc3339(date).is_ok();
            if !ok {
                return Err(spec_error(
                    path,
                    "date",
                    date,
                    "not an ISO date",
                    "write 2026-06-01 or 2026-06-01T10:00:00Z",
                ));
            }
        }
        if let Some(s) = self.conditions.sea_state
            && s > 9
        {
            return Err(spec_error(
                path,
                "conditions.sea_state",
                s,
                "outside the WMO code 0..=9",
                "use the WMO sea state code",
            ));
        }
        if self.sources.is_empty() {
            return Err(spec_error(
                path,
                "source",
                "[]",
                "no source",
                "add a [[source]] table",
            ));
        }
        for (i, source) in self.sources.iter().enumerate() {
            source.validate(path, i)?;
        }
        self.quality.validate(path)?;
        for (key, value) in self.sensors.iter().flat_map(|s| s.entries()) {
            let zero_ok = SENSORS_MAY_BE_ZERO.contains(&key);
            if let Some(v) = value
                && !(v.is_finite() && (v > 0.0 || zero_ok && v == 0.0))
            {
                return Err(spec_error(
                    path,
                    &format!("sensors.{key}"),
                    v.to_string(),
                    if zero_ok {
                        "not a number >= 0"
                    } else {
                        "not a positive number"
                    },
                    "give the data sheet's value in SI units (m/s², rad/s, rad, s)",
                ));
            }
        }
        if let Band::Range([lo, hi]) = self.processing.band_hz
            && !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi)
        {
            return Err(spec_error(
                path,
                "processing.band_hz",
                format!("[{lo}, {hi}]"),
                "not a band",
                "use 0 < low < high, in Hz",
            ));
        }
        Ok(())
    }
}

impl QualitySettings {
    fn validate(&self, path: &Path) -> Result<(), IngestError> {
        let positive = [
            ("quality.jitter_tolerance", self.jitter_tolerance),
            ("quality.spike_z", self.spike_z),
            ("quality.stuck_min_s", self.stuck_min_s),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(spec_error(
                    path,
                    key,
                    v,
                    "must be positive",
                    "remove the key to use the default",
                ));
            }
        }
        if !(self.gap_factor.is_finite() && self.gap_factor > 1.0) {
            return Err(spec_error(
                path,
                "quality.gap_factor",
                self.gap_factor,
                "must exceed 1",
                "1.5 flags one missed sample",
            ));
        }
        if !(self.stuck_sog_mps.is_finite() && self.stuck_sog_mps >= 0.0) {
            return Err(spec_error(
                path,
                "quality.stuck_sog_mps",
                self.stuck_sog_mps,
                "must be >= 0",
                "remove the key to use the default",
            ));
        }
        if self.spike_window < 5 || self.spike_window.is_multiple_of(2) {
            return Err(spec_error(
                path,
                "quality.spike_window",
                self.spike_window,
                "must be odd and >= 5",
                "15 samples is the default",
            ));
        }
        if self.clip_min_run < 2 {
            return Err(spec_error(
                path,
                "quality.clip_min_run",
                self.clip_min_run,
                "must be >= 2",
                "3 is the default",
            ));
        }
        Ok(())
    }
}
