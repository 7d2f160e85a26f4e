//! Sample figures and a sample document for the report tests and the demo bench:
//! synthetic sea-trial-like signals (deterministic), the paper's band-pass filter from
//! `dsp`, a roll/pitch envelope. Shared with `benches/report_demo.rs` by `#[path]`.
#![allow(dead_code)]

use seakeep::dsp::{BandType, Family, IirSpec, response, sosfiltfilt, welch};
use seakeep::report::{
    Axis, BarGroup, Bars, Block, Bode, Cell, DocTable, Document, Envelope, Figure, FigureBlock,
    HLine, Panel, Requirement, Response, Series, Span, Spectrum, SpectrumBand, TimeSeries, Tone,
};

pub const FS_HZ: f64 = 200.0;

/// A heave-acceleration-like record: two wave components, white noise and sparse
/// slamming spikes of 30 m/s², `n` samples at 200 Hz. Deterministic (xorshift).
pub fn heave_accel(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / FS_HZ).collect();
    let a = t
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let noise = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let slam = if i % 3001 == 1500 {
                30.0 * (-((i % 7) as f64)).exp()
            } else {
                0.0
            };
            4.0 * (2.0 * std::f64::consts::PI * 0.8 * t).sin()
                + 1.5 * (2.0 * std::f64::consts::PI * 2.3 * t).sin()
                + 2.0 * noise
                + slam
        })
        .collect();
    (t, a)
}

fn paper_bandpass() -> IirSpec {
    IirSpec::new(
        Family::Cheby1 { ripple_db: 0.5 },
        2,
        BandType::Bandpass,
        &[0.5, 5.0],
    )
}

/// Raw above filtered heave acceleration, with ±9 m/s² limits and their exceedances.
pub fn stacked_time_series(n: usize) -> Figure {
    let (t, raw) = heave_accel(n);
    let sos = paper_bandpass().digital_sos(FS_HZ).unwrap();
    let filtered = sosfiltfilt(&sos, &raw).unwrap();
    let limit = 9.0;
    let spans = exceedances(&t, &filtered, limit);
    let limits = vec![
        HLine {
            label: "limit ±9 m/s²".into(),
            y: limit,
        },
        HLine {
            label: "limit ±9 m/s²".into(),
            y: -limit,
        },
    ];
    Figure::TimeSeries(TimeSeries {
        title: "run-07: heave acceleration, raw and band-passed 0.5–5 Hz".into(),
        x_axis: Axis::new("time", "s"),
        panels: vec![
            Panel {
                title: "raw".into(),
                y_axis: Axis::new("heave accel.", "m/s²"),
                series: vec![Series::new("raw", t.clone(), raw)],
                ..Panel::default()
            },
            Panel {
                title: "filtered (Chebyshev I, zero phase)".into(),
                y_axis: Axis::new("heave accel.", "m/s²"),
                series: vec![Series::new("filtered", t, filtered)],
                limits,
                spans,
                ..Panel::default()
            },
        ],
    })
}

/// The spans where |y| exceeds `limit`.
pub fn exceedances(t: &[f64], y: &[f64], limit: f64) -> Vec<Span> {
    let mut spans = Vec::new();
    let mut start = None;
    for (i, v) in y.iter().enumerate() {
        match (v.abs() > limit, start) {
            (true, None) => start = Some(t[i]),
            (false, Some(t0)) => {
                spans.push(Span { t0, t1: t[i] });
                start = None;
            }
            _ => {}
        }
    }
    if let Some(t0) = start {
        spans.push(Span {
            t0,
            t1: t[t.len() - 1],
        });
    }
    spans
}

/// Welch PSD of the raw record with the filter band marked.
pub fn spectrum(n: usize) -> Figure {
    let (_, raw) = heave_accel(n);
    let psd = welch(&raw, FS_HZ, Some(2048)).unwrap();
    Figure::Spectrum(Spectrum {
        title: "run-07: heave acceleration PSD (Welch, 2048-sample Hann)".into(),
        x_axis: Axis::new("frequency", "Hz"),
        y_axis: Axis::new("PSD", "(m/s²)²/Hz"),
        series: vec![Series::new("raw", psd.freq_hz, psd.psd)],
        band: Some(SpectrumBand {
            f1_hz: 0.5,
            f2_hz: 5.0,
            label: String::new(),
        }),
    })
}

