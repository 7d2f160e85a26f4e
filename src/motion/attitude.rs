//! Roll and pitch from the gyro and the accelerometer.
//!
//! Two estimators, both offline and zero-phase:
//! - **gyro integration** (the paper's way): Euler rates `φ̇ = p + (q sin φ + r cos φ) tan θ`,
//!   `θ̇ = q cos φ − r sin φ` integrated by the trapezoid rule and high-passed to remove the
//!   drift of gyro bias. The kinematics use the angles of a first small-angle pass, so
//!   large angles are not distorted by the shortcut `φ̇ ≈ p`.
//! - **complementary fusion** (the default): the accelerometer's gravity direction gives
//!   the slow attitude (mean trim and heel included), the gyro the fast one:
//!   `angle = tilt + HP(gyro_angle − tilt)`, with a Butterworth high-pass at the crossover
//!   — exactly complementary, since LP = 1 − HP. Samples where the specific force's
//!   magnitude is more than `gate_g` from 1 g (slams, hard manoeuvres) do not inform the
//!   tilt: it is interpolated across them. The slow part of that estimate is then
//!   corrected twice with the specific force rotated into its own level frame, low-passed
//!   at twice the crossover: linear in the accelerations where the tilt of each sample is
//!   a ratio, so sway and heave accelerations at wave frequency do not rectify into a
//!   false mean heel or trim (on the built-in campaign, 10-s edges: median roll error
//!   20 % -> 4.3 %, pitch 15 % -> 4.2 %, better on every one of the 40 runs).
//!
//! References: T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*,
//! 2nd ed. (2021), eq. 2.29 (Euler-angle rates); R. Mahony, T. Hamel, J.-M. Pflimlin,
//! "Nonlinear complementary filters on the special orthogonal group", IEEE TAC 53 (2008).

use crate::dsp::DspError;
use crate::dsp::design::{BandType, butter};
use crate::dsp::integrate::{cumulative_trapezoid, detrend_linear};
use crate::dsp::sos::{Sos, sosfiltfilt};

/// Roll and pitch series, rad.
#[derive(Debug, Clone, PartialEq)]
pub struct Attitude {
    /// Roll φ, rad, positive starboard-down.
    pub roll_rad: Vec<f64>,
    /// Pitch θ, rad, positive bow-down.
    pub pitch_rad: Vec<f64>,
}

/// Roll and pitch of the gravity direction in a specific-force sample (FLU body axes):
/// at rest `f = g [−sin θ, sin φ cos θ, cos φ cos θ]`.
pub fn tilt_from_specific_force(f: [f64; 3]) -> (f64, f64) {
    let roll = f[1].atan2(f[2]);
    let pitch = (-f[0]).atan2(f[1].hypot(f[2]));
    (roll, pitch)
}

/// Euler-angle rates from body rates at the given attitude (zero yaw dependence).
pub fn euler_rates(p: f64, q: f64, r: f64, roll: f64, pitch: f64) -> (f64, f64) {
    let (s, c) = roll.sin_cos();
    let roll_dot = p + (q * s + r * c) * pitch.tan();
    let pitch_dot = q * c - r * s;
    (roll_dot, pitch_dot)
}

/// Integrates the Euler rates of `gyro` at attitude `prior` (or the small-angle rates
/// `p`, `q` without it), with no drift removal: the raw, drifting angles.
fn integrate_rates(gyro: [&[f64]; 3], prior: Option<&Attitude>, dt: f64) -> (Vec<f64>, Vec<f64>) {
    let (rd, pd): (Vec<f64>, Vec<f64>) = (0..gyro[0].len())
        .map(|i| {
            let (p, q, r) = (gyro[0][i], gyro[1][i], gyro[2][i]);
            match prior {
                Some(att) => euler_rates(p, q, r, att.roll_rad[i], att.pitch_rad[i]),
                None => (p, q),
            }
        })
        .unzip();
    (cumulative_trapezoid(&rd, dt), cumulative_trapezoid(&pd, dt))
}

