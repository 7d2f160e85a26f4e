//! MCAP sources (chunked or not, zstd or lz4): one topic per source, ROS 2 `Imu`,
//! `NavSatFix` (lat, lon, ellipsoidal `alt`, `alt_std` from its covariance, `gps_fix`),
//! `TwistStamped` and `TwistWithCovarianceStamped` (`vel_e`, `vel_n`, `vel_u` from the
//! linear velocity, ENU; `vel_std` from the covariance) in CDR, or JSON messages with a
//! field mapping. Header stamps are the time,
//! the log time a fallback that the report names. A damaged chunk or record costs only its
//! own messages, named in one finding, and reading resumes after it ([`walk`]); a truncated
//! file keeps every message before the cut. Units and frames are applied by `load`.

use std::collections::BTreeMap;
use std::path::Path;

use super::quality::{FindingKind, Findings};
use super::ros2::{self, Imu, NavSatFix, TwistStamped, TwistWithCovarianceStamped};
use super::source::{McapSource, Stamp};
use super::units::Unit;
use super::{Format, IngestError, RawChannel, RawSource, Records, RowLabel};

pub(crate) mod walk;

/// What a topic's messages are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Imu,
    NavSatFix,
    Twist,
    TwistCov,
    Json,
}

fn kind_of(encoding: &str, schema: &str) -> Option<Kind> {
    match (encoding, schema) {
        ("cdr", ros2::IMU_SCHEMA) => Some(Kind::Imu),
        ("cdr", ros2::NAVSATFIX_SCHEMA) => Some(Kind::NavSatFix),
        ("cdr", ros2::TWIST_STAMPED_SCHEMA) => Some(Kind::Twist),
        ("cdr", ros2::TWIST_COV_STAMPED_SCHEMA) => Some(Kind::TwistCov),
        ("json", _) => Some(Kind::Json),
        _ => None,
    }
}

/// Reads a whole file and checks the MCAP magic.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, IngestError> {
    let bytes = std::fs::read(path).map_err(|error| IngestError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(IngestError::Read {
            path: path.to_path_buf(),
            message: "not an MCAP file (no magic bytes at the start)".into(),
            hint: "check `format` in the trial file".into(),
        });
    }
    Ok(bytes)
}

/// An error finding per mapped field that messages lack: in all of them the channel is
/// absent (a misspelt field), in some it is NaN there.
fn report_absent_fields(
    path: &Path,
    topic: &str,
    c: &Collector,
    messages: u64,
    out: &mut Findings,
) {
    for ((name, field, _), &absent) in c.names.iter().zip(&c.absent) {
        if absent == 0 {
            continue;
        }
        let message = if absent == messages {
            format!(
                "mapped field `{field}` is in no message of topic {topic}; channel {name} absent"
            )
        } else {
            format!(
                "mapped field `{field}` is missing from {absent} of {messages} messages of topic {topic}; channel {name} NaN there"
            )
        };
        out.error(FindingKind::Missing, path)
            .channel(name)
            .rows(absent)
            .message(message);
    }
}

/// Follows a dotted path (`header.stamp.sec`) in a JSON value.
pub fn json_field<'a>(value: &'a serde_json::Value, path: &str) -> Option<&'a serde_json::Value> {
    path.split('.').try_fold(value, |v, key| v.get(key))
}

/// Seconds of a stamp value: `{sec, nanosec}` (ROS 2), `{secs, nsecs}` (ROS 1) or a number
/// in `unit_s` seconds.
fn stamp_seconds(v: &serde_json::Value, unit_s: f64) -> Option<f64> {
    if let Some(x) = v.as_f64() {
        return Some(x * unit_s);
    }
    let sec = v.get("sec").or_else(|| v.get("secs"))?.as_f64()?;
    let ns = v
        .get("nanosec")
        .or_else(|| v.get("nsecs"))
        .and_then(|n| n.as_f64())
        .unwrap_or(0.0);
    Some(sec + ns * 1e-9)
}

struct Collector {
    names: Vec<(String, String, Unit)>,
    values: Vec<Vec<f64>>,
    /// Per channel, the messages whose mapped field is absent (a field mapping only).
    absent: Vec<u64>,
}

impl Collector {
    fn new(names: Vec<(String, String, Unit)>) -> Self {
        let values = vec![Vec::new(); names.len()];
        let absent = vec![0; names.len()];
        Collector {
            names,
            values,
            absent,
        }
    }
}

