//! Workspace: which limits of the platform file's `[limits]` table a pose or an actuator
//! state violates, which limit binds first towards a pose, and the roll/pitch envelope
//! reachable over a grid of heave. Trajectory needs are `trajectory`'s job; the
//! mechanics are `kinematics`'s and `dynamics`'s.

use std::fmt;

use serde::Serialize;

use super::config::Platform;
use super::dynamics::LegDynamics;
use super::kinematics::{LegsIk, Pose};
use super::{PlatformError, Result};
use crate::ingest::units::Unit;

/// Envelope searches stop at this tilt, rad (85°): close to the slider singularity at
/// 90°, far beyond any motion platform.
pub const DEFAULT_ENVELOPE_MAX_ANGLE_RAD: f64 = 85.0 * std::f64::consts::PI / 180.0;
/// Envelope boundaries are bisected to this, rad (about 0.00006°).
pub const DEFAULT_ENVELOPE_TOL_RAD: f64 = 1e-6;
/// First scan step of envelope searches, rad (0.5°): fine enough not to jump over a
/// feasible island narrower than that.
const SCAN_STEP_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// Points per side of the grid that checks a roll/pitch square (boundary and interior).
const BOX_GRID: usize = 9;

/// A limit of the `[limits]` table (or the mechanism's own reach).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// Actuator shorter than `stroke_min_m` (or the link lengths allow).
    StrokeMin,
    /// Actuator longer than `stroke_max_m` (or the link lengths allow).
    StrokeMax,
    /// `|l̇|` above `velocity_max_mps`.
    Velocity,
    /// Force below `force_min_n`.
    ForceMin,
    /// Force above `force_max_n`.
    ForceMax,
    /// Revolute angle below `theta_min_deg`.
    ThetaMin,
    /// Revolute angle above `theta_max_deg`.
    ThetaMax,
    /// Slider below `slider_min_m`.
    SliderMin,
    /// Slider above `slider_max_m`.
    SliderMax,
    /// The pose is outside the mechanism's reach ([`super::reach`]).
    Unreachable,
}

impl LimitKind {
    /// The `[limits]` key of this limit.
    pub fn key(self) -> &'static str {
        match self {
            LimitKind::StrokeMin => "stroke_min_m",
            LimitKind::StrokeMax => "stroke_max_m",
            LimitKind::Velocity => "velocity_max_mps",
            LimitKind::ForceMin => "force_min_n",
            LimitKind::ForceMax => "force_max_n",
            LimitKind::ThetaMin => "theta_min_deg",
            LimitKind::ThetaMax => "theta_max_deg",
            LimitKind::SliderMin => "slider_min_m",
            LimitKind::SliderMax => "slider_max_m",
            LimitKind::Unreachable => "unreachable",
        }
    }
}

/// One exceeded limit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Violation {
    /// Leg, 1-based.
    pub leg: usize,
    /// The limit.
    pub limit: LimitKind,
    /// The value found (SI: m, m/s, N, rad).
    pub value: f64,
    /// The bound it exceeds (SI).
    pub bound: f64,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (value, bound, unit) = match self.limit {
            LimitKind::ThetaMin | LimitKind::ThetaMax => {
                (self.value.to_degrees(), self.bound.to_degrees(), Unit::Deg)
            }
            LimitKind::Velocity => (self.value, self.bound, Unit::MetrePerSecond),
            LimitKind::ForceMin | LimitKind::ForceMax => (self.value, self.bound, Unit::Newton),
            _ => (self.value, self.bound, Unit::Metre),
        };
        write!(
            f,
            "leg {}: {value:.6} {unit} exceeds limits.{} = {bound:.6} {unit}",
            self.leg,
            self.limit.key()
        )
    }
}

/// The first limit met going from home towards a pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Binding {
    /// The limit.
    pub limit: LimitKind,
    /// Its leg, 1-based.
    pub leg: usize,
    /// Fraction `s` of the way `q = q0 + s (q_pose - q0)` at which it binds (`< 1`: the pose
    /// is beyond it; `>= 1`: the pose is inside, with margin `s - 1`).
    pub fraction: f64,
}

