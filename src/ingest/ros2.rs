//! ROS 2 messages the ingest layer reads from MCAP: `sensor_msgs/msg/Imu` and
//! `sensor_msgs/msg/NavSatFix`, as serde structs in CDR field order (both directions, so
//! the synthetic-campaign generator writes with the same types), and their `.msg`
//! definitions for MCAP schemas. Reading MCAP files is `mcap`'s job.
//!
//! ```
//! use seakeep::ingest::ros2::{Imu, decode_cdr, encode_cdr};
//! let mut imu = Imu::default();
//! imu.linear_acceleration.z = 9.80665;
//! let back: Imu = decode_cdr(&encode_cdr(&imu).unwrap()).unwrap();
//! assert_eq!(back.linear_acceleration.z, 9.80665);
//! ```

use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds since the Unix epoch.
    pub sec: i32,
    /// Nanoseconds, 0..1e9.
    pub nanosec: u32,
}

impl Time {
    /// Seconds as f64.
    pub fn seconds(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }

    /// From seconds (floor to whole seconds, rest in nanoseconds).
    pub fn from_seconds(t_s: f64) -> Time {
        let sec = t_s.floor();
        let nanosec = ((t_s - sec) * 1e9).round().min(999_999_999.0) as u32;
        Time {
            sec: sec as i32,
            nanosec,
        }
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Acquisition time.
    pub stamp: Time,
    /// Frame the data are in.
    pub frame_id: String,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl Quaternion {
    /// Z-Y-X Euler angles (roll, pitch, yaw), rad, of this unit quaternion:
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)` (conventions.md). Pitch is clamped to ±π/2 when
    /// rounding puts `2(wy − zx)` just outside ±1.
    ///
    /// Formulas: Diebel, "Representing Attitude: Euler Angles, Unit Quaternions, and Rotation
    /// Vectors" (2006), eq. 290 for the 3-2-1 sequence.
    pub fn to_euler_zyx(&self) -> (f64, f64, f64) {
        let Quaternion { x, y, z, w } = *self;
        let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
        let pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
        let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
        (roll, pitch, yaw)
    }

    /// The unit quaternion of Z-Y-X Euler angles, rad (inverse of [`Self::to_euler_zyx`]).
    pub fn from_euler_zyx(roll: f64, pitch: f64, yaw: f64) -> Quaternion {
        let (sr, cr) = (roll / 2.0).sin_cos();
        let (sp, cp) = (pitch / 2.0).sin_cos();
        let (sy, cy) = (yaw / 2.0).sin_cos();
        Quaternion {
            w: cr * cp * cy + sr * sp * sy,
            x: sr * cp * cy - cr * sp * sy,
            y: cr * sp * cy + sr * cp * sy,
            z: cr * cp * sy - sr * sp * cy,
        }
    }
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// `sensor_msgs/msg/Imu` (REP 145: SI units, FLU body; covariance[0] = −1 means "not
/// provided").
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Imu {
    /// Stamp and frame.
    pub header: Header,
    /// Attitude.
    pub orientation: Quaternion,
    /// Row-major 3×3; `[0] = -1` when there is no orientation.
    pub orientation_covariance: [f64; 9],
    /// Body rates, rad/s.
    pub angular_velocity: Vector3,
    /// Row-major 3×3.
    pub angular_velocity_covariance: [f64; 9],
    /// Specific force, m/s².
    pub linear_acceleration: Vector3,
    /// Row-major 3×3.
    pub linear_acceleration_covariance: [f64; 9],
}

/// `sensor_msgs/msg/NavSatStatus`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct NavSatStatus {
    /// −1 no fix, 0 fix, 1 SBAS, 2 GBAS.
    pub status: i8,
    /// Bit mask of GNSS services.
    pub service: u16,
}

/// `sensor_msgs/msg/NavSatFix`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct NavSatFix {
    /// Stamp and frame.
    pub header: Header,
    /// Fix status.
    pub status: NavSatStatus,
    /// Degrees, north positive.
    pub latitude: f64,
    /// Degrees, east positive.
    pub longitude: f64,
    /// Metres above the WGS 84 ellipsoid.
    pub altitude: f64,
    /// Row-major 3×3, m².
    pub position_covariance: [f64; 9],
    /// 0 unknown, 1 approximated, 2 diagonal known, 3 known.
    pub position_covariance_type: u8,
}

impl NavSatFix {
    /// The GGA fix-quality code of the status: no fix 0, fix 1, SBAS or GBAS
    /// (differential) 2.
    pub fn gga_quality(&self) -> f64 {
        match self.status.status {
            s if s < 0 => 0.0,
            0 => 1.0,
            _ => 2.0,
        }
    }
}

/// Decodes a CDR message (with its 4-byte encapsulation header, either endianness).
///
/// # Errors
/// The CDR decoder's message when the bytes do not hold a `T`.
pub fn decode_cdr<T: for<'de> Deserialize<'de>>(data: &[u8]) -> Result<T, String> {
    cdr::deserialize::<T>(data).map_err(|e| e.to_string())
}

/// Encodes a message as little-endian CDR with its encapsulation header, as ROS 2 does.
///
/// # Errors
/// The CDR encoder's message (it fails only on types CDR cannot hold).
pub fn encode_cdr<T: Serialize>(msg: &T) -> Result<Vec<u8>, String> {
    cdr::serialize::<_, _, cdr::CdrLe>(msg, cdr::Infinite).map_err(|e| e.to_string())
}

const HEADER_DEFS: &str =
    "================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
";

/// Schema name of [`Imu`].
pub const IMU_SCHEMA: &str = "sensor_msgs/msg/Imu";
/// Schema name of [`NavSatFix`].
pub const NAVSATFIX_SCHEMA: &str = "sensor_msgs/msg/NavSatFix";

/// The `ros2msg` schema text of `sensor_msgs/msg/Imu` with its dependencies.
pub fn imu_msgdef() -> String {
    format!(
        "std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
{HEADER_DEFS}================================================================================
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
"
    )
}

/// The `ros2msg` schema text of `sensor_msgs/msg/NavSatFix` with its dependencies.
pub fn navsatfix_msgdef() -> String {
    format!(
        "std_msgs/Header header
sensor_msgs/NavSatStatus status
float64 latitude
float64 longitude
float64 altitude
float64[9] position_covariance
uint8 position_covariance_type
{HEADER_DEFS}================================================================================
MSG: sensor_msgs/NavSatStatus
int8 status
uint16 service
"
    )
}
