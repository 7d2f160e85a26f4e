//! The built-in campaign: the 40-run trial plan (sea state × speed × heading), the
//! formats and faults of each run, and the simulation of one run from its plan to
//! sensor readings and truth. Writing the files is [`super::write`]'s job.
//!
//! ```
//! use seakeep::synth::campaign::plan;
//! let runs = plan(40, 300.0, 200.0, 7);
//! assert_eq!(runs.len(), 40);
//! assert!(runs.iter().any(|r| !r.faults.is_empty()));
//! ```

use std::fmt;

use crate::checks::RequirementSet;

use super::boat::{BoatParams, Motion, SeaConditions, synthesise_motion};
use super::encounter::Heading;
use super::sea::{DEFAULT_GAMMA, Spectrum, SpectrumKind, uniform01};
use super::sensors::{GnssFix, GnssModel, Measured, Triad, TriadModel, gnss_fixes};
use super::{SynthError, seeded_rng};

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
/// Accelerometer range of a normal run, g; the saturation run uses ±2 g.
const ACCEL_RANGE_G: f64 = 16.0;
const SATURATION_RANGE_G: f64 = 2.0;
/// IMU samples lost in an injected dropout: fewer than the 10 of a gap (trials/FORMAT.md).
const DROPOUT_SAMPLES: usize = 6;
/// Duration of an injected gap (logger stall), s.
const GAP_S: f64 = 0.5;
/// Duration of an injected stuck GNSS, s (or a fifth of the run if shorter).
const STUCK_GPS_S: f64 = 15.0;
/// Size of an injected spike on gyro_x, rad/s (about 170 °/s, within range).
const SPIKE_GYRO_RAD_S: f64 = 3.0;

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

/// A sensor fault injected into a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fault {
    /// A few IMU samples missing (fewer than ten: a dropout, not a gap).
    Dropout,
    /// Half a second of IMU samples missing (the logger stalled).
    Gap,
    /// Accelerometer clipping at a ±2 g range during slams.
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
            }
        })
        .collect()
}

/// A fault as injected: where and when.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultRecord {
    /// What.
    pub fault: Fault,
    /// Which source file: `imu` or `gps`.
    pub source: &'static str,
    /// Canonical channel(s) affected.
    pub channel: String,
    /// Start, s since the start of the run.
    pub t_start_s: f64,
    /// End, s (equal to the start for a single sample).
    pub t_end_s: f64,
    /// First affected sample of the source (0-based, before any dropout).
    pub sample: usize,
    /// Number of affected samples.
    pub samples: usize,
}

/// Truth at the reference point, one row per IMU sample.
#[derive(Debug, Clone, Default)]
pub struct Truth {
    /// Heave, m; its rate, m/s; and acceleration, m/s² (world vertical, up positive).
    pub heave: [Vec<f64>; 3],
    /// Roll: rad, rad/s, rad/s².
    pub roll: [Vec<f64>; 3],
    /// Pitch: rad, rad/s, rad/s².
    pub pitch: [Vec<f64>; 3],
    /// Encountered wave elevation at the CG, m.
    pub wave_m: Vec<f64>,
}

impl Truth {
    /// Largest |heave| (m), |roll| and |pitch| (rad).
    pub fn peaks(&self) -> [f64; 3] {
        let pk = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        [pk(&self.heave[0]), pk(&self.roll[0]), pk(&self.pitch[0])]
    }

    /// The truth series named as in a requirement set (`heave`, `roll_rate`,
    /// `pitch_accel`, ...; SI units), or `None` for another name.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        let (dof, order) = name.split_once('_').unwrap_or((name, ""));
        let d = match dof {
            "heave" => &self.heave,
            "roll" => &self.roll,
            "pitch" => &self.pitch,
            _ => return None,
        };
        let k = match (dof, order) {
            (_, "") => 0,
            ("heave", "velocity") | ("roll" | "pitch", "rate") => 1,
            (_, "accel") => 2,
            _ => return None,
        };
        Some(&d[k])
    }

    /// Channels of `requirements` whose limit the truth exceeds, in the set's order
    /// (for the paper's set: roll ±15°, pitch ±15°, heave ±250 mm at the reference point).
    ///
    /// # Errors
    /// [`SynthError::Requirements`] when the set is invalid or limits a channel the
    /// truth does not have.
    pub fn exceeds(
        &self,
        requirements: &RequirementSet,
        fs_hz: f64,
    ) -> Result<Vec<String>, SynthError> {
        let t_s: Vec<f64> = (0..self.wave_m.len()).map(|k| k as f64 / fs_hz).collect();
        let results = requirements
            .check(&t_s, |c| self.channel(c))
            .map_err(SynthError::Requirements)?;
        Ok(results
            .into_iter()
            .filter(|r| !r.pass)
            .map(|r| r.channel)
            .collect())
    }
}