/// One heave of the reachable envelope; angles in rad, `None` where the pose at that
/// heave is not reachable at all.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnvelopeRow {
    /// Heave `h - h0`, m.
    pub heave_m: f64,
    /// Whether the level pose at this heave keeps every limit.
    pub reachable: bool,
    /// Largest roll (pitch 0), rad, and the limit that stops it.
    pub roll_max_rad: f64,
    /// Smallest (most negative) roll (pitch 0), rad.
    pub roll_min_rad: f64,
    /// Largest pitch (roll 0), rad.
    pub pitch_max_rad: f64,
    /// Smallest pitch (roll 0), rad.
    pub pitch_min_rad: f64,
    /// Largest `φ` such that every `|roll| <= φ`, `|pitch| <= φ` keeps every limit (checked
    /// on a 9×9 grid of the square), rad.
    pub square_rad: f64,
    /// The limit met at the square's edge (`None`: search reached its cap).
    pub square_binding: Option<LimitKind>,
}

/// The reachable workspace over a grid of heave.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Envelope {
    /// One row per heave.
    pub rows: Vec<EnvelopeRow>,
}

impl Platform {
    /// Appends to `out` every pose limit (stroke, revolute angle, slider) that `ik` violates.
    pub fn pose_violations(&self, ik: &LegsIk, out: &mut Vec<Violation>) {
        for (i, leg) in ik.legs.iter().enumerate() {
            self.leg_pose_violations(i, [leg.length_m, leg.theta_rad, leg.slider_m], out);
        }
    }

    /// Appends to `out` every limit that an instant of the dynamics violates: the pose
    /// limits and the actuator speed and force limits.
    pub fn dynamics_violations(&self, legs: &[LegDynamics; 3], out: &mut Vec<Violation>) {
        let b = &self.bounds;
        for (i, leg) in legs.iter().enumerate() {
            self.leg_pose_violations(i, [leg.length_m, leg.theta_rad, leg.slider_m], out);
            if leg.velocity_mps.abs() > b.velocity_max_mps {
                out.push(Violation {
                    leg: i + 1,
                    limit: LimitKind::Velocity,
                    value: leg.velocity_mps,
                    bound: b.velocity_max_mps,
                });
            }
            push_range(
                out,
                i,
                leg.force_n,
                b.force_n,
                LimitKind::ForceMin,
                LimitKind::ForceMax,
            );
        }
    }

    /// Appends to `out` the stroke, revolute-angle and slider limits that leg `i` (from 0)
    /// violates at `[length_m, theta_rad, slider_m]`, in that order.
    fn leg_pose_violations(&self, i: usize, pose: [f64; 3], out: &mut Vec<Violation>) {
        let b = &self.bounds;
        let limits = [
            (b.stroke_m, LimitKind::StrokeMin, LimitKind::StrokeMax),
            (b.theta_rad, LimitKind::ThetaMin, LimitKind::ThetaMax),
            (b.slider_m, LimitKind::SliderMin, LimitKind::SliderMax),
        ];
        for (value, (range, below, above)) in pose.into_iter().zip(limits) {
            push_range(out, i, value, range, below, above);
        }
    }

    /// The pose limits a pose violates (empty: inside the workspace).
    ///
    /// # Errors
    /// Those of [`Platform::inverse_kinematics`].
    pub fn check_pose(&self, pose: &Pose) -> Result<Vec<Violation>> {
        let ik = self.inverse_kinematics(pose)?;
        let mut out = Vec::new();
        self.pose_violations(&ik, &mut out);
        Ok(out)
    }

    /// Inverse kinematics that also refuses a pose outside the `[limits]`.
    ///
    /// # Errors
    /// Those of [`Platform::inverse_kinematics`]; [`PlatformError::OutsideLimits`] naming the
    /// first limit violated.
    pub fn inverse_kinematics_within_limits(&self, pose: &Pose) -> Result<LegsIk> {
        let ik = self.inverse_kinematics(pose)?;
        let mut out = Vec::new();
        self.pose_violations(&ik, &mut out);
        match out.first() {
            Some(v) => Err(PlatformError::OutsideLimits(*v)),
            None => Ok(ik),
        }
    }

