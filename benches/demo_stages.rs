//! The whole demo (`seakeep demo`: synthesis, 40 runs, every figure and report) timed by
//! stage. Run with `cargo bench --bench demo_stages` (add `-- --duration 60` for a quick
//! look). Prints the wall time of synthesis, of the parallel batch and of the campaign
//! report, and, inside the batch, the CPU seconds each stage took summed over the runs
//! and its share: the machine is shared and noisy, so the shares say more than the
//! seconds. The demo's target is under 60 s wall on 2 cores.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use rayon::prelude::*;
use seakeep::batch::{self, ProcessOptions};
use seakeep::ingest::Campaign;
use seakeep::platform::Platform;
use seakeep::washout::WashoutSpec;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let args: Vec<String> = std::env::args().collect();
    let duration_s = args
        .iter()
        .position(|a| a == "--duration")
        .and_then(|i| args.get(i + 1))
        .map_or(Ok(300.0), |s| s.parse::<f64>())?;
    let dir = std::env::temp_dir().join(format!("seakeep-demo-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (camp_dir, out) = (dir.join("campaign"), dir.join("reports"));

    let t0 = Instant::now();
    let synth = seakeep::synth::CampaignOptions {
        out_dir: camp_dir.clone(),
        duration_s,
        ..Default::default()
    };
    seakeep::synth::generate_campaign(&synth)?;
    let t_synth = t0.elapsed();

    let campaign = Campaign::from_path(camp_dir.join("campaign.toml"))?;
    let mut opts = ProcessOptions::new(root.join("filters"));
    let platform_file = root.join("trials/hsb-platform.toml");
    opts.platform = Some((Platform::from_file(&platform_file)?, "hsb-platform".into()));
    let washout_file = root.join("filters/washout-classical.toml");
    opts.washout = Some((WashoutSpec::from_path(&washout_file)?, "washout".into()));

    // The demo's batch: every run in parallel, as `seakeep batch` does.
    let t1 = Instant::now();
    campaign
        .runs
        .par_iter()
        .map(|run| -> Result<(), String> {
            let out_run = batch::campaign::run_dir(&out, &run.spec.id);
            let o = batch::process(&run.spec, &opts).map_err(|e| e.to_string())?;
            batch::write_outputs(&out_run, &o).map_err(|e| e.to_string())?;
            batch::write_figures(&out_run, &o).map_err(|e| e.to_string())?;
            Ok(())
        })
        .collect::<Result<Vec<()>, _>>()?;
    let t_batch = t1.elapsed();

    let t2 = Instant::now();
    let result = batch::summarize(&campaign, &out, &root.join("filters"))?;
    let t_report = t2.elapsed();
    let total = t0.elapsed();

    // Stage shares from every 4th run processed one at a time on this thread: inside the
    // parallel batch a run's stage clock also counts the other runs that rayon's work
    // stealing runs on the same thread while polars waits, so shares are taken here.
    let scratch = dir.join("stages");
    let per_run: Vec<[Duration; 7]> = campaign
        .runs
        .iter()
        .step_by(4)
        .map(|run| -> Result<[Duration; 7], String> {
            let out_run = batch::campaign::run_dir(&scratch, &run.spec.id);
            let o = batch::process(&run.spec, &opts).map_err(|e| e.to_string())?;
            let t = Instant::now();
            batch::write_outputs(&out_run, &o).map_err(|e| e.to_string())?;
            let t_write = t.elapsed();
            let t = Instant::now();
            batch::write_figures(&out_run, &o).map_err(|e| e.to_string())?;
            let s = o.timings;
            Ok([
                s.ingest,
                s.motion,
                s.checks,
                s.platform,
                s.washout,
                t_write,
                t.elapsed(),
            ])
        })
        .collect::<Result<_, _>>()?;

    let names = [
        "ingest",
        "motion",
        "checks",
        "platform",
        "washout",
        "series+json",
        "figures",
    ];
    let sums: Vec<f64> = (0..7)
        .map(|k| per_run.iter().map(|r| r[k].as_secs_f64()).sum())
        .collect();
    let seq: f64 = sums.iter().sum();
    println!(
        "demo: {} runs of {duration_s} s, {} threads, {} processed, {} need washout",
        campaign.runs.len(),
        rayon::current_num_threads(),
        result.processed,
        result.washout.as_ref().map_or(0, |w| w.need_washout)
    );
    println!("  synthesis        {:7.2} s wall", t_synth.as_secs_f64());
    println!("  batch            {:7.2} s wall", t_batch.as_secs_f64());
    println!(
        "    shares of a run's time, {} runs one at a time ({seq:.2} s):",
        per_run.len()
    );
    for (name, s) in names.iter().zip(&sums) {
        println!(
            "    {name:<12} {:5.1} %  ({:.3} s per run)",
            100.0 * s / seq.max(1e-12),
            s / per_run.len() as f64
        );
    }
    println!("  campaign report  {:7.2} s wall", t_report.as_secs_f64());
    println!(
        "  total            {:7.2} s wall = {:.2} x the 60 s target",
        total.as_secs_f64(),
        total.as_secs_f64() / 60.0
    );
    print_sizes(&out);
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// The bytes of the demo's output directory, in all and by file name (the run files
/// summed over the runs, largest first).
fn print_sizes(out: &std::path::Path) {
    let mut by_name = std::collections::BTreeMap::<String, u64>::new();
    let mut stack = vec![out.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let Ok(meta) = e.metadata() else { continue };
            if meta.is_dir() {
                stack.push(e.path());
            } else {
                let under_figures = e.path().components().any(|c| c.as_os_str() == "figures");
                let key = if under_figures {
                    "figures/".to_string()
                } else {
                    e.file_name().to_string_lossy().into_owned()
                };
                *by_name.entry(key).or_default() += meta.len();
            }
        }
    }
    let total: u64 = by_name.values().sum();
    println!("  output           {:7.1} MB in all", total as f64 / 1e6);
    let mut rows: Vec<_> = by_name.into_iter().collect();
    rows.sort_by_key(|r| std::cmp::Reverse(r.1));
    for (name, bytes) in rows.iter().take(8) {
        println!("    {name:<16} {:7.1} MB", *bytes as f64 / 1e6);
    }
}
