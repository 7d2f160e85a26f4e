//! The per-run answer (does the trial fit the platform raw, or only washed out, with
//! which parameters, fidelity and margins) and the campaign-level answer (how many runs
//! need washout, and what stroke would let them all fit raw), serialisable for
//! `summary.json`. The pieces are [`super::fit`]'s, [`super::cueing`]'s and
//! [`super::fidelity`]'s.

use serde::{Deserialize, Serialize};

use super::cueing::{SimMotion, Washout, WashoutParams};
use super::cues::{Cues, boat_cues, sim_cues};
use super::fidelity::{Fidelity, fidelity};
use super::fit::{
    FitTest, GridPoint, LimitSummary, Margins, largest_scale, limit_summaries, margins, search,
    tightened,
};
use super::spec::WashoutSpec;
use super::{BoatMotion, WashoutError, sample_rate};
use crate::platform::{LegNeeds, Needs, Platform, Trajectory};

/// The verdict of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The boat's motion, replayed as it is, keeps every limit with the margin.
    FitsRaw,
    /// It does not, but a washout found by the search does.
    FitsWithWashout,
    /// Not even the smallest scale of the search fits.
    DoesNotFit,
}

/// The raw replay of the boat's heave, roll and pitch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RawFit {
    /// Whether it keeps every limit tightened by the margin.
    pub fits: bool,
    /// Why not: each limit exceeded (against the tightened bounds), how often, how far.
    /// Poses outside the mechanism's reach are listed as `unreachable`.
    pub exceeded: Vec<LimitSummary>,
    /// Per-actuator needs over the reachable poses (`None` when none is).
    pub legs: Option<[LegNeeds; 3]>,
    /// Room left to the untightened limits (negative: exceeded by that much).
    pub margins: Option<Margins>,
}

/// The washed-out motion chosen by the search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WashedOut {
    /// Scale and cut-offs chosen.
    pub params: WashoutParams,
    /// Cue fidelity at the rider's head.
    pub fidelity: Fidelity,
    /// Room left to the untightened limits.
    pub margins: Margins,
    /// Per-actuator needs.
    pub legs: [LegNeeds; 3],
    /// Samples at which the heave limiter clamped the acceleration.
    pub heave_limited_samples: usize,
    /// The search grid.
    pub grid: Vec<GridPoint>,
    /// Washout-and-platform runs of the search.
    pub evaluations: usize,
}

/// The washout analysis of one run, for `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunAnalysis {
    /// The verdict.
    pub verdict: Verdict,
    /// The margin (fraction of each limit's range) kept free.
    pub margin: f64,
    /// The spec used (its name).
    pub spec: Option<String>,
    /// Sample rate of the run, Hz.
    pub fs_hz: f64,
    /// The raw replay.
    pub raw: RawFit,
    /// Cue fidelity of the raw replay (the lever arm of the head about P and any
    /// surge/sway the platform cannot give make it less than perfect).
    pub raw_fidelity: Fidelity,
    /// The washout, when the raw motion does not fit and the search found one.
    pub washout: Option<WashedOut>,
}

/// Everything a run's analysis produces: the summary and the series behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The serialisable summary.
    pub analysis: RunAnalysis,
    /// What the platform runs: the boat's motion when it fits raw (or nothing fits), else
    /// the washed-out motion.
    pub sim: Trajectory,
    /// Its workspace needs on the (untightened) platform (`None` if a pose does not
    /// assemble).
    pub needs: Option<Needs>,
    /// The boat's cues at the head.
    pub boat_cues: Cues,
    /// The simulator's cues at the head, for `sim`.
    pub sim_cues: Cues,
}

/// Analyses one run: the raw replay on `platform`, and, if it does not fit with the
/// spec's margin, the washout search.
///
/// # Errors
/// Non-uniform or too short sampling, a surge/sway series of the wrong length, a design
/// error of the spec at this sample rate.
pub fn analyse(
    boat: &BoatMotion<'_>,
    platform: &Platform,
    spec: &WashoutSpec,
) -> Result<Outcome, WashoutError> {
    let fs_hz = sample_rate(boat)?;
    let g = platform.config().gravity_mps2;
    let tight = tightened(platform, spec.fit.margin)?;
    let boat_cue = boat_cues(boat, g);
    let raw_sim = boat.trajectory.clone();
    let raw_cue = sim_cues(&raw_sim.rows, &spec.head_position_m, g);
    let raw_fidelity = fidelity(&boat_cue, &raw_cue, spec.fidelity.band_hz, fs_hz)?;
    let (raw, raw_needs) = raw_fit(platform, &tight, &raw_sim);
    let mut analysis = RunAnalysis {
        verdict: Verdict::FitsRaw,
        margin: spec.fit.margin,
        spec: spec.name.clone(),
        fs_hz,
        raw,
        raw_fidelity,
        washout: None,
    };
    if !analysis.raw.fits {
        let found = search_at_rate(boat, &tight, spec, fs_hz)?;
        let chosen = match found.best {
            Some(p) => confirm_at_full_rate(boat, &boat_cue, &tight, spec, fs_hz, p)?,
            None => None,
        };
        match chosen {
            Some(c) => return washed_out(platform, analysis, found, c, boat_cue),
            None => analysis.verdict = Verdict::DoesNotFit,
        }
    }
    Ok(Outcome {
        analysis,
        sim: raw_sim,
        needs: raw_needs,
        boat_cues: boat_cue,
        sim_cues: raw_cue,
    })
}