fn imu_channels(with_attitude: bool) -> Vec<(String, String, Unit)> {
    let mut v: Vec<(String, String, Unit)> = ["x", "y", "z"]
        .iter()
        .map(|a| {
            (
                format!("accel_{a}"),
                format!("linear_acceleration.{a}"),
                Unit::MetrePerSecond2,
            )
        })
        .chain(["x", "y", "z"].iter().map(|a| {
            (
                format!("gyro_{a}"),
                format!("angular_velocity.{a}"),
                Unit::RadPerSecond,
            )
        }))
        .collect();
    if with_attitude {
        for a in ["roll", "pitch", "yaw"] {
            v.push((a.into(), "orientation".into(), Unit::Rad));
        }
    }
    v
}

/// Reads one topic of an MCAP file.
///
/// # Errors
/// [`IngestError`] when the file is not an MCAP, or the topic is absent or of a type this
/// layer does not read (the hint lists the topics).
pub(crate) fn read(spec: &McapSource, out: &mut Findings) -> Result<RawSource, IngestError> {
    let bytes = read_bytes(&spec.path)?;
    let truncated = !bytes.ends_with(mcap::MAGIC);
    let mut topic = TopicRead::new(spec);
    for item in walk::Messages::new(&bytes) {
        match item {
            Ok(msg) => topic.message(&msg, out)?,
            Err(damage) => {
                let at = (topic.total, topic.index, topic.log_s.last().copied());
                let lost = report_damage(&spec.path, &spec.topic, truncated, damage, at, out);
                let Some(lost) = lost else {
                    break;
                };
                topic.index += lost;
            }
        }
    }
    topic.finish(truncated, out)
}

/// One message decoded: its header stamp (s, when it has one), the channels' values, and
/// whether it has a GNSS fix (true for what is not a fix).
type Decoded = (Option<f64>, Vec<f64>, bool);

/// The state of reading one topic, message by message.
struct TopicRead<'a> {
    spec: &'a McapSource,
    path: &'a Path,
    topic: &'a str,
    stamp_field: String,
    stamp_unit_s: f64,
    /// Per topic of the file: schema and encoding (for the hint when ours is absent).
    seen: BTreeMap<String, (String, String)>,
    kind: Option<Kind>,
    collector: Option<Collector>,
    t_s: Vec<f64>,
    log_s: Vec<f64>,
    rows: Vec<u64>,
    /// Indices (into `rows`) of the messages without a GNSS fix.
    no_fix: Vec<usize>,
    use_log: bool,
    /// Messages of the topic met (damage included).
    index: u64,
    /// Messages of the file read.
    total: u64,
}

impl<'a> TopicRead<'a> {
    fn new(spec: &'a McapSource) -> Self {
        let time = spec.time.clone().unwrap_or_default();
        TopicRead {
            spec,
            path: &spec.path,
            topic: &spec.topic,
            stamp_field: time.field.clone().unwrap_or_else(|| "header.stamp".into()),
            stamp_unit_s: time.unit.and_then(|u| u.seconds()).unwrap_or(1.0),
            seen: BTreeMap::new(),
            kind: None,
            collector: None,
            t_s: Vec::new(),
            log_s: Vec::new(),
            rows: Vec::new(),
            no_fix: Vec::new(),
            use_log: time.stamp.unwrap_or(Stamp::Header) == Stamp::Log,
            index: 0,
            total: 0,
        }
    }

    /// Takes one message of the file: notes its topic, and decodes and keeps it when it is
    /// of ours (a message that does not decode is a finding and dropped).
    fn message(&mut self, msg: &mcap::Message<'_>, out: &mut Findings) -> Result<(), IngestError> {
        self.total += 1;
        let ch = &msg.channel;
        let schema = ch.schema.as_ref().map_or("", |s| s.name.as_str());
        if !self.seen.contains_key(&ch.topic) {
            let first = (schema.to_string(), ch.message_encoding.clone());
            self.seen.insert(ch.topic.clone(), first);
        }
        if ch.topic != self.topic {
            return Ok(());
        }
        let row = self.index;
        self.index += 1;
        let k = self.kind_of_topic(&ch.message_encoding, schema)?;
        let log = msg.log_time as f64 * 1e-9;
        let decoded = if self.spec.channels.is_empty() {
            decode_struct(k, &msg.data, &mut self.collector)
        } else {
            self.decode_mapped(k, &msg.data)
        };
        match decoded {
            Ok(d) => self.keep(row, log, d, out),
            Err(e) => {
                let topic = self.topic;
                out.error(FindingKind::ParseError, self.path)
                    .row(row)
                    .rows(1)
                    .t_start_s(Some(log))
                    .message(format!(
                        "message {row} of topic {topic} cannot be decoded: {e}; dropped"
                    ));
            }
        }
        Ok(())
    }

