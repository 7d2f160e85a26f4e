//! The block kernel against the direct form and against an exact reference (the direct
//! form in double-double arithmetic, ~106 bits), on the golden designs.

use super::*;
use crate::dsp::design::{BandType, butter, cheby1};
use crate::dsp::sos::{Sos, run, run_backward};

/// Every golden digital design's sections (`tests/golden/dsp_designs.json`), named.
fn golden_designs() -> Vec<(String, Vec<[f64; 6]>)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/dsp_designs.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["digital"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            let rows = d["sos"]
                .as_array()
                .unwrap()
                .iter()
                .map(|r| {
                    let r: Vec<f64> = r
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|c| c.as_f64().unwrap())
                        .collect();
                    r.try_into().unwrap()
                })
                .collect();
            let sos = Sos::try_new(rows).unwrap();
            (
                d["name"].as_str().unwrap().to_owned(),
                sos.sections().to_vec(),
            )
        })
        .collect()
}

/// The golden test signal (`tests/golden/signal_x.f64`): noise and tones.
fn golden_signal() -> Vec<f64> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/signal_x.f64");
    std::fs::read(path)
        .unwrap()
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

/// The direct form in double-double: the exact filter of the f64 coefficients, to ~1e-30.
fn reference(sos: &[[f64; 6]], x: &[f64]) -> Vec<f64> {
    let mut z = vec![[Dd::ZERO; 2]; sos.len()];
    x.iter()
        .map(|&v| {
            let mut u = Dd(v, 0.0);
            for (c, z) in sos.iter().zip(z.iter_mut()) {
                let y = u.mul(c[0]).add(z[0]);
                z[0] = u.mul(c[1]).add(y.mul(-c[4])).add(z[1]);
                z[1] = u.mul(c[2]).add(y.mul(-c[5]));
                u = y;
            }
            u.0
        })
        .collect()
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn max_err(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn block_filter(b: &BlockSos, n_sections: usize, x: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    b.process(
        &mut BlockState::new(&vec![[0.0; 2]; n_sections]),
        &mut Forward(&mut y),
    );
    y
}

/// Block error against the exact filter, and the direct form's, both of the exact
/// output's RMS, on `x`.
fn errors(b: &BlockSos, sos: &[[f64; 6]], x: &[f64]) -> (f64, f64) {
    let want = reference(sos, x);
    let r = rms(&want);
    let mut direct = x.to_vec();
    run(sos, &mut vec![[0.0; 2]; sos.len()], &mut direct);
    let block = block_filter(b, sos.len(), x);
    (max_err(&block, &want) / r, max_err(&direct, &want) / r)
}

/// The golden signal repeated to `n` samples.
fn golden_repeated(n: usize) -> Vec<f64> {
    golden_signal().iter().cycle().take(n).copied().collect()
}

/// How much worse than the direct form the block form may be, and a floor for designs
/// whose direct-form error happens to be a few ulps.
const RATIO: f64 = 4.0;
const FLOOR: f64 = 1e-15;

#[test]
fn block_form_is_as_accurate_as_the_direct_form_on_every_golden_design() {
    let x: Vec<f64> = golden_repeated(40_000);
    let (mut worst_ratio, mut worst_diff) = (0.0f64, 0.0f64);
    for (name, sos) in golden_designs() {
        assert!(BlockSos::accurate(&sos), "{name}: block form declined");
        assert_eq!(
            BlockSos::new(&sos).is_some(),
            FASTER.contains(&sos.len()),
            "{name}"
        );
        let (eb, ed) = errors(&BlockSos::build(&sos), &sos, &x);
        assert!(
            eb <= RATIO * ed + FLOOR,
            "{name}: block error {eb:e}, direct {ed:e} of RMS"
        );
        worst_ratio = worst_ratio.max(eb / ed);
        // Block against direct: within the sum of both errors, at most 1e-10 of RMS.
        worst_diff = worst_diff.max(eb + ed);
    }
    assert!(
        worst_diff < 1e-10,
        "block and direct differ by up to {worst_diff:e} of RMS"
    );
    eprintln!(
        "worst block/direct error ratio {worst_ratio:.2}, worst |block − direct| ≤ {worst_diff:e}"
    );
}

/// The portable kernel (separate multiply and add: twice the roundings) is nearly as
/// accurate.
#[test]
fn portable_kernel_is_nearly_as_accurate() {
    let x: Vec<f64> = golden_repeated(40_000);
    for (name, sos) in golden_designs().into_iter().step_by(3) {
        let mut b = BlockSos::build(&sos);
        b.isa = Isa::Portable;
        let (eb, ed) = errors(&b, &sos, &x);
        assert!(
            eb <= 1.5 * RATIO * ed + FLOOR,
            "{name}: block error {eb:e}, direct {ed:e} of RMS"
        );
    }
}

fn lowpass(order: usize, f: f64, fs: f64) -> Vec<[f64; 6]> {
    butter(order, &[f], BandType::Lowpass, fs)
        .unwrap()
        .sections()
        .to_vec()
}

/// A resonator `1 / (1 − 2r cos w z⁻¹ + r² z⁻²)`.
fn resonator(r: f64, w: f64) -> [f64; 6] {
    [1.0, 0.0, 0.0, 1.0, -2.0 * r * w.cos(), r * r]
}

/// Designs beyond the golden ones in order, narrowness and cutoff, up to the pole-radius
/// bound: the block form is kept and stays as accurate.
#[test]
fn block_form_holds_up_to_the_pole_radius_bound() {
    let x: Vec<f64> = golden_repeated(100_000);
    let cases = [
        ("butter lp 8 0.1 Hz fs 1 kHz", lowpass(8, 0.1, 1000.0)),
        ("butter lp 8 1 Hz fs 1 kHz", lowpass(8, 1.0, 1000.0)),
        (
            "butter hp 8 0.1 Hz fs 1 kHz",
            butter(8, &[0.1], BandType::Highpass, 1000.0)
                .unwrap()
                .sections()
                .to_vec(),
        ),
        (
            "butter bp 4 0.5–1 Hz fs 1 kHz",
            butter(4, &[0.5, 1.0], BandType::Bandpass, 1000.0)
                .unwrap()
                .sections()
                .to_vec(),
        ),
        (
            "cheby1 lp 8 1 Hz fs 1 kHz",
            cheby1(8, 1.0, &[1.0], BandType::Lowpass, 1000.0)
                .unwrap()
                .sections()
                .to_vec(),
        ),
        (
            "butter hp 8 490 Hz fs 1 kHz",
            butter(8, &[490.0], BandType::Highpass, 1000.0)
                .unwrap()
                .sections()
                .to_vec(),
        ),
        ("four equal resonators", vec![resonator(0.999, 0.05); 4]),
        ("resonator near z = −1", vec![resonator(0.9998, 3.1)]),
    ];
    for (name, sos) in cases {
        assert!(BlockSos::accurate(&sos), "{name}: block form declined");
        let (eb, ed) = errors(&BlockSos::build(&sos), &sos, &x);
        let r = sos
            .iter()
            .map(|c| pole_radius(c[4], c[5]))
            .fold(0.0, f64::max);
        eprintln!("{name}: 1-r {:.2e} ratio {:.2}", 1.0 - r, eb / ed);
        assert!(
            eb <= RATIO * ed + FLOOR,
            "{name}: block error {eb:e}, direct {ed:e} of RMS"
        );
    }
}

/// Past the bound the block form falls behind the direct form (so it is declined);
/// unstable sections, and section counts where it is slower, keep the direct form too.
#[test]
fn the_direct_form_is_kept_where_the_block_form_would_be_worse() {
    let sos = lowpass(4, 0.01, 1000.0);
    let r = sos
        .iter()
        .map(|c| pole_radius(c[4], c[5]))
        .fold(0.0, f64::max);
    assert!(r > MAX_POLE_RADIUS && r < 1.0 - 2e-5, "pole radius {r}");
    assert!(!BlockSos::accurate(&sos) && BlockSos::new(&sos).is_none());
    let x: Vec<f64> = golden_repeated(100_000);
    let (eb, ed) = errors(&BlockSos::build(&sos), &sos, &x);
    assert!(
        eb > RATIO * ed,
        "block error {eb:e}, direct {ed:e}: the bound could be relaxed"
    );

    let (inside, outside) = (MAX_POLE_RADIUS - 1e-7, MAX_POLE_RADIUS + 1e-7);
    assert!(BlockSos::new(&[resonator(inside, 0.01), resonator(0.5, 1.0)]).is_some());
    assert!(BlockSos::new(&[resonator(outside, 0.01), resonator(0.5, 1.0)]).is_none());
    assert!(BlockSos::new(&[resonator(1.001, 0.3), resonator(0.5, 1.0)]).is_none());
    // Section counts where the direct form is faster (order N: N / 2 sections).
    for (order, blocked) in [(2, false), (4, true), (8, true), (10, false)] {
        let sos = lowpass(order, 10.0, 100.0);
        assert_eq!(
            BlockSos::new(&sos).is_some(),
            blocked,
            "{} sections",
            sos.len()
        );
    }
}

/// A stream cut anywhere, including inside blocks and around the K-block groups, gives
/// the one-pass result bit for bit; so does the backward pass against the forward pass
/// of the reversed signal.
#[test]
fn chunked_and_reversed_runs_are_exact() {
    let x: Vec<f64> = golden_signal()[..3000].to_vec();
    let cuts = [1, 15, 16, 17, 3, 63, 64, 65, 128, 1, 1, 200, 31, 33, 500, 7];
    for order in [1, 3, 5, 8, 11, 16] {
        let sos = lowpass(order, 7.0, 100.0);
        let b = BlockSos::build(&sos);
        let zi = vec![[0.1, -0.2]; sos.len()];
        let mut one = x.clone();
        b.process(&mut BlockState::new(&zi), &mut Forward(&mut one));
        let mut chunked = x.clone();
        let mut st = BlockState::new(&zi);
        let mut at = 0;
        for c in cuts.iter().cycle() {
            let end = (at + c).min(x.len());
            b.process(&mut st, &mut Forward(&mut chunked[at..end]));
            at = end;
            if at == x.len() {
                break;
            }
        }
        assert!(one == chunked, "order {order}: chunked differs");
        let mut back = x.clone();
        back.reverse();
        b.process(&mut BlockState::new(&zi), &mut Backward(&mut back));
        back.reverse();
        assert!(one == back, "order {order}: backward differs");
        // And against the direct form, to rounding.
        let mut direct = x.clone();
        run(&sos, &mut zi.clone(), &mut direct);
        let e = max_err(&one, &direct) / rms(&direct);
        assert!(
            e < 1e-13,
            "order {order}: {e:e} of RMS from the direct form"
        );
        let mut direct_back = x.clone();
        run_backward(&sos, &mut zi.clone(), &mut direct_back);
        let e = max_err(&direct_back, &back) / rms(&direct);
        assert!(e > 0.0, "the backward pass is not the forward pass");
    }
}
