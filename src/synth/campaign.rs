//! The built-in campaign: the 40-run trial plan (sea state × speed × heading), the
//! sensor positions, and the formats and faults of each run. Simulating a run is
//! [`super::run`]'s job; writing its files is [`super::write`]'s.
//!
//! ```
//! use seakeep::synth::campaign::plan;
//! let runs = plan(40, 300.0, 200.0, 7);
//! assert_eq!(runs.len(), 40);
//! assert!(runs.iter().any(|r| !r.faults.is_empty()));
//! ```

use std::fmt;

use super::boat::SeaConditions;
use super::encounter::Heading;
use super::sea::{DEFAULT_GAMMA, Spectrum, SpectrumKind, uniform01};
pub use super::sensors::{GnssKind, ImuGrade};
use super::{SynthError, seeded_rng};

// Paths of the first version of this module, where simulating a run lived.
pub use super::run::{FaultRecord, RunData, Truth, simulate_run};

/// The random stream of the plan's condition jitter (the run's others are in [`super::run`]).
const STREAM_PLAN: u64 = 5;

/// Accelerometer A1 from the reference point (pilot seat), body FLU, m (forward, low).
pub const R_REF_ACCEL_M: [f64; 3] = [2.0, 0.0, -0.6];
/// The gyro sits under the pilot's seat: at the reference point.
pub const R_REF_GYRO_M: [f64; 3] = [0.0, 0.0, 0.0];
/// GNSS antenna from the reference point, body FLU, m (on the arch, aft and high).
pub const R_REF_GNSS_M: [f64; 3] = [-0.8, 0.0, 1.6];
/// Height of the antenna above the sea at rest, m.
pub const GNSS_HEIGHT_M: f64 = 2.6;
/// Start of every run's track (off Bandar Abbas, Persian Gulf), degrees.
pub const START_LAT_LON_DEG: (f64, f64) = (26.95, 56.30);
/// Direction the waves come from, degrees true: the Gulf's north-westerly Shamal.
pub const WAVES_FROM_DEG: f64 = 315.0;
/// How the IMU log of a run is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImuFormat {
    /// CSV, `,`, time in s, m/s² and rad/s, FLU.
    CsvSi,
    /// CSV, `;`, time in ms, g and deg/s, FRD (a marine motion logger).
    CsvMarine,
    /// CSV without time column (uniform rate), g and deg/s, FLU.
    CsvNoTime,
    /// MCAP with ROS 2 `sensor_msgs/msg/Imu` on `/imu/data`.
    Mcap,
}

impl ImuFormat {
    /// The file the IMU log is written to in the run's folder.
    pub fn file_name(self) -> &'static str {
        match self {
            ImuFormat::Mcap => MCAP_LOG,
            _ => "imu.csv",
        }
    }
}

/// The run's MCAP log: the IMU's, and the GNSS's when it is logged there too.
const MCAP_LOG: &str = "log.mcap";

/// How the GNSS log of a run is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GpsFormat {
    /// CSV: time s, lat/lon deg, sog knots, cog deg.
    Csv,
    /// NMEA 0183 text: GGA, RMC and VTG per fix.
    Nmea,
    /// ROS 2 `sensor_msgs/msg/NavSatFix` on `/gps/fix` in the IMU's MCAP file.
    Mcap,
}

impl GpsFormat {
    /// The file the GNSS log is written to in the run's folder.
    pub fn file_name(self) -> &'static str {
        match self {
            GpsFormat::Csv => "gps.csv",
            GpsFormat::Nmea => "gps.nmea",
            GpsFormat::Mcap => MCAP_LOG,
        }
    }
}

/// A sensor fault injected into a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fault {
    /// A few IMU samples missing (fewer than ten: a dropout, not a gap).
    Dropout,
    /// Half a second of IMU samples missing (the logger stalled).
    Gap,
    /// Accelerometer clipping at a ±2 g range: the peaks of the vertical acceleration
    /// (slams, and the steepest encounters at speed) clip.
    Saturation,
    /// One gyro_x sample off by 3 rad/s.
    Spike,
    /// GNSS fixes frozen (time advancing) for 15 s.
    StuckGps,
}

