//! The classical washout (Reid & Nahon 1985) for the 3-DoF heave/roll/pitch platform:
//! three linear channels and a rate-limited tilt coordination, run over a whole trajectory.
//! Filter design is the DSP layer's; judging the result against the platform's limits is
//! [`super::fit`]'s job; the cues a rider feels are [`super::cues`]'s.
//!
//! # Channels
//! - **Heave**: `a = clamp(k ḧ, ±limit)`, then `z_sim = H_hp(s)/s² · a` with `H_hp` the
//!   spec's high-pass (order ≥ 2). With order 3 (Reid & Nahon's choice) the position
//!   returns to neutral after a sustained acceleration; with order 2 it settles at `a/ω²`.
//! - **Roll and pitch**: `φ_sim = H_hp(s)/s · k φ̇` (and the same for pitch); the rate is
//!   `H_hp · k φ̇` and the acceleration `H_hp · k φ̈` (the filter commutes with d/dt).
//! - **Tilt coordination**: the boat's surge and sway acceleration `(a_x, a_y)`, scaled
//!   and low-passed, become the cabin tilt whose gravity component gives the same specific
//!   force: `pitch = -asin(a_x/g)` (nose up for a forward acceleration), `roll =
//!   asin(a_y/(g cos pitch))`, limited to `max_angle_deg` and to `rate_limit_deg_s` by a
//!   tracker `θ̇ = clamp(θ̇_target + K (θ_target - θ), ±rate_limit)` whose rate stays
//!   continuous (so its acceleration, which the actuators must supply, stays bounded).
//!
//! # Discretisation
//! Each channel is the continuous transfer function discretised by the bilinear
//! transform, built from the DSP layer's own design: the high-pass `H_hp(z)` comes from
//! [`IirSpec::digital_zpk`] (bilinear, pre-warped at the cut-off), and the integrators are
//! the bilinear image of `1/s`, the trapezoid rule `T/2 (z+1)/(z-1)`. The high-pass has
//! its zeros exactly at `z = 1` (the image of `s = 0`), so the integrators' poles cancel
//! symbolically and `H_hp(z) (T/2)^m (z+1)^m/(z-1)^m` is a stable filter in second-order
//! sections ([`zpk2sos`]). Why this rather than a state-space integration: the same design
//! code as `filters/*.toml` (any butter/cheby1 order), unconditional stability for any
//! cut-off, second-order accuracy, and acceleration, velocity and position exactly
//! consistent under the trapezoid rule, with no integrator to drift.
//!
//! References: P. R. Reid and M. A. Nahon, *Flight simulation motion-base drive
//! algorithms: Part 1, developing and testing the equations*, UTIAS Report 296 (1985);
//! R. B. Conrad and S. F. Schmidt, *Motion drive signals for piloted flight simulators*,
//! NASA CR-1601 (1970); E. L. Groen and W. Bles, *How to use body tilt for the simulation
//! of linear self motion*, J. Vestibular Research 14 (2004) 375–385 (tilt-rate threshold).

use num_complex::Complex64 as C64;
use serde::{Deserialize, Serialize};

use super::spec::WashoutSpec;
use super::{BoatMotion, WashoutError};
use crate::dsp::design::{IirSpec, Zpk, zpk2sos};
use crate::dsp::sos::{Sos, SosFilter};
use crate::platform::{Trajectory, TrajectoryRow, Vector3};

/// A zero of a designed high-pass is taken to be at `z = 1` within this distance: the
/// bilinear image of `s = 0` is exactly 1, so only rounding separates them.
const DC_ZERO_TOL: f64 = 1e-9;

/// The parameters a fit chooses: scale and the two high-pass cut-offs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WashoutParams {
    /// Cue scale `k` of every channel.
    pub scale: f64,
    /// Heave high-pass cut-off, Hz.
    pub heave_cutoff_hz: f64,
    /// Roll/pitch high-pass cut-off, Hz.
    pub rotation_cutoff_hz: f64,
}

