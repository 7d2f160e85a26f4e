//! Specific force moved to the reference point (rigid-body lever arm) and the vertical
//! acceleration in the world frame.
//!
//! A rigid body's acceleration at a point `r` from the reference point `O` is
//! `a_r = a_O + α × r + ω × (ω × r)`; gravity is the same at both, so the specific force
//! obeys the same relation and `f_O = f_r − α × r − ω × (ω × r)`, all in body axes
//! (Fossen 2021, §6.5; the accelerometer lever-arm correction of strapdown navigation).

use nalgebra::Vector3;

use crate::dsp::DspError;
use crate::dsp::design::{BandType, butter};
use crate::dsp::sos::sosfiltfilt;

use super::attitude::Attitude;

type Axes = [Vec<f64>; 3];

/// Body angular acceleration `α = dω/dt`: central differences (one-sided at the ends),
/// then a zero-phase Butterworth low-pass at `f_hi_hz` so gyro noise above the
/// rigid-body band is not amplified. Unlike a frequency-domain derivative it needs no
/// window, so the record's ends are as good as its middle.
///
/// # Errors
/// `f_hi_hz` at or above Nyquist, a record shorter than the filter's padding.
pub fn angular_acceleration(gyro: [&[f64]; 3], fs_hz: f64, f_hi_hz: f64) -> Result<Axes, DspError> {
    let lp = butter(2, &[f_hi_hz], BandType::Lowpass, fs_hz)?;
    let d = |w: &[f64]| -> Result<Vec<f64>, DspError> {
        let n = w.len();
        let g: Vec<f64> = (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                (w[b] - w[a]) * fs_hz / (b - a) as f64
            })
            .collect();
        sosfiltfilt(&lp, &g)
    };
    Ok([d(gyro[0])?, d(gyro[1])?, d(gyro[2])?])
}

/// The specific force at the reference point from the one measured at `r_m` (body FLU, m,
/// from the reference point), with body rates `gyro` and their derivative `alpha`.
pub fn transfer_to_reference(
    accel: [&[f64]; 3],
    gyro: [&[f64]; 3],
    alpha: [&[f64]; 3],
    r_m: [f64; 3],
) -> Axes {
    let n = accel[0].len();
    let mut out: Axes = [
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    ];
    let at = |x: [&[f64]; 3], i: usize| Vector3::new(x[0][i], x[1][i], x[2][i]);
    let r = Vector3::from(r_m);
    for i in 0..n {
        let w = at(gyro, i);
        let tangential = at(alpha, i).cross(&r);
        let centripetal = w.cross(&w.cross(&r));
        let f = at(accel, i) - tangential - centripetal;
        for (o, f) in out.iter_mut().zip(f.iter()) {
            o.push(*f);
        }
    }
    out
}

/// World-vertical acceleration (up positive): the specific force rotated into the world
/// frame by `R = Rz(ψ) Ry(θ) Rx(φ)` (its third row does not depend on yaw), minus gravity.
pub fn world_vertical(f: [&[f64]; 3], attitude: &Attitude, g_mps2: f64) -> Vec<f64> {
    (0..f[0].len())
        .map(|i| {
            let (sr, cr) = attitude.roll_rad[i].sin_cos();
            let (sp, cp) = attitude.pitch_rad[i].sin_cos();
            -sp * f[0][i] + cp * sr * f[1][i] + cp * cr * f[2][i] - g_mps2
        })
        .collect()
}

/// The paper's plain version: the body z axis taken as vertical, `f_z − g`.
pub fn plain_vertical(f_z: &[f64], g_mps2: f64) -> Vec<f64> {
    f_z.iter().map(|f| f - g_mps2).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pure rotation about the reference point: the sensor 1 m forward sees
    /// tangential and centripetal terms that the transfer removes exactly.
    #[test]
    fn lever_arm_of_a_pure_rotation_is_removed() {
        let r = [1.0, 0.5, -0.3];
        let (w, al) = ([0.2, -0.4, 0.1], [1.5, 0.3, -0.7]);
        let f_ref = [0.1, -0.2, 9.8];
        let v = |x: [f64; 3]| Vector3::from(x);
        let t = v(al).cross(&v(r));
        let c = v(w).cross(&v(w).cross(&v(r)));
        let f_s: Vec<Vec<f64>> = (0..3).map(|k| vec![f_ref[k] + t[k] + c[k]]).collect();
        let g: Vec<Vec<f64>> = (0..3).map(|k| vec![w[k]]).collect();
        let a: Vec<Vec<f64>> = (0..3).map(|k| vec![al[k]]).collect();
        let out = transfer_to_reference(
            [&f_s[0], &f_s[1], &f_s[2]],
            [&g[0], &g[1], &g[2]],
            [&a[0], &a[1], &a[2]],
            r,
        );
        for k in 0..3 {
            assert!((out[k][0] - f_ref[k]).abs() < 1e-14, "axis {k}");
        }
    }

    /// At rest at any attitude the world-vertical acceleration is zero.
    #[test]
    fn a_tilted_boat_at_rest_has_no_vertical_acceleration() {
        let (roll, pitch, g) = (0.3f64, -0.25f64, 9.80665);
        let f = [
            vec![-g * pitch.sin()],
            vec![g * roll.sin() * pitch.cos()],
            vec![g * roll.cos() * pitch.cos()],
        ];
        let att = Attitude {
            roll_rad: vec![roll],
            pitch_rad: vec![pitch],
        };
        let a = world_vertical([&f[0], &f[1], &f[2]], &att, g);
        assert!(a[0].abs() < 1e-14, "{}", a[0]);
        // The plain version reads the tilt as a vertical acceleration: g (cos φ cos θ − 1).
        let plain = plain_vertical(&f[2], g);
        assert!((plain[0] - g * (roll.cos() * pitch.cos() - 1.0)).abs() < 1e-14);
    }
}
