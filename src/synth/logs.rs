//! The files of a run: the IMU log as CSV (three logger styles), the GNSS log as CSV or
//! NMEA 0183 (MCAP logs are [`super::ros2_msgs`]'), and the truth (`truth.csv`, `truth.json`), with a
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

use serde::Serialize;

use super::SynthError;
use super::campaign::{GpsFormat, ImuFormat};
pub(super) use super::ros2_msgs::write_mcap;
use super::run::RunData;
use super::sea::G_M_S2;
use super::sensors::{GnssFix, m_s_to_kn};
use super::write::civil_from_days;

/// Column names, units, delimiter and frame of each CSV logger style.
pub(super) struct CsvStyle {
    pub(super) delimiter: char,
    pub(super) frame: &'static str,
    pub(super) time: Option<(&'static str, &'static str)>,
    pub(super) columns: [&'static str; 6],
    pub(super) accel_unit: &'static str,
    pub(super) gyro_unit: &'static str,
}

pub(super) fn csv_style(style: ImuFormat) -> CsvStyle {
    match style {
        ImuFormat::CsvMarine => CsvStyle {
            delimiter: ';',
            frame: "FRD",
            time: Some(("t_ms", "ms")),
            columns: [
                "acc_x_g",
                "acc_y_g",
                "acc_z_g",
                "rate_x_dps",
                "rate_y_dps",
                "rate_z_dps",
            ],
            accel_unit: "g",
            gyro_unit: "deg/s",
        },
        ImuFormat::CsvNoTime => CsvStyle {
            delimiter: ',',
            frame: "FLU",
            time: None,
            columns: ["AccX", "AccY", "AccZ", "GyrX", "GyrY", "GyrZ"],
            accel_unit: "g",
            gyro_unit: "deg/s",
        },
        _ => CsvStyle {
            delimiter: ',',
            frame: "FLU",
            time: Some(("time", "s")),
            columns: ["ax", "ay", "az", "gx", "gy", "gz"],
            accel_unit: "m/s^2",
            gyro_unit: "rad/s",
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
    let frd = st.frame == "FRD";
    let (acc_scale, gyro_scale) = if st.accel_unit == "g" {
        (1.0 / G_M_S2, 1f64.to_degrees())
    } else {
        (1.0, 1.0)
    };
    let (acc_dec, gyro_dec) = if st.accel_unit == "g" { (6, 4) } else { (5, 6) };
    for k in 0..run.accel.values.len() {
        if let Some((a, b)) = run.imu_gap
            && (a..b).contains(&k)
        {
            continue;
        }
        let t_s = k as f64 / run.spec.fs_hz;
        match st.time {
            Some((_, "ms")) => push_fixed(&mut line, t_s * 1e3, 3),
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

/// Writes GNSS fixes as CSV: `time,lat,lon,sog_kn,cog_deg,alt_m`.
pub(super) fn write_gps_csv(fixes: &[GnssFix], path: &Path) -> Result<(), SynthError> {
    let mut line = b"time,lat,lon,sog_kn,cog_deg,alt_m\n".to_vec();
    for f in fixes {
        for (v, dec, sep) in [
            (f.t_s, 3, b','),
            (f.lat_deg, 8, b','),
            (f.lon_deg, 8, b','),
            (m_s_to_kn(f.sog_m_s), 3, b','),
            (f.cog_deg, 2, b','),
            (f.alt_m, 2, b'\n'),
        ] {
            push_fixed(&mut line, v, dec);
            line.push(sep);
        }
    }
    write_file(path, &line)
}

/// Writes GNSS fixes as NMEA 0183: GGA, RMC and VTG per fix, talker GP, CRLF.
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
        let (y, mo, d) = civil_from_days(day_s.div_euclid(86_400));
        let lat = nmea_angle(f.lat_deg, 2, ['N', 'S']);
        let lon = nmea_angle(f.lon_deg, 3, ['E', 'W']);
        let kn = m_s_to_kn(f.sog_m_s);
        out.push_str(&nmea_sentence(&format!(
            "GPGGA,{hms},{lat},{lon},1,12,0.8,{:.1},M,-32.0,M,,",
            f.alt_m
        )));
        out.push_str(&nmea_sentence(&format!(
            "GPRMC,{hms},A,{lat},{lon},{kn:.2},{:.2},{d:02}{mo:02}{:02},,,A",
            f.cog_deg,
            y % 100
        )));
        out.push_str(&nmea_sentence(&format!(
            "GPVTG,{:.2},T,,M,{kn:.2},N,{:.2},K,A",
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

/// Writes `truth.json`: peaks, exceedances, impacts and the injected faults with
/// source file, channel, time span and sample range.
pub(super) fn write_truth_json(
    run: &RunData,
    exceeds: &[String],
    path: &Path,
) -> Result<(), SynthError> {
    let [h, r, p] = run.truth.peaks();
    let imu_file = if run.spec.imu_format == ImuFormat::Mcap {
        "log.mcap"
    } else {
        "imu.csv"
    };
    let gps_file = match run.spec.gps_format {
        GpsFormat::Csv => "gps.csv",
        GpsFormat::Nmea => "gps.nmea",
        GpsFormat::Mcap => "log.mcap",
    };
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
                / G_M_S2,
            3,
        ),
        faults: run
            .faults
            .iter()
            .map(|f| FaultJson {
                kind: f.fault.as_str(),
                source: f.source,
                file: if f.source == "imu" {
                    imu_file
                } else {
                    gps_file
                },
                channel: f.channel.clone(),
                t_start_s: round_to(f.t_start_s, 6),
                t_end_s: round_to(f.t_end_s, 6),
                sample: f.sample,
                samples: f.samples,
            })
            .collect(),
    };
    let mut text =
        serde_json::to_string_pretty(&doc).map_err(|e| SynthError::Encode(e.to_string()))?;
    text.push('\n');
    write_file(path, text.as_bytes())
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
