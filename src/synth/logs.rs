//! The files of a run: the IMU log as CSV (three logger styles), the GNSS log as CSV or
//! NMEA 0183 (MCAP logs are [`super::mcap_log`]'), and the truth (`truth.csv`, `truth.json`), with a
//! fixed-point number formatter so that the same data give the same bytes. Which files a
//! run has, the trial description and the manifest are [`super::write`]'s.
//!
//! ```
//! use seakeep::synth::logs::nmea_sentence;
//! // the checksum is the XOR of the bytes between `$` and `*`; the textbook GGA example
//! // (NMEA 0183 references quote it with checksum 47)
//! let body = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
//! assert_eq!(nmea_sentence(body), format!("${body}*47\r\n"));
//! ```

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use chrono::Datelike;
use serde::Serialize;

use super::SynthError;
use super::campaign::ImuFormat;
use super::campaign::RunSpec;
pub(super) use super::mcap_log::write_mcap;
use super::run::{FaultRecord, RunData};
use super::sensors::{GEOID_SEPARATION_M, GnssFix, GnssModel, Triad, m_s_to_kn};
use super::write::utc;
use crate::ingest::source::TimeUnit;
use crate::ingest::units::{Frame, STANDARD_GRAVITY_MPS2, Unit};

/// Column names, units, delimiter and frame of each CSV logger style.
pub(super) struct CsvStyle {
    pub(super) delimiter: char,
    pub(super) frame: Frame,
    pub(super) time: Option<(&'static str, TimeUnit)>,
    pub(super) columns: [&'static str; 6],
    pub(super) accel_unit: Unit,
    pub(super) gyro_unit: Unit,
}

pub(super) fn csv_style(style: ImuFormat) -> CsvStyle {
    match style {
        ImuFormat::CsvMarine => CsvStyle {
            delimiter: ';',
            frame: Frame::Frd,
            time: Some(("t_ms", TimeUnit::Ms)),
            columns: [
                "acc_x_g",
                "acc_y_g",
                "acc_z_g",
                "rate_x_dps",
                "rate_y_dps",
                "rate_z_dps",
            ],
            accel_unit: Unit::G,
            gyro_unit: Unit::DegPerSecond,
        },
        ImuFormat::CsvNoTime => CsvStyle {
            delimiter: ',',
            frame: Frame::Flu,
            time: None,
            columns: ["AccX", "AccY", "AccZ", "GyrX", "GyrY", "GyrZ"],
            accel_unit: Unit::G,
            gyro_unit: Unit::DegPerSecond,
        },
        _ => CsvStyle {
            delimiter: ',',
            frame: Frame::Flu,
            time: Some(("time", TimeUnit::S)),
            columns: ["ax", "ay", "az", "gx", "gy", "gz"],
            accel_unit: Unit::MetrePerSecond2,
            gyro_unit: Unit::RadPerSecond,
        },
    }
}

/// Writes the IMU log as CSV in the given logger style, skipping a dropout's rows.
pub(super) fn write_imu_csv(
    run: &RunData,
    path: &Path,
    style: ImuFormat,
) -> Result<(), SynthError> {
    let st = csv_style(style);
    let d = st.delimiter as u8;
    let mut w = create(path)?;
    let mut line = Vec::with_capacity(128);
    if let Some((col, _)) = st.time {
        line.extend_from_slice(col.as_bytes());
        line.push(d);
    }
    line.extend_from_slice(st.columns.join(&st.delimiter.to_string()).as_bytes());
    line.push(b'\n');
    let frd = st.frame == Frame::Frd;
    let (acc_scale, gyro_scale) = if st.accel_unit == Unit::G {
        (1.0 / STANDARD_GRAVITY_MPS2, 1f64.to_degrees())
    } else {
        (1.0, 1.0)
    };
    let (acc_dec, gyro_dec) = if st.accel_unit == Unit::G {
        (6, 4)
    } else {
        (5, 6)
    };
    for k in 0..run.accel.values.len() {
        if let Some((a, b)) = run.imu_gap
            && (a..b).contains(&k)
        {
            continue;
        }
        let t_s = k as f64 / run.spec.fs_hz;
        match st.time {
            Some((_, TimeUnit::Ms)) => push_fixed(&mut line, t_s * 1e3, 3),
            Some(_) => push_fixed(&mut line, t_s, 6),
            None => {}
        }
        if st.time.is_some() {
            line.push(d);
        }
        let mut vals = [0.0; 6];
        vals[..3].copy_from_slice(&run.accel.values[k]);
        vals[3..].copy_from_slice(&run.gyro.values[k]);
        if frd {
            // FLU → FRD: y and z change sign
            for i in [1, 2, 4, 5] {
                vals[i] = -vals[i];
            }
        }
        for (i, v) in vals.iter().enumerate() {
            if i < 3 {
                push_fixed(&mut line, v * acc_scale, acc_dec);
            } else {
                push_fixed(&mut line, v * gyro_scale, gyro_dec);
            }
            line.push(if i < 5 { d } else { b'\n' });
        }
        if line.len() > 60_000 {
            w.write_all(&line).map_err(|e| SynthError::io(path, e))?;
            line.clear();
        }
    }
    w.write_all(&line).map_err(|e| SynthError::io(path, e))?;
    w.flush().map_err(|e| SynthError::io(path, e))
}

/// Writes GNSS fixes as CSV:
/// `time,lat,lon,sog_kn,cog_deg,alt_m,h_ell_m,vel_e,vel_n,vel_u,vacc_m,fix`: `alt_m` the
/// antenna height above mean sea level, `h_ell_m` the ellipsoidal height (`alt_m` +
/// [`GEOID_SEPARATION_M`]), velocity world ENU in m/s, `vacc_m` the receiver's 1-σ
/// vertical accuracy (its model's), `fix` the GGA quality.
pub(super) fn write_gps_csv(
    fixes: &[GnssFix],
    model: &GnssModel,
    path: &Path,
) -> Result<(), SynthError> {
    let mut line =
        b"time,lat,lon,sog_kn,cog_deg,alt_m,h_ell_m,vel_e,vel_n,vel_u,vacc_m,fix\n".to_vec();
    let vacc = model.alt_sigma_m();
    for f in fixes {
        let [ve, vn, vu] = f.vel_enu_m_s;
        for (v, dec, sep) in [
            (f.t_s, 3, b','),
            (f.lat_deg, 8, b','),
            (f.lon_deg, 8, b','),
            (m_s_to_kn(f.sog_m_s), 3, b','),
            (f.cog_deg, 2, b','),
            (f.alt_m, 3, b','),
            (f.alt_m + GEOID_SEPARATION_M, 3, b','),
            (ve, 3, b','),
            (vn, 3, b','),
            (vu, 3, b','),
            (vacc, 3, b','),
            (f64::from(f.fix_quality), 0, b'\n'),
        ] {
            push_fixed(&mut line, v, dec);
            line.push(sep);
        }
    }
    write_file(path, &line)
}

/// Writes GNSS fixes as NMEA 0183: GGA, RMC and VTG per fix, talker GP, CRLF. GGA carries
/// the fix quality (1, or 4 for RTK fixed), the MSL altitude in millimetres and the geoid
/// separation [`GEOID_SEPARATION_M`]; RMC and VTG the horizontal velocity as speed and
/// course (mode `D` for RTK, else `A`). NMEA 0183 has no standard sentence for the
/// vertical velocity, so `vel_u` is not in this log.
pub(super) fn write_nmea(fixes: &[GnssFix], path: &Path, start_s: i64) -> Result<(), SynthError> {
    let mut out = String::with_capacity(fixes.len() * 200);
    for f in fixes {
        let t_ms = start_s * 1000 + (f.t_s * 1000.0).round() as i64;
        let (day_s, ms) = (t_ms.div_euclid(1000), t_ms.rem_euclid(1000));
        let sod = day_s.rem_euclid(86_400);
        let hms = format!(
            "{:02}{:02}{:02}.{:02}",
            sod / 3600,
            sod / 60 % 60,
            sod % 60,
            ms / 10
        );
        let date = utc(day_s).date_naive();
        let (y, mo, d) = (date.year(), date.month(), date.day());
        let lat = nmea_angle(f.lat_deg, 2, ['N', 'S']);
        let lon = nmea_angle(f.lon_deg, 3, ['E', 'W']);
        let kn = m_s_to_kn(f.sog_m_s);
        let mode = if f.fix_quality == 4 { 'D' } else { 'A' };
        out.push_str(&nmea_sentence(&format!(
            "GPGGA,{hms},{lat},{lon},{},12,0.8,{:.3},M,{GEOID_SEPARATION_M:.1},M,,",
            f.fix_quality, f.alt_m
        )));
        out.push_str(&nmea_sentence(&format!(
            "GPRMC,{hms},A,{lat},{lon},{kn:.2},{:.2},{d:02}{mo:02}{:02},,,{mode}",
            f.cog_deg,
            y % 100
        )));
        out.push_str(&nmea_sentence(&format!(
            "GPVTG,{:.2},T,,M,{kn:.2},N,{:.2},K,{mode}",
            f.cog_deg,
            kn * 1.852
        )));
    }
    write_file(path, out.as_bytes())
}

/// `ddmm.mmmmm,H` (latitude, 2 degree digits) or `dddmm.mmmmm,H` (longitude, 3).
fn nmea_angle(deg: f64, width: usize, hemi: [char; 2]) -> String {
    let h = if deg >= 0.0 { hemi[0] } else { hemi[1] };
    let total_min_e5 = (deg.abs() * 60.0 * 1e5).round() as u64;
    let (d, m_e5) = (total_min_e5 / 6_000_000, total_min_e5 % 6_000_000);
    format!("{d:0width$}{:02}.{:05},{h}", m_e5 / 100_000, m_e5 % 100_000)
}

/// A full NMEA sentence from its body (between `$` and `*`): `$body*HH\r\n`, the
/// checksum being the XOR of the body's bytes in two upper-case hex digits (NMEA 0183 v4.11).
pub fn nmea_sentence(body: &str) -> String {
    let cs = body.bytes().fold(0u8, |a, b| a ^ b);
    format!("${body}*{cs:02X}\r\n")
}

/// Writes the truth at the reference point, one row per IMU sample (dropouts included).
pub(super) fn write_truth_csv(run: &RunData, path: &Path) -> Result<(), SynthError> {
    let t = &run.truth;
    let mut w = create(path)?;
    let mut line =
        b"t_s,heave_m,heave_rate_m_s,heave_acc_m_s2,roll_rad,roll_rate_rad_s,roll_acc_rad_s2,\
pitch_rad,pitch_rate_rad_s,pitch_acc_rad_s2,wave_elevation_m\n"
            .to_vec();
    for k in 0..t.wave_m.len() {
        push_fixed(&mut line, k as f64 / run.spec.fs_hz, 6);
        for col in t.heave.iter().chain(&t.roll).chain(&t.pitch) {
            line.push(b',');
            push_fixed(&mut line, col[k], 7);
        }
        line.push(b',');
        push_fixed(&mut line, t.wave_m[k], 6);
        line.push(b'\n');
        if line.len() > 60_000 {
            w.write_all(&line).map_err(|e| SynthError::io(path, e))?;
            line.clear();
        }
    }
    w.write_all(&line).map_err(|e| SynthError::io(path, e))?;
    w.flush().map_err(|e| SynthError::io(path, e))
}

#[derive(Serialize)]
struct TruthJson<'a> {
    id: &'a str,
    seed: u64,
    reference: &'static str,
    paper_like: bool,
    exceeds: &'a [String],
    peaks: Peaks,
    slams: usize,
    slam_max_g: f64,
    faults: Vec<FaultJson>,
    sensors: SensorsJson,
}

/// Every sensor error drawn for the run, so that what an estimator cannot observe is
/// known.
#[derive(Serialize)]
struct SensorsJson {
    imu_grade: &'static str,
    accel: TriadJson,
    gyro: TriadJson,
    gnss: GnssJson,
}

/// One triad: its model and the constant errors drawn (unit: m/s² or rad/s).
#[derive(Serialize)]
struct TriadJson {
    unit: Unit,
    noise_density: f64,
    bias_sigma: f64,
    bias_instability: f64,
    bias_corr_s: f64,
    random_walk: f64,
    scale_sigma: f64,
    misalign_sigma_rad: f64,
    range: f64,
    turn_on_bias: [f64; 3],
    scale_factor: [f64; 3],
    misalignment_rad: [f64; 3],
    gain: [[f64; 3]; 3],
}

impl TriadJson {
    fn of(t: &Triad, unit: Unit) -> Self {
        let m = &t.model;
        let r = |x: f64| round_to(x, 12);
        TriadJson {
            unit,
            noise_density: r(m.noise_density),
            bias_sigma: r(m.bias_sigma),
            bias_instability: r(m.bias_instability),
            bias_corr_s: m.bias_corr_s,
            random_walk: r(m.random_walk),
            scale_sigma: r(m.scale_sigma),
            misalign_sigma_rad: r(m.misalign_sigma_rad),
            range: r(m.range),
            turn_on_bias: t.bias.map(r),
            scale_factor: t.scale.map(r),
            misalignment_rad: t.misalign_rad.map(r),
            gain: t.gain.map(|row| row.map(r)),
        }
    }
}

/// The GNSS receiver: kind, model and what its errors came to on this run.
#[derive(Serialize)]
struct GnssJson {
    kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    model: Option<GnssModelJson>,
}

#[derive(Serialize)]
struct GnssModelJson {
    rate_hz: f64,
    fix_quality: u8,
    antenna_from_reference_m: [f64; 3],
    geoid_separation_m: f64,
    pos_white_m: f64,
    pos_slow_m: f64,
    pos_slow_corr_s: f64,
    alt_white_m: f64,
    alt_slow_m: f64,
    alt_slow_corr_s: f64,
    sog_m_s: f64,
    vel_u_white_m_s: f64,
    vel_u_slow_m_s: f64,
    vel_u_slow_corr_s: f64,
    /// RMS of the height errors drawn on this run, m.
    alt_error_rms_m: f64,
    /// Mean of the height errors drawn (the datum offset an estimator sees), m.
    alt_error_mean_m: f64,
    /// RMS of the vertical velocity errors drawn, m/s.
    vel_u_error_rms_m_s: f64,
}

#[derive(Serialize)]
struct Peaks {
    heave_m: f64,
    roll_rad: f64,
    pitch_rad: f64,
}

#[derive(Serialize)]
struct FaultJson {
    kind: &'static str,
    source: &'static str,
    file: &'static str,
    channel: String,
    t_start_s: f64,
    t_end_s: f64,
    sample: usize,
    samples: usize,
}

/// Writes `truth.json`: peaks, exceedances, impacts, the injected faults with
/// source file, channel, time span and sample range, and `sensors`: the IMU grade, each
/// triad's model with its drawn turn-on bias, scale factors, misalignment angles and gain
/// matrix, and the GNSS kind with its error model, antenna lever arm, geoid separation and
/// the RMS of the height and vertical velocity errors drawn.
pub(super) fn write_truth_json(
    run: &RunData,
    exceeds: &[String],
    path: &Path,
) -> Result<(), SynthError> {
    let [h, r, p] = run.truth.peaks();
    let doc = TruthJson {
        id: &run.spec.id,
        seed: run.spec.seed,
        reference: "pilot seat",
        paper_like: run.spec.is_paper_like(),
        exceeds,
        peaks: Peaks {
            heave_m: round_to(h, 6),
            roll_rad: round_to(r, 6),
            pitch_rad: round_to(p, 6),
        },
        slams: run.motion.slams.len(),
        slam_max_g: round_to(
            run.motion
                .slams
                .iter()
                .fold(0.0f64, |m, s| m.max(s.peak_m_s2))
                / STANDARD_GRAVITY_MPS2,
            3,
        ),
        faults: run
            .faults
            .iter()
            .map(|f| FaultJson::of(f, &run.spec))
            .collect(),
        sensors: SensorsJson {
            imu_grade: run.spec.imu.as_str(),
            accel: TriadJson::of(&run.accel_sensor, Unit::MetrePerSecond2),
            gyro: TriadJson::of(&run.gyro_sensor, Unit::RadPerSecond),
            gnss: GnssJson {
                kind: run.spec.gnss.as_str(),
                model: run.gnss_model.map(|m| GnssModelJson::of(&m, &run.gnss)),
            },
        },
    };
    let mut text =
        serde_json::to_string_pretty(&doc).map_err(|e| SynthError::Encode(e.to_string()))?;
    text.push('\n');
    write_file(path, text.as_bytes())
}

impl FaultJson {
    /// A fault as the truth names it: kind, sensor, the file it is in, when.
    fn of(f: &FaultRecord, spec: &RunSpec) -> Self {
        let file = if f.source == "imu" {
            spec.imu_format.file_name()
        } else {
            spec.gps_format.file_name()
        };
        FaultJson {
            kind: f.fault.as_str(),
            source: f.source,
            file,
            channel: f.channel.clone(),
            t_start_s: round_to(f.t_start_s, 6),
            t_end_s: round_to(f.t_end_s, 6),
            sample: f.sample,
            samples: f.samples,
        }
    }
}

impl GnssModelJson {
    /// The receiver's error model and the RMS (and mean) of the errors drawn in `fixes`.
    fn of(m: &GnssModel, fixes: &[GnssFix]) -> Self {
        let n = fixes.len().max(1) as f64;
        let rms =
            |f: fn(&GnssFix) -> f64| (fixes.iter().map(|x| f(x) * f(x)).sum::<f64>() / n).sqrt();
        GnssModelJson {
            rate_hz: m.rate_hz,
            fix_quality: m.fix_quality,
            antenna_from_reference_m: super::campaign::R_REF_GNSS_M,
            geoid_separation_m: GEOID_SEPARATION_M,
            pos_white_m: m.pos_white_m,
            pos_slow_m: m.pos_slow_m,
            pos_slow_corr_s: m.pos_slow_corr_s,
            alt_white_m: m.alt_white_m,
            alt_slow_m: m.alt_slow_m,
            alt_slow_corr_s: m.alt_slow_corr_s,
            sog_m_s: m.sog_m_s,
            vel_u_white_m_s: m.vel_u_white_m_s,
            vel_u_slow_m_s: m.vel_u_slow_m_s,
            vel_u_slow_corr_s: m.vel_u_slow_corr_s,
            alt_error_rms_m: round_to(rms(|x| x.alt_err_m), 6),
            alt_error_mean_m: round_to(fixes.iter().map(|x| x.alt_err_m).sum::<f64>() / n, 6),
            vel_u_error_rms_m_s: round_to(rms(|x| x.vel_u_err_m_s), 6),
        }
    }
}

/// Appends `x` with `dec` decimals (round half away from zero on `x·10^dec`), fast and
/// deterministic; never prints `-0`.
pub fn push_fixed(out: &mut Vec<u8>, x: f64, dec: u32) {
    let scale = 10f64.powi(dec as i32);
    let v = (x * scale).round();
    if !v.is_finite() || v.abs() >= 9.0e15 {
        let _ = write!(out, "{x:.*}", dec as usize);
        return;
    }
    let i = v as i64;
    if i < 0 {
        out.push(b'-');
    }
    let u = i.unsigned_abs();
    let p = 10u64.pow(dec);
    let (int, frac) = (u / p, u % p);
    let mut digits = [0u8; 20];
    let mut n = 0;
    let mut q = int;
    loop {
        digits[n] = b'0' + (q % 10) as u8;
        n += 1;
        q /= 10;
        if q == 0 {
            break;
        }
    }
    out.extend(digits[..n].iter().rev());
    if dec > 0 {
        out.push(b'.');
        let mut f = [b'0'; 20];
        let mut q = frac;
        for j in (0..dec as usize).rev() {
            f[j] = b'0' + (q % 10) as u8;
            q /= 10;
        }
        out.extend_from_slice(&f[..dec as usize]);
    }
}

fn round_to(x: f64, dec: i32) -> f64 {
    let s = 10f64.powi(dec);
    (x * s).round() / s
}

fn create(path: &Path) -> Result<BufWriter<File>, SynthError> {
    Ok(BufWriter::with_capacity(
        1 << 16,
        File::create(path).map_err(|e| SynthError::io(path, e))?,
    ))
}

pub(super) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), SynthError> {
    std::fs::write(path, bytes).map_err(|e| SynthError::io(path, e))
}