/// The outcome of a washout the search chose and the full rate confirmed: its motion on
/// the (untightened) platform and what it needs there.
fn washed_out(
    platform: &Platform,
    mut analysis: RunAnalysis,
    found: super::fit::Search,
    chosen: Confirmed,
    boat_cues: Cues,
) -> Result<Outcome, WashoutError> {
    let Confirmed {
        params,
        fidelity: fid,
        sim,
        cues: sim_cues,
    } = chosen;
    let SimMotion {
        trajectory,
        heave_limited_samples,
        ..
    } = sim;
    let mut samples = Vec::new();
    platform.run_trajectory(&trajectory, None, &mut samples)?;
    let needs = platform.needs(&samples);
    analysis.verdict = Verdict::FitsWithWashout;
    analysis.washout = Some(WashedOut {
        params,
        fidelity: fid,
        margins: margins(platform, &needs),
        legs: needs.legs,
        heave_limited_samples,
        grid: found.grid,
        evaluations: found.evaluations,
    });
    Ok(Outcome {
        analysis,
        sim: trajectory,
        needs: Some(needs),
        boat_cues,
        sim_cues,
    })
}

/// The grid search, on a decimated copy of `boat` when the spec's `fit.search_rate_hz`
/// asks for one (the fidelity scores of the grid are then those of the decimated run).
fn search_at_rate(
    boat: &BoatMotion<'_>,
    tight: &Platform,
    spec: &WashoutSpec,
    fs_hz: f64,
) -> Result<super::fit::Search, WashoutError> {
    let k = spec
        .fit
        .search_rate_hz
        .map_or(1, |r| (fs_hz / r).floor().max(1.0) as usize);
    if k == 1 || boat.trajectory.rows.len() / k < super::MIN_SAMPLES {
        return search(boat, tight, spec, fs_hz);
    }
    let coarse = Trajectory::from(
        boat.trajectory
            .rows
            .iter()
            .step_by(k)
            .copied()
            .collect::<Vec<_>>(),
    );
    let surge_sway: Option<Vec<[f64; 2]>> = boat
        .surge_sway_mps2
        .map(|s| s.iter().step_by(k).copied().collect());
    let coarse_boat = BoatMotion {
        trajectory: &coarse,
        surge_sway_mps2: surge_sway.as_deref(),
    };
    search(&coarse_boat, tight, spec, fs_hz / k as f64)
}

/// The washout chosen, run at the full rate.
struct Confirmed {
    params: WashoutParams,
    fidelity: Fidelity,
    sim: SimMotion,
    cues: Cues,
}

/// The search's choice run at the full rate: kept if it keeps every tightened limit,
/// else its scale bisected down at the full rate (`None`: not even `scale_min` fits);
/// with its motion, cues and fidelity at the full rate.
fn confirm_at_full_rate(
    boat: &BoatMotion<'_>,
    boat_cue: &Cues,
    tight: &Platform,
    spec: &WashoutSpec,
    fs_hz: f64,
    params: WashoutParams,
) -> Result<Option<Confirmed>, WashoutError> {
    let g = tight.config().gravity_mps2;
    let at = |scale| WashoutParams { scale, ..params };
    // The last feasible run is kept, so the chosen motion is not computed again.
    let mut kept: Option<(f64, SimMotion)> = None;
    let mut test = FitTest::default();
    let scale = largest_scale(&spec.fit, params.scale, |s| {
        let sim = Washout::with_params(spec, &at(s), fs_hz, g)?.run(boat)?;
        let ok = test.fits(tight, &sim.trajectory);
        if ok {
            kept = Some((s, sim));
        }
        Ok(ok)
    })?;
    let Some(scale) = scale else { return Ok(None) };
    let sim = match kept {
        Some((s, sim)) if s == scale => sim,
        _ => Washout::with_params(spec, &at(scale), fs_hz, g)?.run(boat)?,
    };
    let cues = sim_cues(&sim.trajectory.rows, &spec.head_position_m, g);
    let fidelity = fidelity(boat_cue, &cues, spec.fidelity.band_hz, fs_hz)?;
    Ok(Some(Confirmed {
        params: at(scale),
        fidelity,
        sim,
        cues,
    }))
}