    /// The first pose limit met on the straight path `q0 + s (q - q0)` from home, searched
    /// up to `s = 4` (scan then bisection). `None` when nothing binds up to there.
    ///
    /// # Errors
    /// [`PlatformError::NonFinite`] for a NaN pose.
    pub fn binding_limit(&self, pose: &Pose) -> Result<Option<Binding>> {
        pose.check_finite()?;
        let q0 = self.home_pose().to_vector();
        let dq = pose.to_vector() - q0;
        let at = |s: f64| Pose::from_vector(&(q0 + dq * s));
        const S_MAX: f64 = 4.0;
        const SCAN: usize = 400;
        if let Some((limit, leg)) = self.first_violation(&at(0.0)) {
            return Ok(Some(Binding {
                limit,
                leg,
                fraction: 0.0,
            }));
        }
        let mut lo = 0.0;
        for k in 1..=SCAN {
            let hi = S_MAX * k as f64 / SCAN as f64;
            if self.first_violation(&at(hi)).is_some() {
                let s = bisect(lo, hi, 1e-12, |s| self.first_violation(&at(s)).is_none());
                let (limit, leg) = self
                    .first_violation(&at(s + 1e-11))
                    .or_else(|| self.first_violation(&at(hi)))
                    .unwrap_or((LimitKind::Unreachable, 0));
                return Ok(Some(Binding {
                    limit,
                    leg,
                    fraction: s,
                }));
            }
            lo = hi;
        }
        Ok(None)
    }

    /// The reachable roll/pitch envelope at each heave of `heaves_m` (m, `h - h0`): along
    /// each axis and as the largest square `|roll|, |pitch| <= φ`, keeping the stroke,
    /// slider and revolute limits and away from the singularity. Without `[limits]` only
    /// the singularity and [`DEFAULT_ENVELOPE_MAX_ANGLE_RAD`] stop the search.
    pub fn envelope(&self, heaves_m: &[f64]) -> Envelope {
        let rows = heaves_m
            .iter()
            .map(|&heave| self.envelope_row(heave))
            .collect();
        Envelope { rows }
    }

    /// [`Platform::envelope`] over the heave grid `heave_min_m, heave_min_m + step, ...,
    /// heave_max_m` (m; the last point is included when the step divides the range).
    ///
    /// # Errors
    /// [`PlatformError::InvalidParameter`] for a non-finite bound, `min > max`, a
    /// non-positive step or more than 10 000 grid points.
    pub fn envelope_over(
        &self,
        heave_min_m: f64,
        heave_max_m: f64,
        step_m: f64,
    ) -> Result<Envelope> {
        let bad = |key: &str, value: f64, hint: &str| PlatformError::InvalidParameter {
            path: "<arguments>".into(),
            key: key.to_string(),
            value: value.to_string(),
            hint: hint.to_string(),
        };
        if !(heave_min_m.is_finite() && heave_max_m.is_finite() && heave_min_m <= heave_max_m) {
            return Err(bad(
                "heave_min_m",
                heave_min_m,
                &format!("must be finite and <= heave_max_m = {heave_max_m}"),
            ));
        }
        if !(step_m.is_finite() && step_m > 0.0) {
            return Err(bad("heave_step_m", step_m, "must be a positive step, m"));
        }
        // Round so that a step that divides the range reaches its end despite rounding.
        let intervals = ((heave_max_m - heave_min_m) / step_m + 1e-9).floor();
        if intervals > 10_000.0 {
            return Err(bad(
                "heave_step_m",
                step_m,
                "gives more than 10 000 heave points; use a coarser step",
            ));
        }
        let heaves: Vec<f64> = (0..=intervals as usize)
            .map(|k| heave_min_m + k as f64 * step_m)
            .collect();
        Ok(self.envelope(&heaves))
    }

