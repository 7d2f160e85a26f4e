//! IK plus inverse dynamics per sample (the target: >= 1 million samples/s on
//! one core), and a whole trajectory through `run_trajectory` (adds the condition
//! number's SVD and the limit checks).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use seakeep::platform::{Platform, State, Trajectory, TrajectoryRow, Vector3};

/// The general validation motion (heave, roll and pitch together) at 100 Hz.
fn states(platform: &Platform, n: usize) -> Vec<State> {
    (0..n)
        .map(|k| {
            let t = k as f64 * 0.01;
            let (w_h, w_r, w_p) = (
                std::f64::consts::PI,
                0.6 * std::f64::consts::PI,
                0.8 * std::f64::consts::PI,
            );
            let (a_r, a_p) = (10f64.to_radians(), 8f64.to_radians());
            let mut s = State::at_rest(platform.pose_from_heave(
                0.1 * (w_h * t).cos(),
                a_r * (w_r * t).sin(),
                a_p * (w_p * t).sin(),
            ));
            s.q_dot = Vector3::new(
                -0.1 * w_h * (w_h * t).sin(),
                a_r * w_r * (w_r * t).cos(),
                a_p * w_p * (w_p * t).cos(),
            );
            s.q_ddot = Vector3::new(
                -0.1 * w_h * w_h * (w_h * t).cos(),
                -a_r * w_r * w_r * (w_r * t).sin(),
                -a_p * w_p * w_p * (w_p * t).sin(),
            );
            s
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let platform = Platform::default_paper();
    let n = 10_000;
    let states = states(&platform, n);
    let mut group = c.benchmark_group("platform");
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("ik_plus_inverse_dynamics", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for s in &states {
                let d = platform.inverse_dynamics(black_box(s), None).unwrap();
                sum += d.legs[0].force_n;
            }
            black_box(sum)
        })
    });
    let rows: Vec<TrajectoryRow> = states
        .iter()
        .enumerate()
        .map(|(k, s)| TrajectoryRow {
            line: k as u64 + 2,
            t_s: k as f64 * 0.01,
            heave_m: s.pose.h_m - platform.home_height_m(),
            roll_rad: s.pose.roll_rad,
            pitch_rad: s.pose.pitch_rad,
            q_dot: s.q_dot,
            q_ddot: s.q_ddot,
        })
        .collect();
    let trajectory = Trajectory::from(rows);
    let mut out = Vec::with_capacity(n);
    group.bench_function("run_trajectory_with_condition_and_limits", |b| {
        b.iter(|| {
            platform
                .run_trajectory(black_box(&trajectory), None, &mut out)
                .unwrap();
            black_box(out.len())
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
