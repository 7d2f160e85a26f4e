//! The `seakeep synth` command line: a campaign, a single run, and its errors.

use crate::common::{assert_fails, seakeep_ok};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seakeep-cli-synth-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn campaign_writes_runs_and_manifest() {
    let dir = tmp("campaign");
    let d = dir.to_str().unwrap();
    let out = seakeep_ok(&[
        "synth",
        "--out",
        d,
        "--runs",
        "4",
        "--duration",
        "12",
        "--seed",
        "3",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("wrote 4 run(s)"), "{stdout}");
    let manifest: toml::Table = std::fs::read_to_string(dir.join("campaign.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(manifest["campaign"]["seed"].as_integer(), Some(3));
    let runs = manifest["run"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for r in runs {
        assert!(dir.join(r["trial"].as_str().unwrap()).is_file());
        assert!(dir.join(r["expect"]["truth"].as_str().unwrap()).is_file());
    }
    // 12 s at the default 200 Hz: 2400 truth rows and a header
    let truth = dir.join(runs[0]["expect"]["truth"].as_str().unwrap());
    assert_eq!(
        std::fs::read_to_string(truth).unwrap().lines().count(),
        2401
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `synth --one` of 12 s at 100 Hz with NMEA GNSS and `extra` into a fresh `tmp(name)`.
fn synth_one(name: &str, extra: &[&str]) -> PathBuf {
    let dir = tmp(name);
    let base = [
        "synth",
        "--one",
        "--out",
        dir.to_str().unwrap(),
        "--duration",
        "12",
        "--rate",
        "100",
        "--nmea",
    ];
    seakeep_ok(&[base.as_slice(), extra].concat());
    dir
}

#[test]
fn one_run_with_chosen_conditions() {
    let dir = synth_one(
        "one",
        &["--sea-state", "4", "--speed", "20", "--heading", "beam"],
    );
    let run = dir.join("one-ss4-20kn-beam");
    let trial: toml::Table = std::fs::read_to_string(run.join("trial.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let c = &trial["conditions"];
    assert_eq!(c["sea_state"].as_integer(), Some(4));
    assert_eq!(c["speed_kn"].as_float(), Some(20.0));
    assert_eq!(c["heading"].as_str(), Some("beam"));
    assert_eq!(c["hs_m"].as_float(), Some(1.6));
    assert!(run.join("gps.nmea").is_file());
    let imu = std::fs::read_to_string(run.join("imu.csv")).unwrap();
    assert_eq!(imu.lines().count(), 1201);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn one_run_with_rtk_gnss_and_an_mru() {
    let dir = synth_one("rtk-mru", &["--gnss", "rtk", "--imu", "mru"]);
    let run = dir.join("one-ss3-30kn-head");
    let nmea = std::fs::read_to_string(run.join("gps.nmea")).unwrap();
    let gga = nmea.lines().find(|l| l.starts_with("$GPGGA")).unwrap();
    // quality 4 (RTK fixed), altitude in mm, geoid separation -32.0 m
    let f: Vec<&str> = gga.split(',').collect();
    assert_eq!(f[6], "4", "{gga}");
    assert_eq!(f[9].split('.').nth(1).map(str::len), Some(3), "{gga}");
    assert_eq!(f[11], "-32.0", "{gga}");
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("truth.json")).unwrap()).unwrap();
    assert_eq!(truth["sensors"]["imu_grade"], "mru");
    assert_eq!(truth["sensors"]["gnss"]["kind"], "rtk");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_options_are_one_line_errors_naming_the_option() {
    let dir = tmp("bad");
    let d = dir.to_str().unwrap();
    assert_fails(&["synth", "--out", d, "--rate", "50"], "rate_hz");
    assert_fails(&["synth", "--out", d, "--duration", "1"], "duration_s");
    assert_fails(&["synth", "--out", d, "--runs", "0"], "runs");
    assert_fails(
        &["synth", "--one", "--out", d, "--heading", "sideways"],
        "heading",
    );
    assert_fails(
        &["synth", "--one", "--out", d, "--sea-state", "8"],
        "sea_state",
    );
    assert_fails(&["synth", "--one", "--out", d, "--hs=-1"], "hs_m");
    assert_fails(&["synth", "--out", d, "--gnss", "dgps"], "--gnss");
    assert_fails(&["synth", "--out", d, "--imu", "fog"], "--imu");
    // an output directory that cannot be created: a file stands in the way
    std::fs::create_dir_all(&dir).unwrap();
    let blocker = dir.join("file");
    std::fs::write(&blocker, b"x").unwrap();
    let out = blocker.join("sub");
    assert_fails(
        &["synth", "--out", out.to_str().unwrap(), "--runs", "1"],
        "file",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