/// Removes the drift of an integrated angle: linear detrend, then the zero-phase high-pass.
fn remove_drift(x: &mut Vec<f64>, hp: &Sos) -> Result<(), DspError> {
    detrend_linear(x);
    *x = sosfiltfilt(hp, x)?;
    Ok(())
}

/// The paper's way: gyro rates integrated to roll and pitch, drift removed by the
/// zero-phase high-pass `drift` (e.g. `filters/angle-highpass.toml`). Two passes: small
/// angles, then the Euler-rate kinematics at the first pass's angles.
///
/// # Errors
/// Signals shorter than the high-pass's padding, or non-finite samples.
pub fn gyro_integration(gyro: [&[f64]; 3], fs_hz: f64, drift: &Sos) -> Result<Attitude, DspError> {
    let dt = 1.0 / fs_hz;
    let mut prior = None;
    for _ in 0..2 {
        let (mut roll, mut pitch) = integrate_rates(gyro, prior.as_ref(), dt);
        remove_drift(&mut roll, drift)?;
        remove_drift(&mut pitch, drift)?;
        prior = Some(Attitude {
            roll_rad: roll,
            pitch_rad: pitch,
        });
    }
    Ok(prior.expect("two passes ran"))
}

/// Options of [`complementary`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Complementary {
    /// Crossover between accelerometer tilt (below) and gyro (above), Hz.
    pub crossover_hz: f64,
    /// Samples whose specific-force magnitude differs from 1 g by more than this (in g),
    /// or whose body-z component is not positive, are not used for the tilt.
    pub gate_g: f64,
}

impl Default for Complementary {
    /// Crossover 0.05 Hz (a 20 s period: a planing boat's wave-frequency accelerations,
    /// 0.5 Hz and up, are attenuated 10⁴ times in the tilt, and a MEMS gyro's bias drifts
    /// little in 20 s); gate 0.8 g, which keeps the tilt of vertical accelerations (their
    /// direction is exact) and drops slams and free fall.
    fn default() -> Self {
        Complementary {
            crossover_hz: 0.05,
            gate_g: 0.8,
        }
    }
}

/// Complementary fusion of accelerometer tilt and gyro-integrated angles (see the module
/// docs). `accel` is specific force in body axes, m/s²; `g_mps2` the local gravity.
///
/// # Errors
/// A crossover at or above Nyquist, signals shorter than the filter's padding, no sample
/// passing the gate.
pub fn complementary(
    accel: [&[f64]; 3],
    gyro: [&[f64]; 3],
    fs_hz: f64,
    g_mps2: f64,
    opts: &Complementary,
) -> Result<Attitude, DspError> {
    let n = accel[0].len();
    let hp = butter(2, &[opts.crossover_hz], BandType::Highpass, fs_hz)?;
    let (mut tilt_roll, mut tilt_pitch) = (vec![f64::NAN; n], vec![f64::NAN; n]);
    // Why samples are turned away: (missing, upside down, magnitude off 1 g).
    let mut rejected = (0, 0, 0);
    // Which samples inform the slow attitude (the level correction reads it too).
    let mut usable = vec![false; n];
    for i in 0..n {
        let f = [accel[0][i], accel[1][i], accel[2][i]];
        let mag = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        // f_z > 0: a boat upright; below -1 g of heave acceleration f turns over.
        if f[2] > 0.0 && ((mag - g_mps2) / g_mps2).abs() <= opts.gate_g {
            let (r, p) = tilt_from_specific_force(f);
            tilt_roll[i] = r;
            tilt_pitch[i] = p;
            usable[i] = true;
        } else if !mag.is_finite() {
            rejected.0 += 1;
        } else if f[2] <= 0.0 {
            rejected.1 += 1;
        } else {
            rejected.2 += 1;
        }
    }
    if rejected.0 + rejected.1 + rejected.2 == n {
        let (missing, upside_down, magnitude) = rejected;
        let hint = if upside_down * 2 > n {
            "; the accelerometer reads z <= 0 (FLU wants about +1 g on z at rest): check the source's `frame` (FLU or FRD) and the axis signs"
        } else if magnitude * 2 > n {
            "; check the accelerometer's unit (g or m/s^2) and its scale"
        } else {
            ""
        };
        return Err(DspError::Invalid(format!(
            "no accelerometer sample gives a tilt: of {n}, {missing} are missing, {upside_down} have f_z <= 0 (upside down), {magnitude} are more than {} g from 1 g{hint}",
            opts.gate_g
        )));
    }
    fill_gaps(&mut tilt_roll)?;
    fill_gaps(&mut tilt_pitch)?;
    let dt = 1.0 / fs_hz;
    let mut prior: Option<Attitude> = None;
    for _ in 0..2 {
        let (gr, gp) = integrate_rates(gyro, prior.as_ref(), dt);
        let fuse = |g: Vec<f64>, tilt: &[f64]| -> Result<Vec<f64>, DspError> {
            let mut d: Vec<f64> = g.iter().zip(tilt).map(|(g, t)| g - t).collect();
            remove_drift(&mut d, &hp)?;
            Ok(d.iter().zip(tilt).map(|(d, t)| d + t).collect())
        };
        prior = Some(Attitude {
            roll_rad: fuse(gr, &tilt_roll)?,
            pitch_rad: fuse(gp, &tilt_pitch)?,
        });
    }
    let mut att = prior.expect("two passes ran");
    let level_hp = butter(
        2,
        &[LEVEL_FACTOR * opts.crossover_hz],
        BandType::Highpass,
        fs_hz,
    )?;
    for _ in 0..LEVEL_PASSES {
        level_correction(accel, &usable, &mut att, &level_hp, g_mps2)?;
    }
    Ok(att)
}

