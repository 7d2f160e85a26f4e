//! A trial's `[[source]]` tables (`trials/FORMAT.md`): one type per log format, tagged by
//! `format`, so that a key of another format (a `delimiter` on an MCAP source) is refused
//! by serde as an unknown field, naming the source, the key and the keys that would do.
//! What serde cannot check (units, canonical channel names, a time base) is `validate`'s.
//! The trial around the sources is `trial`'s; reading the logs is the readers'.
//!
//! ```
//! use seakeep::ingest::SourceSpec;
//! let toml = "path = \"gps.nmea\"\nformat = \"nmea\"\ndelimiter = \",\"\n";
//! let err = toml::from_str::<SourceSpec>(toml).unwrap_err().to_string();
//! assert!(err.contains("nmea source: unknown field `delimiter`"), "{err}");
//! let nmea: SourceSpec = toml::from_str("path = \"gps.nmea\"\nformat = \"nmea\"\n").unwrap();
//! assert_eq!(nmea.format(), seakeep::ingest::Format::Nmea);
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::IngestError;
use super::trial::spec_error;
use super::units::{Frame, Quantity, Unit};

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

/// One log file of a trial, by its `format`. Every format has a `path`, a `frame`, a
/// `position_m` and a `time_offset_s` (see the accessors); the other keys are its own.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "format", rename_all = "lowercase")]
pub enum SourceSpec {
    /// `format = "csv"`.
    Csv(CsvSource),
    /// `format = "mcap"`.
    Mcap(McapSource),
    /// `format = "nmea"`.
    Nmea(NmeaSource),
}

/// A CSV source: delimited text, a time column or a declared rate, mapped columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvSource {
    /// The file; relative paths are resolved against the file that names them.
    pub path: PathBuf,
    /// Axes of its vectors and angles (default FLU).
    #[serde(default)]
    pub frame: Frame,
    /// Sensor position from the reference point, FLU body axes, m.
    #[serde(default)]
    pub position_m: [f64; 3],
    /// Seconds added to this source's times, to bring it onto the time base of the others.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_offset_s: Option<f64>,
    /// One-character delimiter (default `,`; `\t` for tabs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delimiter: Option<String>,
    /// Whether the first line is a header (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub header: Option<bool>,
    /// Without a time column: uniform sample rate, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_hz: Option<f64>,
    /// The time column (`[source.time]`), unless `rate_hz` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<CsvTime>,
    /// Canonical channel → column and unit.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub channels: BTreeMap<String, CsvChannel>,
}

/// The time column of a CSV source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvTime {
    /// The column.
    pub column: String,
    /// Unit of its values.
    pub unit: TimeUnit,
}

/// Where a canonical channel is in a CSV source, and its unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsvChannel {
    /// Column name (`column_N`, 1-based, without a header).
    pub column: String,
    /// Unit of the values (see `trials/FORMAT.md`).
    pub unit: String,
}

/// An MCAP source: one topic, decoded by its schema or by mapped JSON fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct McapSource {
    /// The file; relative paths are resolved against the file that names them.
    pub path: PathBuf,
    /// Axes of its vectors and angles (default FLU).
    #[serde(default)]
    pub frame: Frame,
    /// Sensor position from the reference point, FLU body axes, m.
    #[serde(default)]
    pub position_m: [f64; 3],
    /// Seconds added to this source's times, to bring it onto the time base of the others.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_offset_s: Option<f64>,
    /// The topic to read (required: `validate` refuses an empty one with a hint).
    #[serde(default)]
    pub topic: String,
    /// Where the time of each message comes from (also the shorthand `time = "header"` or
    /// `time = "log"` for `[source.time] stamp = ...`).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "mcap_time_or_stamp"
    )]
    pub time: Option<McapTime>,
    /// Canonical channel → field and unit (needed for JSON messages).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub channels: BTreeMap<String, McapChannel>,
}

/// Where the time of an MCAP source's messages comes from.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct McapTime {
    /// Header stamps (default) or the log time of each message.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stamp: Option<Stamp>,
    /// JSON: dotted path of the stamp (default `header.stamp`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// JSON: unit of a numeric stamp.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<TimeUnit>,
}

/// Where a canonical channel is in an MCAP topic's messages, and its unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct McapChannel {
    /// Dotted path of the field (`linear_acceleration.x`).
    pub field: String,
    /// Unit of the values (see `trials/FORMAT.md`).
    pub unit: String,
}

/// An NMEA 0183 log: its sentences give the channels and the times, nothing is mapped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NmeaSource {
    /// The file; relative paths are resolved against the file that names them.
    pub path: PathBuf,
    /// Axes of its vectors and angles (default FLU).
    #[serde(default)]
    pub frame: Frame,
    /// Sensor position from the reference point, FLU body axes, m.
    #[serde(default)]
    pub position_m: [f64; 3],
    /// Seconds added to this source's times, to bring it onto the time base of the others.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_offset_s: Option<f64>,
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

