//! Rendering a 1e6-sample time series (1000 s at 1 kHz) to PNG and to SVG, the
//! min/max decimation alone, and, for the ratio, plotters drawing all 1e6 points
//! without decimation (1 px line, the only width its raster backend draws correctly).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use plotters::prelude::*;
use seakeep::report::decimate::min_max_per_column;
use seakeep::report::{Axis, Figure, Series, Size, TimeSeries};

const N: usize = 1_000_000;
const SIZE: Size = Size {
    width_px: 1000,
    height_px: 420,
};

fn signal() -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..N).map(|i| i as f64 * 1e-3).collect();
    let y = t
        .iter()
        .enumerate()
        .map(|(i, t)| (t * 0.8).sin() * 3.0 + ((i * 7919) % 1000) as f64 * 1e-3)
        .collect();
    (t, y)
}

fn bench(c: &mut Criterion) {
    let (t, y) = signal();
    let fig = Figure::TimeSeries(TimeSeries::single(
        "1e6 samples",
        Axis::new("heave accel.", "m/s²"),
        vec![Series::new("signal", t.clone(), y.clone())],
    ));
    let mut g = c.benchmark_group("report_1e6");
    g.sample_size(10);
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("decimate", |b| {
        b.iter(|| min_max_per_column(black_box(&t), black_box(&y), (0.0, 1000.0), 900))
    });
    g.bench_function("figure_png", |b| {
        b.iter(|| fig.to_png(black_box(SIZE)).unwrap())
    });
    g.bench_function("figure_rgb", |b| {
        b.iter(|| fig.to_rgb(black_box(SIZE)).unwrap())
    });
    g.bench_function("figure_svg", |b| {
        b.iter(|| fig.to_svg(black_box(SIZE)).unwrap())
    });
    // The fixed cost: the same figure with 4000 samples (nothing to decimate).
    let small = Figure::TimeSeries(TimeSeries::single(
        "4000 samples",
        Axis::new("heave accel.", "m/s²"),
        vec![Series::new(
            "signal",
            t[..4000].to_vec(),
            y[..4000].to_vec(),
        )],
    ));
    g.bench_function("figure_rgb_4000_samples", |b| {
        b.iter(|| small.to_rgb(black_box(SIZE)).unwrap())
    });
    g.bench_function("plotters_undecimated_rgb", |b| {
        b.iter(|| {
            let mut buf = vec![255u8; 3 * 1000 * 420];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (1000, 420)).into_drawing_area();
                let mut chart = ChartBuilder::on(&root)
                    .margin(10)
                    .x_label_area_size(40)
                    .y_label_area_size(60)
                    .build_cartesian_2d(0.0..1000.0, -4.0..4.0)
                    .unwrap();
                let points = t.iter().zip(&y).map(|(a, b)| (*a, *b));
                chart
                    .draw_series(LineSeries::new(points, BLUE.stroke_width(1)))
                    .unwrap();
                root.present().unwrap();
            }
            buf
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