/// A simulated run: readings with their faults, and the truth.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The plan.
    pub spec: RunSpec,
    /// The boat's motion at the CG.
    pub motion: Motion,
    /// Truth at the reference point.
    pub truth: Truth,
    /// Accelerometer A1 readings, FLU, m/s².
    pub accel: Measured,
    /// The accelerometer: its drawn bias, scale factor and misalignment.
    pub accel_sensor: Triad,
    /// Gyro readings, FLU, rad/s.
    pub gyro: Measured,
    /// The gyro: its drawn bias, scale factor and misalignment.
    pub gyro_sensor: Triad,
    /// GNSS fixes.
    pub gnss: Vec<GnssFix>,
    /// IMU samples `[start, end)` missing from the log (a dropout).
    pub imu_gap: Option<(usize, usize)>,
    /// Injected faults that occurred.
    pub faults: Vec<FaultRecord>,
}

const STREAM_WAVES: u64 = 0;
const STREAM_SLAMS: u64 = 1;
const STREAM_ACCEL: u64 = 2;
const STREAM_GYRO: u64 = 3;
const STREAM_GNSS: u64 = 4;
const STREAM_PLAN: u64 = 5;

/// Simulates one run: waves, motion, truth at the reference point, sensors, faults.
///
/// Every random stream (waves, slams, each sensor, GNSS) is seeded from
/// (campaign seed, run index, stream), so a run does not depend on the others or on
/// the order runs are computed in.
///
/// # Errors
/// [`SynthError::InvalidParameter`] for an invalid plan.
pub fn simulate_run(spec: &RunSpec, boat: &BoatParams) -> Result<RunData, SynthError> {
    spec.validate()?;
    let (seed, i) = (spec.seed, spec.index as u64);
    let comps = spec.spectrum.realise(
        spec.duration_s,
        spec.spreading_n,
        &mut seeded_rng(seed, i, STREAM_WAVES),
    )?;
    let motion = synthesise_motion(
        boat,
        &spec.sea(),
        &comps,
        spec.duration_s,
        spec.fs_hz,
        &mut seeded_rng(seed, i, STREAM_SLAMS),
    )?;
    let truth = truth_at(&motion, neg(boat.r_ref_cg_m));
    let r_cg_accel = sub(R_REF_ACCEL_M, boat.r_ref_cg_m);
    let f_true: Vec<[f64; 3]> = (0..motion.len())
        .map(|k| motion.specific_force(k, r_cg_accel))
        .collect();
    let w_true: Vec<[f64; 3]> = (0..motion.len()).map(|k| motion.body_rates(k).0).collect();
    let range_g = if spec.faults.contains(&Fault::Saturation) {
        SATURATION_RANGE_G
    } else {
        ACCEL_RANGE_G
    };
    let mut rng_a = seeded_rng(seed, i, STREAM_ACCEL);
    let accel_sensor = Triad::new(TriadModel::mems_accelerometer(range_g), &mut rng_a);
    let accel = accel_sensor.measure(&f_true, spec.fs_hz, &mut rng_a);
    let mut rng_g = seeded_rng(seed, i, STREAM_GYRO);
    let gyro_sensor = Triad::new(TriadModel::mems_gyro(), &mut rng_g);
    let gyro = gyro_sensor.measure(&w_true, spec.fs_hz, &mut rng_g);
    let model = GnssModel {
        rate_hz: spec.gnss_hz,
        ..GnssModel::default()
    };
    let gnss = gnss_fixes(
        &motion,
        &model,
        sub(R_REF_GNSS_M, boat.r_ref_cg_m),
        START_LAT_LON_DEG,
        spec.course_deg(),
        GNSS_HEIGHT_M,
        &mut seeded_rng(seed, i, STREAM_GNSS),
    );
    let mut run = RunData {
        spec: spec.clone(),
        motion,
        truth,
        accel,
        accel_sensor,
        gyro,
        gyro_sensor,
        gnss,
        imu_gap: None,
        faults: Vec::new(),
    };
    inject_faults(&mut run);
    Ok(run)
}

