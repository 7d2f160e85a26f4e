//! NMEA 0183 ingest: a receiver's GGA/RMC/VTG/HDT log with valid and invalid checksums;
//! knots to m/s, course and heading in radians, positions; stuck GPS.

use std::f64::consts::PI;

use seakeep::ingest::units::{KNOT_MPS, Quantity, Unit};
use seakeep::ingest::{FindingKind, Severity, TrialSpec, load};

use crate::common::{ingest_fixture as fixture, trial_in};

fn trial(name: &str, body: &str) -> TrialSpec {
    trial_in("ingest-nmea", name, body)
}

fn truth(key: &str) -> Vec<f64> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("truth.json")).unwrap()).unwrap();
    v["gps"][key]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect()
}

fn nmea_source(file: &str) -> String {
    format!(
        "[[source]]\npath = \"{}\"\nformat = \"nmea\"\n",
        fixture(file)
    )
}

#[test]
fn one_knot_is_0_514444_mps() {
    let k = Unit::Knot.factor_to_canonical(Quantity::Speed).unwrap();
    assert!((k - 0.514444).abs() < 5e-7);
    assert_eq!(k, KNOT_MPS);
}

#[test]
fn receiver_log_converts_and_reports_bad_checksums() {
    let t = load(&trial("gps", &nmea_source("gps.nmea"))).unwrap();
    assert_eq!(t.frame.height(), 50);
    assert!((t.fs_hz() - 5.0).abs() < 1e-6);
    assert_eq!(
        t.meta.start_utc.as_deref(),
        Some("2026-06-01T10:00:00.000000Z")
    );
    let (sog, cog, lat, lon, yaw) = (
        t.channel("sog").unwrap(),
        t.channel("cog").unwrap(),
        t.channel("lat").unwrap(),
        t.channel("lon").unwrap(),
        t.channel("yaw").unwrap(),
    );
    let (sog_kn, cog_deg, lat_t, lon_t, hdg) = (
        truth("sog_kn"),
        truth("cog_deg"),
        truth("lat"),
        truth("lon"),
        truth("heading_deg"),
    );
    for k in 0..50 {
        // The log rounds knots to 3 decimals and degrees to 2; the nmea crate parses f32.
        assert!(
            (sog[k] - sog_kn[k] * 0.514444).abs() < 3e-4,
            "sog {k}: {} vs {}",
            sog[k],
            sog_kn[k]
        );
        assert!((cog[k] - cog_deg[k] * PI / 180.0).abs() < 1e-4, "cog {k}");
        assert!(
            (yaw[k] + hdg[k] * PI / 180.0).abs() < 1e-4,
            "yaw {k} is -heading"
        );
        // ddmm.mmmmm: 1e-5 minute is 1.7e-7 degree.
        assert!(
            (lat[k] - lat_t[k]).abs() < 2e-7 && (lon[k] - lon_t[k]).abs() < 2e-7,
            "pos {k}"
        );
    }
    let bad: Vec<_> = t.quality.of_kind(FindingKind::BadChecksum).collect();
    assert_eq!(bad.len(), 2, "{}", t.quality);
    assert_eq!((bad[0].row, bad[0].severity), (Some(40), Severity::Error));
    assert!(
        bad[0].message.contains("line 41") && bad[0].message.contains("GPGGA"),
        "{}",
        bad[0].message
    );
    assert_eq!(bad[1].row, Some(122));
    let garbage: Vec<_> = t.quality.of_kind(FindingKind::ParseError).collect();
    assert_eq!((garbage.len(), garbage[0].row), (1, Some(200)));
    // Fix 10 lost its GGA but keeps its RMC position; fix 30 lost its VTG but keeps RMC sog.
    assert!(lat[10].is_finite() && sog[30].is_finite());
    assert_eq!(t.meta.channels["sog"].unit, Unit::Knot);
}

#[test]
fn nmea_on_an_imu_time_base() {
    let imu = format!(
        "[[source]]\npath = \"{}\"\nformat = \"csv\"\ndelimiter = \";\"\nframe = \"FRD\"\ntime = {{ column = \"time_ms\", unit = \"ms\" }}\nchannels.accel_z = {{ column = \"az_g\", unit = \"g\" }}\n",
        fixture("imu_frd.csv")
    );
    let t = load(&trial(
        "imu-gps",
        &format!("{imu}{}", nmea_source("gps.nmea")),
    ))
    .unwrap();
    assert!((t.fs_hz() - 200.0).abs() < 1e-6);
    let sog = t.channel("sog").unwrap();
    let s = truth("sog_kn");
    assert!((sog[400] - s[10] * KNOT_MPS).abs() < 3e-4);
    assert!((sog[410] - (0.75 * s[10] + 0.25 * s[11]) * KNOT_MPS).abs() < 3e-4);
    assert!(
        sog[1961].is_nan(),
        "after the last fix at 9.8 s: not extrapolated"
    );
}

#[test]
fn stuck_position_while_moving_is_reported() {
    let t = load(&trial("stuck", &nmea_source("gps_stuck.nmea"))).unwrap();
    let f: Vec<_> = t.quality.of_kind(FindingKind::Stuck).collect();
    assert_eq!(f.len(), 1, "{}", t.quality);
    assert_eq!((f[0].row, f[0].rows), (Some(40), 20));
    assert!((f[0].duration_s.unwrap() - 3.8).abs() < 1e-6);
    assert!((f[0].t_start_s.unwrap() - 2.0).abs() < 1e-6);
    // The 19 repeated fixes after the first are NaN in the receiver's channels, so that
    // no estimator takes a frozen fix for a measurement; the fixes around them are kept.
    assert!(
        f[0].message.contains("its 19 repeated fixes set to NaN"),
        "{}",
        f[0].message
    );
    let (time, lat, sog) = (
        t.t_s(),
        t.channel("lat").unwrap(),
        t.channel("sog").unwrap(),
    );
    let t0 = time[0];
    for (k, &tk) in time.iter().enumerate() {
        let ts = tk - t0;
        if (2.25..=5.75).contains(&ts) {
            assert!(
                lat[k].is_nan() && sog[k].is_nan(),
                "{ts}: {} {}",
                lat[k],
                sog[k]
            );
        } else if ts <= 1.95 || (6.05..=7.0).contains(&ts) {
            assert!(lat[k].is_finite() && sog[k].is_finite(), "{ts}");
        }
    }
    assert!(
        load(&trial("not-stuck", &nmea_source("gps.nmea")))
            .unwrap()
            .quality
            .of_kind(FindingKind::Stuck)
            .next()
            .is_none()
    );
}