/// A `[source.time]` table, or the MCAP shorthand `time = "header"` / `time = "log"`.
fn mcap_time_or_stamp<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<McapTime>, D::Error> {
    struct Visitor;
    impl<'de> serde::de::Visitor<'de> for Visitor {
        type Value = McapTime;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a table { stamp, field, unit } or \"header\" or \"log\"")
        }
        fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<McapTime, E> {
            let stamp = match s {
                "header" => Stamp::Header,
                "log" => Stamp::Log,
                _ => return Err(E::invalid_value(serde::de::Unexpected::Str(s), &self)),
            };
            Ok(McapTime {
                stamp: Some(stamp),
                ..McapTime::default()
            })
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<McapTime, A::Error> {
            McapTime::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }
    d.deserialize_any(Visitor).map(Some)
}

/// Reads the `format` tag, then the rest of the table as that format's source. Written by
/// hand rather than derived with `#[serde(tag)]`: the derived form buffers the table and
/// so loses the key of a wrong type (`expected f64` without `rate_hz`); this keeps it and
/// names the format in every message.
impl<'de> Deserialize<'de> for SourceSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let mut table = toml::Table::deserialize(d)?;
        let format = table
            .remove("format")
            .ok_or_else(|| D::Error::missing_field("format"))?;
        let format = Format::deserialize(format)
            .map_err(|e| D::Error::custom(crate::toml_error::one_line(&e, None)))?;
        let rest = toml::Value::Table(table);
        let spec = match format {
            Format::Csv => rest.try_into().map(SourceSpec::Csv),
            Format::Mcap => rest.try_into().map(SourceSpec::Mcap),
            Format::Nmea => rest.try_into().map(SourceSpec::Nmea),
        };
        spec.map_err(|e: toml::de::Error| {
            let message = crate::toml_error::one_line(&e, None);
            D::Error::custom(format!("{} source: {message}", format.name()))
        })
    }
}

/// `[[source]]` as a list whose errors name the source's index (`source[1]`).
pub(crate) fn sources_by_index<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Vec<SourceSpec>, D::Error> {
    struct Visitor;
    impl<'de> serde::de::Visitor<'de> for Visitor {
        type Value = Vec<SourceSpec>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a list of [[source]] tables")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> Result<Vec<SourceSpec>, A::Error> {
            let mut sources = Vec::new();
            loop {
                let i = sources.len();
                match seq.next_element::<SourceSpec>() {
                    Ok(Some(s)) => sources.push(s),
                    Ok(None) => return Ok(sources),
                    Err(e) => {
                        let message = crate::toml_error::flat(&e.to_string());
                        return Err(serde::de::Error::custom(format!("source[{i}]: {message}")));
                    }
                }
            }
        }
    }
    d.deserialize_seq(Visitor)
}

impl SourceSpec {
    /// Its format.
    pub fn format(&self) -> Format {
        match self {
            SourceSpec::Csv(_) => Format::Csv,
            SourceSpec::Mcap(_) => Format::Mcap,
            SourceSpec::Nmea(_) => Format::Nmea,
        }
    }

    /// The file (resolved against the trial file once read).
    pub fn path(&self) -> &Path {
        match self {
            SourceSpec::Csv(s) => &s.path,
            SourceSpec::Mcap(s) => &s.path,
            SourceSpec::Nmea(s) => &s.path,
        }
    }

    /// Axes of its vectors and angles.
    pub fn frame(&self) -> Frame {
        match self {
            SourceSpec::Csv(s) => s.frame,
            SourceSpec::Mcap(s) => s.frame,
            SourceSpec::Nmea(s) => s.frame,
        }
    }

    /// Sensor position from the reference point, FLU body axes, m.
    pub fn position_m(&self) -> [f64; 3] {
        match self {
            SourceSpec::Csv(s) => s.position_m,
            SourceSpec::Mcap(s) => s.position_m,
            SourceSpec::Nmea(s) => s.position_m,
        }
    }

    /// Seconds added to its times.
    pub fn time_offset_s(&self) -> Option<f64> {
        match self {
            SourceSpec::Csv(s) => s.time_offset_s,
            SourceSpec::Mcap(s) => s.time_offset_s,
            SourceSpec::Nmea(s) => s.time_offset_s,
        }
    }