/// Truth at the point `r_cg_ref_m` (body FLU, m, from the CG).
fn truth_at(motion: &Motion, r_cg_ref_m: [f64; 3]) -> Truth {
    let n = motion.len();
    let mut heave = [
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    ];
    for k in 0..n {
        let p = motion.point(k, r_cg_ref_m);
        heave[0].push(p.pos_m[2]);
        heave[1].push(p.vel_m_s[2]);
        heave[2].push(p.acc_m_s2[2]);
    }
    Truth {
        heave,
        roll: motion.roll.clone(),
        pitch: motion.pitch.clone(),
        wave_m: motion.wave_m.clone(),
    }
}

/// Applies the planned faults to the readings and records those that occurred.
fn inject_faults(run: &mut RunData) {
    let fs = run.spec.fs_hz;
    let n = run.motion.len();
    let dur = n as f64 / fs;
    let mut faults = run.spec.faults.clone();
    faults.sort();
    for fault in faults {
        match fault {
            Fault::Dropout | Fault::Gap => {
                let k0 = (0.4 * dur * fs) as usize;
                let lost = if fault == Fault::Gap {
                    (GAP_S * fs) as usize
                } else {
                    DROPOUT_SAMPLES
                };
                let k1 = (k0 + lost).min(n - 1);
                run.imu_gap = Some((k0, k1));
                run.faults.push(FaultRecord {
                    fault,
                    source: "imu",
                    channel: "accel_x accel_y accel_z gyro_x gyro_y gyro_z".into(),
                    t_start_s: k0 as f64 / fs,
                    t_end_s: (k1 - 1) as f64 / fs,
                    sample: k0,
                    samples: k1 - k0,
                });
            }
            Fault::Saturation => saturation_records(run),
            Fault::Spike => {
                let k = (0.55 * dur * fs) as usize;
                let r = run.gyro.values[k][0] + SPIKE_GYRO_RAD_S;
                run.gyro.values[k][0] = r.min(TriadModel::mems_gyro().range);
                run.faults.push(FaultRecord {
                    fault,
                    source: "imu",
                    channel: "gyro_x".into(),
                    t_start_s: k as f64 / fs,
                    t_end_s: k as f64 / fs,
                    sample: k,
                    samples: 1,
                });
            }
            Fault::StuckGps => {
                let m = run.gnss.len();
                let j0 = (0.3 * m as f64) as usize;
                let len = ((STUCK_GPS_S.min(0.2 * dur)) * run.spec.gnss_hz) as usize;
                let j1 = (j0 + len).min(m);
                if j1 > j0 + 1 {
                    let frozen = run.gnss[j0];
                    for fix in &mut run.gnss[j0 + 1..j1] {
                        *fix = GnssFix {
                            t_s: fix.t_s,
                            ..frozen
                        };
                    }
                    run.faults.push(FaultRecord {
                        fault,
                        source: "gps",
                        channel: "lat lon sog cog".into(),
                        t_start_s: run.gnss[j0].t_s,
                        t_end_s: run.gnss[j1 - 1].t_s,
                        sample: j0,
                        samples: j1 - j0,
                    });
                }
            }
        }
    }
}

/// Groups the accelerometer's clipped samples into intervals, one record per interval.
fn saturation_records(run: &mut RunData) {
    let fs = run.spec.fs_hz;
    let names = ["accel_x", "accel_y", "accel_z"];
    let mut sat = run.accel.saturated.clone();
    sat.sort_by_key(|&(k, axis)| (axis, k));
    let mut records: Vec<FaultRecord> = Vec::new();
    for (k, axis) in sat {
        match records.last_mut() {
            Some(r) if r.channel == names[axis] && r.sample + r.samples == k => {
                r.samples += 1;
                r.t_end_s = k as f64 / fs;
            }
            _ => records.push(FaultRecord {
                fault: Fault::Saturation,
                source: "imu",
                channel: names[axis].into(),
                t_start_s: k as f64 / fs,
                t_end_s: k as f64 / fs,
                sample: k,
                samples: 1,
            }),
        }
    }
    records.sort_by(|a, b| a.sample.cmp(&b.sample).then(a.channel.cmp(&b.channel)));
    run.faults.extend(records);
}

fn neg(a: [f64; 3]) -> [f64; 3] {
    [-a[0], -a[1], -a[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
