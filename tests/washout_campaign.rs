//! The washout analysis on the built-in synthetic campaign (40 runs, 60 s each), through
//! the batch layer as `seakeep batch` runs it: every washed-out motion keeps every limit
//! of `trials/hsb-platform.toml`, checked here sample by sample against the file's
//! `[limits]` (not through the washout's own fit test), and every run that fits raw is
//! reported as needing no washout.

use std::path::Path;

use rayon::prelude::*;
use seakeep::batch::{self, ProcessOptions};
use seakeep::platform::Platform;
use seakeep::washout::{Verdict, WashoutSpec};

/// Limits are compared with this absolute slack (SI units): rounding only.
const SLACK: f64 = 1e-9;

#[test]
fn every_washed_out_run_keeps_the_limits_and_raw_fits_need_none() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (dir, campaign) = crate::common::synth_campaign("washout-camp", 60.0);
    assert_eq!(campaign.runs.len(), 40);

    let platform = Platform::from_file(&root.join("trials/hsb-platform.toml")).unwrap();
    let limits = platform
        .config()
        .limits
        .clone()
        .expect("the HSB platform has limits");
    let spec = WashoutSpec::from_path(&root.join("filters/washout-classical.toml")).unwrap();
    let mut opts = ProcessOptions::new(root.join("filters"));
    opts.platform = Some((platform.clone(), "hsb-platform".into()));
    opts.washout = Some((spec, "washout-classical".into()));

    let verdicts: Vec<(String, Verdict)> = campaign
        .runs
        .par_iter()
        .map(|run| {
            let id = &run.spec.id;
            let out = batch::process(&run.spec, &opts).unwrap_or_else(|e| panic!("{id}: {e}"));
            let o = out.washout.as_ref().expect("washout ran");
            let a = &o.analysis;
            // Compared as JSON: the unreachable entry's NaN fields are null there.
            assert_eq!(
                serde_json::to_value(out.summary.washout.as_ref()).unwrap(),
                serde_json::to_value(Some(a)).unwrap(),
                "{id}: summary"
            );
            match a.verdict {
                Verdict::FitsRaw => {
                    assert!(
                        a.raw.fits && a.washout.is_none(),
                        "{id}: fits raw, needs none"
                    );
                    // The raw motion keeps the limits with the margin, so it keeps them.
                    assert_eq!(
                        out.summary.platform.fits,
                        Some(true),
                        "{id}: platform stage disagrees"
                    );
                }
                Verdict::FitsWithWashout => {
                    assert!(!a.raw.fits, "{id}");
                    let w = a.washout.as_ref().expect("parameters");
                    assert!(w.params.scale > 0.0 && w.params.scale <= 1.0, "{id}");
                    // The washed-out motion, replayed afresh, sample by sample.
                    let mut samples = Vec::new();
                    platform
                        .run_trajectory(&o.sim, None, &mut samples)
                        .unwrap_or_else(|e| panic!("{id}: washed-out pose: {e}"));
                    assert_eq!(samples.len(), o.sim.rows.len());
                    for s in &samples {
                        for (k, leg) in s.dynamics.legs.iter().enumerate() {
                            let t = s.row.t_s;
                            let within = |v: f64, lo: Option<f64>, hi: Option<f64>| {
                                lo.is_none_or(|lo| v >= lo - SLACK)
                                    && hi.is_none_or(|hi| v <= hi + SLACK)
                            };
                            assert!(
                                within(leg.length_m, limits.stroke_min_m, limits.stroke_max_m),
                                "{id} t={t} leg {k}: length {}",
                                leg.length_m
                            );
                            assert!(
                                within(leg.velocity_mps.abs(), None, limits.velocity_max_mps),
                                "{id} t={t} leg {k}: speed {}",
                                leg.velocity_mps
                            );
                            assert!(
                                within(leg.force_n, limits.force_min_n, limits.force_max_n),
                                "{id} t={t} leg {k}: force {}",
                                leg.force_n
                            );
                        }
                    }
                    let m = &w.margins;
                    for v in [m.stroke_low_m, m.stroke_high_m, m.velocity_mps]
                        .into_iter()
                        .chain([m.force_low_n, m.force_high_n, m.theta_low_rad])
                        .chain([m.theta_high_rad, m.slider_low_m, m.slider_high_m])
                        .flatten()
                    {
                        assert!(v >= -SLACK, "{id}: margin {v} in {m:?}");
                    }
                }
                Verdict::DoesNotFit => panic!("{id}: does not fit even washed out"),
            }
            (id.clone(), a.verdict)
        })
        .collect();
    let count = |v: Verdict| verdicts.iter().filter(|(_, x)| *x == v).count();
    // The campaign has calm runs and rough ones: both answers occur.
    assert!(count(Verdict::FitsRaw) >= 5, "{verdicts:?}");
    assert!(count(Verdict::FitsWithWashout) >= 5, "{verdicts:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
