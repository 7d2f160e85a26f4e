//! Fitting a trial into the platform: the limits tightened by the margin, whether a motion
//! keeps them, how often and how far it does not, the room it leaves, and the search for
//! the washout parameters that fit with the best cue fidelity. The mechanics are the
//! platform layer's; the cueing is [`super::cueing`]'s.
//!
//! # The search
//! A grid over the two high-pass cut-offs (`fit.heave_cutoff_grid_hz` ×
//! `fit.rotation_cutoff_grid_hz`) and, at each grid point, the largest scale in
//! `[fit.scale_min, 1]` that keeps every limit (bisection to `fit.scale_tol`): the motion
//! of each linear channel is proportional to the scale, so feasibility is monotone in it
//! (the heave limiter and the tilt rate limit only make a smaller scale easier). Of the
//! feasible points the one with the best fidelity score wins; the largest feasible scale
//! is taken as the best at its cut-offs, since the cue error of a channel grows as the
//! scale falls below 1. Cost: `grid × (1 + log2(1/scale_tol))` washout-and-platform runs,
//! each stopping at its first exceeded limit, and a motion that fails at the sample where
//! the last one failed refused there, before any other ([`FitTest`]). A sample's test
//! takes the conditioning limit on a bound without an SVD where the bound suffices
//! ([`Platform::condition_bound`]). Neither changes an answer.

use serde::{Deserialize, Serialize};

use super::cueing::{Washout, WashoutParams};
use super::cues::{boat_cues, sim_cues};
use super::fidelity::{Fidelity, fidelity};
use super::spec::WashoutSpec;
use super::{BoatMotion, WashoutError};
use crate::platform::{LimitKind, Limits, Needs, Platform, Trajectory, TrajectoryRow, Violation};

/// How a limit was exceeded over a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LimitSummary {
    /// The limit.
    pub limit: LimitKind,
    /// Samples at which some leg exceeds it.
    pub samples: usize,
    /// `samples` over the run's samples.
    pub time_fraction: f64,
    /// Leg (1-based) of the worst excess.
    pub worst_leg: usize,
    /// The worst value found (SI: m, m/s, N, rad).
    #[serde(deserialize_with = "nan_if_null")]
    pub worst_value: f64,
    /// The bound it exceeds (tightened by the margin).
    #[serde(deserialize_with = "nan_if_null")]
    pub bound: f64,
    /// How far beyond the bound, SI: `|worst_value - bound|` (`|worst_value| - bound` for
    /// the velocity limit, which bounds the speed).
    #[serde(deserialize_with = "nan_if_null")]
    pub worst_excess: f64,
}

/// JSON has no NaN: serde_json writes it as `null`, read back here as NaN.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Room left to each limit by a motion that keeps them, SI (rad for θ); `None` where the
/// platform file sets no such limit. Negative: the limit is exceeded by that much.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Margins {
    /// Shortest actuator length minus the stroke minimum, m.
    pub stroke_low_m: Option<f64>,
    /// Stroke maximum minus the longest actuator length, m.
    pub stroke_high_m: Option<f64>,
    /// Velocity limit minus the peak actuator speed, m/s.
    pub velocity_mps: Option<f64>,
    /// Smallest force minus `force_min_n`, N.
    pub force_low_n: Option<f64>,
    /// `force_max_n` minus the largest force, N.
    pub force_high_n: Option<f64>,
    /// Smallest revolute angle minus `theta_min`, rad.
    pub theta_low_rad: Option<f64>,
    /// `theta_max` minus the largest revolute angle, rad.
    pub theta_high_rad: Option<f64>,
    /// Smallest slider position minus `slider_min_m`, m.
    pub slider_low_m: Option<f64>,
    /// `slider_max_m` minus the largest slider position, m.
    pub slider_high_m: Option<f64>,
}