impl WashoutParams {
    /// The parameters a spec file gives.
    pub fn of(spec: &WashoutSpec) -> Self {
        WashoutParams {
            scale: spec.scale,
            heave_cutoff_hz: spec.heave.cutoff_hz,
            rotation_cutoff_hz: spec.rotation.cutoff_hz,
        }
    }
}

/// The simulator motion a washout produces.
#[derive(Debug, Clone, PartialEq)]
pub struct SimMotion {
    /// Heave `h - h0`, roll, pitch and their rates and accelerations, one row per input row
    /// (same lines and times).
    pub trajectory: Trajectory,
    /// The tilt-coordination part of `(roll, pitch)`, rad (zero without surge/sway input).
    pub tilt_rad: Vec<[f64; 2]>,
    /// How many samples the heave limiter clamped.
    pub heave_limited_samples: usize,
}

/// Filters of one linear channel: the high-pass and its integral(s).
#[derive(Debug, Clone)]
struct Channel {
    /// `H_hp`: acceleration → acceleration (heave) or rate → rate (rotation).
    highpass: Sos,
    /// `H_hp / s`.
    once: Sos,
    /// `H_hp / s²` (heave only).
    twice: Option<Sos>,
}

/// A washout ready to run at one sample rate.
#[derive(Debug, Clone)]
pub struct Washout {
    params: WashoutParams,
    fs_hz: f64,
    g_mps2: f64,
    heave_limit_mps2: f64,
    heave: Channel,
    rotation: Channel,
    tilt_lowpass: Sos,
    tilt_rate_limit_radps: f64,
    tilt_max_sin: f64,
    tilt_gain_per_s: f64,
}

impl Washout {
    /// The spec's washout at sample rate `fs_hz` with gravity `g_mps2`.
    ///
    /// # Errors
    /// [`WashoutError::Design`] when a cut-off is at or above Nyquist or invalid.
    pub fn new(spec: &WashoutSpec, fs_hz: f64, g_mps2: f64) -> Result<Self, WashoutError> {
        Self::with_params(spec, &WashoutParams::of(spec), fs_hz, g_mps2)
    }

