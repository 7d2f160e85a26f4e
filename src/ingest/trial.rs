//! Trial descriptions (`trials/FORMAT.md`): the TOML schema, its validation, and the
//! helpers campaign manifests share. Campaigns are `campaign`'s; reading the logs a trial
//! names is `load`'s.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::IngestError;
use super::units::{Frame, Quantity, Unit};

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
    #[serde(rename = "source")]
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

/// Log format of a source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Delimited text.
    Csv,
    /// MCAP container (ROS 2 CDR or JSON messages).
    Mcap,
    /// NMEA 0183 text log.
    Nmea,
}

impl Format {
    /// `"csv"`, `"mcap"` or `"nmea"`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Mcap => "mcap",
            Format::Nmea => "nmea",
        }
    }
}

/// One log file of a trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceSpec {
    /// The file; relative paths are resolved against the file that names them.
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
    /// Axes of its vectors and angles (default FLU).
    #[serde(default)]
    pub frame: Frame,
    /// Sensor position from the reference point, FLU body axes, m.
    #[serde(default)]
    pub position_m: [f64; 3],
    /// CSV: one-character delimiter (default `,`; `\t` for tabs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delimiter: Option<String>,
    /// CSV: whether the first line is a header (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<bool>,
    /// CSV without a time column: uniform sample rate, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
    /// Where the time of each record comes from (MCAP also accepts the shorthand
    /// `time = "header"` or `time = "log"` for `[source.time] stamp = ...`).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "time_spec_or_stamp"
    )]
    pub time: Option<TimeSpec>,
    /// Seconds added to this source's times, to bring it onto the time base of the others.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_offset_s: Option<f64>,
    /// MCAP: the topic to read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub topic: Option<String>,
    /// Canonical channel → column (CSV) or field (MCAP JSON) and unit.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub channels: BTreeMap<String, ChannelSpec>,
}

/// Where a source's time comes from.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// CSV: the time column.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    /// CSV, or an MCAP JSON numeric time field: unit of the time values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<TimeUnit>,
    /// MCAP: header stamps (default) or the log time of each message.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stamp: Option<Stamp>,
    /// MCAP JSON: dotted path of the stamp (default `header.stamp`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
}

/// A `[source.time]` table, or the MCAP shorthand `time = "header"` / `time = "log"`.
fn time_spec_or_stamp<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<TimeSpec>, D::Error> {
    struct Visitor;
    impl<'de> serde::de::Visitor<'de> for Visitor {
        type Value = TimeSpec;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table { column, unit, stamp, field } or \"header\" or \"log\"")
        }
        fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<TimeSpec, E> {
            let stamp = match s {
                "header" => Stamp::Header,
                "log" => Stamp::Log,
                _ => return Err(E::invalid_value(serde::de::Unexpected::Str(s), &self)),
            };
            Ok(TimeSpec {
                stamp: Some(stamp),
                ..TimeSpec::default()
            })
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<TimeSpec, A::Error> {
            TimeSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }
    d.deserialize_any(Visitor).map(Some)
}

/// Unit of a time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TimeUnit {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    Us,
    /// Nanoseconds.
    Ns,
    /// ISO 8601 / RFC 3339 timestamps (`2026-06-01T10:00:00.005Z`; no zone means UTC).
    Iso8601,
}

impl TimeUnit {
    /// Seconds per unit (`None` for ISO timestamps).
    pub fn seconds(self) -> Option<f64> {
        match self {
            TimeUnit::S => Some(1.0),
            TimeUnit::Ms => Some(1e-3),
            TimeUnit::Us => Some(1e-6),
            TimeUnit::Ns => Some(1e-9),
            TimeUnit::Iso8601 => None,
        }
    }
}

/// MCAP time source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stamp {
    /// `header.stamp` of each message (falls back to log time, with a warning, when absent).
    Header,
    /// The MCAP log time of each message.
    Log,
}

