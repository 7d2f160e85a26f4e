//! Motion reconstruction against analytic rigid-body truth: a boat whose reference point
//! heaves, rolls and pitches as sums of sines, sensed by an accelerometer away from the
//! reference point (gravity, tilt and lever-arm terms exact) with noise and bias.

use std::f64::consts::PI;

use seakeep::motion::{Band, HeaveMethod, ImuInput, MotionOptions, reconstruct};

/// `(frequency Hz, amplitude, phase rad)` terms.
type Terms = Vec<(f64, f64, f64)>;

fn eval(terms: &Terms, mean: f64, t: f64, deriv: u32) -> f64 {
    let base = if deriv == 0 { mean } else { 0.0 };
    base + terms
        .iter()
        .map(|&(f, a, ph)| {
            let w = 2.0 * PI * f;
            let x = w * t + ph;
            match deriv {
                0 => a * x.sin(),
                1 => a * w * x.cos(),
                _ => -a * w * w * x.sin(),
            }
        })
        .sum::<f64>()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

struct Truth {
    fs: f64,
    heave: Vec<f64>,
    roll: Vec<f64>,
    pitch: Vec<f64>,
    accel: [Vec<f64>; 3],
    gyro: [Vec<f64>; 3],
    r: [f64; 3],
}

/// Deterministic pseudo-random normal numbers (Box–Muller on a 64-bit LCG).
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        (-2.0 * self.uniform().ln()).sqrt() * (2.0 * PI * self.uniform()).cos()
    }
}

fn simulate(
    fs: f64,
    secs: f64,
    heave: &Terms,
    roll: (f64, &Terms),
    pitch: (f64, &Terms),
    noise: f64,
) -> Truth {
    let n = (fs * secs) as usize;
    let g = 9.80665;
    let r = if std::env::var("R0").is_ok() {
        [0.0; 3]
    } else {
        [1.8, 0.4, -0.5]
    };
    let mut rng = Noise(42);
    let bias = [0.2 * noise, -0.16 * noise, 0.3 * noise];
    let gbias = [2e-4, -1e-4, 1.5e-4];
    let mut tr = Truth {
        fs,
        heave: vec![],
        roll: vec![],
        pitch: vec![],
        accel: Default::default(),
        gyro: Default::default(),
        r,
    };
    for i in 0..n {
        let t = i as f64 / fs;
        let (z, zdd) = (eval(heave, 0.0, t, 0), eval(heave, 0.0, t, 2));
        let (ph, phd, phdd) = (
            eval(roll.1, roll.0, t, 0),
            eval(roll.1, 0.0, t, 1),
            eval(roll.1, 0.0, t, 2),
        );
        let (th, thd, thdd) = (
            eval(pitch.1, pitch.0, t, 0),
            eval(pitch.1, 0.0, t, 1),
            eval(pitch.1, 0.0, t, 2),
        );
        let (sp, cp) = ph.sin_cos();
        let (st, ct) = th.sin_cos();
        // Zero yaw rate: p = φ̇, q = θ̇ cos φ, r = −θ̇ sin φ.
        let w = [phd, thd * cp, -thd * sp];
        let al = [
            phdd,
            thdd * cp - thd * phd * sp,
            -thdd * sp - thd * phd * cp,
        ];
        // Specific force at the reference point in body axes: Rᵀ (0, 0, z̈ + g).
        let fz = zdd + g;
        let f_ref = [-st * fz, ct * sp * fz, ct * cp * fz];
        let tang = cross(al, r);
        let cent = cross(w, cross(w, r));
        for k in 0..3 {
            tr.accel[k].push(f_ref[k] + tang[k] + cent[k] + bias[k] + noise * rng.normal());
            tr.gyro[k].push(w[k] + gbias[k] + 0.01 * noise * rng.normal());
        }
        tr.heave.push(z);
        tr.roll.push(ph);
        tr.pitch.push(th);
    }
    tr
}