    /// As [`Washout::new`] with the scale and cut-offs of `params` instead of the spec's.
    ///
    /// # Errors
    /// As [`Washout::new`]; [`WashoutError::Spec`] for a scale outside (0, 1].
    pub fn with_params(
        spec: &WashoutSpec,
        params: &WashoutParams,
        fs_hz: f64,
        g_mps2: f64,
    ) -> Result<Self, WashoutError> {
        if !(params.scale > 0.0 && params.scale <= 1.0) {
            return Err(WashoutError::Spec {
                path: "<parameters>".into(),
                key: "scale".into(),
                value: params.scale.to_string(),
                hint: "must be in (0, 1]".into(),
            });
        }
        let design = |what: &'static str, d: Result<IirSpec, String>| {
            d.map_err(|message| WashoutError::Design { what, message })
        };
        let heave = design("heave high-pass", spec.heave_design(params.heave_cutoff_hz))?;
        let rotation = design(
            "rotation high-pass",
            spec.rotation_design(params.rotation_cutoff_hz),
        )?;
        let tilt = design("tilt low-pass", spec.tilt_design())?;
        let dt = 1.0 / fs_hz;
        let t = &spec.tilt;
        Ok(Washout {
            params: *params,
            fs_hz,
            g_mps2,
            heave_limit_mps2: spec.heave.limit_mps2,
            heave: channel("heave high-pass", &heave, fs_hz, dt, 2)?,
            rotation: channel("rotation high-pass", &rotation, fs_hz, dt, 1)?,
            tilt_lowpass: digital("tilt low-pass", &tilt, fs_hz)?,
            tilt_rate_limit_radps: t.rate_limit_deg_s.to_radians(),
            tilt_max_sin: t.max_angle_deg.to_radians().sin(),
            tilt_gain_per_s: t.tracking_gain_per_s,
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &WashoutParams {
        &self.params
    }

    /// The heave position filter `H_hp(z)/s²` as sections (for inspection and tests).
    pub fn heave_position_sos(&self) -> Option<&Sos> {
        self.heave.twice.as_ref()
    }

    /// Runs the washout over a boat motion sampled at this washout's rate, from rest.
    ///
    /// # Errors
    /// [`WashoutError::Length`] when the surge/sway series does not match the rows.
    pub fn run(&self, boat: &BoatMotion<'_>) -> Result<SimMotion, WashoutError> {
        let rows = &boat.trajectory.rows;
        let n = rows.len();
        if let Some(xy) = boat.surge_sway_mps2
            && xy.len() != n
        {
            return Err(WashoutError::Length {
                what: "surge_sway_mps2",
                len: xy.len(),
                rows: n,
            });
        }
        let k = self.params.scale;
        let lim = self.heave_limit_mps2;
        let mut heave_limited_samples = 0;
        let a: Vec<f64> = rows
            .iter()
            .map(|r| {
                let x = k * r.q_ddot[0];
                if x.abs() > lim {
                    heave_limited_samples += 1;
                }
                x.clamp(-lim, lim)
            })
            .collect();
        let heave_pos = filter(self.heave.twice.as_ref().unwrap_or(&self.heave.once), &a);
        let heave_vel = filter(&self.heave.once, &a);
        let heave_acc = filter(&self.heave.highpass, &a);
        // Per axis (roll, pitch): angle, rate, acceleration.
        let rot = [1, 2].map(|axis| {
            let rate: Vec<f64> = rows.iter().map(|r| k * r.q_dot[axis]).collect();
            let acc: Vec<f64> = rows.iter().map(|r| k * r.q_ddot[axis]).collect();
            [
                filter(&self.rotation.once, &rate),
                filter(&self.rotation.highpass, &rate),
                filter(&self.rotation.highpass, &acc),
            ]
        });
        let tilt = self.tilt(boat.surge_sway_mps2, n);
        let sim_rows = rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let (roll, pitch) = (&rot[0], &rot[1]);
                let [tr, tp] = &tilt;
                TrajectoryRow {
                    line: r.line,
                    t_s: r.t_s,
                    heave_m: heave_pos[i],
                    roll_rad: roll[0][i] + tr.angle[i],
                    pitch_rad: pitch[0][i] + tp.angle[i],
                    q_dot: Vector3::new(
                        heave_vel[i],
                        roll[1][i] + tr.rate[i],
                        pitch[1][i] + tp.rate[i],
                    ),
                    q_ddot: Vector3::new(
                        heave_acc[i],
                        roll[2][i] + tr.acc[i],
                        pitch[2][i] + tp.acc[i],
                    ),
                }
            })
            .collect();
        let tilt_rad = (0..n)
            .map(|i| [tilt[0].angle[i], tilt[1].angle[i]])
            .collect();
        Ok(SimMotion {
            trajectory: Trajectory {
                path: boat.trajectory.path.clone(),
                rows: sim_rows,
                derivatives: boat.trajectory.derivatives,
            },
            tilt_rad,
            heave_limited_samples,
        })
    }

    /// Tilt coordination of the surge/sway acceleration: `[roll, pitch]` tilt series.
    fn tilt(&self, surge_sway: Option<&[[f64; 2]]>, n: usize) -> [Tilt; 2] {
        let Some(xy) = surge_sway else {
            return [Tilt::zeros(n), Tilt::zeros(n)];
        };
        let k = self.params.scale;
        let g = self.g_mps2;
        let s = self.tilt_max_sin;
        let lx = filter(
            &self.tilt_lowpass,
            &xy.iter().map(|a| k * a[0]).collect::<Vec<_>>(),
        );
        let ly = filter(
            &self.tilt_lowpass,
            &xy.iter().map(|a| k * a[1]).collect::<Vec<_>>(),
        );
        // Forward acceleration is cued by nose-up (negative) pitch: f_x = -g sin(pitch).
        let pitch_target: Vec<f64> = lx.iter().map(|x| -(x / g).clamp(-s, s).asin()).collect();
        let roll_target: Vec<f64> = ly
            .iter()
            .zip(&pitch_target)
            .map(|(y, p)| (y / (g * p.cos())).clamp(-s, s).asin())
            .collect();
        [self.track(&roll_target), self.track(&pitch_target)]
    }

