//! The MCAP log of a run (ROS 2 profile): `/imu/data` (`sensor_msgs/msg/Imu`) and, for a
//! run whose GNSS is logged in MCAP, `/gps/fix` (`sensor_msgs/msg/NavSatFix`, the
//! ellipsoidal height and the receiver's covariance) and `/gps/vel`
//! (`geometry_msgs/msg/TwistStamped` in ENU). The messages, their schemas and CDR are
//! [`crate::ingest::ros2`]'s, the reader's own types; which runs are MCAP is
//! [`super::write`]'s choice.
//!
//! Stages: open the writer ([`open`]) in [`write_mcap`], register the schemas and channels
//! ([`Channels::add`]), then in time order every GNSS fix due before an IMU sample
//! ([`Channels::write_fix`]) and the sample itself ([`Channels::write_imu`]).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use serde::Serialize;

use super::SynthError;
use super::campaign::GpsFormat;
use super::run::RunData;
use super::sensors::{GEOID_SEPARATION_M, GnssFix, GnssModel};
use crate::ingest::ros2::{
    self, Header, Imu, NavSatFix, NavSatStatus, Quaternion, Time, Twist, TwistStamped, Vector3,
};

type Writer = mcap::Writer<BufWriter<File>>;

/// The IMU message is logged 1 ms after acquisition, as a ROS driver would.
const IMU_LOG_DELAY_NS: u64 = 1_000_000;
/// The GNSS messages are logged 2 ms after the fix.
const GNSS_LOG_DELAY_NS: u64 = 2_000_000;
/// `NavSatStatus.service` of a GPS receiver.
const SERVICE_GPS: u16 = 1;
/// `position_covariance_type` of a diagonal known covariance.
const COVARIANCE_TYPE_DIAGONAL_KNOWN: u8 = 2;

/// Writes the IMU (and, for MCAP GNSS, the NavSatFix and velocity) messages into a
/// chunked, zstd-compressed MCAP file, profile `ros2`, in log-time order; times are
/// `start_s` (Unix seconds) plus the run's time.
pub(super) fn write_mcap(run: &RunData, path: &Path, start_s: i64) -> Result<(), SynthError> {
    let file = File::create(path).map_err(|e| SynthError::io(path, e))?;
    open(file)
        .and_then(|w| write_messages(w, run, start_s))
        .map_err(|e| e.at(path))
}

/// The messages of [`write_mcap`] in log-time order, then the file's summary.
fn write_messages(mut w: Writer, run: &RunData, start_s: i64) -> Result<(), WriteError> {
    let mut ch = Channels::add(&mut w, run)?;
    let start_ns = start_s as u64 * 1_000_000_000;
    let mut fixes = run.gnss.iter().peekable();
    for k in 0..run.accel.values.len() {
        let t_s = k as f64 / run.spec.fs_hz;
        if let Some(gps) = ch.gps {
            while let Some(fix) = fixes.next_if(|fix| fix.t_s <= t_s) {
                ch.write_fix(&mut w, &gps, fix, start_ns)?;
            }
        }
        if let Some((a, b)) = run.imu_gap
            && (a..b).contains(&k)
        {
            continue;
        }
        let sample = (run.accel.values[k], run.gyro.values[k]);
        ch.write_imu(&mut w, sample, stamp(start_ns, t_s))?;
    }
    w.finish()?;
    Ok(())
}

/// A failure of the MCAP writer or of the CDR encoder.
enum WriteError {
    Mcap(mcap::McapError),
    Encode(String),
}

impl WriteError {
    /// As a [`SynthError`] of the file at `path`.
    fn at(self, path: &Path) -> SynthError {
        match self {
            WriteError::Mcap(e) => SynthError::Mcap {
                path: path.to_path_buf(),
                message: e.to_string(),
            },
            WriteError::Encode(message) => SynthError::Encode(message),
        }
    }
}

impl From<mcap::McapError> for WriteError {
    fn from(e: mcap::McapError) -> Self {
        WriteError::Mcap(e)
    }
}

/// Creates the file and the writer: profile `ros2`, zstd chunks of the default size,
/// single-threaded compression (the same bytes whatever the machine's core count).
fn open(file: File) -> Result<Writer, WriteError> {
    let opts = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .chunk_size(Some(mcap::WriteOptions::DEFAULT_CHUNK_SIZE));
    Ok(opts.create(BufWriter::new(file))?)
}

/// The GNSS channels of a run whose GNSS is logged in MCAP, and the receiver's model.
#[derive(Clone, Copy)]
struct GpsChannels {
    fix: u16,
    vel: u16,
    model: GnssModel,
}

/// The channels of the log and each one's next sequence number.
struct Channels {
    imu: u16,
    gps: Option<GpsChannels>,
    seq_imu: u32,
    seq_gps: u32,
}

impl Channels {
    /// Registers the schemas and channels, the IMU's first, then the GNSS ones when the
    /// run logs its GNSS in MCAP and has a receiver.
    fn add(w: &mut Writer, run: &RunData) -> Result<Channels, mcap::McapError> {
        let imu = add_channel(w, ros2::IMU_SCHEMA, &ros2::imu_msgdef(), "/imu/data")?;
        let gps = match run.gnss_model {
            Some(model) if run.spec.gps_format == GpsFormat::Mcap => {
                let fix = ros2::navsatfix_msgdef();
                let fix = add_channel(w, ros2::NAVSATFIX_SCHEMA, &fix, "/gps/fix")?;
                let vel = ros2::twist_stamped_msgdef();
                let vel = add_channel(w, ros2::TWIST_STAMPED_SCHEMA, &vel, "/gps/vel")?;
                Some(GpsChannels { fix, vel, model })
            }
            _ => None,
        };
        Ok(Channels {
            imu,
            gps,
            seq_imu: 0,
            seq_gps: 0,
        })
    }

