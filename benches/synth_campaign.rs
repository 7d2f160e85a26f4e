//! Speed of `seakeep synth`: the whole default campaign (40 runs × 300 s at 200 Hz, every
//! file written), reported as ratios: simulated seconds per wall second (real-time
//! factor), the time against an I/O floor (writing the same bytes to the same number
//! of files with `std::fs::write`), on all cores and on one, and the share of the time
//! spent simulating (no files) against simulating and writing. CPU time (user + system,
//! from getrusage) is printed beside wall time, because a shared machine inflates wall
//! time.
//!
//! Run: `cargo bench --bench synth_campaign` (optional argument: repetitions, default 3).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use rayon::prelude::*;
use seakeep::synth::boat::BoatParams;
use seakeep::synth::campaign::plan;
use seakeep::synth::run::simulate_run;
use seakeep::synth::{CampaignOptions, generate_campaign};

/// User + system CPU time of this process so far, s.
fn cpu_s() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(u.ru_utime) + tv(u.ru_stime)
}

fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read_dir").flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

fn best_of(reps: usize, mut f: impl FnMut() -> Duration) -> Duration {
    (0..reps).map(|_| f()).min().unwrap_or_default()
}

fn main() {
    let reps: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let out = std::env::temp_dir().join(format!("seakeep-bench-synth-{}", std::process::id()));
    let opts = CampaignOptions {
        out_dir: out.clone(),
        ..CampaignOptions::default()
    };
    let run_once = || {
        let _ = std::fs::remove_dir_all(&out);
        let t0 = Instant::now();
        generate_campaign(&opts).expect("campaign");
        t0.elapsed()
    };
    let threads = rayon::current_num_threads();
    let cpu0 = cpu_s();
    let all_cores = best_of(reps, run_once);
    let cpu_per_campaign = (cpu_s() - cpu0) / reps as f64;
    let specs = plan(opts.runs, opts.duration_s, opts.fs_hz, opts.seed);
    let simulate_only = best_of(reps, || {
        let t0 = Instant::now();
        let n: usize = specs
            .par_iter()
            .map(|s| {
                simulate_run(s, &BoatParams::default())
                    .expect("run")
                    .accel
                    .values
                    .len()
            })
            .sum();
        assert!(n > 0);
        t0.elapsed()
    });
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let one_core = best_of(reps, || one.install(run_once));

    let files = files_under(&out);
    let sizes: Vec<usize> = files
        .iter()
        .map(|p| std::fs::metadata(p).map_or(0, |m| m.len() as usize))
        .collect();
    let bytes: usize = sizes.iter().sum();
    let floor_dir = out.with_extension("floor");
    let io_floor = best_of(reps, || {
        let _ = std::fs::remove_dir_all(&floor_dir);
        std::fs::create_dir_all(&floor_dir).expect("mkdir");
        let buf = vec![b'x'; sizes.iter().copied().max().unwrap_or(0)];
        let t0 = Instant::now();
        for (i, n) in sizes.iter().enumerate() {
            std::fs::write(floor_dir.join(i.to_string()), &buf[..*n]).expect("write");
        }
        t0.elapsed()
    });
    let _ = std::fs::remove_dir_all(&floor_dir);
    let _ = std::fs::remove_dir_all(&out);

    let simulated_s = opts.runs as f64 * opts.duration_s;
    let s = |d: Duration| d.as_secs_f64();
    println!(
        "synth campaign: {} runs x {} s at {} Hz, {} files, {:.1} MB",
        opts.runs,
        opts.duration_s,
        opts.fs_hz,
        files.len(),
        bytes as f64 / 1e6
    );
    println!(
        "  {threads} threads: {:.3} s (best of {reps}), real-time factor {:.0}x, {:.1}x the I/O floor",
        s(all_cores),
        simulated_s / s(all_cores),
        s(all_cores) / s(io_floor)
    );
    println!(
        "  1 thread:   {:.3} s, real-time factor {:.0}x, {:.1}x the I/O floor; parallel speed-up {:.2}x",
        s(one_core),
        simulated_s / s(one_core),
        s(one_core) / s(io_floor),
        s(one_core) / s(all_cores)
    );
    println!(
        "  I/O floor (same bytes, same file count): {:.3} s",
        s(io_floor)
    );
    println!(
        "  CPU time per campaign (all threads): {cpu_per_campaign:.3} s; simulating without files: {:.3} s wall ({:.0} % of the whole)",
        s(simulate_only),
        100.0 * s(simulate_only) / s(all_cores)
    );
}