/// The effective ranges of a platform file's `[limits]`, SI, infinite where unset.
#[derive(Debug, Clone, Copy)]
struct Ranges {
    stroke: (f64, f64),
    velocity: f64,
    force: (f64, f64),
    theta: (f64, f64),
    slider: (f64, f64),
}

fn ranges(platform: &Platform) -> Ranges {
    let inf = f64::INFINITY;
    let l = platform.config().limits.clone().unwrap_or_default();
    let pair = |lo: Option<f64>, hi: Option<f64>| (lo.unwrap_or(-inf), hi.unwrap_or(inf));
    let mut stroke = pair(l.stroke_min_m, l.stroke_max_m);
    if let (Some(l1), Some(l2)) = (l.lower_link_length_m, l.upper_link_length_m) {
        stroke = (stroke.0.max(l1.max(l2)), stroke.1.min(l1 + l2));
    }
    let theta = pair(l.theta_min_deg, l.theta_max_deg);
    Ranges {
        stroke,
        velocity: l.velocity_max_mps.unwrap_or(inf),
        force: pair(l.force_min_n, l.force_max_n),
        theta: (theta.0.to_radians(), theta.1.to_radians()),
        slider: pair(l.slider_min_m, l.slider_max_m),
    }
}

/// A range shrunk by `m` of its span at each end (by `m |bound|` when one-sided).
fn shrink((lo, hi): (f64, f64), m: f64) -> (Option<f64>, Option<f64>) {
    let span = hi - lo;
    let cut = |b: f64| {
        if span.is_finite() {
            m * span
        } else {
            m * b.abs()
        }
    };
    (
        lo.is_finite().then(|| lo + cut(lo)),
        hi.is_finite().then(|| hi - cut(hi)),
    )
}

/// The platform with every limit tightened by `margin` (a fraction of each range).
///
/// # Errors
/// [`WashoutError::Platform`] if the tightened limits are invalid (cannot happen for a
/// margin below 0.5 of valid limits).
pub fn tightened(platform: &Platform, margin: f64) -> Result<Platform, WashoutError> {
    if !platform.has_limits() || margin == 0.0 {
        return Ok(platform.clone());
    }
    let r = ranges(platform);
    let (stroke_min_m, stroke_max_m) = shrink(r.stroke, margin);
    let (force_min_n, force_max_n) = shrink(r.force, margin);
    let (theta_min, theta_max) = shrink(r.theta, margin);
    let (slider_min_m, slider_max_m) = shrink(r.slider, margin);
    let mut config = platform.config().clone();
    config.limits = Some(Limits {
        stroke_min_m,
        stroke_max_m,
        velocity_max_mps: r
            .velocity
            .is_finite()
            .then_some(r.velocity * (1.0 - margin)),
        force_min_n,
        force_max_n,
        theta_min_deg: theta_min.map(f64::to_degrees),
        theta_max_deg: theta_max.map(f64::to_degrees),
        slider_min_m,
        slider_max_m,
        lower_link_length_m: None,
        upper_link_length_m: None,
    });
    Ok(Platform::from_config(config)?)
}

/// Whether every sample of `trajectory` keeps every limit of `platform` (stops at the
/// first that does not; a singular or non-assembling pose does not fit).
pub fn fits(platform: &Platform, trajectory: &Trajectory) -> bool {
    FitTest::default().fits(platform, trajectory)
}

/// [`fits`] for a sequence of related motions (a search's): the sample at which the last
/// motion failed is tried first, since the search's motions, scaled or filtered a little
/// differently, tend to fail at the same instant, and a failing motion is then refused
/// after one sample instead of a scan up to its first failure. Every sample must keep
/// every limit whatever the order, so the answer is [`fits`]'s.
#[derive(Debug, Default)]
pub(super) struct FitTest {
    /// The sample that failed last.
    witness: Option<usize>,
    buffer: Vec<Violation>,
}

