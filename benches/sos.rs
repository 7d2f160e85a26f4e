//! Causal and zero-phase SOS filtering throughput on a 10-million-sample signal.
//! Criterion reports time per iteration and elements/s; ns per sample per section is
//! time / (10⁷ · sections). `benches/scipy_sos.py` runs scipy beside it for the ratio.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use seakeep::dsp::design::{BandType, cheby1};
use seakeep::dsp::sos::{SosFilter, sosfiltfilt};

const N: usize = 10_000_000;

fn signal() -> Vec<f64> {
    // A deterministic mix of tones and a pseudo-random term (no RNG crate needed).
    (0..N)
        .map(|i| {
            let t = i as f64 / 200.0;
            (2.0 * std::f64::consts::PI * 1.3 * t).sin()
                + 0.1
                    * (((i as u64).wrapping_mul(6364136223846793005) >> 40) as f64 / 16777216.0
                        - 0.5)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let x = signal();
    let mut g = c.benchmark_group("sos_10M");
    g.sample_size(10);
    g.throughput(Throughput::Elements(N as u64));
    for order in [1usize, 2, 4] {
        // Band-pass of order N has N sections: the paper's band, 1, 2 and 4 sections.
        let sos = cheby1(order, 0.5, &[0.5, 5.0], BandType::Bandpass, 200.0).expect("design");
        let s = sos.n_sections();
        let mut y = x.clone();
        g.bench_function(format!("sosfilt_{s}_sections"), |b| {
            b.iter(|| {
                y.copy_from_slice(&x);
                SosFilter::new(&sos).process(&mut y);
            })
        });
        g.bench_function(format!("sosfiltfilt_{s}_sections"), |b| {
            b.iter(|| sosfiltfilt(&sos, &x).expect("long enough"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
