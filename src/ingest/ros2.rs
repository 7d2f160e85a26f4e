//! ROS 2 messages the ingest layer reads from MCAP: `sensor_msgs/msg/Imu`,
//! `sensor_msgs/msg/NavSatFix` and the velocity topics of GNSS drivers,
//! `geometry_msgs/msg/TwistStamped` and `geometry_msgs/msg/TwistWithCovarianceStamped`
//! (linear velocity in the world frame: ENU per REP 103/105), as serde structs in CDR
//! field order (CDR is positional), their schema names and `ros2msg` definitions for MCAP,
//! and CDR encoding and decoding. The one owner of these messages: `ingest::mcap` reads
//! with them and the synthetic-campaign generator (`synth`) writes with them. Reading
//! MCAP files is `ingest::mcap`'s job, writing them `synth`'s.
//!
//! ```
//! use seakeep::ingest::ros2::{Imu, decode_cdr, encode_cdr};
//! let mut imu = Imu::default();
//! imu.linear_acceleration.z = 9.80665;
//! let back: Imu = decode_cdr(&encode_cdr(&imu).unwrap()).unwrap();
//! assert_eq!(back.linear_acceleration.z, 9.80665);
//! // 4-byte encapsulation header (CDR little endian), then int32 and uint32
//! let bytes = encode_cdr(&seakeep::ingest::ros2::Time { sec: 1, nanosec: 2 }).unwrap();
//! assert_eq!(bytes, [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0]);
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
    /// The 1-σ vertical accuracy, m: the root of `position_covariance[8]` (the up-up
    /// variance of the ENU covariance), or NaN when the covariance type is unknown (0) or
    /// the variance is negative or not finite.
    pub fn alt_std_m(&self) -> f64 {
        let var = self.position_covariance[8];
        if self.position_covariance_type == 0 || !var.is_finite() || var < 0.0 {
            f64::NAN
        } else {
            var.sqrt()
        }
    }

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

/// `geometry_msgs/msg/Twist`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear velocity, m/s (a GNSS driver's: world ENU).
    pub linear: Vector3,
    /// Angular velocity, rad/s.
    pub angular: Vector3,
}

/// `geometry_msgs/msg/TwistStamped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The velocity.
    pub twist: Twist,
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The velocity.
    pub twist: Twist,
    /// Row-major 6×6 over (x, y, z, rot x, rot y, rot z), (m/s)² and (rad/s)²: the
    /// `float64[36]` of the message as six rows (the same CDR bytes; serde has no arrays
    /// longer than 32).
    pub covariance: [[f64; 6]; 6],
}

impl Default for TwistWithCovariance {
    fn default() -> Self {
        TwistWithCovariance {
            twist: Twist::default(),
            covariance: [[0.0; 6]; 6],
        }
    }
}

impl TwistWithCovariance {
    /// The 1-σ of one linear velocity component, m/s: the root of the mean of the three
    /// linear variances (diagonal 0, 7, 14), or NaN when the covariance is unknown (all
    /// zero, the convention of GNSS drivers, or a negative first element).
    pub fn vel_std_m_s(&self) -> f64 {
        let c = &self.covariance;
        let (a, b, d) = (c[0][0], c[1][1], c[2][2]);
        let known = a >= 0.0 && b >= 0.0 && d >= 0.0 && (a + b + d) > 0.0;
        let mean = (a + b + d) / 3.0;
        if known && mean.is_finite() {
            mean.sqrt()
        } else {
            f64::NAN
        }
    }
}

/// `geometry_msgs/msg/TwistWithCovarianceStamped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovarianceStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The velocity and its covariance.
    pub twist: TwistWithCovariance,
}

/// Decodes a CDR message (with its 4-byte encapsulation header, either endianness) of a
/// type that starts with a `std_msgs/Header`, as every type here does.
///
/// # Errors
/// The CDR decoder's message when the bytes do not hold a `T`; a header whose `frame_id`
/// is longer than the message (the decoder would allocate and zero the length it reads,
/// up to 4 GiB per message, before finding the bytes missing).
pub fn decode_cdr<T: for<'de> Deserialize<'de>>(data: &[u8]) -> Result<T, String> {
    // Encapsulation (4), stamp sec and nanosec (8), then the string's u32 length.
    if let (Some(kind), Some(len)) = (data.get(1), data.get(12..16)) {
        let len: [u8; 4] = len.try_into().unwrap_or_default();
        let len = if kind & 1 == 1 {
            u32::from_le_bytes(len)
        } else {
            u32::from_be_bytes(len)
        };
        let room = data.len() - 16;
        if len as usize > room {
            return Err(format!(
                "header.frame_id of {len} bytes in a message with {room} bytes left"
            ));
        }
    }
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

/// Schema name of [`TwistStamped`].
pub const TWIST_STAMPED_SCHEMA: &str = "geometry_msgs/msg/TwistStamped";
/// Schema name of [`TwistWithCovarianceStamped`].
pub const TWIST_COV_STAMPED_SCHEMA: &str = "geometry_msgs/msg/TwistWithCovarianceStamped";

const TWIST_DEFS: &str =
    "================================================================================
MSG: geometry_msgs/Twist
Vector3 linear
Vector3 angular
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
";

/// The `ros2msg` schema text of `geometry_msgs/msg/TwistStamped` with its dependencies.
pub fn twist_stamped_msgdef() -> String {
    format!("std_msgs/Header header\ngeometry_msgs/Twist twist\n{HEADER_DEFS}{TWIST_DEFS}")
}

/// The `ros2msg` schema text of `geometry_msgs/msg/TwistWithCovarianceStamped` with its
/// dependencies.
pub fn twist_cov_stamped_msgdef() -> String {
    format!(
        "std_msgs/Header header
geometry_msgs/TwistWithCovariance twist
{HEADER_DEFS}================================================================================
MSG: geometry_msgs/TwistWithCovariance
Twist twist
float64[36] covariance
{TWIST_DEFS}"
    )
}

/// The `ros2msg` schema text of `sensor_msgs/msg/Imu` with its dependencies: the message
/// definition followed by those of the types it uses, each after a separator line and
/// `MSG: pkg/Type` (the layout `ros2 bag record` writes into MCAP, with the defaults of
/// `geometry_msgs/Quaternion`).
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
float64 x 0
float64 y 0
float64 z 0
float64 w 1
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
"
    )
}

/// The `ros2msg` schema text of `sensor_msgs/msg/NavSatFix` with its dependencies and the
/// constants of the covariance type, fix status and service (see [`imu_msgdef`]).
pub fn navsatfix_msgdef() -> String {
    format!(
        "std_msgs/Header header
NavSatStatus status
float64 latitude
float64 longitude
float64 altitude
float64[9] position_covariance
uint8 COVARIANCE_TYPE_UNKNOWN = 0
uint8 COVARIANCE_TYPE_APPROXIMATED = 1
uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2
uint8 COVARIANCE_TYPE_KNOWN = 3
uint8 position_covariance_type
{HEADER_DEFS}================================================================================
MSG: sensor_msgs/NavSatStatus
int8 STATUS_NO_FIX = -1
int8 STATUS_FIX = 0
int8 STATUS_SBAS_FIX = 1
int8 STATUS_GBAS_FIX = 2
int8 status
uint16 SERVICE_GPS = 1
uint16 SERVICE_GLONASS = 2
uint16 SERVICE_COMPASS = 4
uint16 SERVICE_GALILEO = 8
uint16 service
"
    )
}
