//! The toolkit's units and the frames of the canonical channels: [`Unit`] is the one
//! vocabulary every layer names a unit in (a source's columns, requirement limits,
//! statistics, figure axes); which unit a channel may be declared in, the factor to SI,
//! and the sign change from FRD to FLU. Reading files is the readers' job.

use serde::{Deserialize, Serialize};

/// Standard gravity, m/s² (CGPM 1901, ISO 80000-3): the factor of the unit `g`.
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// One international knot, m/s (1852 m per hour, exactly).
pub const KNOT_MPS: f64 = 1852.0 / 3600.0;

/// One km/h in m/s.
pub const KMH_MPS: f64 = 1000.0 / 3600.0;

/// The canonical channels (conventions.md), in frame order: the GNSS height `alt` (m, up)
/// and velocity `vel_e`, `vel_n`, `vel_u` (m/s, world ENU), their 1-σ accuracies `alt_std`
/// (m) and `vel_std` (m/s, per velocity component) where a source gives them, and
/// `gps_fix` (GGA fix quality code: 0 none, 1 GPS, 2 differential, 4 RTK fixed, 5 RTK
/// float, ...).
pub const CANONICAL_CHANNELS: &[&str] = &[
    "accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z", "roll", "pitch", "yaw", "lat",
    "lon", "sog", "cog", "heave", "alt", "vel_e", "vel_n", "vel_u", "alt_std", "vel_std",
    "gps_fix",
];

/// Whether `channel` is a 1-σ accuracy a receiver reports (`alt_std`, `vel_std`), not a
/// measurement: it steps when the fix changes and is not checked for spikes.
pub fn is_accuracy(channel: &str) -> bool {
    matches!(channel, "alt_std" | "vel_std")
}

/// The physical quantity a channel holds, which fixes the units it may be declared in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Specific force, m/s².
    Acceleration,
    /// Angular rate, rad/s.
    AngularRate,
    /// Attitude or course angle, rad.
    Angle,
    /// Geodetic latitude or longitude, degrees (kept in degrees, as conventions.md says).
    Position,
    /// Speed or velocity component, m/s.
    Speed,
    /// Length, m.
    Length,
    /// A dimensionless code.
    Code,
}

impl Quantity {
    /// The quantity of canonical channel `channel`, or `None` when it is not canonical.
    pub fn of_channel(channel: &str) -> Option<Quantity> {
        Some(match channel {
            "accel_x" | "accel_y" | "accel_z" => Quantity::Acceleration,
            "gyro_x" | "gyro_y" | "gyro_z" => Quantity::AngularRate,
            "roll" | "pitch" | "yaw" | "cog" => Quantity::Angle,
            "lat" | "lon" => Quantity::Position,
            "sog" | "vel_e" | "vel_n" | "vel_u" | "vel_std" => Quantity::Speed,
            "heave" | "alt" | "alt_std" => Quantity::Length,
            "gps_fix" => Quantity::Code,
            _ => return None,
        })
    }

    /// The unit names accepted for this quantity, for hints.
    pub fn accepted(self) -> &'static str {
        match self {
            Quantity::Acceleration => "m/s^2, g",
            Quantity::AngularRate => "rad/s, deg/s",
            Quantity::Angle => "rad, deg",
            Quantity::Position => "deg",
            Quantity::Speed => "m/s, knots, km/h",
            Quantity::Length => "m, mm",
            Quantity::Code => "1",
        }
    }
}

/// A unit of the toolkit: the units a source may declare for a channel, and those results
/// are stated in (requirement limits, statistics, figure axes, replay fields). Written and
/// read as its [`Unit::name`] (`m/s^2`, `deg/s`); drawn as its [`Unit::symbol`] (`m/s²`).
///
/// # Example
/// ```
/// use seakeep::ingest::units::Unit;
/// let u: Unit = "deg/s^2".parse().unwrap();
/// assert_eq!((u.name(), u.symbol()), ("deg/s^2", "deg/s²"));
/// assert_eq!(u.si(), (Unit::RadPerSecond2, std::f64::consts::PI / 180.0));
/// assert_eq!(Unit::of_column("heave_accel_mps2"), Some(Unit::MetrePerSecond2));
/// assert!("furlong".parse::<Unit>().unwrap_err().contains("unknown unit 'furlong'"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "&'static str")]
pub enum Unit {
    /// m/s².
    MetrePerSecond2,
    /// Standard gravity, 9.80665 m/s².
    G,
    /// rad/s.
    RadPerSecond,
    /// deg/s.
    DegPerSecond,
    /// rad/s² (an angular acceleration: results only, no source channel is one).
    RadPerSecond2,
    /// deg/s² (results only).
    DegPerSecond2,
    /// rad.
    Rad,
    /// deg.
    Deg,
    /// m/s.
    MetrePerSecond,
    /// International knot, 0.514444 m/s.
    Knot,
    /// km/h.
    KmPerHour,
    /// m.
    Metre,
    /// mm.
    Millimetre,
    /// Newton (actuator forces: results only).
    Newton,
    /// Watt (actuator power: results only).
    Watt,
    /// Dimensionless.
    One,
}