    /// The kind of the topic's messages, from its first message; an error for a schema
    /// or encoding ingest does not read, or JSON without a field mapping.
    fn kind_of_topic(&mut self, encoding: &str, schema: &str) -> Result<Kind, IngestError> {
        if let Some(k) = self.kind {
            return Ok(k);
        }
        let topic = self.topic;
        let k = kind_of(encoding, schema).ok_or_else(|| IngestError::Read {
            path: self.path.to_path_buf(),
            message: format!(
                "topic {topic} holds {} in {} encoding, which ingest does not read",
                crate::text::quote(schema, 120),
                crate::text::quote(encoding, 40)
            ),
            hint: "ROS 2 sensor_msgs/msg/Imu or NavSatFix, geometry_msgs/msg/TwistStamped or \
                   TwistWithCovarianceStamped in CDR, or JSON messages with [source.channels] \
                   fields"
                .into(),
        })?;
        if k == Kind::Json && self.spec.channels.is_empty() {
            return Err(IngestError::Read {
                path: self.path.to_path_buf(),
                message: format!("topic {topic} holds JSON messages but the source maps no field"),
                hint: "add [source.channels] with field = \"a.b\" and unit for each channel".into(),
            });
        }
        self.kind = Some(k);
        Ok(k)
    }

    /// Decodes a message into a JSON value (JSON, or CDR through its struct) and takes the
    /// mapped fields from it, counting the messages that lack one.
    fn decode_mapped(&mut self, k: Kind, data: &[u8]) -> Result<Decoded, String> {
        fn json<T: serde::Serialize>(m: T) -> Result<serde_json::Value, String> {
            serde_json::to_value(m).map_err(|e| e.to_string())
        }
        let value: serde_json::Value = match k {
            Kind::Json => serde_json::from_slice(data).map_err(|e| e.to_string())?,
            Kind::Imu => json(ros2::decode_cdr::<Imu>(data)?)?,
            Kind::NavSatFix => json(ros2::decode_cdr::<NavSatFix>(data)?)?,
            Kind::Twist => json(ros2::decode_cdr::<TwistStamped>(data)?)?,
            Kind::TwistCov => json(ros2::decode_cdr::<TwistWithCovarianceStamped>(data)?)?,
        };
        let spec = self.spec;
        let c = self.collector.get_or_insert_with(|| {
            let names = spec.channels.iter().map(|(n, c)| {
                let unit = Unit::parse(&c.unit).unwrap_or(Unit::One);
                (n.clone(), c.field.clone(), unit)
            });
            Collector::new(names.collect())
        });
        let vals = c
            .names
            .iter()
            .zip(c.absent.iter_mut())
            .map(|((_, f, _), absent)| match json_field(&value, f) {
                Some(v) => v.as_f64().unwrap_or(f64::NAN),
                None => {
                    *absent += 1;
                    f64::NAN
                }
            })
            .collect();
        let st =
            json_field(&value, &self.stamp_field).and_then(|v| stamp_seconds(v, self.stamp_unit_s));
        Ok((st, vals, true))
    }

    /// Keeps a decoded message; the first without a header stamp switches the topic to
    /// log time, with a warning.
    fn keep(&mut self, row: u64, log: f64, (st, vals, fix): Decoded, out: &mut Findings) {
        if !fix {
            self.no_fix.push(self.rows.len());
        }
        if !self.use_log && st.is_none() && self.t_s.is_empty() {
            self.use_log = true;
            let (topic, stamp_field) = (self.topic, &self.stamp_field);
            out.warning(FindingKind::TimeSource, self.path)
                .channel("t")
                .row(row)
                .t_start_s(Some(log))
                .message(format!(
                    "topic {topic}: message {row} has no `{stamp_field}`; \
                     log time used for the whole topic"
                ));
        }
        self.t_s.push(st.unwrap_or(f64::NAN));
        self.log_s.push(log);
        self.rows.push(row);
        if let Some(c) = self.collector.as_mut() {
            for (dst, v) in c.values.iter_mut().zip(vals) {
                dst.push(v);
            }
        }
    }