impl FitTest {
    pub(super) fn fits(&mut self, platform: &Platform, trajectory: &Trajectory) -> bool {
        let rows = &trajectory.rows;
        if let Some(w) = self.witness.filter(|&w| w < rows.len())
            && !self.keeps(platform, &rows[w])
        {
            return false;
        }
        match rows.iter().position(|row| !self.keeps(platform, row)) {
            Some(i) => {
                self.witness = Some(i);
                false
            }
            None => true,
        }
    }

    /// Whether one sample keeps every limit.
    fn keeps(&mut self, platform: &Platform, row: &TrajectoryRow) -> bool {
        let Ok((ik, grads)) = platform.inverse_kinematics_reach(&row.pose(platform)) else {
            return false;
        };
        let Ok(d) = platform.dynamics_with(&ik, &grads, &row.q_dot, &row.q_ddot, None) else {
            return false;
        };
        self.buffer.clear();
        platform.dynamics_violations(&d.legs, &mut self.buffer);
        self.buffer.is_empty()
    }
}

/// Per limit: how many samples exceed it, and the worst excess.
pub fn limit_summaries(needs: &Needs) -> Vec<LimitSummary> {
    let mut out: Vec<LimitSummary> = Vec::new();
    let mut last_line: Vec<(LimitKind, u64, f64)> = Vec::new();
    for v in &needs.violations {
        // The velocity limit bounds |l̇|; the others bound the value itself.
        let excess = match v.violation.limit {
            LimitKind::Velocity => v.violation.value.abs() - v.violation.bound,
            _ => (v.violation.value - v.violation.bound).abs(),
        };
        let idx = match out.iter().position(|s| s.limit == v.violation.limit) {
            Some(i) => i,
            None => {
                out.push(LimitSummary {
                    limit: v.violation.limit,
                    samples: 0,
                    time_fraction: 0.0,
                    worst_leg: v.violation.leg,
                    worst_value: v.violation.value,
                    bound: v.violation.bound,
                    worst_excess: excess,
                });
                last_line.push((v.violation.limit, u64::MAX, f64::NAN));
                out.len() - 1
            }
        };
        let s = &mut out[idx];
        // Violations come in time order; a sample counts once however many legs exceed.
        let (_, line, t) = &mut last_line[idx];
        if *line != v.line || *t != v.t_s {
            s.samples += 1;
            (*line, *t) = (v.line, v.t_s);
        }
        if excess > s.worst_excess {
            s.worst_excess = excess;
            s.worst_leg = v.violation.leg;
            s.worst_value = v.violation.value;
            s.bound = v.violation.bound;
        }
    }
    for s in &mut out {
        s.time_fraction = s.samples as f64 / needs.samples.max(1) as f64;
    }
    out
}

/// The room `needs` leaves to the (untightened) limits of `platform`.
pub fn margins(platform: &Platform, needs: &Needs) -> Margins {
    let r = ranges(platform);
    let fold = |f: fn(&crate::platform::LegNeeds) -> f64, min: bool| {
        let it = needs.legs.iter().map(f);
        if min {
            it.fold(f64::INFINITY, f64::min)
        } else {
            it.fold(f64::NEG_INFINITY, f64::max)
        }
    };
    let room = |x: f64| x.is_finite().then_some(x);
    Margins {
        stroke_low_m: room(fold(|n| n.stroke_min_m, true) - r.stroke.0),
        stroke_high_m: room(r.stroke.1 - fold(|n| n.stroke_max_m, false)),
        velocity_mps: room(r.velocity - fold(|n| n.velocity_peak_mps, false)),
        force_low_n: room(fold(|n| n.force_min_n, true) - r.force.0),
        force_high_n: room(r.force.1 - fold(|n| n.force_max_n, false)),
        theta_low_rad: room(fold(|n| n.theta_min_rad, true) - r.theta.0),
        theta_high_rad: room(r.theta.1 - fold(|n| n.theta_max_rad, false)),
        slider_low_m: room(fold(|n| n.slider_min_m, true) - r.slider.0),
        slider_high_m: room(r.slider.1 - fold(|n| n.slider_max_m, false)),
    }
}