    /// Writes one fix as a NavSatFix on `/gps/fix` and its velocity on `/gps/vel`, with
    /// the same sequence number and times.
    fn write_fix(
        &mut self,
        w: &mut Writer,
        gps: &GpsChannels,
        fix: &GnssFix,
        start_ns: u64,
    ) -> Result<(), WriteError> {
        let (time, ns) = stamp(start_ns, fix.t_s);
        let header = message_header(gps.fix, self.seq_gps, ns + GNSS_LOG_DELAY_NS);
        write(w, &header, &navsatfix(fix, &gps.model, time))?;
        let header = mcap::records::MessageHeader {
            channel_id: gps.vel,
            ..header
        };
        write(w, &header, &twist(fix, time))?;
        self.seq_gps += 1;
        Ok(())
    }

    /// Writes one IMU sample (specific force, rates; FLU) on `/imu/data`.
    fn write_imu(
        &mut self,
        w: &mut Writer,
        (accel, gyro): ([f64; 3], [f64; 3]),
        (time, ns): (Time, u64),
    ) -> Result<(), WriteError> {
        let header = message_header(self.imu, self.seq_imu, ns + IMU_LOG_DELAY_NS);
        write(w, &header, &imu(accel, gyro, time))?;
        self.seq_imu += 1;
        Ok(())
    }
}

/// Adds a `ros2msg` schema and its CDR channel on `topic`; returns the channel id.
fn add_channel(
    w: &mut Writer,
    schema: &str,
    msgdef: &str,
    topic: &str,
) -> Result<u16, mcap::McapError> {
    let id = w.add_schema(schema, "ros2msg", msgdef.as_bytes())?;
    w.add_channel(id, topic, "cdr", &BTreeMap::new())
}

/// The header of a message logged and published at `log_time_ns`.
fn message_header(
    channel_id: u16,
    sequence: u32,
    log_time_ns: u64,
) -> mcap::records::MessageHeader {
    mcap::records::MessageHeader {
        channel_id,
        sequence,
        log_time: log_time_ns,
        publish_time: log_time_ns,
    }
}

/// Encodes `msg` as CDR and writes it.
fn write<T: Serialize>(
    w: &mut Writer,
    header: &mcap::records::MessageHeader,
    msg: &T,
) -> Result<(), WriteError> {
    let bytes = ros2::encode_cdr(msg).map_err(WriteError::Encode)?;
    Ok(w.write_to_known_channel(header, &bytes)?)
}

/// The stamp of run time `t_s` (rounded to the nanosecond) and its Unix nanoseconds.
fn stamp(start_ns: u64, t_s: f64) -> (Time, u64) {
    let ns = start_ns + (t_s * 1e9).round() as u64;
    let time = Time {
        sec: (ns / 1_000_000_000) as i32,
        nanosec: (ns % 1_000_000_000) as u32,
    };
    (time, ns)
}

/// The NavSatFix of a fix: RTK fixed (GGA quality 4) is a ground-based augmentation
/// (GBAS, status 2), standalone a plain fix (0); the altitude is above the WGS 84
/// ellipsoid; the covariance is the model's, diagonal.
fn navsatfix(fix: &GnssFix, model: &GnssModel, stamp: Time) -> NavSatFix {
    let (h2, v2) = (model.pos_sigma_m().powi(2), model.alt_sigma_m().powi(2));
    NavSatFix {
        header: Header {
            stamp,
            frame_id: "gps_link".into(),
        },
        status: NavSatStatus {
            status: if fix.fix_quality == 4 { 2 } else { 0 },
            service: SERVICE_GPS,
        },
        latitude: fix.lat_deg,
        longitude: fix.lon_deg,
        altitude: fix.alt_m + GEOID_SEPARATION_M,
        position_covariance: [h2, 0.0, 0.0, 0.0, h2, 0.0, 0.0, 0.0, v2],
        position_covariance_type: COVARIANCE_TYPE_DIAGONAL_KNOWN,
    }
}

/// The velocity of a fix as a TwistStamped in ENU (no angular rate).
fn twist(fix: &GnssFix, stamp: Time) -> TwistStamped {
    let [x, y, z] = fix.vel_enu_m_s;
    TwistStamped {
        header: Header {
            stamp,
            frame_id: "enu".into(),
        },
        twist: Twist {
            linear: Vector3 { x, y, z },
            angular: Vector3::default(),
        },
    }
}

/// The Imu message of one sample: no orientation (covariance[0] = −1 by the message's
/// convention), rates and specific force without covariance.
fn imu(accel: [f64; 3], gyro: [f64; 3], stamp: Time) -> Imu {
    let mut orientation_covariance = [0.0; 9];
    orientation_covariance[0] = -1.0;
    let [ax, ay, az] = accel;
    let [gx, gy, gz] = gyro;
    Imu {
        header: Header {
            stamp,
            frame_id: "imu_link".into(),
        },
        orientation: Quaternion::default(),
        orientation_covariance,
        angular_velocity: Vector3 {
            x: gx,
            y: gy,
            z: gz,
        },
        angular_velocity_covariance: [0.0; 9],
        linear_acceleration: Vector3 {
            x: ax,
            y: ay,
            z: az,
        },
        linear_acceleration_covariance: [0.0; 9],
    }
}