impl Fault {
    /// The name in manifests and fault lists.
    pub fn as_str(self) -> &'static str {
        match self {
            Fault::Dropout => "dropout",
            Fault::Gap => "gap",
            Fault::Saturation => "saturation",
            Fault::Spike => "spike",
            Fault::StuckGps => "stuck_gps",
        }
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Everything that defines one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Position in the campaign, 0-based.
    pub index: usize,
    /// Trial id, e.g. `hsb-07-ss2-25kn-head`.
    pub id: String,
    /// WMO sea state code 1..5.
    pub sea_state: u8,
    /// The wave spectrum.
    pub spectrum: Spectrum,
    /// cos^n spreading exponent (`None`: long-crested).
    pub spreading_n: Option<f64>,
    /// Speed, knots.
    pub speed_kn: f64,
    /// Relative heading.
    pub heading: Heading,
    /// IMU log format.
    pub imu_format: ImuFormat,
    /// GNSS log format.
    pub gps_format: GpsFormat,
    /// Faults to inject.
    pub faults: Vec<Fault>,
    /// Duration, s.
    pub duration_s: f64,
    /// IMU sample rate, Hz.
    pub fs_hz: f64,
    /// GNSS rate, Hz.
    pub gnss_hz: f64,
    /// Campaign seed.
    pub seed: u64,
    /// Kind of GNSS receiver (`standalone` by default).
    pub gnss: GnssKind,
    /// Grade of the IMU (`mems` by default).
    pub imu: ImuGrade,
}

impl RunSpec {
    /// The conditions like the paper's particular run: sea state 2–3, head seas,
    /// planing at 25 knots or more (vertical motion mostly in 0.5–5 Hz).
    pub fn is_paper_like(&self) -> bool {
        (2..=3).contains(&self.sea_state) && self.heading == Heading::Head && self.speed_kn >= 25.0
    }

    /// The sea as the boat meets it.
    pub fn sea(&self) -> SeaConditions {
        SeaConditions {
            spectrum: self.spectrum,
            spreading_n: self.spreading_n,
            speed_kn: self.speed_kn,
            wave_heading_deg: self.heading.wave_heading_deg(),
        }
    }

    /// True course, degrees: the boat meets waves from [`WAVES_FROM_DEG`] at its heading.
    pub fn course_deg(&self) -> f64 {
        (WAVES_FROM_DEG - 180.0 + self.heading.wave_heading_deg()).rem_euclid(360.0)
    }

    /// Checks the duration, rates and conditions.
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] naming the value.
    pub fn validate(&self) -> Result<(), SynthError> {
        self.spectrum.validate()?;
        if self.sea_state > 7 {
            return Err(SynthError::invalid(
                "sea_state",
                f64::from(self.sea_state),
                "WMO sea states 0..7 are modelled",
            ));
        }
        if !(self.duration_s >= 10.0 && self.duration_s <= 86_400.0) {
            return Err(SynthError::invalid(
                "duration_s",
                self.duration_s,
                "give 10 s to 1 day",
            ));
        }
        if !(100.0..=400.0).contains(&self.fs_hz) {
            return Err(SynthError::invalid(
                "rate_hz",
                self.fs_hz,
                "IMU rates of 100..400 Hz are supported",
            ));
        }
        if !(1.0..=20.0).contains(&self.gnss_hz) {
            return Err(SynthError::invalid(
                "gnss_hz",
                self.gnss_hz,
                "GNSS rates of 1..20 Hz are supported",
            ));
        }
        if !(0.0..=60.0).contains(&self.speed_kn) {
            return Err(SynthError::invalid(
                "speed_kn",
                self.speed_kn,
                "give 0..60 knots",
            ));
        }
        Ok(())
    }
}

/// Significant wave height (m) and peak period (s) of a WMO sea state for the short
/// fetches of the Persian Gulf (mid-band Hs of WMO code 3700; steep, short-period
/// wind seas, Tp ≈ 4.5 √Hs).
pub fn sea_state_hs_tp(sea_state: u8) -> (f64, f64) {
    match sea_state {
        0 => (0.0, 2.0),
        1 => (0.1, 2.0),
        2 => (0.35, 3.0),
        3 => (0.9, 4.2),
        4 => (1.6, 5.5),
        5 => (2.6, 6.8),
        6 => (4.5, 8.5),
        _ => (7.0, 10.5),
    }
}

