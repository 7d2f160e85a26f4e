//! Properties of the DSP layer that hold for any input, and analytic checks of the
//! integrators.

use std::f64::consts::PI;

use proptest::prelude::*;
use seakeep::dsp::design::{BandType, Family, IirSpec, butter, cheby1};
use seakeep::dsp::integrate::{FftIntegrator, Phase, cumulative_trapezoid, integrate_chain};
use seakeep::dsp::response::sos_response;
use seakeep::dsp::sos::{SosFilter, sosfilt, sosfiltfilt};
use seakeep::dsp::spectral::dominant_frequency;

fn families() -> impl Strategy<Value = Family> {
    prop_oneof![
        Just(Family::Butter),
        (0.1f64..3.0).prop_map(|ripple_db| Family::Cheby1 { ripple_db }),
        (20.0f64..80.0).prop_map(|stopband_db| Family::Cheby2 { stopband_db }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Streaming a signal through in random chunk sizes gives the one-pass result bit for bit.
    #[test]
    fn streaming_in_chunks_equals_one_pass(
        family in families(),
        order in 1usize..8,
        f in 1.0f64..40.0,
        chunks in prop::collection::vec(1usize..400, 1..20),
        seed in 0u64..1000,
    ) {
        let sos = IirSpec::new(family, order, BandType::Lowpass, &[f]).digital_sos(100.0).unwrap();
        let n: usize = chunks.iter().sum();
        let x: Vec<f64> = (0..n).map(|i| ((i as u64 * 2654435761 + seed) % 1000) as f64 / 500.0 - 1.0).collect();
        let one = sosfilt(&sos, &x).unwrap();
        let mut y = x.clone();
        let mut filter = SosFilter::new(&sos);
        let mut at = 0;
        for c in chunks {
            filter.process(&mut y[at..at + c]);
            at += c;
        }
        prop_assert_eq!(y, one);
    }

    /// A zero-phase filter leaves a pass-band sine in phase: its output peaks where the
    /// input does, with the squared pass-band gain.
    #[test]
    fn zero_phase_has_no_lag(f_sig in 0.8f64..3.0, order in 1usize..5) {
        let fs = 200.0;
        let sos = butter(order, &[0.2, 20.0], BandType::Bandpass, fs).unwrap();
        let n = 8000;
        let x: Vec<f64> = (0..n).map(|i| (2.0 * PI * f_sig * i as f64 / fs).sin()).collect();
        let y = sosfiltfilt(&sos, &x).unwrap();
        let g = sos_response(&sos, &[f_sig], fs)[0].h.norm().powi(2);
        // Least-squares fit y ≈ a sin + b cos over the middle: atan2(b, a) is the phase.
        let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, yi) in y.iter().enumerate().take(3 * n / 4).skip(n / 4) {
            let (s, c) = (2.0 * PI * f_sig * i as f64 / fs).sin_cos();
            ss += s * s;
            sc += s * c;
            cc += c * c;
            ys += yi * s;
            yc += yi * c;
        }
        let det = ss * cc - sc * sc;
        let a = (ys * cc - yc * sc) / det;
        let b = (yc * ss - ys * sc) / det;
        let phase = b.atan2(a);
        prop_assert!(phase.abs() < 1e-4, "phase {} rad", phase);
        let amp = (a * a + b * b).sqrt();
        prop_assert!((amp - g).abs() < 1e-4, "amplitude {} vs |H|² {}", amp, g);
    }
}

#[test]
fn trapezoid_is_exact_on_linear_and_second_order_on_quadratics() {
    // Linear: exact.
    let dt = 0.01;
    let y: Vec<f64> = (0..1001).map(|i| 3.0 - 2.0 * i as f64 * dt).collect();
    let x = cumulative_trapezoid(&y, dt);
    for (i, v) in x.iter().enumerate() {
        let t = i as f64 * dt;
        assert!((v - (3.0 * t - t * t)).abs() < 1e-12);
    }
    // Quadratic: the error is dt² T / 6 · y'' / 2 ... so halving dt quarters it.
    let err = |dt: f64| {
        let n = (1.0 / dt).round() as usize;
        let y: Vec<f64> = (0..=n).map(|i| (i as f64 * dt).powi(2)).collect();
        (cumulative_trapezoid(&y, dt)[n] - 1.0 / 3.0).abs()
    };
    let (e1, e2) = (err(0.01), err(0.005));
    assert!((e1 / e2 - 4.0).abs() < 1e-6, "error ratio {}", e1 / e2);
    assert!((e1 - 0.01f64.powi(2) / 6.0).abs() < 1e-12, "error {e1}");
}

#[test]
fn trapezoid_integrates_a_sine_to_second_order() {
    let f = 1.0;
    let err = |fs: f64| {
        let n = (10.0 * fs) as usize;
        let dt = 1.0 / fs;
        let y: Vec<f64> = (0..=n)
            .map(|i| (2.0 * PI * f * i as f64 * dt).cos())
            .collect();
        let x = cumulative_trapezoid(&y, dt);
        x.iter()
            .enumerate()
            .map(|(i, v)| (v - (2.0 * PI * f * i as f64 * dt).sin() / (2.0 * PI * f)).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (err(100.0), err(200.0));
    assert!((e1 / e2 - 4.0).abs() < 0.05, "error ratio {}", e1 / e2);
}

/// A displacement made of sines inside the band, its analytic acceleration, and what
/// the frequency-domain double integrator makes of it.
#[test]
fn fft_integrator_recovers_band_limited_displacement_within_1_percent() {
    let fs = 200.0;
    let n = 60_000;
    let comps = [(0.8, 0.10, 0.3), (1.7, 0.05, 1.1), (3.1, 0.02, 2.0)];
    let t = |i: usize| i as f64 / fs;
    let disp: Vec<f64> = (0..n)
        .map(|i| {
            comps
                .iter()
                .map(|(f, a, p)| a * (2.0 * PI * f * t(i) + p).sin())
                .sum()
        })
        .collect();
    let accel: Vec<f64> = (0..n)
        .map(|i| {
            comps
                .iter()
                .map(|(f, a, p)| -a * (2.0 * PI * f).powi(2) * (2.0 * PI * f * t(i) + p).sin())
                .sum()
        })
        .collect();
    let x = FftIntegrator::new([0.5, 5.0])
        .integrate(&accel, fs, 2)
        .unwrap();
    let edge = n / 20;
    let (mut e2, mut r2) = (0.0, 0.0);
    for i in edge..n - edge {
        e2 += (x[i] - disp[i]).powi(2);
        r2 += disp[i].powi(2);
    }
    let rel = (e2 / r2).sqrt();
    assert!(rel < 0.01, "relative RMS error {rel}");
}

#[test]
fn fft_integrator_velocity_of_a_sine() {
    let fs = 100.0;
    let n = 20_000;
    let f = 1.25;
    let a: Vec<f64> = (0..n)
        .map(|i| (2.0 * PI * f * i as f64 / fs).cos())
        .collect();
    let v = FftIntegrator::new([0.5, 5.0]).integrate(&a, fs, 1).unwrap();
    for (i, vi) in v.iter().enumerate().take(9 * n / 10).skip(n / 10) {
        let want = (2.0 * PI * f * i as f64 / fs).sin() / (2.0 * PI * f);
        assert!((vi - want).abs() < 0.01 / (2.0 * PI * f), "sample {i}");
    }
}

/// The paper's chain on a clean in-band heave: zero-phase recovers amplitude and phase
/// closely; causal lags, as the paper's real-time blocks do.
#[test]
fn paper_chain_recovers_an_in_band_heave() {
    let fs = 200.0;
    let f = 1.5;
    let amp = 0.2;
    let n = 40_000;
    let w = 2.0 * PI * f;
    let accel: Vec<f64> = (0..n)
        .map(|i| -amp * w * w * (w * i as f64 / fs).sin())
        .collect();
    let hp = cheby1(2, 0.5, &[0.5], BandType::Highpass, fs).unwrap();
    let lp = cheby1(2, 0.5, &[5.0], BandType::Lowpass, fs).unwrap();
    let out = integrate_chain(&accel, fs, &[hp.clone(), lp], &hp, 2, Phase::ZeroPhase).unwrap();
    let x = &out[2];
    let mid = n / 4..3 * n / 4;
    let peak = x[mid.clone()].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // In-band gains: |H|² of HP and LP at 1.5 Hz, and of the two drift high-passes.
    let g = |s: &seakeep::dsp::Sos| sos_response(s, &[f], fs)[0].h.norm().powi(2);
    let hp_g = g(&hp);
    let expected = amp * hp_g.powi(3) * g(&cheby1(2, 0.5, &[5.0], BandType::Lowpass, fs).unwrap());
    assert!(
        (peak - expected).abs() < 0.01 * expected,
        "peak {peak} vs {expected}"
    );
    let f_dom = dominant_frequency(x, fs, Some(4096)).unwrap();
    assert!((f_dom - f).abs() < 0.02, "{f_dom}");
}
