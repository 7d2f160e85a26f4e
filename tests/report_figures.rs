//! Figures: every kind renders to PNG and SVG; the PNG decodes at the asked size, the
//! SVG parses and carries the title; text is drawn from the embedded font; the two
//! formats look alike; decimation keeps every peak on screen; bad input is an error.

use crate::report_common;

use report_common as common;
use seakeep::report::{Axis, Figure, ReportError, Series, Size, TimeSeries, fonts};

/// Decodes a PNG into (width, height, RGB bytes).
fn decode(png_bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut dec = png::Decoder::new(std::io::Cursor::new(png_bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; dec.output_buffer_size().unwrap()];
    let info = dec.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Pixels in rows `rows` darker than 128 on every channel (text, axes, dark lines).
fn dark_pixels(rgb: &[u8], width: u32, rows: std::ops::Range<u32>) -> usize {
    rows.flat_map(|y| (0..width).map(move |x| ((y * width + x) * 3) as usize))
        .filter(|&i| rgb[i] < 128 && rgb[i + 1] < 128 && rgb[i + 2] < 128)
        .count()
}

fn parse_svg(svg: &str) -> usvg::Tree {
    let mut opts = usvg::Options::default();
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(fonts::regular().to_vec());
    db.load_font_data(fonts::bold().to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    opts.fontdb = std::sync::Arc::new(db);
    usvg::Tree::from_str(svg, &opts).unwrap()
}

#[test]
fn every_kind_renders_png_and_svg_at_the_asked_size() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-figures");
    for (stem, _, fig) in common::sample_figures() {
        let size = fig.default_size();
        let files = fig.write(&dir, stem).unwrap();
        let (w, h, rgb) = decode(&std::fs::read(&files.png).unwrap());
        assert_eq!((w, h), (size.width_px, size.height_px), "{stem}");
        // A figure is mostly white background with some ink: between 1 % and 60 %.
        let non_white = rgb.chunks(3).filter(|p| p != &[255, 255, 255]).count();
        let share = non_white as f64 / (w * h) as f64;
        assert!(
            (0.01..0.6).contains(&share),
            "{stem}: {share:.3} of pixels inked"
        );
        let svg = std::fs::read_to_string(&files.svg).unwrap();
        let tree = parse_svg(&svg);
        assert_eq!(tree.size().width(), size.width_px as f32, "{stem}");
        assert_eq!(tree.size().height(), size.height_px as f32, "{stem}");
        let escaped = fig
            .title()
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
            .replace('\'', "&apos;");
        assert!(svg.contains(&escaped), "{stem}: the SVG lacks its title");
    }
}

#[test]
fn the_title_is_drawn_from_the_embedded_font() {
    let fig = common::bode();
    let Figure::Bode(mut untitled) = fig.clone() else {
        unreachable!()
    };
    untitled.title.clear();
    let size = fig.default_size();
    let band = 0..44; // the title's band: 10 px margin + a 30 px font
    let (w, _, with) = decode(&fig.to_png(size).unwrap());
    let (_, _, without) = decode(&Figure::Bode(untitled).to_png(size).unwrap());
    let inked = dark_pixels(&with, w, band.clone());
    // The title is ~55 characters of 30 px bold text: thousands of dark pixels.
    assert!(inked > 2000, "title band has {inked} dark pixels");
    assert_eq!(dark_pixels(&without, w, 0..8), 0, "the top margin is blank");
    assert!(dark_pixels(&without, w, band) < inked / 10);
}

/// Columns and rows with an unbroken dark run over a quarter of the height (columns) or
/// 30 % of the width (rows):
/// the axis lines (text is broken). Adjacent lines (a 2 px axis) count once.
fn axis_lines(img: &[u8], stride: usize, w: u32, h: u32) -> (Vec<u32>, Vec<u32>) {
    let dark = |x: u32, y: u32| {
        let i = ((y * w + x) as usize) * stride;
        img[i] < 128 && img[i + 1] < 128 && img[i + 2] < 128
    };
    let firsts = |v: Vec<u32>| -> Vec<u32> {
        v.iter()
            .enumerate()
            .filter(|(k, x)| *k == 0 || v[k - 1] + 1 != **x)
            .map(|(_, x)| *x)
            .collect()
    };
    let longest = |it: &mut dyn Iterator<Item = bool>| {
        it.fold((0, 0), |(best, run), d| {
            if d {
                (best.max(run + 1), run + 1)
            } else {
                (best, 0)
            }
        })
        .0
    };
    let cols = (0..w)
        .filter(|&x| longest(&mut (0..h).map(|y| dark(x, y))) as f64 > 0.25 * h as f64)
        .collect();
    let rows = (0..h)
        .filter(|&y| longest(&mut (0..w).map(|x| dark(x, y))) as f64 > 0.3 * w as f64)
        .collect();
    (firsts(cols), firsts(rows))
}

#[test]
fn png_and_svg_look_alike() {
    // Rasterise the SVG with resvg and compare with our PNG. The axes must be at the
    // same pixels; and over 4×4 blocks, few may differ: text is set by two engines
    // (ab_glyph, usvg, a few px apart vertically) and edges are anti-aliased
    // differently, which costs ~5 % of blocks on a dense signal, while a different
    // layout (every line, tick and label moved) would cost far more.
    for (stem, _, fig) in common::sample_figures().into_iter().take(4) {
        let size = fig.default_size();
        let (w, h, ours) = decode(&fig.to_png(size).unwrap());
        let tree = parse_svg(&fig.to_svg(size).unwrap());
        let mut pix = resvg::tiny_skia::Pixmap::new(w, h).unwrap();
        pix.fill(resvg::tiny_skia::Color::WHITE);
        resvg::render(
            &tree,
            resvg::tiny_skia::Transform::identity(),
            &mut pix.as_mut(),
        );
        let theirs = pix.data();
        let (ours_axes, their_axes) = (axis_lines(&ours, 3, w, h), axis_lines(theirs, 4, w, h));
        assert!(
            !ours_axes.0.is_empty() && !ours_axes.1.is_empty(),
            "{stem}: no axes found: {ours_axes:?} {their_axes:?}"
        );
        let near = |a: &[u32], b: &[u32]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.abs_diff(*y) <= 1)
        };
        assert!(
            near(&ours_axes.0, &their_axes.0),
            "{stem}: y axes at {:?} vs {:?}",
            ours_axes.0,
            their_axes.0
        );
        assert!(
            near(&ours_axes.1, &their_axes.1),
            "{stem}: x axes at {:?} vs {:?}",
            ours_axes.1,
            their_axes.1
        );
        // Compare 4×4 block means: anti-aliasing and glyph rasterisation mostly average
        // out; a moved line, tick or label does not.
        let block = |img: &[u8], stride: usize, bx: u32, by: u32, c: usize| -> f64 {
            let mut sum = 0u32;
            for y in by * 4..by * 4 + 4 {
                for x in bx * 4..bx * 4 + 4 {
                    sum += u32::from(img[((y * w + x) as usize) * stride + c]);
                }
            }
            f64::from(sum) / 16.0
        };
        let (bw, bh) = (w / 4, h / 4);
        let differ = (0..bh)
            .flat_map(|by| (0..bw).map(move |bx| (bx, by)))
            .filter(|&(bx, by)| {
                (0..3).any(|c| {
                    (block(&ours, 3, bx, by, c) - block(theirs, 4, bx, by, c)).abs() > 48.0
                })
            })
            .count();
        let share = differ as f64 / (bw * bh) as f64;
        if share >= 0.07 {
            // Keep the SVG's raster beside the PNG for a look at what differs.
            let tmp = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
            let _ = pix.save_png(tmp.join(format!("{stem}.from-svg.png")));
            let _ = std::fs::write(tmp.join(format!("{stem}.png")), fig.to_png(size).unwrap());
        }
        assert!(
            share < 0.07,
            "{stem}: {:.2} % of pixels differ",
            100.0 * share
        );
    }
}

