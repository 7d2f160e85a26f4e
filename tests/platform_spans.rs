//! A trajectory beyond the platform: unreachable poses are reported in spans, not fatal,
//! and per-sample limit violations condense into spans whose worst value is the extreme.

use std::path::Path;

use seakeep::platform::{LimitKind, Platform, trajectory_from_columns, violation_spans};

#[test]
fn a_sweep_past_the_reach_reports_spans_and_keeps_the_rest() {
    let platform = Platform::from_file(Path::new("trials/hsb-platform.toml")).unwrap();
    let n = 2001;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
    // Roll ramps from 0 to 80 degrees and back, past the slider limit; for 11 samples the
    // platform is lowered onto the base (h = 0, legs of zero length) and one sample is NaN:
    // those two do not assemble.
    let roll: Vec<f64> = t
        .iter()
        .map(|&t| (80f64).to_radians() * (1.0 - (t - 10.0).abs() / 10.0))
        .collect();
    let zero = vec![0.0; n];
    let mut heave = zero.clone();
    heave[500..511]
        .iter_mut()
        .for_each(|h| *h = -platform.home_height_m());
    heave[1500] = f64::NAN;
    let traj = trajectory_from_columns(&t, [&heave, &roll, &zero], [&zero; 3], [&zero; 3]);
    let (samples, unreachable) = platform.run_trajectory_lenient(&traj);
    let lost: usize = unreachable.iter().map(|u| u.samples).sum();
    assert_eq!(
        samples.len() + lost,
        n,
        "every sample is either solved or reported"
    );
    assert_eq!(unreachable.len(), 2, "{unreachable:?}");
    let (u, v) = (&unreachable[0], &unreachable[1]);
    assert_eq!((u.samples, v.samples), (11, 1), "{unreachable:?}");
    assert!(
        (u.start_s - 5.0).abs() < 1e-9 && (u.duration_s - 0.1).abs() < 1e-9,
        "{u:?}"
    );
    assert!(u.reason.contains("length"), "{}", u.reason);
    assert!(
        (v.start_s - 15.0).abs() < 1e-9 && v.reason.contains("not finite"),
        "{v:?}"
    );

    let needs = platform.needs(&samples);
    let spans = violation_spans(&needs, 0.05);
    assert!(
        !spans.is_empty(),
        "an 80-degree sweep must exceed a limit of the paper's platform"
    );
    for s in &spans {
        let worst_in_samples = needs
            .violations
            .iter()
            .filter(|v| v.violation.leg == s.leg && v.violation.limit == s.limit)
            .filter(|v| v.t_s >= s.start_s - 1e-12 && v.t_s <= s.start_s + s.duration_s + 1e-12)
            .map(|v| (v.violation.value - v.violation.bound).abs())
            .fold(0.0, f64::max);
        assert!(
            ((s.worst - s.bound).abs() - worst_in_samples).abs() < 1e-12,
            "{s:?}"
        );
        assert_ne!(s.limit, LimitKind::Singularity);
    }
    // Each (leg, limit) is violated on the way up and on the way down: two spans each.
    let first = spans[0];
    let same = spans
        .iter()
        .filter(|s| s.leg == first.leg && s.limit == first.limit)
        .count();
    assert!(
        same == 2 || same == 1 && first.start_s < 10.0 && first.start_s + first.duration_s > 10.0,
        "{spans:?}"
    );
}