/// The paper's band-pass: digital at 200 Hz beside the analog prototype.
pub fn bode() -> Figure {
    let spec = paper_bandpass();
    let f = response::log_grid(0.01, 99.0, 400);
    let digital = response::sos_response(&spec.digital_sos(FS_HZ).unwrap(), &f, FS_HZ);
    let analog = response::analog_response(&spec.analog_zpk().unwrap(), &f);
    let to_resp = |name: &str, pts: &[response::Point]| Response {
        name: name.into(),
        f_hz: pts.iter().map(|p| p.freq_hz).collect(),
        magnitude_db: pts.iter().map(|p| p.mag_db()).collect(),
        phase_deg: pts.iter().map(|p| p.phase_rad().to_degrees()).collect(),
        ..Response::default()
    };
    let mut analog = to_resp("analog prototype", &analog);
    analog.style = seakeep::report::LineStyle::Dashed;
    Figure::Bode(Bode {
        title: "Heave band-pass: Chebyshev I, order 2, 0.5 dB, 0.5–5 Hz".into(),
        responses: vec![to_resp("digital, fs = 200 Hz", &digital), analog],
        marks_hz: vec![0.5, 5.0],
        magnitude_depth_db: None,
    })
}

/// A reachable roll/pitch envelope, the trial's points and the ±15° requirement box.
pub fn envelope() -> Figure {
    let ring: Vec<(f64, f64)> = (0..72)
        .map(|k| {
            let a = k as f64 * 5f64.to_radians();
            // A squarish reachable set (|x|^3 + |y|^3 = 20^3).
            let (c, s) = (a.cos(), a.sin());
            let r = 20.0 / (c.abs().powi(3) + s.abs().powi(3)).cbrt();
            (r * c, r * s)
        })
        .collect();
    let n = 40_000;
    let roll: Vec<f64> = (0..n)
        .map(|i| 12.0 * (i as f64 * 0.0031).sin() * (i as f64 * 0.00017).cos())
        .collect();
    let pitch: Vec<f64> = (0..n)
        .map(|i| 9.0 * (i as f64 * 0.0047 + 0.5).sin())
        .collect();
    Figure::Envelope(Envelope {
        title: "run-07: roll and pitch against the platform's envelope".into(),
        x_axis: Axis::new("roll", "°"),
        y_axis: Axis::new("pitch", "°"),
        polygons: vec![Series::new(
            "reachable (heave 0)",
            ring.iter().map(|p| p.0).collect(),
            ring.iter().map(|p| p.1).collect(),
        )],
        points: vec![Series::new("trial samples", roll, pitch)],
        requirement: Some(Requirement {
            label: "requirement ±15°".into(),
            x: [-15.0, 15.0],
            y: [-15.0, 15.0],
        }),
    })
}

pub fn run_ids(n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("run-{i:02}")).collect()
}

/// Peak roll per run against the requirement.
pub fn bars(runs: usize) -> Figure {
    let ids = run_ids(runs);
    let roll: Vec<f64> = (0..runs)
        .map(|i| 6.0 + 9.0 * ((i * 7 % 11) as f64 / 10.0))
        .collect();
    let pitch: Vec<f64> = (0..runs)
        .map(|i| 4.0 + 8.0 * ((i * 5 % 9) as f64 / 8.0))
        .collect();
    Figure::Bars(Bars {
        title: "Peak roll and pitch per run".into(),
        y_axis: Axis::new("peak angle", "°"),
        categories: ids,
        groups: vec![
            BarGroup {
                name: "roll".into(),
                values: roll,
                color: None,
            },
            BarGroup {
                name: "pitch".into(),
                values: pitch,
                color: None,
            },
        ],
        limits: vec![HLine {
            label: "requirement 15°".into(),
            y: 15.0,
        }],
    })
}

/// One of each kind: (file stem, caption, figure).
pub fn sample_figures() -> Vec<(&'static str, &'static str, Figure)> {
    vec![
        (
            "heave_accel",
            "heave acceleration, raw and filtered, with exceedances of ±9 m/s²",
            stacked_time_series(120_000),
        ),
        (
            "heave_psd",
            "Welch spectrum of the raw heave acceleration; the filter band shaded",
            spectrum(120_000),
        ),
        (
            "bandpass_bode",
            "the heave band-pass filter, digital and analog",
            bode(),
        ),
        (
            "envelope",
            "trial roll and pitch inside the platform's reachable set",
            envelope(),
        ),
        ("peaks_12", "peak angles of 12 runs", bars(12)),
        ("peaks_40", "peak angles of 40 runs", bars(40)),
    ]
}