/// The trial plan: (sea state, speed kn, heading) of the 40 runs, by sea state as a
/// campaign goes from day to day. Weighted like a season in the Persian Gulf: mostly
/// sea states 1–3, a few rough days; the higher the sea, the lower the speeds.
pub const MATRIX: [(u8, f64, Heading); 40] = {
    use Heading::*;
    [
        (1, 25.0, Head),
        (1, 35.0, Head),
        (1, 45.0, Head),
        (1, 45.0, Bow),
        (1, 35.0, Beam),
        (1, 45.0, Beam),
        (1, 35.0, Quartering),
        (1, 45.0, Following),
        (2, 25.0, Head),
        (2, 35.0, Head),
        (2, 45.0, Head),
        (2, 40.0, Head),
        (2, 30.0, Bow),
        (2, 40.0, Bow),
        (2, 45.0, Bow),
        (2, 20.0, Beam),
        (2, 30.0, Beam),
        (2, 40.0, Beam),
        (2, 25.0, Quartering),
        (2, 35.0, Quartering),
        (2, 45.0, Quartering),
        (2, 25.0, Following),
        (2, 35.0, Following),
        (2, 45.0, Following),
        (3, 20.0, Head),
        (3, 30.0, Head),
        (3, 40.0, Head),
        (3, 30.0, Bow),
        (3, 20.0, Beam),
        (3, 30.0, Beam),
        (3, 30.0, Quartering),
        (3, 20.0, Following),
        (3, 30.0, Following),
        (3, 40.0, Following),
        (4, 15.0, Head),
        (4, 25.0, Head),
        (4, 20.0, Bow),
        (4, 15.0, Beam),
        (4, 25.0, Following),
        (5, 12.0, Head),
    ]
};

/// Faults injected by plan position (0-based), a few per campaign.
fn planned_faults(index: usize) -> Vec<Fault> {
    match index % 40 {
        6 => vec![Fault::Dropout],
        33 => vec![Fault::Gap],
        8 | 27 => vec![Fault::Spike],
        9 | 30 => vec![Fault::StuckGps],
        26 => vec![Fault::Saturation],
        _ => Vec::new(),
    }
}

/// The campaign's runs: run i takes row `i mod 40` of [`MATRIX`]; its Hs and Tp vary by
/// ±10 % and ±8 % around the sea state's (from the seed), as real conditions do.
///
/// * `runs`: how many; `duration_s`: each run's length, s; `fs_hz`: IMU rate, Hz;
///   `seed`: the campaign seed.
pub fn plan(runs: usize, duration_s: f64, fs_hz: f64, seed: u64) -> Vec<RunSpec> {
    (0..runs)
        .map(|i| {
            let (ss, speed_kn, heading) = MATRIX[i % 40];
            let (hs0, tp0) = sea_state_hs_tp(ss);
            let mut rng = seeded_rng(seed, i as u64, STREAM_PLAN);
            let hs_m = hs0 * (0.9 + 0.2 * uniform01(&mut rng));
            let tp_s = tp0 * (0.92 + 0.16 * uniform01(&mut rng));
            let imu_format = match (i % 5, i % 3) {
                (3, _) => ImuFormat::Mcap,
                (_, 0) => ImuFormat::CsvSi,
                (_, 1) => ImuFormat::CsvMarine,
                _ => ImuFormat::CsvNoTime,
            };
            let gps_format = match (imu_format, i % 4) {
                (ImuFormat::Mcap, _) => GpsFormat::Mcap,
                (_, 1) => GpsFormat::Nmea,
                _ => GpsFormat::Csv,
            };
            let spec = Spectrum {
                kind: SpectrumKind::Jonswap {
                    gamma: DEFAULT_GAMMA,
                },
                hs_m,
                tp_s,
            };
            RunSpec {
                index: i,
                id: format!("hsb-{:02}-ss{ss}-{speed_kn:.0}kn-{heading}", i + 1),
                sea_state: ss,
                spectrum: spec,
                spreading_n: Some(if i % 2 == 0 { 2.0 } else { 4.0 }),
                speed_kn,
                heading,
                imu_format,
                gps_format,
                faults: planned_faults(i),
                duration_s,
                fs_hz,
                gnss_hz: if i % 2 == 0 { 5.0 } else { 10.0 },
                seed,
                gnss: GnssKind::default(),
                imu: ImuGrade::default(),
            }
        })
        .collect()
}
