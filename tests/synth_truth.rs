//! Truth by construction (issue 5): the written sensor signals equal what an independent
//! rigid-body computation of the truth motion says they should read, to within the noise
//! model; the truth at the reference point is the kinematics of the motion at the CG.
//!
//! The independent computation uses nalgebra's Z-Y-X rotation and finite differences of
//! positions and attitudes only, never the generator's analytic rates and accelerations.

use std::path::PathBuf;

use nalgebra::{Matrix3, Rotation3, Vector3};
use seakeep::synth::boat::BoatParams;
use seakeep::synth::campaign::{ImuFormat, R_REF_ACCEL_M, RunSpec, plan};
use seakeep::synth::kinematics::Motion;
use seakeep::synth::run::{RunData, simulate_run};
use seakeep::synth::write::write_run;

const G: f64 = 9.80665;

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seakeep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Row 25 of the plan: sea state 3, 30 knots, head seas (slams), 400 Hz.
fn run_with_slams(style: ImuFormat) -> RunData {
    let mut spec: RunSpec = plan(40, 40.0, 400.0, 7).remove(25);
    spec.imu_format = style;
    spec.faults.clear();
    let run = simulate_run(&spec, &BoatParams::default()).unwrap();
    assert!(
        run.motion.slams.len() >= 3,
        "{} slams",
        run.motion.slams.len()
    );
    run
}

fn rot(m: &Motion, k: usize) -> Matrix3<f64> {
    *Rotation3::from_euler_angles(m.roll[0][k], m.pitch[0][k], m.yaw_rad).matrix()
}

/// Fourth-order central second derivative of `x` at `k` with step `h`.
fn d2(x: &[Vector3<f64>], k: usize, h: f64) -> Vector3<f64> {
    (-x[k + 2] + 16.0 * x[k + 1] - 30.0 * x[k] + 16.0 * x[k - 1] - x[k - 2]) / (12.0 * h * h)
}

/// Samples away from the ends and from the kinks of the slam pulses (where the impact's
/// acceleration starts and stops, and a finite difference is not exact).
fn usable(m: &Motion) -> Vec<usize> {
    let n = m.len();
    let edges: Vec<f64> = m
        .slams
        .iter()
        .flat_map(|s| [s.t_s - 0.5 * s.width_s, s.t_s + 0.5 * s.width_s])
        .collect();
    (3..n - 3)
        .filter(|&k| {
            let t = k as f64 / m.fs_hz;
            edges.iter().all(|e| (t - e).abs() > 4.0 / m.fs_hz)
        })
        .collect()
}

/// Reads the IMU CSV back into FLU SI readings (accel m/s², gyro rad/s), by hand.
fn read_imu_csv(path: &std::path::Path, style: ImuFormat) -> Vec<[f64; 6]> {
    let (delim, frd, in_g) = match style {
        ImuFormat::CsvMarine => (b';', true, true),
        ImuFormat::CsvNoTime => (b',', false, true),
        _ => (b',', false, false),
    };
    let skip = usize::from(style != ImuFormat::CsvNoTime);
    let mut rdr = csv::ReaderBuilder::new()
        .delimiter(delim)
        .from_path(path)
        .unwrap();
    rdr.records()
        .map(|r| {
            let r = r.unwrap();
            let v: Vec<f64> = r.iter().skip(skip).map(|s| s.parse().unwrap()).collect();
            let mut out = [0.0; 6];
            for i in 0..6 {
                let unit = match (in_g, i < 3) {
                    (true, true) => G,
                    (true, false) => 1f64.to_radians(),
                    _ => 1.0,
                };
                let sign = if frd && matches!(i, 1 | 2 | 4 | 5) {
                    -1.0
                } else {
                    1.0
                };
                out[i] = v[i] * unit * sign;
            }
            out
        })
        .collect()
}

