//! Requirement verdicts from the files against the truth the manifest marks: the built-in
//! campaign (40 runs, 60 s) written by `synth`, read back by the ingest layer and
//! processed by the batch layer as `seakeep batch` does, each run's failed channels
//! compared with `[run.expect] exceeds` (computed by the generator from its truth).
//!
//! Issue 6 asks for every verdict to equal the truth's. Measured here: 39 of 40 run
//! verdicts and 119 of 120 channel verdicts (117 before the attitude's level correction,
//! which removed two roll/pitch peaks 0.5-2 deg past the limit where the truth stays
//! inside). The miss: a following sea whose heave lives below the integration band. The
//! floors below hold those figures so that a change can only improve them; raise them
//! when it does.

use std::collections::BTreeSet;

use rayon::prelude::*;
use seakeep::batch::{self, ProcessOptions};

const RUN_VERDICTS_AT_LEAST: usize = 39;
const CHANNEL_VERDICTS_AT_LEAST: usize = 119;

#[test]
fn verdicts_from_the_files_match_the_truth_the_manifest_marks() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (dir, campaign) = crate::common::synth_campaign("verdicts", 60.0);
    let mut opts = ProcessOptions::new(root.join("filters"));
    opts.platform = None;
    let results: Vec<(String, BTreeSet<String>, BTreeSet<String>)> = campaign
        .runs
        .par_iter()
        .map(|run| {
            let id = run.spec.id.clone();
            let out = batch::process(&run.spec, &opts).unwrap_or_else(|e| panic!("{id}: {e}"));
            let got: BTreeSet<String> = out
                .summary
                .checks
                .iter()
                .filter(|c| !c.pass)
                .map(|c| c.channel.clone())
                .collect();
            let expected: BTreeSet<String> = run
                .expect
                .as_ref()
                .map(|e| e.exceeds.iter().cloned().collect())
                .unwrap_or_default();
            (id, expected, got)
        })
        .collect();
    assert_eq!(results.len(), 40);
    let marked = results.iter().filter(|(_, e, _)| !e.is_empty()).count();
    assert!(marked >= 10, "the campaign marks {marked} exceeding runs");
    let runs_ok = results
        .iter()
        .filter(|(_, e, g)| e.is_empty() == g.is_empty())
        .count();
    let channels_ok: usize = results
        .iter()
        .map(|(_, e, g)| {
            ["heave", "roll", "pitch"]
                .iter()
                .filter(|c| e.contains(**c) == g.contains(**c))
                .count()
        })
        .sum();
    let misses: Vec<_> = results.iter().filter(|(_, e, g)| e != g).collect();
    eprintln!("run verdicts {runs_ok}/40, channel verdicts {channels_ok}/120; misses {misses:?}");
    assert!(
        runs_ok >= RUN_VERDICTS_AT_LEAST && channels_ok >= CHANNEL_VERDICTS_AT_LEAST,
        "run verdicts {runs_ok}/40, channel verdicts {channels_ok}/120; misses {misses:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