/// Where a canonical channel is in a source, and its unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// CSV column name (`column_N`, 1-based, without a header).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    /// MCAP JSON: dotted path of the field (`linear_acceleration.x`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// Unit of the values (see `trials/FORMAT.md`).
    pub unit: String,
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
    /// Complementary fusion of the accelerometer's tilt and the gyro.
    #[default]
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
}

impl Sensors {
    /// The keys with their values, for validation and merging.
    pub fn entries(&self) -> [(&'static str, Option<f64>); 7] {
        [
            ("accel_noise_density", self.accel_noise_density),
            ("accel_bias_instability", self.accel_bias_instability),
            ("accel_bias_corr_s", self.accel_bias_corr_s),
            ("gyro_noise_density", self.gyro_noise_density),
            ("gyro_bias_instability", self.gyro_bias_instability),
            ("gyro_bias_corr_s", self.gyro_bias_corr_s),
            ("gyro_turn_on_bias", self.gyro_turn_on_bias),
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
        message: crate::error::toml_message(&e, Some(&text)),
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
                    message: crate::error::toml_message(&e, None),
                })?;
        spec.file = Some(path.to_path_buf());
        spec.validate(path)?;
        Ok(spec)
    }

    /// Checks the values serde cannot: ids, dates, units, per-format keys, thresholds.
    ///
    /// # Errors
    /// [`IngestError::Spec`] naming the key, its value and what would be valid.
    pub fn validate(&self, path: &Path) -> Result<(), IngestError> {
        // An id names the run's output directory: it may not start with '.' (".", ".."
        // and hidden names would write into or beside the campaign's directory).
        let id_ok = !self.id.is_empty()
            && !self.id.starts_with('.')
            && self
                .id
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
        if !id_ok {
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
            if let Some(v) = value
                && !(v.is_finite() && v > 0.0)
            {
                return Err(spec_error(
                    path,
                    &format!("sensors.{key}"),
                    v.to_string(),
                    "not a positive number",
                    "give the data sheet's value in SI units (m/s², rad/s, s)",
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

impl SourceSpec {
    /// The delimiter byte of a CSV source (default `,`).
    pub fn delimiter_byte(&self) -> u8 {
        match self.delimiter.as_deref() {
            None => b',',
            Some("\\t") => b'\t',
            Some(d) => d.as_bytes().first().copied().unwrap_or(b','),
        }
    }

    fn validate(&self, path: &Path, i: usize) -> Result<(), IngestError> {
        let key = |k: &str| format!("source[{i}].{k}");
        let not_for = |k: &str, present: bool| -> Result<(), IngestError> {
            if present {
                let fmt = self.format.name();
                return Err(spec_error(
                    path,
                    &key(k),
                    "(set)",
                    &format!("not a key of a {fmt} source"),
                    "see trials/FORMAT.md for the keys of each format",
                ));
            }
            Ok(())
        };
        if self.position_m.iter().any(|v| !v.is_finite()) {
            return Err(spec_error(
                path,
                &key("position_m"),
                format!("{:?}", self.position_m),
                "not finite",
                "metres from the reference point, FLU",
            ));
        }
        if let Some(off) = self.time_offset_s
            && !off.is_finite()
        {
            return Err(spec_error(
                path,
                &key("time_offset_s"),
                off,
                "not finite",
                "seconds",
            ));
        }
        let time = self.time.clone().unwrap_or_default();
        match self.format {
            Format::Csv => {
                not_for("topic", self.topic.is_some())?;
                not_for("time.stamp", time.stamp.is_some())?;
                not_for("time.field", time.field.is_some())?;
                if let Some(d) = &self.delimiter
                    && d != "\\t"
                    && d.len() != 1
                {
                    return Err(spec_error(
                        path,
                        &key("delimiter"),
                        d,
                        "not one ASCII character",
                        "write \",\", \";\", \"\\t\" or \" \"",
                    ));
                }
                match (&self.time, self.rate_hz) {
                    (Some(_), Some(_)) => {
                        return Err(spec_error(
                            path,
                            &key("rate_hz"),
                            "(set)",
                            "both a time column and rate_hz",
                            "keep one: [source.time] or rate_hz",
                        ));
                    }
                    (None, None) => {
                        return Err(spec_error(
                            path,
                            &key("time"),
                            "(missing)",
                            "no time column and no rate_hz",
                            "add [source.time] column/unit, or rate_hz",
                        ));
                    }
                    (None, Some(r)) if !(r.is_finite() && r > 0.0) => {
                        return Err(spec_error(
                            path,
                            &key("rate_hz"),
                            r,
                            "must be positive",
                            "samples per second",
                        ));
                    }
                    _ => {}
                }
                if self.time.is_some() {
                    if time.column.is_none() {
                        return Err(spec_error(
                            path,
                            &key("time.column"),
                            "(missing)",
                            "no time column named",
                            "name the column holding time",
                        ));
                    }
                    if time.unit.is_none() {
                        return Err(spec_error(
                            path,
                            &key("time.unit"),
                            "(missing)",
                            "no time unit",
                            "one of s, ms, us, ns, iso8601",
                        ));
                    }
                }
                if self.channels.is_empty() {
                    return Err(spec_error(
                        path,
                        &key("channels"),
                        "{}",
                        "no channel mapped",
                        "map canonical channels to columns in [source.channels]",
                    ));
                }
            }
            Format::Mcap => {
                not_for("delimiter", self.delimiter.is_some())?;
                not_for("header", self.header.is_some())?;
                not_for("rate_hz", self.rate_hz.is_some())?;
                not_for("time.column", time.column.is_some())?;
                if self.topic.as_deref().is_none_or(str::is_empty) {
                    return Err(spec_error(
                        path,
                        &key("topic"),
                        "(missing)",
                        "no topic",
                        "name the topic; `seakeep inspect FILE` lists them",
                    ));
                }
            }
            Format::Nmea => {
                for (k, present) in [
                    ("delimiter", self.delimiter.is_some()),
                    ("header", self.header.is_some()),
                    ("rate_hz", self.rate_hz.is_some()),
                    ("time", self.time.is_some()),
                    ("topic", self.topic.is_some()),
                    ("channels", !self.channels.is_empty()),
                ] {
                    not_for(k, present)?;
                }
            }
        }
        for (name, ch) in &self.channels {
            let ck = key(&format!("channels.{name}"));
            let Some(quantity) = Quantity::of_channel(name) else {
                return Err(spec_error(
                    path,
                    &ck,
                    name,
                    "not a canonical channel",
                    "accel_x..z, gyro_x..z, roll, pitch, yaw, lat, lon, sog, cog, heave, alt, vel_e, vel_n, vel_u, alt_std, vel_std, gps_fix",
                ));
            };
            let Some(unit) = Unit::parse(&ch.unit) else {
                return Err(spec_error(
                    path,
                    &format!("{ck}.unit"),
                    &ch.unit,
                    "unknown unit",
                    quantity.accepted(),
                ));
            };
            if unit.factor_to_canonical(quantity).is_none() {
                return Err(spec_error(
                    path,
                    &format!("{ck}.unit"),
                    &ch.unit,
                    "does not measure this channel",
                    quantity.accepted(),
                ));
            }
            match self.format {
                Format::Csv if ch.column.is_none() || ch.field.is_some() => {
                    return Err(spec_error(
                        path,
                        &ck,
                        "(field)",
                        "a CSV channel needs `column` (and no `field`)",
                        "write { column = \"ax\", unit = \"g\" }",
                    ));
                }
                Format::Mcap if ch.field.is_none() || ch.column.is_some() => {
                    return Err(spec_error(
                        path,
                        &ck,
                        "(column)",
                        "an MCAP channel needs `field` (and no `column`)",
                        "write { field = \"linear_acceleration.x\", unit = \"m/s^2\" }",
                    ));
                }
                _ => {}
            }
        }
        Ok(())
    }
}