    fn envelope_row(&self, heave_m: f64) -> EnvelopeRow {
        let h = self.h0_m + heave_m;
        let feasible = |roll: f64, pitch: f64| {
            self.first_violation(&Pose {
                h_m: h,
                roll_rad: roll,
                pitch_rad: pitch,
            })
            .is_none()
        };
        let reachable = feasible(0.0, 0.0);
        let mut row = EnvelopeRow {
            heave_m,
            reachable,
            roll_max_rad: 0.0,
            roll_min_rad: 0.0,
            pitch_max_rad: 0.0,
            pitch_min_rad: 0.0,
            square_rad: 0.0,
            square_binding: None,
        };
        if !reachable {
            row.square_binding = self
                .first_violation(&Pose {
                    h_m: h,
                    roll_rad: 0.0,
                    pitch_rad: 0.0,
                })
                .map(|(kind, _)| kind);
            return row;
        }
        row.roll_max_rad = reach(|x| feasible(x, 0.0));
        row.roll_min_rad = -reach(|x| feasible(-x, 0.0));
        row.pitch_max_rad = reach(|x| feasible(0.0, x));
        row.pitch_min_rad = -reach(|x| feasible(0.0, -x));
        let square_ok = |phi: f64| {
            (0..BOX_GRID).all(|j| {
                (0..BOX_GRID).all(|k| {
                    let grid = |n: usize| phi * (2.0 * n as f64 / (BOX_GRID - 1) as f64 - 1.0);
                    feasible(grid(j), grid(k))
                })
            })
        };
        row.square_rad = reach(square_ok);
        if row.square_rad < DEFAULT_ENVELOPE_MAX_ANGLE_RAD {
            let phi = row.square_rad + 2.0 * DEFAULT_ENVELOPE_TOL_RAD;
            row.square_binding = (0..BOX_GRID * BOX_GRID).find_map(|n| {
                let grid = |n: usize| phi * (2.0 * n as f64 / (BOX_GRID - 1) as f64 - 1.0);
                let pose = Pose {
                    h_m: h,
                    roll_rad: grid(n / BOX_GRID),
                    pitch_rad: grid(n % BOX_GRID),
                };
                self.first_violation(&pose).map(|(kind, _)| kind)
            });
        }
        row
    }

    /// The first violated pose limit (or the singularity), with its 1-based leg.
    fn first_violation(&self, pose: &Pose) -> Option<(LimitKind, usize)> {
        match self.inverse_kinematics(pose) {
            Err(PlatformError::Unreachable { violation, .. }) => {
                Some((LimitKind::Unreachable, violation.leg.unwrap_or(0)))
            }
            Err(_) => Some((LimitKind::Unreachable, 0)),
            Ok(ik) => {
                let mut out = Vec::new();
                self.pose_violations(&ik, &mut out);
                out.first().map(|v| (v.limit, v.leg))
            }
        }
    }
}

fn push_range(
    out: &mut Vec<Violation>,
    i: usize,
    value: f64,
    (lo, hi): (f64, f64),
    below: LimitKind,
    above: LimitKind,
) {
    if value < lo {
        out.push(Violation {
            leg: i + 1,
            limit: below,
            value,
            bound: lo,
        });
    } else if value > hi {
        out.push(Violation {
            leg: i + 1,
            limit: above,
            value,
            bound: hi,
        });
    }
}

/// Largest `x` in `[0, DEFAULT_ENVELOPE_MAX_ANGLE_RAD]` with `ok(x)`, scanning from 0 in
/// [`SCAN_STEP_RAD`] then bisecting to [`DEFAULT_ENVELOPE_TOL_RAD`]; `ok(0)` is assumed.
fn reach(ok: impl Fn(f64) -> bool) -> f64 {
    let mut lo = 0.0;
    while lo < DEFAULT_ENVELOPE_MAX_ANGLE_RAD {
        let hi = (lo + SCAN_STEP_RAD).min(DEFAULT_ENVELOPE_MAX_ANGLE_RAD);
        if !ok(hi) {
            return bisect(lo, hi, DEFAULT_ENVELOPE_TOL_RAD, ok);
        }
        lo = hi;
    }
    DEFAULT_ENVELOPE_MAX_ANGLE_RAD
}

/// Bisection for the boundary between `ok(lo) = true` and `ok(hi) = false`; returns the
/// last `ok` point.
fn bisect(mut lo: f64, mut hi: f64, tol: f64, ok: impl Fn(f64) -> bool) -> f64 {
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if ok(mid) { lo = mid } else { hi = mid }
    }
    lo
}

impl fmt::Display for Envelope {
    /// A table in degrees, one row per heave.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:>9} {:>9} {:>9} {:>9} {:>9} {:>9}  square binds on",
            "heave_m", "roll-", "roll+", "pitch-", "pitch+", "square"
        )?;
        for r in &self.rows {
            let binding = r.square_binding.map_or("(search cap)", LimitKind::key);
            if !r.reachable {
                writeln!(f, "{:>9.3}  unreachable: {binding}", r.heave_m)?;
                continue;
            }
            writeln!(
                f,
                "{:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3}  {binding}",
                r.heave_m,
                r.roll_min_rad.to_degrees(),
                r.roll_max_rad.to_degrees(),
                r.pitch_min_rad.to_degrees(),
                r.pitch_max_rad.to_degrees(),
                r.square_rad.to_degrees()
            )?;
        }
        write!(f, "(angles in degrees)")
    }
}