/// The raw replay against the tightened limits; needs on the untightened platform, over
/// the poses inside the mechanism's reach (those outside are one `unreachable` entry of
/// `exceeded`, and no envelope sees them).
fn raw_fit(platform: &Platform, tight: &Platform, raw: &Trajectory) -> (RawFit, Option<Needs>) {
    let (samples, unreachable) = platform.run_trajectory_lenient(raw);
    let mut exceeded = limit_summaries(&tight.needs(&samples));
    let outside: usize = unreachable.iter().map(|u| u.samples).sum();
    if outside > 0 {
        exceeded.push(LimitSummary {
            limit: crate::platform::LimitKind::Unreachable,
            samples: outside,
            time_fraction: outside as f64 / raw.rows.len().max(1) as f64,
            worst_leg: unreachable.iter().find_map(|u| u.leg).unwrap_or(0),
            worst_value: f64::NAN,
            bound: f64::NAN,
            worst_excess: f64::NAN,
        });
    }
    if samples.is_empty() {
        let fit = RawFit {
            fits: false,
            exceeded,
            legs: None,
            margins: None,
        };
        return (fit, None);
    }
    let needs = platform.needs(&samples);
    let fit = RawFit {
        fits: exceeded.is_empty(),
        exceeded,
        legs: Some(needs.legs),
        margins: Some(margins(platform, &needs)),
    };
    (fit, Some(needs))
}

/// The campaign-level answer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampaignWashout {
    /// Runs analysed.
    pub runs: usize,
    /// Runs that fit raw.
    pub fit_raw: usize,
    /// Runs that need washout (and fit with it).
    pub need_washout: usize,
    /// Runs that do not fit even washed out.
    pub do_not_fit: usize,
    /// Actuator length range every run's raw motion needs over its reachable poses, m
    /// (`None` when no run has one).
    pub stroke_needed_m: Option<[f64; 2]>,
    /// The stroke limits that would hold `stroke_needed_m` with the margin kept free at
    /// each end, m: `[lo - m S, hi + m S]` with `S = (hi - lo)/(1 - 2m)`.
    pub stroke_with_margin_m: Option<[f64; 2]>,
    /// Peak actuator speed of the raw runs, m/s.
    pub velocity_needed_mps: f64,
    /// Force range of the raw runs, N.
    pub force_needed_n: [f64; 2],
    /// Limits other than the stroke that some raw run exceeds: a longer stroke alone
    /// would not make those runs fit.
    pub other_limits_exceeded: Vec<crate::platform::LimitKind>,
    /// Runs whose raw motion leaves the mechanism's reach (no actuator makes them fit raw;
    /// the needs above leave those poses out).
    pub runs_leaving_reach: usize,
    /// Their time outside the reach, summed over the campaign, s.
    pub unreachable_s: f64,
}

/// Sums per-run analyses into the campaign's answer.
pub fn campaign(runs: &[RunAnalysis]) -> CampaignWashout {
    use crate::platform::LimitKind as K;
    let count = |v: Verdict| runs.iter().filter(|r| r.verdict == v).count();
    let margin = runs.first().map_or(0.0, |r| r.margin);
    let (mut lo, mut hi, mut v, mut f_lo, mut f_hi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0f64,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    let mut other = Vec::new();
    let (mut leaving, mut unreachable_s) = (0, 0.0);
    for r in runs {
        for n in r.raw.legs.iter().flatten() {
            lo = lo.min(n.stroke_min_m);
            hi = hi.max(n.stroke_max_m);
            v = v.max(n.velocity_peak_mps);
            f_lo = f_lo.min(n.force_min_n);
            f_hi = f_hi.max(n.force_max_n);
        }
        for s in &r.raw.exceeded {
            if s.limit == K::Unreachable {
                leaving += 1;
                unreachable_s += s.samples as f64 / r.fs_hz;
            } else if !matches!(s.limit, K::StrokeMin | K::StrokeMax) && !other.contains(&s.limit) {
                other.push(s.limit);
            }
        }
    }
    let stroke = lo.is_finite().then_some([lo, hi]);
    let with_margin = stroke.map(|[a, b]| {
        let span = (b - a) / (1.0 - 2.0 * margin);
        [a - margin * span, b + margin * span]
    });
    CampaignWashout {
        runs: runs.len(),
        fit_raw: count(Verdict::FitsRaw),
        need_washout: count(Verdict::FitsWithWashout),
        do_not_fit: count(Verdict::DoesNotFit),
        stroke_needed_m: stroke,
        stroke_with_margin_m: with_margin,
        velocity_needed_mps: v,
        force_needed_n: [f_lo, f_hi],
        other_limits_exceeded: other,
        runs_leaving_reach: leaving,
        unreachable_s,
    }
}
