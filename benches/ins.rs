//! The aided INS (forward filter, then the RTS pass with covariance smoothing, as
//! smsfusion's `FixedIntervalSmoother(cov_smoothing=True)`) on a golden-format input:
//! prints ns per sample. `python3 benches/ins_vs_smsfusion.py` writes a 300-s input,
//! times smsfusion on it and runs this beside it on the same file; without an argument
//! the committed 60-s `tests/golden/ins_aided.json` is used. Best of 7 runs, each with
//! a fresh smoother (its store mapped anew, as for one record); the second line is the
//! thread's CPU time, which on a loaded machine moves less than the wall clock. Both
//! covariance steps are timed: every sample (smsfusion's filter, which the golden vectors
//! check) and between updates (the toolkit's, `ins::CovarianceStep`).

#[path = "../tests/ins_support/mod.rs"]
mod ins_support;

use std::time::Instant;

use seakeep::motion::ins::CovarianceStep;

/// CPU time of this thread \[s\]: on a shared machine the wall clock also counts the
/// time other processes hold the core; this does not.
fn thread_cpu_s() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid timespec to write; the clock exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
}

fn main() {
    let path = std::env::args()
        .skip(1)
        .find(|a| a.ends_with(".json"))
        .unwrap_or_else(|| format!("{}/tests/golden/ins_aided.json", env!("CARGO_MANIFEST_DIR")));
    let g = ins_support::load_path(&path);
    let n = g.inputs.f_imu.len();
    // `SEAKEEP_BENCH_STEP=EverySample` or `BetweenUpdates` times one of them only.
    let only = std::env::var("SEAKEEP_BENCH_STEP").ok();
    for (step, what) in [
        (CovarianceStep::EverySample, "every sample, smsfusion's"),
        (
            CovarianceStep::BetweenUpdates,
            "between updates, the toolkit's",
        ),
    ] {
        if only
            .as_ref()
            .is_some_and(|o| !format!("{step:?}").eq_ignore_ascii_case(o))
        {
            continue;
        }
        let mut best = [f64::INFINITY; 2];
        let mut best_cpu = [f64::INFINITY; 2];
        for _ in 0..7 {
            let mut params = g.params();
            params.covariance_step = step;
            let ins = seakeep::motion::ins::AidedIns15::new(&params, g.x0()).expect("15 states");
            let imu = g.imu();
            let aid = g.aiding();
            let (t0, c0) = (Instant::now(), thread_cpu_s());
            let mut sm = seakeep::motion::ins::Smoother::new(ins, n, true);
            for (s, a) in imu.iter().zip(&aid) {
                sm.update(s, a);
            }
            let (t1, c1) = (Instant::now(), thread_cpu_s());
            let smoothed = sm.smooth();
            let (t2, c2) = (Instant::now(), thread_cpu_s());
            std::hint::black_box(&smoothed);
            best[0] = best[0].min((t1 - t0).as_secs_f64());
            best[1] = best[1].min((t2 - t1).as_secs_f64());
            best_cpu[0] = best_cpu[0].min(c1 - c0);
            best_cpu[1] = best_cpu[1].min(c2 - c1);
        }
        let ns = |s: f64| 1e9 * s / n as f64;
        println!(
            "seakeep aided INS, covariance {what}, {n} samples: forward {:.0} ns/sample, RTS {:.0} ns/sample, total {:.0} ns/sample",
            ns(best[0]),
            ns(best[1]),
            ns(best[0] + best[1])
        );
        println!(
            "  thread CPU time: forward {:.0} ns/sample, RTS {:.0} ns/sample, sum {:.0} ns/sample",
            ns(best_cpu[0]),
            ns(best_cpu[1]),
            ns(best_cpu[0] + best_cpu[1])
        );
    }
}