    /// Checks the values serde cannot: a finite position and offset, then the format's
    /// own (a CSV time base, an MCAP topic, units and canonical names of the channels).
    ///
    /// # Errors
    /// [`IngestError::Spec`] naming `source[i].KEY`, its value and what would be valid.
    pub(crate) fn validate(&self, path: &Path, i: usize) -> Result<(), IngestError> {
        let key = |k: &str| format!("source[{i}].{k}");
        let position_m = self.position_m();
        if position_m.iter().any(|v| !v.is_finite()) {
            return Err(spec_error(
                path,
                &key("position_m"),
                format!("{position_m:?}"),
                "not finite",
                "metres from the reference point, FLU",
            ));
        }
        if let Some(off) = self.time_offset_s().filter(|v| !v.is_finite()) {
            let k = key("time_offset_s");
            return Err(spec_error(path, &k, off, "not finite", "seconds"));
        }
        match self {
            SourceSpec::Csv(csv) => csv.validate(path, &key),
            SourceSpec::Mcap(mcap) => mcap.validate(path, &key),
            SourceSpec::Nmea(_) => Ok(()),
        }
    }
}

impl CsvSource {
    /// The delimiter byte (default `,`).
    pub fn delimiter_byte(&self) -> u8 {
        match self.delimiter.as_deref() {
            None => b',',
            Some("\\t") => b'\t',
            Some(d) => d.as_bytes().first().copied().unwrap_or(b','),
        }
    }

    /// One delimiter character; a time column or a positive rate, not both; a channel.
    fn validate(&self, path: &Path, key: &dyn Fn(&str) -> String) -> Result<(), IngestError> {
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
        self.validate_time_base(path, key)?;
        if self.channels.is_empty() {
            return Err(spec_error(
                path,
                &key("channels"),
                "{}",
                "no channel mapped",
                "map canonical channels to columns in [source.channels]",
            ));
        }
        let mapped = self.channels.iter().map(|(n, c)| (n, &c.column, &c.unit));
        validate_channels(mapped, path, key)
    }

    /// Exactly one of `[source.time]` and a positive `rate_hz`.
    fn validate_time_base(
        &self,
        path: &Path,
        key: &dyn Fn(&str) -> String,
    ) -> Result<(), IngestError> {
        match (&self.time, self.rate_hz) {
            (Some(_), Some(_)) => Err(spec_error(
                path,
                &key("rate_hz"),
                "(set)",
                "both a time column and rate_hz",
                "keep one: [source.time] or rate_hz",
            )),
            (None, None) => Err(spec_error(
                path,
                &key("time"),
                "(missing)",
                "no time column and no rate_hz",
                "add [source.time] column/unit, or rate_hz",
            )),
            (None, Some(r)) if !(r.is_finite() && r > 0.0) => Err(spec_error(
                path,
                &key("rate_hz"),
                r,
                "must be positive",
                "samples per second",
            )),
            _ => Ok(()),
        }
    }
}

impl McapSource {
    /// A topic; units and canonical names of the mapped fields.
    fn validate(&self, path: &Path, key: &dyn Fn(&str) -> String) -> Result<(), IngestError> {
        if self.topic.is_empty() {
            return Err(spec_error(
                path,
                &key("topic"),
                "(missing)",
                "no topic",
                "name the topic; `seakeep inspect FILE` lists them",
            ));
        }
        let mapped = self.channels.iter().map(|(n, c)| (n, &c.field, &c.unit));
        validate_channels(mapped, path, key)
    }
}

/// Canonical channel names, units that measure them, and one channel per column or field:
/// the reader hands a column over once, and a measurement is not two axes. `mapped` gives
/// (channel, column or field, unit).
fn validate_channels<'a>(
    mapped: impl Iterator<Item = (&'a String, &'a String, &'a String)>,
    path: &Path,
    key: &dyn Fn(&str) -> String,
) -> Result<(), IngestError> {
    let mut seen: BTreeMap<&str, &str> = BTreeMap::new();
    for (name, column, unit) in mapped {
        let ck = key(&format!("channels.{name}"));
        let Some(quantity) = Quantity::of_channel(name) else {
            return Err(spec_error(
                path,
                &ck,
                name,
                "not a canonical channel",
                "accel_x..z, gyro_x..z, roll, pitch, yaw, lat, lon, sog, cog, heave, alt, \
                 vel_e, vel_n, vel_u, alt_std, vel_std, gps_fix",
            ));
        };
        let problem = match Unit::parse(unit) {
            None => Some("unknown unit"),
            Some(u) if u.factor_to_canonical(quantity).is_none() => {
                Some("does not measure this channel")
            }
            Some(_) => None,
        };
        if let Some(problem) = problem {
            let k = format!("{ck}.unit");
            return Err(spec_error(path, &k, unit, problem, quantity.accepted()));
        }
        if let Some(first) = seen.insert(column, name) {
            return Err(spec_error(
                path,
                &ck,
                column,
                &format!("already mapped to channel {first}"),
                "map each column or field to one channel",
            ));
        }
    }
    Ok(())
}