    /// The source: the truncation, fix and absent-field findings, and its channels.
    fn finish(mut self, truncated: bool, out: &mut Findings) -> Result<RawSource, IngestError> {
        let (path, topic) = (self.path, self.topic);
        if truncated && !out_has_truncation(out, path) {
            let total = self.total;
            out.error(FindingKind::Truncated, path).message(format!(
                "the file does not end with the MCAP magic: truncated after {total} messages; \
                 all complete messages kept"
            ));
        }
        let Some(collector) = self.collector.take() else {
            return Err(self.no_message_error());
        };
        if self.use_log {
            self.t_s = std::mem::take(&mut self.log_s);
        }
        report_no_fix(path, topic, &self.no_fix, &self.rows, &self.t_s, out);
        report_absent_fields(path, topic, &collector, self.rows.len() as u64, out);
        Ok(RawSource {
            file: path.to_path_buf(),
            format: Format::Mcap,
            channels: raw_channels(topic, collector, self.rows.len() as u64),
            t_s: self.t_s,
            rows: Records::Listed(self.rows),
            time_source: if self.use_log {
                format!("{topic} log_time")
            } else {
                format!("{topic} {}", self.stamp_field)
            },
            row_label: RowLabel::Message,
            declared_rate_hz: None,
        })
    }

    /// No message of the topic could be read: the hint lists the file's topics.
    fn no_message_error(&self) -> IngestError {
        let list: Vec<String> = self
            .seen
            .iter()
            .map(|(t, (s, e))| format!("{t} ({s}, {e})"))
            .collect();
        IngestError::Read {
            path: self.path.to_path_buf(),
            message: format!("no readable message on topic {}", self.topic),
            hint: format!(
                "topics in the file: {}",
                if list.is_empty() {
                    "none".into()
                } else {
                    // Names as the file holds them, control characters escaped (a damaged
                    // schema name keeps the message on one line).
                    crate::text::quote(&list.join(", "), 400)
                }
            ),
        }
    }
}

/// The collected channels of a topic of `messages` messages. An accuracy the source never
/// gives (covariance type unknown throughout) is no channel, nor is a mapped field that no
/// message has.
fn raw_channels(topic: &str, collector: Collector, messages: u64) -> Vec<RawChannel> {
    collector
        .names
        .into_iter()
        .zip(collector.values)
        .zip(collector.absent)
        .filter(|(_, absent)| *absent < messages)
        .map(|(c, _)| c)
        .filter(|((name, _, _), values)| {
            !super::units::is_accuracy(name) || values.iter().any(|v| v.is_finite())
        })
        .map(|((name, source, unit), values)| RawChannel {
            name,
            source: format!("{topic}:{source}"),
            unit,
            flu: false,
            values,
            parse_failed: Vec::new(),
        })
        .collect()
}

/// Decodes a CDR message into its struct's channels (the collector is made from the
/// first message: whether an IMU gives attitude, a twist its accuracy).
fn decode_struct(
    k: Kind,
    data: &[u8],
    collector: &mut Option<Collector>,
) -> Result<Decoded, String> {
    match k {
        Kind::Imu => decode_imu(ros2::decode_cdr(data)?, collector),
        Kind::NavSatFix => decode_navsatfix(ros2::decode_cdr(data)?, collector),
        Kind::Twist => {
            let m: TwistStamped = ros2::decode_cdr(data)?;
            decode_twist(m.header, m.twist, None, collector)
        }
        Kind::TwistCov => {
            let m: TwistWithCovarianceStamped = ros2::decode_cdr(data)?;
            let sd = m.twist.vel_std_m_s();
            decode_twist(m.header, m.twist.twist, Some(sd), collector)
        }
        Kind::Json => Err("JSON without mapping".into()),
    }
}

/// The header stamp, s, unless it is zero (not set).
fn header_stamp_s(header: &ros2::Header) -> Option<f64> {
    (header.stamp != ros2::Time::default()).then(|| header.stamp.seconds())
}

fn decode_imu(m: Imu, collector: &mut Option<Collector>) -> Result<Decoded, String> {
    let c = collector
        .get_or_insert_with(|| Collector::new(imu_channels(m.orientation_covariance[0] != -1.0)));
    let (a, g) = (m.linear_acceleration, m.angular_velocity);
    let mut vals = vec![a.x, a.y, a.z, g.x, g.y, g.z];
    if c.names.len() == 9 {
        let (r, p, y) = m.orientation.to_euler_zyx();
        vals.extend([r, p, y]);
    }
    Ok((header_stamp_s(&m.header), vals, true))
}