impl Unit {
    /// Every unit, in declaration order.
    pub const ALL: [Unit; 16] = [
        Unit::MetrePerSecond2,
        Unit::G,
        Unit::RadPerSecond,
        Unit::DegPerSecond,
        Unit::RadPerSecond2,
        Unit::DegPerSecond2,
        Unit::Rad,
        Unit::Deg,
        Unit::MetrePerSecond,
        Unit::Knot,
        Unit::KmPerHour,
        Unit::Metre,
        Unit::Millimetre,
        Unit::Newton,
        Unit::Watt,
        Unit::One,
    ];

    /// Parses a unit name as written in a trial file (case-sensitive).
    pub fn parse(name: &str) -> Option<Unit> {
        Unit::ALL.into_iter().find(|u| u.name() == name)
    }

    /// The unit's name as written in a trial, requirement or summary file.
    pub fn name(self) -> &'static str {
        match self {
            Unit::MetrePerSecond2 => "m/s^2",
            Unit::G => "g",
            Unit::RadPerSecond => "rad/s",
            Unit::DegPerSecond => "deg/s",
            Unit::RadPerSecond2 => "rad/s^2",
            Unit::DegPerSecond2 => "deg/s^2",
            Unit::Rad => "rad",
            Unit::Deg => "deg",
            Unit::MetrePerSecond => "m/s",
            Unit::Knot => "knots",
            Unit::KmPerHour => "km/h",
            Unit::Metre => "m",
            Unit::Millimetre => "mm",
            Unit::Newton => "N",
            Unit::Watt => "W",
            Unit::One => "1",
        }
    }

    /// The suffix that names the unit in a column or field name (`heave_accel_mps2`,
    /// `roll_rate_degps`, `force1_n`); `None` for a dimensionless value, whose name has
    /// no unit.
    pub fn suffix(self) -> Option<&'static str> {
        Some(match self {
            Unit::MetrePerSecond2 => "mps2",
            Unit::G => "g",
            Unit::RadPerSecond => "radps",
            Unit::DegPerSecond => "degps",
            Unit::RadPerSecond2 => "radps2",
            Unit::DegPerSecond2 => "degps2",
            Unit::Rad => "rad",
            Unit::Deg => "deg",
            Unit::MetrePerSecond => "mps",
            Unit::Knot => "kn",
            Unit::KmPerHour => "kmh",
            Unit::Metre => "m",
            Unit::Millimetre => "mm",
            Unit::Newton => "n",
            Unit::Watt => "w",
            Unit::One => return None,
        })
    }

    /// The unit a column or field name ends in (`_` then [`Unit::suffix`]), or `None`.
    pub fn of_column(name: &str) -> Option<Unit> {
        let (_, suffix) = name.rsplit_once('_')?;
        Unit::ALL.into_iter().find(|u| u.suffix() == Some(suffix))
    }

    /// The unit as drawn on a figure's axis or in a field's description: the name with
    /// `^2` as `²` (`m/s²`).
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::MetrePerSecond2 => "m/s²",
            Unit::RadPerSecond2 => "rad/s²",
            Unit::DegPerSecond2 => "deg/s²",
            other => other.name(),
        }
    }

    /// The SI unit of the same quantity (rad for angles), and the factor that takes a
    /// value in this unit to it: `(Unit::Metre, 1e-3)` for mm.
    pub fn si(self) -> (Unit, f64) {
        let deg = std::f64::consts::PI / 180.0;
        match self {
            Unit::G => (Unit::MetrePerSecond2, STANDARD_GRAVITY_MPS2),
            Unit::DegPerSecond => (Unit::RadPerSecond, deg),
            Unit::DegPerSecond2 => (Unit::RadPerSecond2, deg),
            Unit::Deg => (Unit::Rad, deg),
            Unit::Knot => (Unit::MetrePerSecond, KNOT_MPS),
            Unit::KmPerHour => (Unit::MetrePerSecond, KMH_MPS),
            Unit::Millimetre => (Unit::Metre, 1e-3),
            si => (si, 1.0),
        }
    }

    /// The quantities this unit can measure.
    fn fits(self, quantity: Quantity) -> bool {
        matches!(
            (self, quantity),
            (Unit::MetrePerSecond2 | Unit::G, Quantity::Acceleration)
                | (
                    Unit::RadPerSecond | Unit::DegPerSecond,
                    Quantity::AngularRate
                )
                | (Unit::Rad | Unit::Deg, Quantity::Angle)
                | (Unit::Deg, Quantity::Position)
                | (
                    Unit::MetrePerSecond | Unit::Knot | Unit::KmPerHour,
                    Quantity::Speed
                )
                | (Unit::Metre | Unit::Millimetre, Quantity::Length)
                | (Unit::One, Quantity::Code)
        )
    }

    /// The factor that takes a value in this unit to the channel's canonical unit
    /// (SI, except latitude and longitude, which stay in degrees).
    ///
    /// # Errors
    /// `None` when the unit does not measure `quantity` (knots for an acceleration).
    ///
    /// # Example
    /// ```
    /// use seakeep::ingest::units::{Quantity, Unit};
    /// let k = Unit::Knot.factor_to_canonical(Quantity::Speed).unwrap();
    /// assert!((k - 0.514444).abs() < 1e-6);
    /// ```
    pub fn factor_to_canonical(self, quantity: Quantity) -> Option<f64> {
        if !self.fits(quantity) {
            return None;
        }
        // Latitude and longitude stay in degrees; every other channel is SI.
        Some(if quantity == Quantity::Position {
            1.0
        } else {
            self.si().1
        })
    }
}

