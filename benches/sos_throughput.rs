//! Throughput of causal and zero-phase SOS filtering on a signal file, for
//! `benches/scipy_sos.py`, which runs scipy.signal on the same signal and prints the ratio.
//!
//! `cargo bench --bench sos_throughput -- --sos SOS.json --input X.f64 [--repeats R]`
//! prints one JSON line: ns per sample per section (best of R) and output checksums.

use std::time::Instant;

use seakeep::dsp::sos::{Sos, SosFilter, sosfiltfilt};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let sos_path = arg("--sos").ok_or_else(|| anyhow::anyhow!("--sos SOS.json is required"))?;
    let input = arg("--input").ok_or_else(|| anyhow::anyhow!("--input X.f64 is required"))?;
    let repeats: usize = arg("--repeats").map_or(Ok(3), |r| r.parse())?;

    let rows: Vec<[f64; 6]> = serde_json::from_str(&std::fs::read_to_string(&sos_path)?)?;
    let sos = Sos::try_new(rows)?;
    let x: Vec<f64> = std::fs::read(&input)?
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
        .collect();
    let per = |secs: f64| secs * 1e9 / (x.len() * sos.n_sections()) as f64;

    let mut best_filt = f64::INFINITY;
    let mut y = x.clone();
    for _ in 0..repeats {
        y.copy_from_slice(&x);
        let t0 = Instant::now();
        SosFilter::new(&sos).process(&mut y);
        best_filt = best_filt.min(t0.elapsed().as_secs_f64());
    }
    let sum_filt: f64 = y.iter().sum();

    let mut best_ff = f64::INFINITY;
    let mut sum_ff = 0.0;
    for _ in 0..repeats {
        let t0 = Instant::now();
        let yy = sosfiltfilt(&sos, &x)?;
        best_ff = best_ff.min(t0.elapsed().as_secs_f64());
        sum_ff = yy.iter().sum();
    }
    println!(
        "{}",
        serde_json::json!({
            "sosfilt_ns_per_sample_section": per(best_filt),
            "sosfiltfilt_ns_per_sample_section": per(best_ff),
            "checksum_sosfilt": sum_filt,
            "checksum_sosfiltfilt": sum_ff,
            "samples": x.len(),
            "sections": sos.n_sections(),
        })
    );
    Ok(())
}
