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
//!
//! With three-valued checks (issue 13) a check that cannot be judged is `inconclusive`:
//! the definite ones (`pass`, `fail`) must then be right, and the saturated run's heave
//! must be among the inconclusive ones.

use std::collections::BTreeSet;

use rayon::prelude::*;
use seakeep::batch::{self, ProcessOptions, RunOutput};
use seakeep::checks::Status;

/// `motion.csv`'s `valid` column: 0 over the edges the summary states, and 0 within
/// the faults' influence; 1 elsewhere (hsb-07 has a dropout of every IMU channel).
fn check_valid_column(out: &RunOutput, dir: &std::path::Path) {
    let run_dir = dir.join("valid-column");
    let mut out_csv = out.clone();
    out_csv.outputs.series = batch::SeriesFormat::Csv;
    out_csv.outputs.replay = false;
    batch::write_outputs(&run_dir, &out_csv).unwrap();
    let text = std::fs::read_to_string(run_dir.join("motion.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap().rsplit(',').next(), Some("valid"));
    let valid: Vec<bool> = lines.map(|l| l.ends_with(",1")).collect();
    assert_eq!(valid.len(), out.t_s.len());
    let w = out.summary.validity.window_s;
    let fs = out.summary.fs_hz;
    let (a, b) = ((w[0] * fs).round() as usize, (w[1] * fs).round() as usize);
    assert!(a > 0 && b < valid.len(), "{w:?}");
    assert!(valid[..a].iter().chain(&valid[b..]).all(|v| !v));
    let inside = valid[a..b].iter().filter(|v| **v).count();
    let expected = out.summary.validity.valid_fraction * (b - a) as f64;
    assert!(
        (inside as f64 - expected).abs() < 1.0,
        "{inside} vs {expected}"
    );
    assert!(out.summary.validity.heave_faults.faults >= 3);
    assert!(inside > 0 && inside < b - a, "{inside} of {}", b - a);
}

/// Exceedances seen at valid samples against the truth's (an inconclusive check counts as
/// no exceedance here): the two misses are now inconclusive checks, hsb-27's clipped heave
/// (was a fail of a heave twice the truth's) and hsb-32's heave below the band.
const RUN_VERDICTS_AT_LEAST: usize = 38;
const CHANNEL_VERDICTS_AT_LEAST: usize = 118;
/// Measured: 17 of 120 channel checks inconclusive on these 60-s runs (13 heave whose
/// band's lower edge cuts the motion, hsb-27's clipped heave, hsb-34's roll and pitch
/// around its gyro gap); every definite verdict right.
const INCONCLUSIVE_AT_MOST: usize = 17;

#[test]
fn verdicts_from_the_files_match_the_truth_the_manifest_marks() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (dir, campaign) = crate::common::synth_campaign("verdicts", 60.0);
    let mut opts = ProcessOptions::new(root.join("filters"));
    opts.platform = None;
    type Statuses = Vec<(String, Status, Vec<String>)>;
    let results: Vec<(String, BTreeSet<String>, BTreeSet<String>, Statuses)> = campaign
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
            let statuses = out
                .summary
                .checks
                .iter()
                .map(|c| (c.channel.clone(), c.status, c.reasons.clone()))
                .collect();
            if id.starts_with("hsb-07") {
                check_valid_column(&out, &dir);
            }
            (id, expected, got, statuses)
        })
        .collect();
    assert_eq!(results.len(), 40);
    let marked = results.iter().filter(|(_, e, _, _)| !e.is_empty()).count();
    assert!(marked >= 10, "the campaign marks {marked} exceeding runs");
    // Definite verdicts are right: a failed check's channel exceeds in the truth, a passed
    // one does not.
    let mut inconclusive = Vec::new();
    let mut wrong = Vec::new();
    for (id, e, _, statuses) in &results {
        for (ch, st, _) in statuses {
            match st {
                Status::Inconclusive => inconclusive.push(format!("{id} {ch}")),
                Status::Fail if !e.contains(ch) => wrong.push(format!("{id} {ch}: false fail")),
                Status::Pass if e.contains(ch) => wrong.push(format!("{id} {ch}: false pass")),
                _ => {}
            }
        }
    }
    eprintln!(
        "{} inconclusive channel checks: {inconclusive:?}; wrong definite verdicts: {wrong:?}",
        inconclusive.len()
    );
    assert!(wrong.is_empty(), "{wrong:?}");
    assert!(
        inconclusive.len() <= INCONCLUSIVE_AT_MOST,
        "{inconclusive:?}"
    );
    // The saturated run (accel_z clipped at 2 g in its slams): its heave is inconclusive,
    // naming the clipping.
    let (_, _, _, st27) = results
        .iter()
        .find(|(id, ..)| id.starts_with("hsb-27"))
        .unwrap();
    let (_, status, reasons) = st27.iter().find(|(ch, ..)| ch == "heave").unwrap();
    assert_eq!(*status, Status::Inconclusive, "{reasons:?}");
    assert!(
        reasons
            .iter()
            .any(|r| r.contains("accel_z clipped") && r.contains("unbounded")),
        "{reasons:?}"
    );
    let runs_ok = results
        .iter()
        .filter(|(_, e, g, _)| e.is_empty() == g.is_empty())
        .count();
    let channels_ok: usize = results
        .iter()
        .map(|(_, e, g, _)| {
            ["heave", "roll", "pitch"]
                .iter()
                .filter(|c| e.contains(**c) == g.contains(**c))
                .count()
        })
        .sum();
    let misses: Vec<_> = results
        .iter()
        .filter(|(_, e, g, _)| e != g)
        .map(|(id, e, g, _)| (id, e, g))
        .collect();
    eprintln!("run verdicts {runs_ok}/40, channel verdicts {channels_ok}/120; misses {misses:?}");
    assert!(
        runs_ok >= RUN_VERDICTS_AT_LEAST && channels_ok >= CHANNEL_VERDICTS_AT_LEAST,
        "run verdicts {runs_ok}/40, channel verdicts {channels_ok}/120; misses {misses:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