fn decode_navsatfix(m: NavSatFix, collector: &mut Option<Collector>) -> Result<Decoded, String> {
    collector.get_or_insert_with(|| {
        Collector::new(vec![
            ("lat".into(), "latitude".into(), Unit::Deg),
            ("lon".into(), "longitude".into(), Unit::Deg),
            (
                "alt".into(),
                "altitude (ellipsoidal height, WGS 84)".into(),
                Unit::Metre,
            ),
            (
                "alt_std".into(),
                "sqrt(position_covariance[8])".into(),
                Unit::Metre,
            ),
            ("gps_fix".into(), "status.status".into(), Unit::One),
        ])
    });
    let fix = m.status.status >= 0;
    let (lat, lon, alt, alt_std) = if fix {
        (m.latitude, m.longitude, m.altitude, m.alt_std_m())
    } else {
        (f64::NAN, f64::NAN, f64::NAN, f64::NAN)
    };
    let vals = vec![lat, lon, alt, alt_std, m.gga_quality()];
    Ok((header_stamp_s(&m.header), vals, fix))
}

fn decode_twist(
    header: ros2::Header,
    twist: ros2::Twist,
    vel_std: Option<f64>,
    collector: &mut Option<Collector>,
) -> Result<Decoded, String> {
    let c = collector.get_or_insert_with(|| {
        let mut names: Vec<(String, String, Unit)> = [("e", "x"), ("n", "y"), ("u", "z")]
            .iter()
            .map(|(c, a)| {
                (
                    format!("vel_{c}"),
                    format!("twist.linear.{a} (ENU)"),
                    Unit::MetrePerSecond,
                )
            })
            .collect();
        if vel_std.is_some() {
            names.push((
                "vel_std".into(),
                "sqrt(mean of covariance[0], [7], [14])".into(),
                Unit::MetrePerSecond,
            ));
        }
        Collector::new(names)
    });
    let v = twist.linear;
    let mut vals = vec![v.x, v.y, v.z];
    if c.names.len() == 4 {
        vals.push(vel_std.unwrap_or(f64::NAN));
    }
    Ok((header_stamp_s(&header), vals, true))
}

/// The finding for damage the record walk met at `(messages read, messages of the topic
/// read, last log time)`: a skipped stretch (returns the topic's messages it held, so that
/// later messages keep their numbers) or the end of what can be read (`None`).
fn report_damage(
    path: &Path,
    topic: &str,
    truncated: bool,
    damage: walk::Damage,
    (total, index, last_log_s): (u64, u64, Option<f64>),
    out: &mut Findings,
) -> Option<u64> {
    match damage {
        walk::Damage::Skipped(lost) => {
            let rows = lost.messages_of(topic).unwrap_or(0);
            let (t, dt) = lost.log_ns.map_or((None, None), |(a, b)| {
                (
                    Some(a as f64 * 1e-9),
                    Some(b.saturating_sub(a) as f64 * 1e-9),
                )
            });
            let message = lost.describe(topic);
            out.error(FindingKind::ParseError, path)
                .row(index)
                .rows(rows)
                .t_start_s(t)
                .duration_s(dt)
                .message(message);
            Some(rows)
        }
        walk::Damage::Rest(e) => {
            let (kind, what) = if truncated {
                (FindingKind::Truncated, "the file is truncated")
            } else {
                (FindingKind::ParseError, "the file is corrupt")
            };
            out.error(kind, path)
                .row(index)
                .t_start_s(last_log_s)
                .message(format!(
                    "{what} after {total} messages ({index} of topic {topic}): {e}; \
                     the messages before are kept, the rest of the file is lost"
                ));
            None
        }
    }
}

fn out_has_truncation(out: &Findings, path: &Path) -> bool {
    out.contains(path, FindingKind::Truncated)
}

fn report_no_fix(
    path: &Path,
    topic: &str,
    no_fix: &[usize],
    rows: &[u64],
    t_s: &[f64],
    out: &mut Findings,
) {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for &i in no_fix {
        match runs.last_mut() {
            Some((s, len)) if *s + *len == i => *len += 1,
            _ => runs.push((i, 1)),
        }
    }
    for (s, len) in runs {
        out.warning(FindingKind::NoFix, path)
            .channel("lat")
            .row(rows[s])
            .rows(len as u64)
            .t_start_s(t_s.get(s).copied())
            .message(format!(
                "{len} messages of {topic} without a GNSS fix from message {}; position NaN",
                rows[s]
            ));
    }
}