/// Residual statistics of `y - (G x + b + drift)` per axis over `keep`.
fn residual_stats(
    y: &[[f64; 3]],
    x: &[Vector3<f64>],
    run_sensor: &seakeep::synth::sensors::Triad,
    drift: &[[f64; 3]],
    keep: &[usize],
) -> [(f64, f64); 3] {
    let g = Matrix3::from_fn(|i, j| run_sensor.gain[i][j]);
    let mut acc = [(0.0, 0.0); 3];
    for &k in keep {
        let model = g * x[k];
        for i in 0..3 {
            let r = y[k][i] - model[i] - run_sensor.bias[i] - drift[k][i];
            acc[i].0 += r;
            acc[i].1 += r * r;
        }
    }
    let n = keep.len() as f64;
    acc.map(|(s, s2)| {
        let mean = s / n;
        (mean, (s2 / n - mean * mean).sqrt())
    })
}

#[test]
fn written_accelerometer_is_the_specific_force_at_its_position() {
    for style in [ImuFormat::CsvMarine, ImuFormat::CsvSi] {
        let run = run_with_slams(style);
        let m = &run.motion;
        let (n, h) = (m.len(), 1.0 / m.fs_hz);
        let dir = tmp_dir(&format!("accel-{style:?}"));
        write_run(&run, &dir).unwrap();
        let rows = read_imu_csv(&dir.join(&run.spec.id).join("imu.csv"), style);
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(rows.len(), n);
        let written: Vec<[f64; 3]> = rows.iter().map(|r| [r[0], r[1], r[2]]).collect();

        // the accelerometer's position from the CG, and its world position over time
        let r_ref_cg = Vector3::from(BoatParams::default().r_ref_cg_m);
        let r = Vector3::from(R_REF_ACCEL_M) - r_ref_cg;
        let p: Vec<Vector3<f64>> = (0..n)
            .map(|k| Vector3::new(0.0, 0.0, m.heave[0][k]) + rot(m, k) * r)
            .collect();
        let f: Vec<Vector3<f64>> = (0..n)
            .map(|k| {
                if (2..n - 2).contains(&k) {
                    rot(m, k).transpose() * (d2(&p, k, h) + Vector3::new(0.0, 0.0, G))
                } else {
                    Vector3::zeros()
                }
            })
            .collect();
        let keep = usable(m);
        let sigma = run.accel_sensor.model.noise_density * (0.5 * m.fs_hz).sqrt();
        let stats = residual_stats(&written, &f, &run.accel_sensor, &run.accel.drift, &keep);
        for (i, (mean, std)) in stats.iter().enumerate() {
            assert!(
                (std / sigma - 1.0).abs() < 0.1,
                "{style:?} axis {i}: residual σ {std}, noise model σ {sigma}"
            );
            assert!(
                mean.abs() < 5.0 * sigma / (keep.len() as f64).sqrt(),
                "{style:?} axis {i}: residual mean {mean}"
            );
        }
        // the motion is real: gravity, tilt and slams make the signal far larger than noise
        let z_max = written.iter().map(|v| v[2]).fold(f64::MIN, f64::max);
        assert!(z_max > G + 3.0, "largest z reading {z_max} m/s²");
    }
}

#[test]
fn written_gyro_is_the_body_rate_of_the_attitude() {
    let run = run_with_slams(ImuFormat::CsvMarine);
    let m = &run.motion;
    let (n, h) = (m.len(), 1.0 / m.fs_hz);
    let dir = tmp_dir("gyro");
    write_run(&run, &dir).unwrap();
    let rows = read_imu_csv(
        &dir.join(&run.spec.id).join("imu.csv"),
        ImuFormat::CsvMarine,
    );
    std::fs::remove_dir_all(&dir).unwrap();
    let written: Vec<[f64; 3]> = rows.iter().map(|r| [r[3], r[4], r[5]]).collect();
    // [ω]× = Rᵀ dR/dt, dR/dt by a fourth-order central difference
    let rs: Vec<Matrix3<f64>> = (0..n).map(|k| rot(m, k)).collect();
    let mut w = vec![Vector3::zeros(); n];
    for k in 2..n - 2 {
        let dr = (-rs[k + 2] + 8.0 * rs[k + 1] - 8.0 * rs[k - 1] + rs[k - 2]) / (12.0 * h);
        let om = rs[k].transpose() * dr;
        w[k] = Vector3::new(om[(2, 1)], om[(0, 2)], om[(1, 0)]);
    }
    let keep = usable(m);
    let sigma = run.gyro_sensor.model.noise_density * (0.5 * m.fs_hz).sqrt();
    let stats = residual_stats(&written, &w, &run.gyro_sensor, &run.gyro.drift, &keep);
    for (i, (mean, std)) in stats.iter().enumerate() {
        assert!(
            (std / sigma - 1.0).abs() < 0.1,
            "axis {i}: residual σ {std}, noise model σ {sigma}"
        );
        assert!(mean.abs() < 5.0 * sigma / (keep.len() as f64).sqrt());
    }
    let roll_rate_max = w.iter().map(|v| v[0].abs()).fold(0.0, f64::max);
    assert!(
        roll_rate_max > 20.0 * sigma,
        "roll rate peak {roll_rate_max}"
    );
}