    /// The rate-limited tracker of a tilt target (see the module doc), from rest.
    fn track(&self, target: &[f64]) -> Tilt {
        let dt = 1.0 / self.fs_hz;
        let r_max = self.tilt_rate_limit_radps;
        let mut out = Tilt::zeros(target.len());
        let (mut x, mut prev_target, mut prev_rate) = (0.0, 0.0, 0.0);
        for (i, &t) in target.iter().enumerate() {
            let target_rate = (t - prev_target) / dt;
            let rate = (target_rate + self.tilt_gain_per_s * (t - x)).clamp(-r_max, r_max);
            x += rate * dt;
            out.angle[i] = x;
            out.rate[i] = rate;
            out.acc[i] = (rate - prev_rate) / dt;
            (prev_target, prev_rate) = (t, rate);
        }
        out
    }
}

/// One tilt axis: angle, rate, acceleration (rad, rad/s, rad/s²).
struct Tilt {
    angle: Vec<f64>,
    rate: Vec<f64>,
    acc: Vec<f64>,
}

impl Tilt {
    /// No tilt over `n` samples.
    fn zeros(n: usize) -> Self {
        Tilt {
            angle: vec![0.0; n],
            rate: vec![0.0; n],
            acc: vec![0.0; n],
        }
    }
}

/// Causal filtering from rest.
fn filter(sos: &Sos, x: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    SosFilter::new(sos).process(&mut y);
    y
}

fn digital(what: &'static str, spec: &IirSpec, fs_hz: f64) -> Result<Sos, WashoutError> {
    spec.digital_sos(fs_hz).map_err(|e| WashoutError::Design {
        what,
        message: e.to_string(),
    })
}

/// The high-pass and its integrals up to `integrations` (1 or 2).
fn channel(
    what: &'static str,
    spec: &IirSpec,
    fs_hz: f64,
    dt: f64,
    integrations: usize,
) -> Result<Channel, WashoutError> {
    let err = |message: String| WashoutError::Design { what, message };
    let zpk = spec.digital_zpk(fs_hz).map_err(|e| err(e.to_string()))?;
    let sos = |z: &Zpk| zpk2sos(z).map_err(|e| err(e.to_string()));
    let once = integrated(&zpk, 1, dt).ok_or_else(|| err(no_dc_zero(1)))?;
    let twice = match integrations {
        2 => Some(sos(
            &integrated(&zpk, 2, dt).ok_or_else(|| err(no_dc_zero(2)))?
        )?),
        _ => None,
    };
    Ok(Channel {
        highpass: sos(&zpk)?,
        once: sos(&once)?,
        twice,
    })
}

fn no_dc_zero(m: usize) -> String {
    format!(
        "the high-pass needs at least {m} zero(s) at DC to be integrated {m} time(s); raise its order"
    )
}

/// `H(z) · (T/2)^m (z+1)^m / (z-1)^m` with the `m` poles at 1 cancelled against zeros of
/// `H` at 1; `None` when `H` has fewer than `m` zeros there.
///
/// The trapezoid rule `y_n = y_{n-1} + T/2 (x_n + x_{n-1})` is `T/2 (1 + z⁻¹)/(1 - z⁻¹)`.
pub(crate) fn integrated(h: &Zpk, m: usize, dt: f64) -> Option<Zpk> {
    let one = C64::new(1.0, 0.0);
    let mut z = h.z.clone();
    for _ in 0..m {
        let i = z.iter().position(|x| (x - one).norm() <= DC_ZERO_TOL)?;
        z.remove(i);
    }
    z.extend(std::iter::repeat_n(C64::new(-1.0, 0.0), m));
    Some(Zpk {
        z,
        p: h.p.clone(),
        k: h.k * (0.5 * dt).powi(m as i32),
    })
}
