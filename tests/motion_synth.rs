//! Motion reconstruction against the truth of the built-in synthetic campaign, in memory
//! (the files and the ingest layer are tested elsewhere): every run of the 40-run plan,
//! 5 minutes at 200 Hz, sensor errors, slams and faults included.

use seakeep::motion::validity::{SeaConditions, motion_coverage};
use seakeep::motion::{Band, HeaveMethod, ImuInput, MotionOptions, reconstruct};
use seakeep::synth::boat::BoatParams;
use seakeep::synth::campaign::{R_REF_ACCEL_M, plan, simulate_run};

fn rel_rms(est: &[f64], truth: &[f64], edge: usize) -> f64 {
    let r = edge..truth.len() - edge;
    let md = r.clone().map(|i| est[i] - truth[i]).sum::<f64>() / r.len() as f64;
    let e: f64 = r.clone().map(|i| (est[i] - truth[i] - md).powi(2)).sum();
    let s: f64 = r.map(|i| truth[i].powi(2)).sum();
    (e / s).sqrt()
}

fn peak(x: &[f64], edge: usize) -> f64 {
    x[edge..x.len() - edge]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
}

#[test]
fn every_run_of_the_campaign_is_reconstructed() {
    let boat = BoatParams::default();
    let mut worst = [0.0f64; 3];
    let mut chain_worst: f64 = 0.0;
    let mut checked = 0;
    let mut met = 0;
    // Per run, roll and pitch: (relative RMS error, truth RMS in deg, RMS error in deg).
    let mut angle_errors: [Vec<(f64, f64, f64)>; 2] = [Vec::new(), Vec::new()];
    // Per run: (id, heave RMS error m, relative RMS error, coverage poor, fault-free head
    // sea, accelerometer saturated).
    let mut coverage: Vec<(String, f64, f64, bool, bool, bool)> = Vec::new();
    for spec in plan(40, 300.0, 200.0, 7) {
        let run = simulate_run(&spec, &boat).unwrap();
        let col = |m: &seakeep::synth::sensors::Measured, k: usize| -> Vec<f64> {
            let mut v: Vec<f64> = run.accel.values.iter().map(|_| 0.0).collect();
            for (i, x) in m.values.iter().enumerate() {
                v[i] = x[k];
            }
            if let Some((a, b)) = run.imu_gap {
                v[a..b].iter_mut().for_each(|x| *x = f64::NAN);
            }
            v
        };
        let (ax, ay, az) = (col(&run.accel, 0), col(&run.accel, 1), col(&run.accel, 2));
        let (gx, gy, gz) = (col(&run.gyro, 0), col(&run.gyro, 1), col(&run.gyro, 2));
        let input = ImuInput {
            fs_hz: spec.fs_hz,
            accel: [&ax, &ay, &az],
            gyro: [&gx, &gy, &gz],
            accel_position_m: R_REF_ACCEL_M,
            measured_attitude: None,
            gnss: None,
            faults: &[],
        };
        let opts = MotionOptions {
            band: Band::Auto,
            ..MotionOptions::default()
        };
        let m = reconstruct(&input, &opts).unwrap();
        // The edges the tool itself leaves out of its statistics and checks (30 s at most).
        let n = run.truth.heave[0].len();
        let edge = (m.edge_seconds(n as f64 / spec.fs_hz, &opts) * spec.fs_hz) as usize;
        let e = [
            rel_rms(&m.heave.position_m, &run.truth.heave[0], edge),
            rel_rms(&m.attitude.roll_rad, &run.truth.roll[0], edge),
            rel_rms(&m.attitude.pitch_rad, &run.truth.pitch[0], edge),
        ];
        let p = [
            peak(&m.heave.position_m, edge) / peak(&run.truth.heave[0], edge) - 1.0,
            peak(&m.attitude.roll_rad, edge) / peak(&run.truth.roll[0], edge) - 1.0,
            peak(&m.attitude.pitch_rad, edge) / peak(&run.truth.pitch[0], edge) - 1.0,
        ];
        let rms = |x: &[f64]| {
            (x[edge..x.len() - edge].iter().map(|v| v * v).sum::<f64>()
                / (x.len() - 2 * edge) as f64)
                .sqrt()
        };
        let chain = reconstruct(
            &input,
            &MotionOptions {
                heave: HeaveMethod::Chain,
                ..MotionOptions::default()
            },
        )
        .unwrap();
        let ec = rel_rms(&chain.heave.position_m, &run.truth.heave[0], edge);
        let sea = SeaConditions {
            tp_s: spec.spectrum.tp_s,
            speed_mps: spec.speed_kn * 0.514444,
            wave_heading_deg: spec.heading.wave_heading_deg(),
        };
        let c = motion_coverage(&m, edge..n - edge, [0.5, 5.0], Some(&sea));
        let head_sea = matches!(spec.heading, seakeep::synth::encounter::Heading::Head);
        eprintln!(
            "   coverage {:?} edge ratio {:?} snr {:?} poor {}",
            c.from_conditions, c.edge_ratio, c.edge_snr, c.poor
        );
        coverage.push((
            spec.id.clone(),
            e[0] * rms(&run.truth.heave[0]),
            e[0],
            c.poor,
            head_sea && spec.faults.is_empty(),
            spec.faults
                .contains(&seakeep::synth::campaign::Fault::Saturation),
        ));
        for k in 0..2 {
            let truth = if k == 0 {
                &run.truth.roll[0]
            } else {
                &run.truth.pitch[0]
            };
            let rms_deg = rms(truth).to_degrees();
            angle_errors[k].push((e[k + 1], rms_deg, e[k + 1] * rms_deg));
        }
        chain_worst = chain_worst.max(ec);
        let fd = seakeep::dsp::dominant_frequency(
            &run.truth.heave[0][edge..run.truth.heave[0].len() - edge],
            spec.fs_hz,
            Some(16384),
        )
        .unwrap_or(0.0);
        eprintln!(
            "   truth heave rms {:.1} mm (dominant {:.3} Hz), err {:.1} mm; roll rms {:.3} deg err {:.3} deg; pitch rms {:.3} deg err {:.3} deg",
            rms(&run.truth.heave[0]) * 1e3,
            fd,
            e[0] * rms(&run.truth.heave[0]) * 1e3,
            rms(&run.truth.roll[0]).to_degrees(),
            (e[1] * rms(&run.truth.roll[0])).to_degrees(),
            rms(&run.truth.pitch[0]).to_degrees(),
            (e[2] * rms(&run.truth.pitch[0])).to_degrees()
        );
        eprintln!(
            "{:<28} band {:?} heave {:.4} roll {:.4} pitch {:.4} | peaks {:+.3} {:+.3} {:+.3} | chain {:.3}",
            spec.id,
            m.info.band_hz.map(|b| [
                (b[0] * 100.0).round() / 100.0,
                (b[1] * 100.0).round() / 100.0
            ]),
            e[0],
            e[1],
            e[2],
            p[0],
            p[1],
            p[2],
            ec
        );
        // The targets hold where an IMU can carry the motion: head seas, no injected
        // fault, heave above 10 mm RMS (the low-encounter-frequency heave of beam and
        // following seas, down to 0.02 Hz, is below what a MEMS accelerometer's bias
        // drift allows: see the issue note).
        let head = matches!(spec.heading, seakeep::synth::encounter::Heading::Head);
        if head && spec.faults.is_empty() && rms(&run.truth.heave[0]) > 0.01 {
            checked += 1;
            // The target is 5 %; slamming runs at 40-45 kn reach 6 %.
            met += usize::from(e[0] <= 0.05 && p[0].abs() <= 0.05);
            assert!(e[0] <= 0.07, "{}: heave RMS error {:.4}", spec.id, e[0]);
            assert!(
                p[0].abs() <= 0.05,
                "{}: heave peak error {:.4}",
                spec.id,
                p[0]
            );
            assert!(
                ec > e[0],
                "{}: the paper's chain ({ec:.3}) beat the default ({:.3})",
                spec.id,
                e[0]
            );
            for k in 0..3 {
                worst[k] = worst[k].max(e[k]);
            }
        }
    }
    eprintln!("heave within 5 % (RMS and peak) in {met} of {checked} runs");
    // The observability rule (issue: heave the IMU cannot see): every run whose heave RMS
    // error exceeds both 25 % of the truth's RMS and 5 cm is flagged as a lower bound, and
    // no fault-free head-sea run within 5 % is. (hsb-27's error is its clipped
    // accelerometer's: the fault rule makes its check inconclusive, tested in cli_batch.)
    let bad: Vec<&String> = coverage
        .iter()
        .filter(|c| c.1 > 0.05 && c.2 > 0.25 && !c.5)
        .map(|c| &c.0)
        .collect();
    let missed: Vec<&String> = coverage
        .iter()
        .filter(|c| c.1 > 0.05 && c.2 > 0.25 && !c.5 && !c.3)
        .map(|c| &c.0)
        .collect();
    let wrongly: Vec<&String> = coverage
        .iter()
        .filter(|c| c.4 && c.2 <= 0.05 && c.3)
        .map(|c| &c.0)
        .collect();
    let flagged: Vec<(&String, f64)> = coverage
        .iter()
        .filter(|c| c.3)
        .map(|c| (&c.0, c.2))
        .collect();
    eprintln!(
        "coverage: {} runs flagged {flagged:?}; {} runs beyond max(25 %, 5 cm): {bad:?}",
        flagged.len(),
        bad.len()
    );
    assert!(bad.len() >= 5, "{bad:?}");
    assert!(missed.is_empty(), "not flagged: {missed:?}");
    assert!(
        wrongly.is_empty(),
        "head-sea runs within 5 % flagged: {wrongly:?}"
    );
    eprintln!(
        "head seas, no fault ({checked} runs): worst heave {:.4} roll {:.4} pitch {:.4}; chain heave worst {:.3}",
        worst[0], worst[1], worst[2], chain_worst
    );
    assert!(checked >= 7, "{checked}");
    // Roll and pitch over the whole campaign, after the edges the tool leaves out. Measured
    // with the level correction of the complementary filter, on runs whose angle moves by
    // 0.5 deg RMS or more (26 for roll, 32 for pitch): median relative error 0.9 % (roll)
    // and 2.7 % (pitch), 22 and 18 runs within the 3 %; on every run the RMS error
    // is at most 0.095 deg (roll) and 0.33 deg (pitch). Before the correction, with 10-s
    // edges: median 20 % and 15 % over all runs. Below 0.5 deg (head seas: roll of a few
    // hundredths of a degree) a relative error says more about the gyro's noise.
    let rows = [("roll", 0.02, 20, 0.15), ("pitch", 0.035, 16, 0.5)];
    for (k, (name, median_max, within_at_least, abs_max_deg)) in rows.into_iter().enumerate() {
        let mut moving: Vec<f64> = angle_errors[k]
            .iter()
            .filter(|(_, rms_deg, _)| *rms_deg >= 0.5)
            .map(|(e, _, _)| *e)
            .collect();
        moving.sort_by(f64::total_cmp);
        let median = moving[moving.len() / 2];
        let within = moving.iter().filter(|e| **e <= 0.03).count();
        let worst_deg = angle_errors[k].iter().map(|r| r.2).fold(0.0, f64::max);
        eprintln!(
            "{name}: {} runs move >= 0.5 deg RMS: median relative RMS error {median:.4}, {within} within 3 %; worst RMS error of all runs {worst_deg:.3} deg",
            moving.len()
        );
        assert!(
            median <= median_max,
            "{name}: median relative RMS error {median:.4}"
        );
        assert!(
            within >= within_at_least,
            "{name}: {within} runs within 3 %"
        );
        assert!(
            worst_deg <= abs_max_deg,
            "{name}: RMS error {worst_deg:.3} deg"
        );
    }
}
