//! Cueing per sample (the target: at least real time × 1000 on one core for 200 Hz
//! data, i.e. 200 000 samples/s): the whole classical washout with tilt coordination on a
//! minute of 200 Hz motion, and beside it the head cues and the platform limit check that
//! the fitting search adds per evaluation. Real-time multiple = throughput / 200 Hz.

use std::f64::consts::TAU;
use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use seakeep::platform::{Platform, Trajectory, TrajectoryRow, Vector3};
use seakeep::washout::{BoatMotion, Washout, WashoutSpec, fit, sim_cues};

const FS_HZ: f64 = 200.0;

fn trial(n: usize) -> (Trajectory, Vec<[f64; 2]>) {
    let (wh, wr, wp) = (TAU * 0.35, TAU * 0.2, TAU * 0.27);
    let (ah, ar, ap) = (0.4, 20f64.to_radians(), 8f64.to_radians());
    let rows = (0..n)
        .map(|k| {
            let t = k as f64 / FS_HZ;
            TrajectoryRow {
                line: k as u64 + 2,
                t_s: t,
                heave_m: ah * (wh * t).sin(),
                roll_rad: ar * (wr * t).sin(),
                pitch_rad: ap * (wp * t).sin(),
                q_dot: Vector3::new(
                    ah * wh * (wh * t).cos(),
                    ar * wr * (wr * t).cos(),
                    ap * wp * (wp * t).cos(),
                ),
                q_ddot: Vector3::new(
                    -ah * wh * wh * (wh * t).sin(),
                    -ar * wr * wr * (wr * t).sin(),
                    -ap * wp * wp * (wp * t).sin(),
                ),
            }
        })
        .collect::<Vec<_>>();
    let surge = (0..n)
        .map(|k| {
            let t = k as f64 / FS_HZ;
            [0.8 * (TAU * 0.02 * t).sin(), 0.3 * (TAU * 0.03 * t).cos()]
        })
        .collect();
    (Trajectory::from(rows), surge)
}

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec = WashoutSpec::from_path(&root.join("filters/washout-classical.toml")).unwrap();
    // Without limits the check never stops early: it times every sample's IK, dynamics
    // and limit test, the cost of a feasible evaluation of the search.
    let platform = Platform::default_paper();
    let n = 12_000; // one minute at 200 Hz
    let (trajectory, surge) = trial(n);
    let boat = BoatMotion {
        trajectory: &trajectory,
        surge_sway_mps2: Some(&surge),
    };
    let washout = Washout::new(&spec, FS_HZ, 9.81).unwrap();
    let sim = washout.run(&boat).unwrap();
    let mut group = c.benchmark_group("washout");
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("cueing_heave_roll_pitch_tilt", |b| {
        b.iter(|| black_box(washout.run(black_box(&boat)).unwrap().heave_limited_samples))
    });
    group.bench_function("head_cues", |b| {
        b.iter(|| {
            black_box(sim_cues(
                black_box(&sim.trajectory.rows),
                &spec.head_position_m,
                9.81,
            ))
        })
    });
    group.bench_function("platform_limit_check", |b| {
        b.iter(|| {
            let ok = fit::fits(&platform, black_box(&sim.trajectory));
            assert!(ok);
            black_box(ok)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
