//! Statistical acceptance tests of the synthetic sea, encounter, boat and sensors
//! (issue 5): spectra against their formulas, measured with the dsp layer's Welch PSD
//! (itself checked against scipy), and sensor error processes against their models.

use std::f64::consts::PI;

use seakeep::dsp::spectral::{dominant_frequency, welch};
use seakeep::synth::boat::{BoatParams, SeaConditions, synthesise_motion};
use seakeep::synth::campaign::{RunSpec, plan};
use seakeep::synth::run::simulate_run;
use seakeep::synth::sea::{Spectrum, SpectrumKind, elevation_fixed};
use seakeep::synth::seeded_rng;
use seakeep::synth::sensors::{Triad, TriadModel};

const G: f64 = 9.80665;

fn jonswap(hs_m: f64, tp_s: f64) -> Spectrum {
    Spectrum {
        kind: SpectrumKind::Jonswap { gamma: 3.3 },
        hs_m,
        tp_s,
    }
}

/// Hs = 4 √m0 and Tp = 1 / (peak frequency) of a fixed-point wave record, from its
/// Welch spectrum.
fn hs_tp_of_record(sea: &Spectrum, seed: u64) -> (f64, f64) {
    let (duration_s, fs_hz) = (2048.0, 4.0);
    let comps = sea
        .realise(duration_s, None, &mut seeded_rng(seed, 0, 0))
        .unwrap();
    let eta = elevation_fixed(&comps, fs_hz, (duration_s * fs_hz) as usize);
    let psd = welch(&eta, fs_hz, Some(1024)).unwrap();
    let m0 = psd.band_power(0.0, fs_hz / 2.0);
    let fp = dominant_frequency(&eta, fs_hz, Some(1024)).unwrap();
    (4.0 * m0.sqrt(), 1.0 / fp)
}

#[test]
fn wave_record_gives_requested_hs_within_5pc_and_tp_within_10pc() {
    for (sea, seed) in [
        (jonswap(1.2, 5.0), 1),
        (jonswap(0.35, 3.0), 2),
        (
            Spectrum {
                kind: SpectrumKind::PiersonMoskowitz,
                hs_m: 2.6,
                tp_s: 6.8,
            },
            3,
        ),
    ] {
        let (hs, tp) = hs_tp_of_record(&sea, seed);
        assert!(
            (hs / sea.hs_m - 1.0).abs() < 0.05,
            "{sea:?}: Hs {hs} m from the record"
        );
        assert!(
            (tp / sea.tp_s - 1.0).abs() < 0.10,
            "{sea:?}: Tp {tp} s from the record"
        );
    }
}

#[test]
fn jonswap_density_integrates_to_hs_squared_over_16() {
    // m0 = Hs²/16 within the ±2 % of the A_γ approximation (DNV-RP-C205 §3.5.5)
    let sea = jonswap(1.0, 5.0);
    let df = 1e-4;
    let m0: f64 = (1..100_000)
        .map(|k| sea.density_hz(k as f64 * df) * df)
        .sum();
    assert!((m0 * 16.0 - 1.0).abs() < 0.02, "m0 = {m0}");
}

/// The encountered peak the formula predicts: the argmax over ω of the encountered
/// density `S(ω) / |dωe/dω|` at `ωe = ω - ω² U cos μ / g`, in Hz.
fn predicted_encounter_peak_hz(sea: &Spectrum, u_m_s: f64, mu_rad: f64) -> f64 {
    let (mut best, mut best_fe) = (0.0, 0.0);
    for k in 1..20_000 {
        let w = k as f64 * 1e-4 * 2.0 * PI;
        let dwe = 1.0 - 2.0 * w * u_m_s * mu_rad.cos() / G;
        let we = w - w * w * u_m_s * mu_rad.cos() / G;
        let d = sea.density_rad(w) / dwe.abs();
        if d > best {
            (best, best_fe) = (d, we.abs() / (2.0 * PI));
        }
    }
    best_fe
}

#[test]
fn encounter_shift_moves_the_spectral_peak_where_the_formula_says() {
    let sea = jonswap(1.0, 6.0);
    let (duration_s, fs_hz) = (1600.0, 20.0);
    let comps = sea
        .realise(duration_s, None, &mut seeded_rng(11, 0, 0))
        .unwrap();
    for (speed_kn, mu_deg) in [(20.0, 180.0), (35.0, 135.0), (20.0, 90.0), (0.0, 180.0)] {
        let cond = SeaConditions {
            spectrum: sea,
            spreading_n: None,
            speed_kn,
            wave_heading_deg: mu_deg,
        };
        let motion = synthesise_motion(
            &BoatParams::default(),
            &cond,
            &comps,
            duration_s,
            fs_hz,
            &mut seeded_rng(11, 0, 1),
        )
        .unwrap();
        let fe = dominant_frequency(&motion.wave_m, fs_hz, Some(4096)).unwrap();
        let u = speed_kn * 0.514444;
        let want = predicted_encounter_peak_hz(&sea, u, f64::to_radians(mu_deg));
        assert!(
            (fe / want - 1.0).abs() < 0.05,
            "{speed_kn} kn, μ {mu_deg}°: peak {fe} Hz, formula {want} Hz"
        );
        if speed_kn > 0.0 && mu_deg > 90.0 {
            // the shift is real: well above the fixed-point peak 1/Tp
            assert!(fe > 1.3 / sea.tp_s, "{fe} Hz");
        }
    }
}