/// The level correction's crossover over the fusion's.
const LEVEL_FACTOR: f64 = 2.0;
/// Passes of the level correction.
const LEVEL_PASSES: usize = 2;

/// Corrects the slow part of `att` with the specific force levelled by it, from the
/// `usable` samples (those that passed the gate; the others are interpolated across).
///
/// Rotated into the yaw-free level frame of the estimate, the specific force is
/// `a_h + g e × ẑ` horizontally, `e` the attitude error: its level components over `g`
/// are the roll and pitch errors plus the boat's horizontal acceleration over `g`, which
/// averages out. Low-passed by `hp`'s complement, they correct the estimate. Unlike the tilt of
/// each sample (a ratio of body-axis components), this is linear in the accelerations, so
/// the wave-frequency accelerations do not rectify into a mean heel or trim.
fn level_correction(
    accel: [&[f64]; 3],
    usable: &[bool],
    att: &mut Attitude,
    hp: &Sos,
    g_mps2: f64,
) -> Result<(), DspError> {
    let n = accel[0].len();
    let (mut roll_err, mut pitch_err) = (vec![f64::NAN; n], vec![f64::NAN; n]);
    for i in (0..n).filter(|&i| usable[i]) {
        let f = [accel[0][i], accel[1][i], accel[2][i]];
        // f_level = R_y(θ) R_x(φ) f: [0, 0, g] when the estimate is the attitude.
        let (sr, cr) = att.roll_rad[i].sin_cos();
        let (sp, cp) = att.pitch_rad[i].sin_cos();
        let y = cr * f[1] - sr * f[2];
        let z = sr * f[1] + cr * f[2];
        let x = cp * f[0] + sp * z;
        roll_err[i] = y / g_mps2;
        pitch_err[i] = -x / g_mps2;
    }
    fill_gaps(&mut roll_err)?;
    fill_gaps(&mut pitch_err)?;
    for (angle, err) in [
        (&mut att.roll_rad, roll_err),
        (&mut att.pitch_rad, pitch_err),
    ] {
        let high = sosfiltfilt(hp, &err)?;
        for ((a, e), h) in angle.iter_mut().zip(&err).zip(&high) {
            *a += e - h;
        }
    }
    Ok(())
}

