//! The `seakeep inspect` and `seakeep ingest` subcommands, run as a user would.

use std::path::PathBuf;
use std::process::Command;

use polars::prelude::{ParquetReader, SerReader};

use crate::common::ingest_fixture as fixture;

fn seakeep(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_seakeep"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("ingest-cli", name)
}

#[test]
fn inspect_mcap_lists_topics_counts_rates() {
    let (code, out, err) = seakeep(&["inspect", &fixture("imu_zstd.mcap"), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let s = &v["streams"][0];
    assert_eq!(s["name"], "/imu/data");
    assert_eq!(s["count"], 2000);
    assert!(s["kind"].as_str().unwrap().contains("sensor_msgs/msg/Imu"));
    assert!((s["rate_hz"].as_f64().unwrap() - 200.0).abs() < 1e-3);
    let (code, out, _) = seakeep(&["inspect", &fixture("imu_truncated.mcap")]);
    assert_eq!(code, 0);
    assert!(out.contains("truncated"), "{out}");
}

#[test]
fn inspect_nmea_and_csv() {
    let (code, out, _) = seakeep(&["inspect", &fixture("gps.nmea"), "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let gga = v["streams"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "GPGGA")
        .unwrap();
    assert_eq!(
        (gga["count"].as_u64(), gga["bad"].as_u64()),
        (Some(50), Some(1))
    );
    assert!((gga["rate_hz"].as_f64().unwrap() - 5.0).abs() < 1e-6);
    let (code, out, _) = seakeep(&["inspect", &fixture("imu_frd.csv"), "--delimiter", ";"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("time_ms") && out.contains("az_g") && out.contains("2000 rows"),
        "{out}"
    );
}

#[test]
fn ingest_writes_parquet_and_csv_and_prints_the_report() {
    let dir = scratch("ingest");
    let trial = dir.join("trial.toml");
    std::fs::write(
        &trial,
        format!(
            "id = \"cli\"\n[[source]]\npath = \"{}\"\nformat = \"csv\"\ntime = {{ column = \"t_ms\", unit = \"ms\" }}\nchannels.accel_z = {{ column = \"az\", unit = \"m/s^2\" }}\n[[source]]\npath = \"{}\"\nformat = \"nmea\"\n",
            fixture("imu_text_backwards.csv"),
            fixture("gps.nmea")
        ),
    )
    .unwrap();
    let pq = dir.join("out.parquet");
    let (code, out, err) = seakeep(&[
        "ingest",
        trial.to_str().unwrap(),
        "--output",
        pq.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let kinds: Vec<&str> = report["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["kind"].as_str().unwrap())
        .collect();
    assert!(
        kinds.contains(&"parse_error")
            && kinds.contains(&"bad_checksum")
            && kinds.contains(&"non_monotonic"),
        "{kinds:?}"
    );
    assert!(err.contains("errors"), "{err}");
    let df = ParquetReader::new(std::fs::File::open(&pq).unwrap())
        .finish()
        .unwrap();
    assert_eq!(df.height(), 2000);
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    assert_eq!(
        names,
        // `alt`: the GGA altitude plus geoid separation of the NMEA fixture
        [
            "t", "accel_z", "yaw", "lat", "lon", "sog", "cog", "alt", "gps_fix"
        ]
    );
    let az = df.column("accel_z").unwrap().f64().unwrap();
    assert!(az.get(100).unwrap().is_nan());
    assert!((az.get(0).unwrap() - 9.80665).abs() < 1e-12);

    let csv = dir.join("out.csv");
    let (code, out, _) = seakeep(&[
        "ingest",
        trial.to_str().unwrap(),
        "-o",
        csv.to_str().unwrap(),
        "--quality",
    ]);
    assert_eq!(code, 0);
    assert!(
        out.contains("bad_checksum") && out.contains("line 41"),
        "{out}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 2001);
    assert!(text.starts_with("t,accel_z,yaw,lat,lon"));
}

#[test]
fn ingest_of_a_bad_trial_fails_naming_the_key() {
    let dir = scratch("bad");
    let trial = dir.join("trial.toml");
    std::fs::write(&trial, "id = \"x\"\nsourcez = []\n").unwrap();
    let (code, _, err) = seakeep(&["ingest", trial.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("sourcez") && err.contains("trial.toml"),
        "{err}"
    );
}