#[test]
fn sensor_white_noise_psd_matches_the_stated_density_within_10pc() {
    let fs_hz = 200.0;
    let n = 1 << 16;
    for (model, name) in [
        (TriadModel::mems_accelerometer(16.0), "accelerometer"),
        (TriadModel::mems_gyro(), "gyro"),
    ] {
        let noise_only = TriadModel {
            noise_density: model.noise_density,
            ..TriadModel::ideal()
        };
        let mut rng = seeded_rng(5, 0, 0);
        let sensor = Triad::new(noise_only, &mut rng);
        let out = sensor.measure(&vec![[0.0; 3]; n], fs_hz, &mut rng);
        for axis in 0..3 {
            let x: Vec<f64> = out.values.iter().map(|v| v[axis]).collect();
            let psd = welch(&x, fs_hz, Some(1024)).unwrap();
            let band: Vec<f64> = psd
                .freq_hz
                .iter()
                .zip(&psd.psd)
                .filter(|(f, _)| **f > 1.0 && **f < 95.0)
                .map(|(_, p)| *p)
                .collect();
            let mean = band.iter().sum::<f64>() / band.len() as f64;
            let want = model.noise_density.powi(2);
            assert!(
                (mean / want - 1.0).abs() < 0.10,
                "{name} axis {axis}: PSD {mean:e}, density² {want:e}"
            );
        }
    }
}

#[test]
fn accelerometer_at_rest_reads_g() {
    // calm water, boat stopped: the whole chain (sea, boat, kinematics, sensor)
    let mut spec: RunSpec = plan(1, 60.0, 200.0, 3).remove(0);
    spec.spectrum.hs_m = 0.0;
    spec.speed_kn = 0.0;
    let run = simulate_run(&spec, &BoatParams::default()).unwrap();
    let n = run.accel.values.len() as f64;
    let mean = [0, 1, 2].map(|i| run.accel.values.iter().map(|v| v[i]).sum::<f64>() / n);
    // the ideal reading [0, 0, g] through this sensor's gain and turn-on bias, plus its
    // mean drift; what is left is white noise averaged over n samples
    let s = &run.accel_sensor;
    let sigma_mean = s.model.noise_density * (0.5 * 200.0f64).sqrt() / n.sqrt();
    for i in 0..3 {
        let drift = run.accel.drift.iter().map(|d| d[i]).sum::<f64>() / n;
        let want = s.gain[i][2] * G + s.bias[i] + drift;
        assert!(
            (mean[i] - want).abs() < 5.0 * sigma_mean + s.model.lsb,
            "axis {i}: mean {} want {want}",
            mean[i]
        );
    }
    // and within the datasheet's errors of +g on z, 0 on x and y
    assert!((mean[2] - G).abs() < 0.1, "z reads {}", mean[2]);
    assert!(mean[0].abs() < 0.1 && mean[1].abs() < 0.1, "{mean:?}");
}

#[test]
fn bias_random_walk_grows_like_sqrt_t() {
    let fs_hz = 100.0;
    let k = TriadModel::mems_gyro().random_walk;
    let model = TriadModel {
        random_walk: k,
        ..TriadModel::ideal()
    };
    let (sensors, n) = (300usize, 10_000usize);
    let (i25, i100) = (2_500 - 1, n - 1);
    let (mut v25, mut v100) = (0.0, 0.0);
    for s in 0..sensors {
        let mut rng = seeded_rng(9, s as u64, 0);
        let out = Triad::new(model, &mut rng).measure(&vec![[0.0; 3]; n], fs_hz, &mut rng);
        for axis in 0..3 {
            v25 += out.values[i25][axis].powi(2);
            v100 += out.values[i100][axis].powi(2);
        }
    }
    let m = (3 * sensors) as f64;
    let (s25, s100) = ((v25 / m).sqrt(), (v100 / m).sqrt());
    // the walk starts at 0 and takes one step per sample after the first
    let t = |i: usize| i as f64 / fs_hz;
    assert!(
        (s25 / (k * t(i25).sqrt()) - 1.0).abs() < 0.1,
        "σ(25 s) = {s25}"
    );
    assert!(
        (s100 / (k * t(i100).sqrt()) - 1.0).abs() < 0.1,
        "σ(100 s) = {s100}"
    );
    // √t: four times the time, twice the spread
    assert!((s100 / s25 / 2.0 - 1.0).abs() < 0.1, "ratio {}", s100 / s25);
}

#[test]
fn paper_like_runs_have_most_heave_energy_in_half_to_five_hz() {
    let fs_hz = 100.0;
    let specs: Vec<RunSpec> = plan(40, 120.0, fs_hz, 7)
        .into_iter()
        .filter(RunSpec::is_paper_like)
        .collect();
    assert!(specs.len() >= 4, "{} paper-like runs", specs.len());
    for spec in &specs {
        let run = simulate_run(spec, &BoatParams::default()).unwrap();
        let psd = welch(&run.truth.heave[0], fs_hz, Some(2048)).unwrap();
        let total = psd.band_power(0.0, fs_hz / 2.0);
        let band = psd.band_power(0.5, 5.0);
        assert!(
            band / total >= 0.8,
            "{}: {:.1} % of the heave variance in 0.5–5 Hz",
            spec.id,
            100.0 * band / total
        );
    }
}