fn run(tr: &Truth, opts: &MotionOptions) -> seakeep::motion::Motion {
    let input = ImuInput {
        fs_hz: tr.fs,
        accel: [&tr.accel[0], &tr.accel[1], &tr.accel[2]],
        gyro: [&tr.gyro[0], &tr.gyro[1], &tr.gyro[2]],
        accel_position_m: tr.r,
        measured_attitude: None,
        gnss: None,
        faults: &[],
    };
    reconstruct(&input, opts).unwrap()
}

/// RMS error relative to the truth's RMS about its mean, over the middle 80 %.
fn rel_rms(est: &[f64], truth: &[f64]) -> f64 {
    let n = truth.len();
    let mid = n / 10..n - n / 10;
    let m = truth[mid.clone()].iter().sum::<f64>() / mid.len() as f64;
    let e: f64 = mid.clone().map(|i| (est[i] - truth[i]).powi(2)).sum();
    let s: f64 = mid.map(|i| (truth[i] - m).powi(2)).sum();
    (e / s).sqrt()
}

fn peak(x: &[f64]) -> f64 {
    let n = x.len();
    x[n / 10..n - n / 10]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
}

fn hsb() -> Truth {
    let heave: Terms = vec![
        (0.7, 0.08, 0.0),
        (1.1, 0.10, 1.0),
        (1.9, 0.04, 2.0),
        (3.2, 0.01, 0.5),
    ];
    let roll: Terms = vec![(0.6, 0.12, 0.3), (1.3, 0.06, 1.2)];
    let pitch: Terms = vec![(0.9, 0.10, 2.2), (1.7, 0.04, 0.1)];
    simulate(200.0, 180.0, &heave, (0.03, &roll), (-0.02, &pitch), 0.05)
}

#[test]
fn default_method_meets_the_accuracy_targets_on_a_planing_boat() {
    let tr = hsb();
    let m = run(&tr, &MotionOptions::default());
    let (eh, er, ep) = (
        rel_rms(&m.heave.position_m, &tr.heave),
        rel_rms(&m.attitude.roll_rad, &tr.roll),
        rel_rms(&m.attitude.pitch_rad, &tr.pitch),
    );
    eprintln!("default: heave {eh:.4}, roll {er:.4}, pitch {ep:.4}");
    assert!(eh <= 0.05, "heave RMS error {eh}");
    assert!(er <= 0.03, "roll RMS error {er}");
    assert!(ep <= 0.03, "pitch RMS error {ep}");
    for (est, truth, name) in [
        (&m.heave.position_m, &tr.heave, "heave"),
        (&m.attitude.roll_rad, &tr.roll, "roll"),
        (&m.attitude.pitch_rad, &tr.pitch, "pitch"),
    ] {
        let (pe, pt) = (peak(est), peak(truth));
        assert!((pe - pt).abs() <= 0.05 * pt, "{name} peak {pe} vs {pt}");
    }
    // The world-vertical rotation matters: the plain f_z − g differs by the tilt coupling.
    assert!(
        m.info.plain_vs_world_rms_mps2 > 0.01,
        "{}",
        m.info.plain_vs_world_rms_mps2
    );
}

#[test]
fn auto_band_serves_the_planing_boat_too() {
    let tr = hsb();
    let opts = MotionOptions {
        band: Band::Auto,
        ..MotionOptions::default()
    };
    let m = run(&tr, &opts);
    let eh = rel_rms(&m.heave.position_m, &tr.heave);
    eprintln!("auto band {:?}: heave {eh:.4}", m.info.auto_band);
    assert!(
        eh <= 0.05,
        "heave RMS error {eh} with band {:?}",
        m.info.band_hz
    );
}