/// Replaces NaN runs by linear interpolation between their neighbours (held at the ends).
///
/// # Errors
/// Every sample is NaN.
pub fn fill_gaps(x: &mut [f64]) -> Result<usize, DspError> {
    let valid: Vec<usize> = (0..x.len()).filter(|&i| x[i].is_finite()).collect();
    let (Some(&first), Some(&last)) = (valid.first(), valid.last()) else {
        return Err(DspError::Invalid(
            "no sample is usable (all are missing or gated out)".into(),
        ));
    };
    let filled = x.len() - valid.len();
    let (a, b) = (x[first], x[last]);
    x[..first].iter_mut().for_each(|v| *v = a);
    x[last + 1..].iter_mut().for_each(|v| *v = b);
    for w in valid.windows(2) {
        let (i, j) = (w[0], w[1]);
        for k in i + 1..j {
            let u = (k - i) as f64 / (j - i) as f64;
            x[k] = x[i] + u * (x[j] - x[i]);
        }
    }
    Ok(filled)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn tilt_of_a_static_pose() {
        let (roll, pitch) = (0.3f64, -0.2f64);
        let g = 9.81;
        let f = [
            -g * pitch.sin(),
            g * roll.sin() * pitch.cos(),
            g * roll.cos() * pitch.cos(),
        ];
        let (r, p) = tilt_from_specific_force(f);
        assert!((r - roll).abs() < 1e-12 && (p - pitch).abs() < 1e-12);
    }

    /// A large roll oscillation with a pitch bias: gyro rates from the exact inverse of
    /// the Euler-rate kinematics; both estimators recover the angles.
    #[test]
    fn both_estimators_recover_a_large_angle_motion() {
        let fs = 100.0;
        let n = 30_000;
        let t = |i: usize| i as f64 / fs;
        let roll = |t: f64| 0.4 * (2.0 * PI * 0.3 * t).sin();
        let pitch = |t: f64| 0.05 + 0.2 * (2.0 * PI * 0.45 * t + 1.0).sin();
        let droll = |t: f64| 0.4 * 2.0 * PI * 0.3 * (2.0 * PI * 0.3 * t).cos();
        let dpitch = |t: f64| 0.2 * 2.0 * PI * 0.45 * (2.0 * PI * 0.45 * t + 1.0).cos();
        // Body rates with zero yaw rate: p = φ̇ − ψ̇ sin θ = φ̇, q = θ̇ cos φ, r = −θ̇ sin φ.
        let (mut p, mut q, mut r) = (vec![], vec![], vec![]);
        let (mut ax, mut ay, mut az) = (vec![], vec![], vec![]);
        let g = 9.81;
        for i in 0..n {
            let (ph, th) = (roll(t(i)), pitch(t(i)));
            p.push(droll(t(i)));
            q.push(dpitch(t(i)) * ph.cos());
            r.push(-dpitch(t(i)) * ph.sin());
            ax.push(-g * th.sin());
            ay.push(g * ph.sin() * th.cos());
            az.push(g * ph.cos() * th.cos());
        }
        let gyro = [&p[..], &q[..], &r[..]];
        let hp = butter(2, &[0.05], BandType::Highpass, fs).unwrap();
        let gi = gyro_integration(gyro, fs, &hp).unwrap();
        let cf = complementary(
            [&ax[..], &ay[..], &az[..]],
            gyro,
            fs,
            g,
            &Complementary::default(),
        )
        .unwrap();
        let mid = n / 5..4 * n / 5;
        let err = |est: &[f64], truth: &dyn Fn(f64) -> f64, remove_mean: bool| {
            let m = if remove_mean { 0.05 } else { 0.0 };
            mid.clone()
                .map(|i| (est[i] - (truth(t(i)) - m)).abs())
                .fold(0.0, f64::max)
        };
        // Gyro integration loses the mean pitch (high-pass) but keeps the oscillation.
        assert!(
            err(&gi.roll_rad, &roll, false) < 0.01,
            "{}",
            err(&gi.roll_rad, &roll, false)
        );
        assert!(
            err(&gi.pitch_rad, &pitch, true) < 0.01,
            "{}",
            err(&gi.pitch_rad, &pitch, true)
        );
        // Fusion keeps the mean too.
        assert!(
            err(&cf.roll_rad, &roll, false) < 1e-3,
            "{}",
            err(&cf.roll_rad, &roll, false)
        );
        assert!(
            err(&cf.pitch_rad, &pitch, false) < 1e-3,
            "{}",
            err(&cf.pitch_rad, &pitch, false)
        );
    }

    #[test]
    fn gaps_are_interpolated() {
        let mut x = [f64::NAN, 1.0, f64::NAN, f64::NAN, 4.0, f64::NAN];
        assert_eq!(fill_gaps(&mut x).unwrap(), 4);
        assert_eq!(x, [1.0, 1.0, 2.0, 3.0, 4.0, 4.0]);
    }

    /// Sway and heave accelerations in phase with each other rectify in the tilt of each
    /// sample, `atan2(f_y, f_z)`, into a false mean heel of about `-B C / (2 g^2)`; the level
    /// correction, linear in the accelerations, removes it.
    #[test]
    fn in_phase_sway_and_heave_do_not_bias_the_heel() {
        let (fs, g) = (50.0, 9.81);
        let n = (600.0 * fs) as usize;
        let (heel, amp, w) = (0.05, 0.2, 2.0 * PI * 0.5);
        let (sway, heave) = (3.0, 3.0);
        let mut f = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut p = vec![0.0; n];
        let mut truth = vec![0.0; n];
        for i in 0..n {
            let t = i as f64 / fs;
            let roll = heel + amp * (w * t).sin();
            truth[i] = roll;
            p[i] = amp * w * (w * t).cos();
            // f_body = R_x(roll)^T (a_world + g z).
            let (y, z) = (sway * (w * t).cos(), g + heave * (w * t).cos());
            let (sr, cr) = roll.sin_cos();
            f[1][i] = cr * y + sr * z;
            f[2][i] = -sr * y + cr * z;
        }
        let tilt_bias = (0..n)
            .map(|i| tilt_from_specific_force([f[0][i], f[1][i], f[2][i]]).0 - truth[i])
            .sum::<f64>()
            / n as f64;
        let expected = -sway * heave / (2.0 * g * g);
        assert!(
            (tilt_bias - expected).abs() < 0.2 * expected.abs(),
            "{tilt_bias} vs {expected}"
        );
        let zeros = vec![0.0; n];
        let att = complementary(
            [&f[0], &f[1], &f[2]],
            [&p, &zeros, &zeros],
            fs,
            g,
            &Complementary::default(),
        )
        .unwrap();
        let mid = n / 6..n - n / 6;
        let err: Vec<f64> = mid.clone().map(|i| att.roll_rad[i] - truth[i]).collect();
        let mean = err.iter().sum::<f64>() / err.len() as f64;
        let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
        // The per-sample tilt is 0.047 rad off; the estimate within 2 mrad, 1/20 of it.
        assert!(mean.abs() < 2e-3, "mean heel error {mean}");
        assert!(rms < 3e-3, "RMS roll error {rms}");
        let pitch = mid.map(|i| att.pitch_rad[i].abs()).fold(0.0, f64::max);
        assert!(pitch < 2e-3, "pitch {pitch}");
    }

    /// An FRD log declared FLU reads -1 g on z: the error says so and points at the frame.
    #[test]
    fn an_upside_down_accelerometer_is_named() {
        let n = 4000;
        let x = vec![0.0; n];
        let error_with_z = |z_value: f64| {
            let z = vec![z_value; n];
            complementary(
                [&x, &x, &z],
                [&x, &x, &x],
                100.0,
                9.81,
                &Complementary::default(),
            )
            .unwrap_err()
            .to_string()
        };
        let err = error_with_z(-9.81);
        assert!(err.contains(&format!("{n} have f_z <= 0")), "{err}");
        assert!(err.contains("`frame` (FLU or FRD)"), "{err}");
        // In g instead of m/s^2: the magnitude gate, and the unit named.
        let err = error_with_z(1.0);
        assert!(err.contains("unit (g or m/s^2)"), "{err}");
    }
}