/// A campaign-like document: cover with verdict, a 40-row runs table (sortable, linked
/// to per-run sections), then sections with figures: (stem, caption, figure); the HTML
/// shows `figures/<stem>.svg`.
pub fn sample_document(runs: usize, figures: &[(&str, &str, Figure)]) -> Document {
    let mut doc = Document::new("Sea-trial campaign demo: platform requirements");
    doc.verdict(
        Tone::Fail,
        "FAIL: 3 of 40 runs exceed the ±15° roll requirement",
    )
    .paragraph(
        "Every run of the campaign was filtered with the paper's Chebyshev band-pass \
             (0.5–5 Hz, order 2, 0.5 dB ripple), integrated to velocity and position, and \
             checked against roll ±15°, pitch ±15° and heave ±250 mm. The table lists each \
             run's peaks and margins; each run's figures follow.",
    );
    let mut t = DocTable::new(
        "Runs",
        &[
            "run",
            "sea state",
            "speed [kn]",
            "peak roll [°]",
            "peak pitch [°]",
            "peak heave [mm]",
            "verdict",
        ],
    );
    t.sortable = true;
    for (i, id) in run_ids(runs).iter().enumerate() {
        let roll = 6.0 + 9.6 * ((i * 7 % 11) as f64 / 10.0);
        let verdict = if roll > 15.0 {
            Cell::new("fail").tone(Tone::Fail)
        } else {
            Cell::new("pass").tone(Tone::Pass)
        };
        t.rows.push(vec![
            Cell::new(id.clone()).link(format!("#{id}")),
            Cell::new(format!("{}", 2 + i % 4)),
            Cell::new(format!("{:.1}", 18.0 + (i % 5) as f64 * 4.5)),
            Cell::new(format!("{roll:.2}")),
            Cell::new(format!("{:.2}", 4.0 + 8.0 * ((i * 5 % 9) as f64 / 8.0))),
            Cell::new(format!("{:.0}", 80.0 + (i * 13 % 17) as f64 * 9.0)),
            verdict,
        ]);
    }
    doc.table(t);
    doc.page_break();
    for (k, id) in run_ids(runs.min(2)).iter().enumerate() {
        doc.heading(1, id.clone(), Some(id));
        doc.paragraph(format!(
            "Conditions of {id}: head seas, sea state {}.",
            2 + k
        ));
        for (stem, caption, fig) in figures {
            let mut block = FigureBlock::from_figure(fig, format!("{id}: {caption}")).unwrap();
            block.href = Some(format!("figures/{stem}.svg"));
            doc.push(Block::Figure(block));
        }
        doc.page_break();
    }
    doc
}

/// Writes every sample figure (PNG, SVG), `report.pdf` and `index.html` into `dir`;
/// returns the files written.
pub fn write_demo(
    dir: &std::path::Path,
) -> Result<Vec<std::path::PathBuf>, seakeep::report::ReportError> {
    let figures = sample_figures();
    let mut out = Vec::new();
    for (stem, _, fig) in &figures {
        let files = fig.write(&dir.join("figures"), stem)?;
        out.push(files.png);
        out.push(files.svg);
    }
    let doc = sample_document(40, &figures);
    seakeep::report::pdf::write(&doc, &dir.join("report.pdf"))?;
    out.push(dir.join("report.pdf"));
    seakeep::report::html::write(&doc, &dir.join("index.html"))?;
    out.push(dir.join("index.html"));
    Ok(out)
}

/// A PNG's size and how many of its pixels `pick` (given the pixel's channels) selects.
pub fn count_pixels(png: Vec<u8>, pick: impl Fn(&[u8]) -> bool) -> ((u32, u32), usize) {
    let mut dec = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .unwrap();
    let mut buf = vec![0; dec.output_buffer_size().unwrap()];
    let info = dec.next_frame(&mut buf).unwrap();
    let picked = buf[..info.buffer_size()]
        .chunks(info.color_type.samples())
        .filter(|p| pick(p))
        .count();
    ((info.width, info.height), picked)
}
