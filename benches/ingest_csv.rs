//! Times `seakeep::ingest::load` on a trial (used by `benches/ingest_vs_pandas.py`).
//!
//! `cargo bench --bench ingest_csv -- TRIAL.toml [REPEATS]` prints one JSON line:
//! the best wall time of a full ingest (read, convert, check, align, build the frame), s,
//! and of its first stage alone for a CSV source (the numeric reader), s.

use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let trial = args
        .next()
        .ok_or("usage: ingest_csv TRIAL.toml [REPEATS]")?;
    let repeats: usize = args.next().map_or(Ok(3), |r| r.parse())?;
    let spec = seakeep::ingest::TrialSpec::from_path(&trial)?;
    let mut best = f64::INFINITY;
    let mut rows = 0;
    let mut findings = 0;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let t = seakeep::ingest::load(&spec)?;
        best = best.min(start.elapsed().as_secs_f64());
        rows = t.frame.height();
        findings = t.quality.findings.len();
    }
    let mut read_best = f64::NAN;
    if let Some(seakeep::ingest::SourceSpec::Csv(source)) = spec.sources.first() {
        let header = source.header.unwrap_or(true);
        let names =
            seakeep::ingest::csv::column_names(&source.path, source.delimiter_byte(), header)?;
        let wanted: Vec<usize> = (0..names.len()).collect();
        for _ in 0..repeats.max(1) {
            let start = Instant::now();
            let cols = seakeep::ingest::numeric_csv::read(
                &source.path,
                source.delimiter_byte(),
                header,
                &wanted,
            )?;
            read_best = read_best.min(start.elapsed().as_secs_f64());
            drop(cols);
        }
    }
    println!(
        "{{\"seconds\": {best}, \"read_seconds\": {read_best}, \"rows\": {rows}, \"findings\": {findings}}}"
    );
    Ok(())
}
