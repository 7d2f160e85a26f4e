//! Running a reconstructed trial through the platform without stopping at the first pose
//! it cannot assemble, and condensing per-sample limit violations into time spans, as a
//! report lists them.

use serde::Serialize;

use super::PlatformError;
use super::Vector3;
use super::config::Platform;
use super::reach::ReachLimit;
use super::trajectory::{DerivativeSource, Sample, Trajectory, TrajectoryRow};
use super::workspace::LimitKind;

/// Consecutive samples of a trajectory outside the mechanism's reach, as one span.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Unreachable {
    /// First sample's time, s.
    pub start_s: f64,
    /// Span, s (0 for a single sample).
    pub duration_s: f64,
    /// Samples in the span.
    pub samples: usize,
    /// The reachability condition the first sample breaks (`None`: the pose could not be
    /// solved for another reason, which `reason` gives).
    pub limit: Option<ReachLimit>,
    /// The leg of that condition, 1-based (`None` for P or the Jacobian).
    pub leg: Option<usize>,
    /// Why, for the first sample.
    pub reason: String,
}

/// Consecutive samples that exceed the same limit of the same leg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct ViolationSpan {
    /// Leg, 1-based.
    pub leg: usize,
    /// The limit.
    pub limit: LimitKind,
    /// Start, s.
    pub start_s: f64,
    /// Duration, s (0 for a single sample).
    pub duration_s: f64,
    /// The value furthest beyond the bound (SI).
    pub worst: f64,
    /// The bound (SI).
    pub bound: f64,
}

/// A trajectory built from columns of equal length (heave `h − h0`, m; angles, rad; and
/// their first and second time derivatives).
pub fn trajectory_from_columns(
    t_s: &[f64],
    pose: [&[f64]; 3],
    rates: [&[f64]; 3],
    accels: [&[f64]; 3],
) -> Trajectory {
    let rows = (0..t_s.len())
        .map(|i| TrajectoryRow {
            line: 0,
            t_s: t_s[i],
            heave_m: pose[0][i],
            roll_rad: pose[1][i],
            pitch_rad: pose[2][i],
            q_dot: Vector3::new(rates[0][i], rates[1][i], rates[2][i]),
            q_ddot: Vector3::new(accels[0][i], accels[1][i], accels[2][i]),
        })
        .collect();
    Trajectory {
        path: Default::default(),
        rows,
        derivatives: DerivativeSource::Given,
    }
}

impl Platform {
    /// Like [`Platform::run_trajectory`], but a pose outside the mechanism's reach
    /// ([`super::reach`]) is not fatal: its samples are left out of the result (so of
    /// every envelope computed from it) and reported, in spans, with the reason.
    pub fn run_trajectory_lenient(
        &self,
        trajectory: &Trajectory,
    ) -> (Vec<Sample>, Vec<Unreachable>) {
        let mut samples = Vec::with_capacity(trajectory.rows.len());
        let mut unreachable: Vec<Unreachable> = Vec::new();
        let mut last_bad: Option<usize> = None;
        let mut violations = Vec::new();
        for (i, row) in trajectory.rows.iter().enumerate() {
            let pose = self.pose_from_heave(row.heave_m, row.roll_rad, row.pitch_rad);
            let solved = self.inverse_kinematics(&pose).and_then(|ik| {
                let dynamics = self.inverse_dynamics_at(&ik, &row.q_dot, &row.q_ddot, None)?;
                Ok((ik, dynamics))
            });
            match solved {
                Ok((ik, dynamics)) => {
                    violations.clear();
                    self.dynamics_violations(&dynamics.legs, &mut violations);
                    samples.push(Sample {
                        row: *row,
                        dynamics,
                        condition_number: ik.condition_number,
                        violation: violations.first().copied(),
                    });
                }
                Err(e) => {
                    match (last_bad, unreachable.last_mut()) {
                        (Some(j), Some(span)) if j + 1 == i => {
                            span.samples += 1;
                            span.duration_s = row.t_s - span.start_s;
                        }
                        _ => {
                            let (limit, leg) = match &e {
                                PlatformError::Unreachable { violation, .. } => {
                                    (Some(violation.limit), violation.leg)
                                }
                                PlatformError::ActuatorSingular { .. } => {
                                    (Some(ReachLimit::Conditioning), None)
                                }
                                _ => (None, None),
                            };
                            unreachable.push(Unreachable {
                                start_s: row.t_s,
                                duration_s: 0.0,
                                samples: 1,
                                limit,
                                leg,
                                reason: e.to_string(),
                            })
                        }
                    }
                    last_bad = Some(i);
                }
            }
        }
        (samples, unreachable)
    }
}

/// Condenses the per-sample violations of [`super::Needs::violations`] into spans of
/// consecutive samples (gaps up to `max_gap_s` are bridged) per leg and limit.
pub fn violation_spans(needs: &super::Needs, max_gap_s: f64) -> Vec<ViolationSpan> {
    let mut spans: Vec<ViolationSpan> = Vec::new();
    let mut open: Vec<(usize, f64)> = Vec::new(); // (index into spans, last time)
    for v in &needs.violations {
        let w = v.violation;
        let found = open.iter_mut().find(|(k, last)| {
            let s = &spans[*k];
            s.leg == w.leg && s.limit == w.limit && v.t_s - *last <= max_gap_s
        });
        let beyond = |value: f64, bound: f64| (value - bound).abs();
        match found {
            Some((k, last)) => {
                let s = &mut spans[*k];
                s.duration_s = v.t_s - s.start_s;
                if beyond(w.value, w.bound) > beyond(s.worst, s.bound) {
                    s.worst = w.value;
                }
                *last = v.t_s;
            }
            None => {
                open.retain(|(k, _)| !(spans[*k].leg == w.leg && spans[*k].limit == w.limit));
                open.push((spans.len(), v.t_s));
                spans.push(ViolationSpan {
                    leg: w.leg,
                    limit: w.limit,
                    start_s: v.t_s,
                    duration_s: 0.0,
                    worst: w.value,
                    bound: w.bound,
                });
            }
        }
    }
    spans
}
