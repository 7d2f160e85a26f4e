//! Workspace and trajectories: the envelope and binding limit against closed-form
//! boundaries, trajectory needs against the analytic vertical motion, the smoothing
//! differentiator against analytic derivatives, trajectory file errors, and the CLI.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

use seakeep::platform::{
    DEFAULT_ENVELOPE_MAX_ANGLE_RAD, DerivativeSource, LimitKind, Limits, Platform, PlatformConfig,
    PlatformError, Pose, read_trajectory_csv,
};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("seakeep-platform-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn with_limits(limits: Limits) -> Platform {
    Platform::from_config(PlatformConfig {
        limits: Some(limits),
        ..PlatformConfig::default()
    })
    .unwrap()
}

const HEADER: &str = "t_s,heave_m,roll_rad,pitch_rad,heave_dot_mps,roll_dot_radps,pitch_dot_radps,heave_ddot_mps2,roll_ddot_radps2,pitch_ddot_radps2";

/// Vertical validation motion `heave = 0.1 cos(π t)` sampled at `fs_hz` for 4 s.
fn vertical_csv(path: &Path, fs_hz: f64, with_derivatives: bool) {
    let mut text = if with_derivatives {
        HEADER.to_string()
    } else {
        "t_s,heave_m,roll_rad,pitch_rad".into()
    };
    let n = (4.0 * fs_hz) as usize;
    for k in 0..=n {
        let t = k as f64 / fs_hz;
        let (h, hd, hdd) = (
            0.1 * (PI * t).cos(),
            -0.1 * PI * (PI * t).sin(),
            -0.1 * PI * PI * (PI * t).cos(),
        );
        text += &if with_derivatives {
            format!("\n{t},{h},0,0,{hd},0,0,{hdd},0,0")
        } else {
            format!("\n{t},{h},0,0")
        };
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn pitch_envelope_and_binding_limit_match_the_closed_form() {
    // Level roll: leg 1 stays in the x-z plane with D_1 = (a, 0, h - a tan(pitch)), so its
    // length is h - a tan(pitch) and a stroke bound s binds at pitch = ±atan((h - s)/a)
    // (legs 2 and 3 move half as much).
    let p = with_limits(Limits {
        stroke_min_m: Some(0.8),
        stroke_max_m: Some(1.0),
        ..Limits::default()
    });
    let expected = (0.1f64 / 0.3).atan();
    let env = p.envelope(&[0.0]);
    let row = env.rows[0];
    assert!(row.reachable);
    assert!(
        (row.pitch_max_rad - expected).abs() < 2e-6,
        "{}",
        row.pitch_max_rad
    );
    assert!(
        (row.pitch_min_rad + expected).abs() < 2e-6,
        "{}",
        row.pitch_min_rad
    );
    let binding = p
        .binding_limit(&Pose {
            h_m: 0.9,
            roll_rad: 0.0,
            pitch_rad: 2.0 * expected,
        })
        .unwrap()
        .unwrap();
    assert_eq!((binding.limit, binding.leg), (LimitKind::StrokeMin, 1));
    assert!(
        (binding.fraction - 0.5).abs() < 1e-9,
        "{}",
        binding.fraction
    );
    let binding = p
        .binding_limit(&Pose {
            h_m: 0.9,
            roll_rad: 0.0,
            pitch_rad: -0.5 * expected,
        })
        .unwrap()
        .unwrap();
    assert_eq!((binding.limit, binding.leg), (LimitKind::StrokeMax, 1));
    assert!(
        (binding.fraction - 2.0).abs() < 1e-9,
        "{}",
        binding.fraction
    );
    // Heave: level poses reach exactly the stroke bounds (legs vertical, l = h).
    let env = p.envelope(&[0.1 - 1e-9, 0.1 + 1e-6, -0.1 - 1e-6]);
    assert!(env.rows[0].reachable && !env.rows[1].reachable && !env.rows[2].reachable);
    assert_eq!(env.rows[1].square_binding, Some(LimitKind::StrokeMax));
    // The square is inside the axis envelope.
    let row = p.envelope(&[0.0]).rows[0];
    assert!(row.square_rad <= row.pitch_max_rad && row.square_rad > 0.5 * expected);
}

#[test]
fn without_limits_only_the_reach_binds() {
    let p = Platform::default_paper();
    let row = p.envelope(&[0.0]).rows[0];
    // The reach's u·v >= 0.5: pitch binds at acos(0.5) = 60° (u_1·v_1 = cos pitch), roll
    // at acos(1/3) = 70.5° (u_2·v_2 = 1/4 + 3/4 cos roll), both short of the 85° cap.
    assert!(
        (row.pitch_max_rad - 60f64.to_radians()).abs() < 1e-5,
        "{}",
        row.pitch_max_rad.to_degrees()
    );
    assert!(
        (row.roll_min_rad + (1.0f64 / 3.0).acos()).abs() < 1e-5,
        "{}",
        row.roll_min_rad.to_degrees()
    );
    assert!(row.pitch_max_rad < DEFAULT_ENVELOPE_MAX_ANGLE_RAD);
    assert_eq!(
        p.binding_limit(&Pose {
            h_m: 1.0,
            roll_rad: 0.1,
            pitch_rad: 0.1
        })
        .unwrap(),
        None
    );
}

#[test]
fn the_shipped_platform_meets_the_seakeeping_requirement() {
    let p = Platform::from_file(Path::new("trials/hsb-platform.toml")).unwrap();
    let env = p.envelope_over(-0.25, 0.25, 0.05).unwrap();
    assert_eq!(env.rows.len(), 11);
    for row in &env.rows {
        assert!(
            row.square_rad >= 15f64.to_radians(),
            "heave {}: {}",
            row.heave_m,
            row.square_rad.to_degrees()
        );
    }
    assert!(p.envelope_over(0.25, -0.25, 0.05).is_err());
    assert!(p.envelope_over(-0.25, 0.25, 0.0).is_err());
}

#[test]
fn trajectory_needs_of_the_vertical_motion_are_analytic() {
    let path = tmp("vertical_given.csv");
    vertical_csv(&path, 50.0, true);
    let p = with_limits(Limits {
        velocity_max_mps: Some(0.2),
        ..Limits::default()
    });
    let traj = read_trajectory_csv(&path, 5).unwrap();
    assert_eq!(traj.derivatives, DerivativeSource::Given);
    let mut samples = Vec::new();
    p.run_trajectory(&traj, None, &mut samples).unwrap();
    let needs = p.needs(&samples);
    let total_kg = 1176.0 + 29.0 + 3.0 * 11.0;
    let mut expected_violations = 0;
    let (mut p_max, mut p_min) = (f64::NEG_INFINITY, f64::INFINITY);
    for row in &traj.rows {
        let power = total_kg * (9.81 + row.q_ddot[0]) / 3.0 * row.q_dot[0];
        p_max = p_max.max(power);
        p_min = p_min.min(power);
        expected_violations += 3 * usize::from(row.q_dot[0].abs() > 0.2);
    }
    for leg in needs.legs {
        assert!((leg.stroke_min_m - 0.8).abs() < 1e-12 && (leg.stroke_max_m - 1.0).abs() < 1e-12);
        assert!((leg.velocity_peak_mps - 0.1 * PI).abs() < 1e-12);
        assert!((leg.accel_peak_mps2 - 0.1 * PI * PI).abs() < 1e-12);
        assert!((leg.force_min_n - total_kg * (9.81 - 0.1 * PI * PI) / 3.0).abs() < 1e-8);
        assert!((leg.force_max_n - total_kg * (9.81 + 0.1 * PI * PI) / 3.0).abs() < 1e-8);
        assert!((leg.power_max_w - p_max).abs() < 1e-8 && (leg.power_min_w - p_min).abs() < 1e-8);
    }
    assert!(expected_violations > 0);
    assert_eq!(needs.violations.len(), expected_violations);
    assert!(
        needs
            .violations
            .iter()
            .all(|v| v.violation.limit == LimitKind::Velocity)
    );
    assert!((needs.condition_max - 2f64.sqrt()).abs() < 1e-9);
}

#[test]
fn derived_derivatives_match_the_analytic_ones() {
    // Local quartic over 11 samples at 50 Hz (0.2 s) of a 0.5 Hz cosine: the error is the
    // fit's bias, largest at the ends where the window is one-sided. numpy.polyfit on the
    // same windows gives 1.05e-5 m/s and 8.07e-4 m/s²; bounds are 3x and 2.4x that.
    let path = tmp("vertical_poses.csv");
    vertical_csv(&path, 50.0, false);
    let traj = read_trajectory_csv(&path, 5).unwrap();
    assert_eq!(
        traj.derivatives,
        DerivativeSource::Derived { half_window: 5 }
    );
    let (mut err_v, mut err_a): (f64, f64) = (0.0, 0.0);
    for row in &traj.rows {
        let t = row.t_s;
        err_v = err_v.max((row.q_dot[0] + 0.1 * PI * (PI * t).sin()).abs());
        err_a = err_a.max((row.q_ddot[0] + 0.1 * PI * PI * (PI * t).cos()).abs());
        assert_eq!((row.q_dot[1], row.q_ddot[2]), (0.0, 0.0));
    }
    println!("derived: max |error| velocity {err_v:.3e} m/s, acceleration {err_a:.3e} m/s²");
    assert!(err_v < 1e-4 * 0.1 * PI, "{err_v}");
    assert!(err_a < 2e-3 * 0.1 * PI * PI, "{err_a}");
}

#[test]
fn bad_trajectory_files_are_errors_naming_file_column_and_line() {
    let err = |name: &str, text: &str| {
        let path = tmp(name);
        std::fs::write(&path, text).unwrap();
        read_trajectory_csv(&path, 5).unwrap_err()
    };
    let e = err("no_pitch.csv", "t_s,heave_m,roll_rad\n0,0,0\n");
    assert!(
        matches!(&e, PlatformError::MissingColumn { column, .. } if column == "pitch_rad"),
        "{e}"
    );
    assert!(e.to_string().contains("no_pitch.csv"), "{e}");

    // Files whose error must say each of `needles`.
    let rows = "t_s,heave_m,roll_rad,pitch_rad\n0,0,0,0\n";
    for (name, text, needles) in [
        (
            "partial.csv",
            "t_s,heave_m,roll_rad,pitch_rad,heave_dot_mps\n0,0,0,0,0\n".to_string(),
            &["roll_dot_radps"][..],
        ),
        (
            "text.csv",
            format!("{rows}0.1,abc,0,0\n"),
            &["line 3, column `heave_m`: `abc`"],
        ),
        (
            "ragged.csv",
            format!("{rows}0.1,0,0\n"),
            &["ragged.csv", "line: 3"],
        ),
    ] {
        let e = err(name, &text).to_string();
        assert!(needles.iter().all(|n| e.contains(n)), "{name}: {e}");
    }

    let e = err("backwards.csv", &format!("{rows}0.1,0,0,0\n0.1,0,0,0\n"));
    assert!(
        matches!(e, PlatformError::NonMonotonicTime { line: 4, .. }),
        "{e}"
    );
    let e = err("short.csv", &format!("{rows}0.1,0,0,0\n"));
    assert!(
        matches!(
            e,
            PlatformError::TooShort {
                rows: 2,
                needed: 11,
                ..
            }
        ),
        "{e}"
    );
    let e = err("empty.csv", &format!("{HEADER}\n"));
    assert!(matches!(e, PlatformError::TooShort { rows: 0, .. }), "{e}");

    // A pose that does not assemble names the sample.
    let mut text = HEADER.to_string();
    for (k, pitch) in [0.0, 0.5 * PI].iter().enumerate() {
        text += &format!("\n{k},0,0,{pitch},0,0,0,0,0,0");
    }
    let path = tmp("singular.csv");
    std::fs::write(&path, &text).unwrap();
    let traj = read_trajectory_csv(&path, 5).unwrap();
    let err = Platform::default_paper()
        .run_trajectory(&traj, None, &mut Vec::new())
        .unwrap_err();
    assert!(
        err.to_string().contains("line 3 (t_s = 1 s)") && err.to_string().contains("singular"),
        "{err}"
    );
}

fn seakeep(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_seakeep"))
        .args(args)
        .output()
        .unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (
        out.status.code().unwrap_or(-1),
        text(out.stdout),
        text(out.stderr),
    )
}

#[test]
fn cli_ik_prints_the_legs_as_json() {
    let (code, out, err) = seakeep(&[
        "platform",
        "ik",
        "--config",
        "trials/hsb-platform.toml",
        "--heave-m",
        "-0.1",
        "--roll-deg",
        "5",
        "--pitch-deg",
        "-3",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let p = Platform::from_file(Path::new("trials/hsb-platform.toml")).unwrap();
    let ik = p
        .inverse_kinematics(&p.pose_from_heave(-0.1, 5f64.to_radians(), -3f64.to_radians()))
        .unwrap();
    for (i, leg) in ik.legs.iter().enumerate() {
        let j = &json["legs"][i];
        assert!((j["length_m"].as_f64().unwrap() - leg.length_m).abs() < 1e-15);
        assert!((j["theta_rad"].as_f64().unwrap() - leg.theta_rad).abs() < 1e-15);
        assert!((j["slider_m"].as_f64().unwrap() - leg.slider_m).abs() < 1e-15);
    }
    // Beyond the stroke: exit 1 and the limit named.
    let (code, out, _) = seakeep(&[
        "platform",
        "ik",
        "--config",
        "trials/hsb-platform.toml",
        "--heave-m",
        "0.5",
        "--roll-deg",
        "0",
        "--pitch-deg",
        "0",
    ]);
    assert_eq!(code, 1);
    assert!(out.contains("limits.stroke_max_m"), "{out}");
    // A bad platform file: exit 2 with one line naming the file and key.
    let bad = tmp("bad.toml");
    std::fs::write(&bad, "base_radius_m = [0.3, 0.3, 0.3]\n").unwrap();
    let (code, _, err) = seakeep(&[
        "platform",
        "ik",
        "--config",
        bad.to_str().unwrap(),
        "--heave-m",
        "0",
        "--roll-deg",
        "0",
        "--pitch-deg",
        "0",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("bad.toml") && err.contains("missing field"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn cli_dynamics_writes_forces_and_says_when_it_derives() {
    let input = tmp("cli_vertical.csv");
    vertical_csv(&input, 50.0, false);
    let output = tmp("cli_vertical_out.csv");
    let (code, _, err) = seakeep(&[
        "platform",
        "dynamics",
        "--config",
        "trials/hsb-platform.toml",
        "--trajectory",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("derived"), "{err}");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(output.with_extension("meta.json")).unwrap())
            .unwrap();
    assert_eq!(meta["derivatives"]["source"], "derived");
    let mut reader = csv::Reader::from_path(&output).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let (t, l1, f1, f3, v1, p1) = (
        col("t_s"),
        col("length1_m"),
        col("force1_n"),
        col("force3_n"),
        col("velocity1_mps"),
        col("power1_w"),
    );
    let total_kg = 1176.0 + 29.0 + 3.0 * 11.0;
    let mut rows = 0;
    for record in reader.records() {
        let r = record.unwrap();
        let x = |k: usize| r[k].parse::<f64>().unwrap();
        let time = x(t);
        assert!((x(l1) - (0.9 + 0.1 * (PI * time).cos())).abs() < 1e-12);
        let f_exact = total_kg * (9.81 - 0.1 * PI * PI * (PI * time).cos()) / 3.0;
        // Derived accelerations: within 0.2 % of the acceleration amplitude (see above).
        assert!(
            (x(f1) - f_exact).abs() < 0.002 * total_kg * 0.1 * PI * PI / 3.0,
            "t {time}: {} vs {f_exact}",
            x(f1)
        );
        assert!((x(f1) - x(f3)).abs() < 1e-9);
        assert!((x(p1) - x(f1) * x(v1)).abs() < 1e-9 * x(f1).abs());
        rows += 1;
    }
    assert_eq!(rows, 201);
}

#[test]
fn cli_workspace_reports_the_envelope_and_needs() {
    let input = tmp("cli_ws.csv");
    vertical_csv(&input, 20.0, true);
    let (code, out, err) = seakeep(&[
        "platform",
        "workspace",
        "--config",
        "trials/hsb-platform.toml",
        "--trajectory",
        input.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(json["envelope"].as_array().unwrap().len(), 11);
    let leg = &json["needs"]["legs"][0];
    assert!((leg["stroke_max_m"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(json["needs"]["violations"].as_array().unwrap().len(), 0);
    let (code, out, _) = seakeep(&[
        "platform",
        "workspace",
        "--config",
        "trials/hsb-platform.toml",
    ]);
    assert_eq!(code, 0);
    assert!(out.contains("square binds on"), "{out}");
}