impl std::fmt::Display for Unit {
    /// The name (`m/s^2`), padded to a width when one is given.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

impl std::str::FromStr for Unit {
    type Err = String;
    /// # Errors
    /// An unknown name: `unknown unit 'furlong' (expected m/s^2, g, ...)`.
    fn from_str(name: &str) -> Result<Unit, String> {
        Unit::parse(name).ok_or_else(|| {
            let names: Vec<&str> = Unit::ALL.iter().map(|u| u.name()).collect();
            format!("unknown unit '{name}' (expected {})", names.join(", "))
        })
    }
}

impl TryFrom<String> for Unit {
    type Error = String;
    fn try_from(name: String) -> Result<Unit, String> {
        name.parse()
    }
}

impl From<Unit> for &'static str {
    fn from(unit: Unit) -> &'static str {
        unit.name()
    }
}

/// The axes convention of a source's vectors and angles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Frame {
    /// x forward, y to port, z up (the toolkit's body frame, ROS REP 103).
    #[default]
    #[serde(rename = "FLU")]
    Flu,
    /// x forward, y to starboard, z down (NED world / FRD body: most marine sensors).
    #[serde(rename = "FRD")]
    Frd,
}

impl Frame {
    /// The sign that takes `channel` from this frame to FLU: FRD → FLU negates y and z
    /// components, pitch and yaw (a rotation about a negated axis changes sign) and heave
    /// (`heave = -Z_down`) and the vertical GNSS velocity (an FRD source's world frame is
    /// NED: `vel_u = -vel_d`; its north and east columns map to `vel_n`, `vel_e` as they
    /// are); roll, positions, the height `alt`, speed and course are unchanged
    /// (conventions.md, "Frames and signs").
    ///
    /// # Example
    /// ```
    /// use seakeep::ingest::units::Frame;
    /// assert_eq!(Frame::Frd.sign_to_flu("accel_z"), -1.0);
    /// assert_eq!(Frame::Frd.sign_to_flu("roll"), 1.0);
    /// ```
    pub fn sign_to_flu(self, channel: &str) -> f64 {
        match (self, channel) {
            (
                Frame::Frd,
                "accel_y" | "accel_z" | "gyro_y" | "gyro_z" | "pitch" | "yaw" | "heave" | "vel_u",
            ) => -1.0,
            _ => 1.0,
        }
    }

    /// `"FLU"` or `"FRD"`.
    pub fn name(self) -> &'static str {
        match self {
            Frame::Flu => "FLU",
            Frame::Frd => "FRD",
        }
    }
}

/// The plausible range of a canonical channel (canonical units), outside which a value is
/// taken as a sensor or transmission error. Wide on purpose: a planing hull slamming reaches
/// 10–20 g at the bow, so 50 g is the line; 2000 deg/s is the range of common MEMS gyros.
pub fn plausible_range(channel: &str) -> (f64, f64) {
    use std::f64::consts::PI;
    match channel {
        "accel_x" | "accel_y" | "accel_z" => {
            (-50.0 * STANDARD_GRAVITY_MPS2, 50.0 * STANDARD_GRAVITY_MPS2)
        }
        "gyro_x" | "gyro_y" | "gyro_z" => (-2000.0_f64.to_radians(), 2000.0_f64.to_radians()),
        "roll" | "pitch" => (-PI, PI),
        "yaw" => (-2.0 * PI, 2.0 * PI),
        "cog" => (-2.0 * PI, 2.0 * PI),
        "lat" => (-90.0, 90.0),
        "lon" => (-180.0, 180.0),
        // 60 m/s is 117 knots: faster than any high-speed boat.
        "sog" => (0.0, 60.0),
        "heave" => (-20.0, 20.0),
        // From the Dead Sea shore (-430 m) to 10 km: a boat's antenna is far inside.
        "alt" => (-500.0, 10_000.0),
        // 100 m/s per component: above any boat (sog's limit is 60 m/s).
        "vel_e" | "vel_n" | "vel_u" => (-100.0, 100.0),
        // A receiver without a fix reports accuracies of kilometres; a negative one is an error.
        "alt_std" => (0.0, 10_000.0),
        "vel_std" => (0.0, 100.0),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

/// Whether `channel` is an angle that wraps (interpolated after unwrapping).
pub fn wraps(channel: &str) -> bool {
    matches!(channel, "yaw" | "cog")
}