#[test]
fn truth_is_the_motion_at_the_reference_point() {
    let run = run_with_slams(ImuFormat::CsvSi);
    let (m, t) = (&run.motion, &run.truth);
    let (n, h) = (m.len(), 1.0 / m.fs_hz);
    let r = -Vector3::from(BoatParams::default().r_ref_cg_m);
    for k in (0..n).step_by(7) {
        let z = m.heave[0][k] + (rot(m, k) * r)[2] - r[2];
        assert!((t.heave[0][k] - z).abs() < 1e-12, "sample {k}");
        assert_eq!((t.roll[0][k], t.pitch[0][k]), (m.roll[0][k], m.pitch[0][k]));
    }
    // rates and accelerations are the derivatives of the positions
    let as_vec =
        |x: &[f64]| -> Vec<Vector3<f64>> { x.iter().map(|v| Vector3::new(*v, 0.0, 0.0)).collect() };
    for (name, dof) in [("heave", &t.heave), ("roll", &t.roll), ("pitch", &t.pitch)] {
        let x = as_vec(&dof[0]);
        let peak = |s: &[f64]| s.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let (peak_rate, peak_acc) = (peak(&dof[1]), peak(&dof[2]));
        for &k in &usable(m) {
            let acc = d2(&x, k, h)[0];
            let vel = (-dof[0][k + 2] + 8.0 * dof[0][k + 1] - 8.0 * dof[0][k - 1] + dof[0][k - 2])
                / (12.0 * h);
            assert!(
                (acc - dof[2][k]).abs() < 1e-3 * peak_acc,
                "{name} acceleration at sample {k}: {acc} vs {}",
                dof[2][k]
            );
            assert!(
                (vel - dof[1][k]).abs() < 1e-4 * peak_rate,
                "{name} rate at sample {k}"
            );
        }
    }
}

#[test]
fn written_truth_csv_holds_the_truth() {
    let run = run_with_slams(ImuFormat::CsvSi);
    let dir = tmp_dir("truth-csv");
    write_run(&run, &dir).unwrap();
    let path = dir.join(&run.spec.id).join("truth.csv");
    let mut rdr = csv::Reader::from_path(&path).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(header[0], "t_s");
    assert_eq!(header[1], "heave_m");
    assert_eq!(header[10], "wave_elevation_m");
    let t = &run.truth;
    let mut rows = 0;
    for (k, rec) in rdr.records().enumerate() {
        let v: Vec<f64> = rec.unwrap().iter().map(|s| s.parse().unwrap()).collect();
        assert!((v[0] - k as f64 / run.spec.fs_hz).abs() < 1e-6);
        let want = [
            t.heave[0][k],
            t.heave[1][k],
            t.heave[2][k],
            t.roll[0][k],
            t.roll[1][k],
            t.roll[2][k],
            t.pitch[0][k],
            t.pitch[1][k],
            t.pitch[2][k],
            t.wave_m[k],
        ];
        for (j, w) in want.iter().enumerate() {
            assert!(
                (v[j + 1] - w).abs() <= 1e-6,
                "row {k} column {}",
                header[j + 1]
            );
        }
        rows += 1;
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(rows, run.truth.wave_m.len());
}