/// One point of the search grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridPoint {
    /// Heave cut-off, Hz.
    pub heave_cutoff_hz: f64,
    /// Rotation cut-off, Hz.
    pub rotation_cutoff_hz: f64,
    /// Largest scale that fits (`None`: not even `scale_min` fits).
    pub scale: Option<f64>,
    /// Fidelity score at that scale.
    pub score: Option<f64>,
}

/// What the search found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Search {
    /// The best parameters (`None`: nothing on the grid fits).
    pub best: Option<WashoutParams>,
    /// Its fidelity.
    pub fidelity: Option<Fidelity>,
    /// Every grid point.
    pub grid: Vec<GridPoint>,
    /// Washout-and-platform runs made.
    pub evaluations: usize,
}

/// Searches washout parameters that keep `tight` (the platform with its limits already
/// tightened by the margin) for `boat` sampled at `fs_hz`; see the module doc.
///
/// # Errors
/// Design errors of a cut-off on the grid (e.g. above Nyquist); length errors of `boat`.
pub fn search(
    boat: &BoatMotion<'_>,
    tight: &Platform,
    spec: &WashoutSpec,
    fs_hz: f64,
) -> Result<Search, WashoutError> {
    let g = tight.config().gravity_mps2;
    let boat_cue = boat_cues(boat, g);
    let mut evaluations = 0;
    let mut test = FitTest::default();
    let mut feasible = |params: &WashoutParams| -> Result<bool, WashoutError> {
        evaluations += 1;
        let sim = Washout::with_params(spec, params, fs_hz, g)?.run(boat)?;
        Ok(test.fits(tight, &sim.trajectory))
    };
    let mut grid = Vec::new();
    let mut best: Option<(WashoutParams, Fidelity)> = None;
    for &heave_cutoff_hz in &spec.fit.heave_cutoff_grid_hz {
        for &rotation_cutoff_hz in &spec.fit.rotation_cutoff_grid_hz {
            let at = |scale| WashoutParams {
                scale,
                heave_cutoff_hz,
                rotation_cutoff_hz,
            };
            let scale = largest_scale(&spec.fit, 1.0, |s| feasible(&at(s)))?;
            let mut point = GridPoint {
                heave_cutoff_hz,
                rotation_cutoff_hz,
                scale,
                score: None,
            };
            if let Some(s) = scale {
                let sim = Washout::with_params(spec, &at(s), fs_hz, g)?.run(boat)?;
                let cue = sim_cues(&sim.trajectory.rows, &spec.head_position_m, g);
                let fid = fidelity(&boat_cue, &cue, spec.fidelity.band_hz, fs_hz)?;
                point.score = Some(fid.score);
                if best.as_ref().is_none_or(|(_, b)| fid.score > b.score) {
                    best = Some((at(s), fid));
                }
            }
            grid.push(point);
        }
    }
    let (best, fidelity) = best.unzip();
    Ok(Search {
        best,
        fidelity,
        grid,
        evaluations,
    })
}

/// The largest scale in `[scale_min, top]` with `ok(scale)`, by bisection; `None` when
/// `scale_min` fails.
pub(super) fn largest_scale(
    fit: &super::spec::FitSpec,
    top: f64,
    mut ok: impl FnMut(f64) -> Result<bool, WashoutError>,
) -> Result<Option<f64>, WashoutError> {
    if ok(top)? {
        return Ok(Some(top));
    }
    if top <= fit.scale_min || !ok(fit.scale_min)? {
        return Ok(None);
    }
    let (mut lo, mut hi) = (fit.scale_min, top);
    while hi - lo > fit.scale_tol {
        let mid = 0.5 * (lo + hi);
        if ok(mid)? { lo = mid } else { hi = mid }
    }
    Ok(Some(lo))
}