#[test]
fn a_million_samples_keep_their_single_spike_and_dip() {
    let n = 1_000_000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let mut y = vec![0.0; n];
    y[123_457] = 10.0; // one sample high
    y[876_543] = -5.0; // one sample low
    let blue = seakeep::report::Color(0, 0, 255);
    let fig = Figure::TimeSeries(TimeSeries::single(
        "",
        Axis::new("x", ""),
        vec![Series::new("", t, y).with_color(blue)],
    ));
    let size = Size {
        width_px: 800,
        height_px: 400,
    };
    let png = fig.to_png(size).unwrap();
    std::fs::write(
        std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("spike.png"),
        &png,
    )
    .unwrap();
    let (w, h, rgb) = decode(&png);
    let rows: Vec<u32> = (0..w * h)
        .filter(|i| rgb[(3 * i) as usize..(3 * i + 3) as usize] == [0, 0, 255])
        .map(|i| i / w)
        .collect();
    let (top, bottom) = (*rows.iter().min().unwrap(), *rows.iter().max().unwrap());
    // The y axis spans [-5, 10] plus 6 % each side: the spike reaches the top of the
    // plot area and the dip its bottom; the flat line lies at a third from the bottom.
    let span = bottom - top;
    assert!(span > 250, "line spans rows {top}..{bottom}");
    // The flat line is the row with the most blue pixels.
    let mut count = vec![0usize; h as usize];
    rows.iter().for_each(|&r| count[r as usize] += 1);
    let zero_row = (0..h).max_by_key(|&r| count[r as usize]).unwrap();
    assert!(
        count[zero_row as usize] > 500,
        "the flat line spans the plot"
    );
    let expected = top as f64 + span as f64 * 10.0 / 15.0;
    assert!(
        (zero_row as f64 - expected).abs() < 6.0,
        "zero at row {zero_row}, expected {expected:.0}"
    );
}

#[test]
fn bad_input_is_an_error_naming_the_series() {
    let fig = Figure::TimeSeries(TimeSeries::single(
        "run-03: roll",
        Axis::new("roll", "°"),
        vec![Series::new("roll", vec![0.0, 1.0, 2.0], vec![0.0, 1.0])],
    ));
    let err = fig.to_png(fig.default_size()).unwrap_err();
    assert!(matches!(
        err,
        ReportError::LengthMismatch {
            x_len: 3,
            y_len: 2,
            ..
        }
    ));
    assert_eq!(
        err.to_string(),
        "figure 'run-03: roll': series 'roll' has 3 x values but 2 y values"
    );
    let ok = common::bode();
    let err = ok
        .to_svg(Size {
            width_px: 0,
            height_px: 10,
        })
        .unwrap_err();
    assert!(err.to_string().contains("0×10 px"), "{err}");
}

#[test]
fn figures_round_trip_through_json() {
    for (stem, _, fig) in common::sample_figures().into_iter().skip(2) {
        let json = serde_json::to_string(&fig).unwrap();
        assert!(json.starts_with(r#"{"kind":""#), "{stem}: {}", &json[..40]);
        let back: Figure = serde_json::from_str(&json).unwrap();
        assert_eq!(back, fig, "{stem}");
    }
}
