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
    let path = spec.path.as_path();
    let topic = spec.topic.clone();
    let bytes = read_bytes(path)?;
    let truncated = !bytes.ends_with(mcap::MAGIC);
    let time = spec.time.clone().unwrap_or_default();
    let stamp = time.stamp.unwrap_or(Stamp::Header);
    let stamp_field = time.field.clone().unwrap_or_else(|| "header.stamp".into());
    let stamp_unit_s = time.unit.and_then(|u| u.seconds()).unwrap_or(1.0);

    let mut seen: BTreeMap<String, (String, String)> = BTreeMap::new();
    let mut kind = None;
    let mut collector: Option<Collector> = None;
    let mut t_s = Vec::new();
    let mut log_s = Vec::new();
    let mut rows = Vec::new();
    let mut no_fix = Vec::new();
    let mut use_log = stamp == Stamp::Log;
    let mut index = 0u64;
    let mut total = 0u64;
    for item in walk::Messages::new(&bytes) {
        let msg = match item {
            Ok(m) => m,
            Err(damage) => {
                let at = (total, index, log_s.last().copied());
                let Some(lost) = report_damage(path, &topic, truncated, damage, at, out) else {
                    break;
                };
                index += lost;
                continue;
            }
        };
        total += 1;
        let ch = &msg.channel;
        let schema = ch
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        seen.entry(ch.topic.clone())
            .or_insert_with(|| (schema.clone(), ch.message_encoding.clone()));
        if ch.topic != topic {
            continue;
        }
        let row = index;
        index += 1;
        let k = match kind {
            Some(k) => k,
            None => {
                let k = kind_of(&ch.message_encoding, &schema).ok_or_else(|| IngestError::Read {
                    path: path.to_path_buf(),
                    message: format!("topic {topic} holds {} in {} encoding, which ingest does not read", crate::text::quote(&schema, 120), crate::text::quote(&ch.message_encoding, 40)),
                    hint: "ROS 2 sensor_msgs/msg/Imu or NavSatFix, geometry_msgs/msg/TwistStamped or TwistWithCovarianceStamped in CDR, or JSON messages with [source.channels] fields".into(),
                })?;
                if k == Kind::Json && spec.channels.is_empty() {
                    return Err(IngestError::Read {
                        path: path.to_path_buf(),
                        message: format!(
                            "topic {topic} holds JSON messages but the source maps no field"
                        ),
                        hint:
                            "add [source.channels] with field = \"a.b\" and unit for each channel"
                                .into(),
                    });
                }
                kind = Some(k);
                k
            }
        };
        // Decode into a JSON value when a field mapping is given, else into the struct.
        let decoded: Result<(Option<f64>, Vec<f64>, bool), String> = (|| {
            if !spec.channels.is_empty() {
                let value: serde_json::Value = match k {
                    Kind::Json => serde_json::from_slice(&msg.data).map_err(|e| e.to_string())?,
                    Kind::Imu => serde_json::to_value(ros2::decode_cdr::<Imu>(&msg.data)?)
                        .map_err(|e| e.to_string())?,
                    Kind::NavSatFix => {
                        serde_json::to_value(ros2::decode_cdr::<NavSatFix>(&msg.data)?)
                            .map_err(|e| e.to_string())?
                    }
                    Kind::Twist => {
                        serde_json::to_value(ros2::decode_cdr::<TwistStamped>(&msg.data)?)
                            .map_err(|e| e.to_string())?
                    }
                    Kind::TwistCov => serde_json::to_value(ros2::decode_cdr::<
                        TwistWithCovarianceStamped,
                    >(&msg.data)?)
                    .map_err(|e| e.to_string())?,
                };
                let c = collector.get_or_insert_with(|| {
                    Collector::new(
                        spec.channels
                            .iter()
                            .map(|(n, c)| {
                                (
                                    n.clone(),
                                    c.field.clone(),
                                    Unit::parse(&c.unit).unwrap_or(Unit::One),
                                )
                            })
                            .collect(),
                    )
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
                    json_field(&value, &stamp_field).and_then(|v| stamp_seconds(v, stamp_unit_s));
                return Ok((st, vals, true));
            }
            match k {
                Kind::Imu => {
                    let m: Imu = ros2::decode_cdr(&msg.data)?;
                    let c = collector.get_or_insert_with(|| {
                        Collector::new(imu_channels(m.orientation_covariance[0] != -1.0))
                    });
                    let (a, g) = (m.linear_acceleration, m.angular_velocity);
                    let mut vals = vec![a.x, a.y, a.z, g.x, g.y, g.z];
                    if c.names.len() == 9 {
                        let (r, p, y) = m.orientation.to_euler_zyx();
                        vals.extend([r, p, y]);
                    }
                    let st =
                        (m.header.stamp != ros2::Time::default()).then(|| m.header.stamp.seconds());
                    Ok((st, vals, true))
                }
                Kind::NavSatFix => {
                    let m: NavSatFix = ros2::decode_cdr(&msg.data)?;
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
                    let st =
                        (m.header.stamp != ros2::Time::default()).then(|| m.header.stamp.seconds());
                    Ok((st, vec![lat, lon, alt, alt_std, m.gga_quality()], fix))
                }
                Kind::Twist | Kind::TwistCov => {
                    let (header, twist, vel_std) = if k == Kind::Twist {
                        let m: TwistStamped = ros2::decode_cdr(&msg.data)?;
                        (m.header, m.twist, None)
                    } else {
                        let m: TwistWithCovarianceStamped = ros2::decode_cdr(&msg.data)?;
                        let sd = m.twist.vel_std_m_s();
                        (m.header, m.twist.twist, Some(sd))
                    };
                    let c = collector.get_or_insert_with(|| {
                        let mut names: Vec<(String, String, Unit)> =
                            [("e", "x"), ("n", "y"), ("u", "z")]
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
                    let st =
                        (header.stamp != ros2::Time::default()).then(|| header.stamp.seconds());
                    Ok((st, vals, true))
                }
                Kind::Json => Err("JSON without mapping".into()),
            }
        })();
        let (st, vals, fix) = match decoded {
            Ok(d) => d,
            Err(e) => {
                out.error(FindingKind::ParseError, path)
                    .row(row)
                    .rows(1)
                    .t_start_s(Some(msg.log_time as f64 * 1e-9))
                    .message(format!(
                        "message {row} of topic {topic} cannot be decoded: {e}; dropped"
                    ));
                continue;
            }
        };
        if !fix {
            no_fix.push(rows.len());
        }
        let log = msg.log_time as f64 * 1e-9;
        if !use_log && st.is_none() && t_s.is_empty() {
            use_log = true;
            out.warning(FindingKind::TimeSource, path)
                .channel("t")
                .row(row)
                .t_start_s(Some(log))
                .message(format!(
                    "topic {topic}: message {row} has no `{stamp_field}`; \
                     log time used for the whole topic"
                ));
        }
        t_s.push(st.unwrap_or(f64::NAN));
        log_s.push(log);
        rows.push(row);
        if let Some(c) = collector.as_mut() {
            for (dst, v) in c.values.iter_mut().zip(vals) {
                dst.push(v);
            }
        }
    }
    if truncated && !out_has_truncation(out, path) {
        out.error(FindingKind::Truncated, path).message(format!(
            "the file does not end with the MCAP magic: truncated after {total} messages; \
             all complete messages kept"
        ));
    }
    let Some(collector) = collector else {
        let list: Vec<String> = seen
            .iter()
            .map(|(t, (s, e))| format!("{t} ({s}, {e})"))
            .collect();
        return Err(IngestError::Read {
            path: path.to_path_buf(),
            message: format!("no readable message on topic {topic}"),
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
        });
    };
    if use_log {
        t_s = log_s;
    }
    report_no_fix(path, &topic, &no_fix, &rows, &t_s, out);
    report_absent_fields(path, &topic, &collector, rows.len() as u64, out);
    // An accuracy the source never gives (covariance type unknown throughout) is no channel,
    // nor is a mapped field that no message has.
    let messages = rows.len() as u64;
    let channels = collector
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
        .collect();
    Ok(RawSource {
        file: path.to_path_buf(),
        format: Format::Mcap,
        t_s,
        rows: Records::Listed(rows),
        channels,
        time_source: if use_log {
            format!("{topic} log_time")
        } else {
            format!("{topic} {stamp_field}")
        },
        row_label: RowLabel::Message,
        declared_rate_hz: None,
    })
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