#[test]
fn the_papers_chain_is_worse_and_causal_worst() {
    let tr = hsb();
    let e = |heave| {
        let m = run(
            &tr,
            &MotionOptions {
                heave,
                ..MotionOptions::default()
            },
        );
        rel_rms(&m.heave.position_m, &tr.heave)
    };
    let (fft, zero, causal) = (
        e(HeaveMethod::Fft),
        e(HeaveMethod::Chain),
        e(HeaveMethod::ChainCausal),
    );
    eprintln!(
        "heave RMS error: fft {fft:.4}, chain zero-phase {zero:.4}, chain causal {causal:.4}"
    );
    assert!(
        zero > fft && causal > zero,
        "fft {fft}, chain {zero}, causal {causal}"
    );
    // The causal chain's phase lag makes it an unusable time history (error above 50 %).
    assert!(causal > 0.5, "{causal}");
}

#[test]
fn a_large_vessel_is_reconstructed_with_the_automatic_band() {
    let heave: Terms = vec![
        (0.05, 1.0, 0.0),
        (0.08, 0.8, 1.0),
        (0.11, 0.6, 2.0),
        (0.15, 0.3, 0.5),
    ];
    let roll: Terms = vec![(0.06, 0.08, 0.3), (0.1, 0.05, 1.2)];
    let pitch: Terms = vec![(0.09, 0.03, 2.2), (0.13, 0.02, 0.1)];
    let tr = simulate(10.0, 1800.0, &heave, (0.0, &roll), (0.01, &pitch), 0.01);
    let opts = MotionOptions {
        band: Band::Auto,
        ..MotionOptions::default()
    };
    let m = run(&tr, &opts);
    let (eh, er, ep) = (
        rel_rms(&m.heave.position_m, &tr.heave),
        rel_rms(&m.attitude.roll_rad, &tr.roll),
        rel_rms(&m.attitude.pitch_rad, &tr.pitch),
    );
    eprintln!(
        "ship: band {:?}, heave {eh:.4}, roll {er:.4}, pitch {ep:.4}",
        m.info.band_hz
    );
    assert!(peak(&tr.heave) > 2.0);
    assert!(
        eh <= 0.05,
        "heave RMS error {eh} with band {:?}",
        m.info.band_hz
    );
    assert!(er <= 0.03 && ep <= 0.03, "roll {er}, pitch {ep}");
}

#[test]
fn rates_and_accelerations_are_consistent_with_the_angles() {
    let tr = hsb();
    let m = run(&tr, &MotionOptions::default());
    let n = tr.roll.len();
    let dt = 1.0 / tr.fs;
    // Central differences of the reconstructed angle against the reconstructed rate.
    let d: Vec<f64> = (1..n - 1)
        .map(|i| (m.attitude.roll_rad[i + 1] - m.attitude.roll_rad[i - 1]) / (2.0 * dt))
        .collect();
    let e = rel_rms(&m.roll_rate_radps[1..n - 1], &d);
    assert!(e < 0.01, "roll rate vs derivative of roll: {e}");
    let dv: Vec<f64> = (1..n - 1)
        .map(|i| (m.heave.position_m[i + 1] - m.heave.position_m[i - 1]) / (2.0 * dt))
        .collect();
    let e = rel_rms(&m.heave.velocity_mps[1..n - 1], &dv);
    assert!(e < 0.01, "heave velocity vs derivative of heave: {e}");
}

#[test]
fn mismatched_and_empty_inputs_are_errors() {
    let a = vec![0.0; 1000];
    let b = vec![0.0; 999];
    let input = ImuInput {
        fs_hz: 100.0,
        accel: [&a, &a, &a],
        gyro: [&a, &b, &a],
        accel_position_m: [0.0; 3],
        measured_attitude: None,
        gnss: None,
        faults: &[],
    };
    let e = reconstruct(&input, &MotionOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("gyro_y") && e.contains("999"), "{e}");
    let nan = vec![f64::NAN; 1000];
    let input = ImuInput {
        gyro: [&a, &a, &nan],
        ..input
    };
    let e = reconstruct(&input, &MotionOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("gyro_z"), "{e}");
    let input = ImuInput {
        fs_hz: 0.0,
        gyro: [&a, &a, &a],
        ..input
    };
    assert!(reconstruct(&input, &MotionOptions::default()).is_err());
}
