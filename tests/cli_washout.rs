//! The `seakeep washout` command line: verdict and exit code, JSON, the cue CSV, errors.

use crate::common::seakeep;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::Output;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("seakeep-cli-washout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A 40 s, 50 Hz trajectory CSV of heave `a_h sin(2π 0.3 t)` and roll `a_r sin(2π 0.2 t)`,
/// with surge `surge` m/s² when given.
fn write_trajectory(name: &str, a_h: f64, a_r_deg: f64, surge: Option<f64>) -> PathBuf {
    let path = tmp(name);
    let mut text = String::from("t_s,heave_m,roll_rad,pitch_rad");
    if surge.is_some() {
        text.push_str(",surge_mps2,sway_mps2");
    }
    text.push('\n');
    for k in 0..2000 {
        let t = k as f64 / 50.0;
        let h = a_h * (TAU * 0.3 * t).sin();
        let r = a_r_deg.to_radians() * (TAU * 0.2 * t).sin();
        text.push_str(&format!("{t},{h},{r},0"));
        if let Some(a) = surge {
            text.push_str(&format!(",{a},0"));
        }
        text.push('\n');
    }
    std::fs::write(&path, text).unwrap();
    path
}

const PLATFORM: &str = "trials/hsb-platform.toml";
const SPEC: &str = "filters/washout-classical.toml";

/// `seakeep washout --spec SPEC --trajectory TRAJECTORY`, then `extra`.
fn washout(spec: &str, trajectory: &Path, extra: &[&str]) -> Output {
    let base = [
        "washout",
        "--spec",
        spec,
        "--trajectory",
        trajectory.to_str().unwrap(),
    ];
    seakeep(&[base.as_slice(), extra].concat())
}

#[test]
fn small_motion_fits_raw_with_exit_0_and_json() {
    let traj = write_trajectory("small.csv", 0.02, 2.0, None);
    let out = washout(SPEC, &traj, &["--config", PLATFORM, "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["verdict"], "fits_raw");
    assert!(v["washout"].is_null());
    assert_eq!(v["fs_hz"].as_f64().unwrap().round(), 50.0);
}

#[test]
fn large_motion_is_washed_out_and_the_cue_csv_is_written() {
    let traj = write_trajectory("large.csv", 0.45, 20.0, Some(0.5));
    let cues = tmp("cues.csv");
    let out = washout(
        SPEC,
        &traj,
        &["--config", PLATFORM, "--output", cues.to_str().unwrap()],
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.starts_with("needs washout: fits with it"), "{text}");
    assert!(
        text.contains("raw motion exceeds:") && text.contains("stroke_"),
        "{text}"
    );
    let csv = std::fs::read_to_string(&cues).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 17);
    assert_eq!(header[16], "valid");
    assert_eq!(header[..4], ["t_s", "heave_m", "roll_rad", "pitch_rad"]);
    assert_eq!(lines.count(), 2000);
}

#[test]
fn bad_input_exits_2_naming_the_file() {
    let traj = write_trajectory("ok.csv", 0.02, 2.0, None);
    let bad_spec = tmp("washout-bad.toml");
    let text =
        std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(SPEC)).unwrap();
    std::fs::write(&bad_spec, text.replace("cutoff_hz = 0.3", "cutof_hz = 0.3")).unwrap();
    let out = washout(bad_spec.to_str().unwrap(), &traj, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("washout-bad.toml") && err.contains("cutof_hz"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
    let half = tmp("half.csv");
    std::fs::write(
        &half,
        "t_s,heave_m,roll_rad,pitch_rad,surge_mps2\n0,0,0,0,1\n",
    )
    .unwrap();
    let out = washout(SPEC, &half, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("half.csv"), "{err}");
}
