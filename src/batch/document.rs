//! The campaign report: `report.pdf` and `index.html`, the same content: a cover with the
//! campaign's verdict, the table of runs, the campaign's envelope (which runs drive the
//! platform's stroke and force needs), the filters, then a section per run.

use std::path::Path;

use crate::dsp::response::{analog_response, log_grid, sos_response};
use crate::error::Result;
use crate::report::{
    self, Axis, BarGroup, Bars, Bode, Cell, Color, Document, Figure, FigureBlock, HLine, LineStyle,
    Response, Table, Tone,
};

use super::collate::{CampaignResult, RunEntry};
use super::figures::FIGURES;

fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

fn tone_of(r: &RunEntry) -> Tone {
    match r.verdict() {
        "pass" => Tone::Pass,
        "fail" => Tone::Fail,
        _ => Tone::Warn,
    }
}

fn response(
    name: String,
    f: &[f64],
    pts: &[crate::dsp::response::Point],
    style: LineStyle,
) -> Response {
    Response {
        name,
        f_hz: f.to_vec(),
        magnitude_db: pts.iter().map(|p| p.mag_db()).collect(),
        phase_deg: pts.iter().map(|p| p.phase_rad().to_degrees()).collect(),
        color: None,
        style,
    }
}

/// Builds the campaign document. `fig_href` turns a run's figure into the path the HTML
/// page links (relative to the report), `None` to inline.
///
/// # Errors
/// A figure cannot be rendered.
pub fn campaign_document(
    result: &CampaignResult,
    out_dir: &Path,
    heave_filters: &[(String, crate::dsp::IirSpec)],
    fs_hz: f64,
) -> Result<Document> {
    let mut doc = Document::new(format!("seakeep report: {}", result.name));
    let n = result.runs.len();
    let tone = if result.failed > 0 {
        Tone::Warn
    } else if result.requirement_failed > 0 {
        Tone::Fail
    } else {
        Tone::Pass
    };
    doc.heading(1, format!("Campaign {}", result.name), Some("cover"));
    doc.verdict(
        tone,
        format!(
            "{} of {n} runs exceed the requirement; {} of {n} need more than the platform allows; {} failed processing.",
            result.requirement_failed, result.platform_misfits, result.failed
        ),
    );
    doc.paragraph(format!(
        "Manifest {}. Processed by seakeep {}. Requirement checks, actuator envelopes and quality findings per run below; summary.csv and summary.json hold the same numbers.",
        result.manifest,
        env!("CARGO_PKG_VERSION")
    ));
    let mut table = Table::new(
        "Runs (click a column to sort)",
        &[
            "run",
            "verdict",
            "sea state",
            "speed kn",
            "heading",
            "heave mm",
            "roll deg",
            "pitch deg",
            "stroke m",
            "force kN",
            "platform",
            "quality",
        ],
    );
    table.sortable = true;
    for r in &result.runs {
        let peak = |ch: &str| r.check(ch).and_then(|c| c["peak"].as_f64());
        let fail = |ch: &str| r.check(ch).is_some_and(|c| c["pass"] == false);
        let cell = |ch: &str| {
            let c = Cell::new(fmt(peak(ch), 1));
            if fail(ch) { c.tone(Tone::Fail) } else { c }
        };
        let s = r.summary.as_ref();
        let cond = |k: &str| {
            s.map_or("-".into(), |s| match &s["conditions"][k] {
                serde_json::Value::Null => "-".into(),
                serde_json::Value::String(x) => x.clone(),
                v => v.to_string(),
            })
        };
        let stroke = match (r.legs("stroke_min_m", false), r.legs("stroke_max_m", true)) {
            (Some(a), Some(b)) => format!("{a:.3}-{b:.3}"),
            _ => "-".into(),
        };
        let force = match (r.legs("force_min_n", false), r.legs("force_max_n", true)) {
            (Some(a), Some(b)) => format!("{:.2}..{:.2}", a / 1e3, b / 1e3),
            _ => "-".into(),
        };
        let fits = s.map(|s| s["platform"]["fits"] == true);
        let findings = s
            .and_then(|s| s["quality"]["findings"].as_array())
            .map_or(0, |f| f.len());
        table.row(vec![
            Cell::new(r.id.clone()).link(format!("#run-{}", r.id)),
            Cell::new(r.verdict()).tone(tone_of(r)),
            Cell::new(cond("sea_state")),
            Cell::new(cond("speed_kn")),
            Cell::new(cond("heading")),
            cell("heave"),
            cell("roll"),
            cell("pitch"),
            Cell::new(stroke),
            Cell::new(force),
            match fits {
                Some(true) => Cell::new("fits").tone(Tone::Pass),
                Some(false) => Cell::new("exceeds").tone(Tone::Fail),
                None => Cell::new("-"),
            },
            Cell::new(if findings == 0 {
                "clean".into()
            } else {
                format!("{findings} findings")
            })
            .tone(if findings == 0 {
                Tone::Neutral
            } else {
                Tone::Warn
            }),
        ]);
    }
    doc.table(table);
    doc.page_break();
    doc.heading(2, "Campaign envelope", Some("envelope"));
    doc.paragraph("Peaks of every run against the requirement; and the actuator stroke and force each run needs: the tallest bars are the runs that size the platform.");
    let ids: Vec<String> = result.runs.iter().map(|r| r.id.clone()).collect();
    for (ch, unit) in [("heave", "mm"), ("roll", "deg"), ("pitch", "deg")] {
        let vals: Vec<f64> = result
            .runs
            .iter()
            .map(|r| r.check(ch).and_then(|c| c["peak"].as_f64()).unwrap_or(0.0))
            .collect();
        let limit = result
            .runs
            .iter()
            .find_map(|r| r.check(ch).and_then(|c| c["limit"].as_f64()));
        let fig = Figure::Bars(Bars {
            title: format!("Peak {ch} per run"),
            y_axis: Axis::new(format!("peak {ch}"), unit),
            categories: ids.clone(),
            groups: vec![BarGroup {
                name: format!("peak {ch}"),
                values: vals,
                color: None,
            }],
            limits: limit
                .map(|y| {
                    vec![HLine {
                        label: "requirement".into(),
                        y,
                    }]
                })
                .unwrap_or_default(),
        });
        doc.figure(FigureBlock::from_figure(
            &fig,
            format!("Peak {ch} of each run and the requirement"),
        )?);
    }
    let strokes: Vec<f64> = result
        .runs
        .iter()
        .map(
            |r| match (r.legs("stroke_min_m", false), r.legs("stroke_max_m", true)) {
                (Some(a), Some(b)) => b - a,
                _ => 0.0,
            },
        )
        .collect();
    let forces: Vec<f64> = result
        .runs
        .iter()
        .map(|r| r.legs("force_max_n", true).unwrap_or(0.0) / 1e3)
        .collect();
    for (title, unit, vals) in [
        ("Actuator stroke used per run", "m", strokes),
        ("Largest actuator force per run", "kN", forces),
    ] {
        let fig = Figure::Bars(Bars {
            title: title.into(),
            y_axis: Axis::new(title, unit),
            categories: ids.clone(),
            groups: vec![BarGroup {
                name: title.into(),
                values: vals,
                color: Some(Color(40, 90, 160)),
            }],
            limits: vec![],
        });
        doc.figure(FigureBlock::from_figure(&fig, title)?);
    }
    if !heave_filters.is_empty() {
        doc.heading(2, "Filters", Some("filters"));
        let f = log_grid(0.01, 0.45 * fs_hz, 400);
        let mut responses = Vec::new();
        for (name, spec) in heave_filters {
            if let Ok(sos) = spec.digital_sos(fs_hz) {
                let r = sos_response(&sos, &f, fs_hz);
                responses.push(response(
                    format!("{name} (digital, {fs_hz} Hz)"),
                    &f,
                    &r,
                    LineStyle::Solid,
                ));
            }
            if let Ok(zpk) = spec.analog_zpk() {
                let r = analog_response(&zpk, &f);
                responses.push(response(
                    format!("{name} (analog)"),
                    &f,
                    &r,
                    LineStyle::Dashed,
                ));
            }
        }
        let fig = Figure::Bode(Bode {
            title: "Heave filters: analog and digital".into(),
            responses,
            marks_hz: vec![0.5, 5.0],
            magnitude_depth_db: None,
        });
        doc.figure(FigureBlock::from_figure(
            &fig,
            "The paper's filters as continuous-time blocks and their bilinear digital versions",
        )?);
    }
    for r in &result.runs {
        doc.page_break();
        doc.heading(2, format!("Run {}", r.id), Some(&format!("run-{}", r.id)));
        let Some(s) = &r.summary else {
            doc.verdict(
                Tone::Warn,
                format!("not processed: {}", r.error.clone().unwrap_or_default()),
            );
            continue;
        };
        doc.verdict(tone_of(r), format!("verdict: {}", r.verdict()));
        let mut checks = Table::new(
            "Requirement checks",
            &[
                "channel",
                "peak",
                "limit",
                "margin",
                "time exceeded s",
                "result",
            ],
        );
        for c in s["checks"].as_array().into_iter().flatten() {
            let unit = c["unit"].as_str().unwrap_or("");
            let pass = c["pass"] == true;
            checks.row(vec![
                Cell::new(c["channel"].as_str().unwrap_or("")),
                Cell::new(format!("{} {unit}", fmt(c["peak"].as_f64(), 2))),
                Cell::new(format!("{} {unit}", fmt(c["limit"].as_f64(), 1))),
                Cell::new(fmt(c["margin"].as_f64(), 2)),
                Cell::new(fmt(c["time_exceeded_s"].as_f64(), 2)),
                Cell::new(if pass { "pass" } else { "fail" }).tone(if pass {
                    Tone::Pass
                } else {
                    Tone::Fail
                }),
            ]);
        }
        doc.table(checks);
        let findings = s["quality"]["findings"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        if !findings.is_empty() {
            let mut q = Table::new(
                "Quality findings",
                &["severity", "kind", "channel", "row", "t s", "message"],
            );
            for f in findings.iter().take(20) {
                q.row(vec![
                    Cell::new(f["severity"].as_str().unwrap_or("")).tone(
                        if f["severity"] == "error" {
                            Tone::Fail
                        } else {
                            Tone::Warn
                        },
                    ),
                    Cell::new(f["kind"].as_str().unwrap_or("")),
                    Cell::new(f["channel"].as_str().unwrap_or("-")),
                    Cell::new(f["row"].as_u64().map_or("-".into(), |r| r.to_string())),
                    Cell::new(fmt(f["t_start_s"].as_f64(), 2)),
                    Cell::new(f["message"].as_str().unwrap_or("")),
                ]);
            }
            doc.table(q);
        }
        let dir = super::campaign::run_dir(out_dir, &r.id).join("figures");
        for (stem, caption) in FIGURES {
            let path = dir.join(format!("{stem}.svg"));
            if let Ok(svg) = std::fs::read_to_string(&path) {
                let href = Some(format!("runs/{}/figures/{stem}.svg", r.id));
                doc.figure(FigureBlock {
                    caption: caption.into(),
                    svg,
                    href,
                });
            }
        }
    }
    Ok(doc)
}

/// Writes `report.pdf` and `index.html` into `out_dir`; returns the PDF's page count.
///
/// # Errors
/// The document cannot be rendered or written.
pub fn write_reports(doc: &Document, out_dir: &Path) -> Result<usize> {
    let pages = report::pdf::write(doc, &out_dir.join("report.pdf"))?;
    report::html::write(doc, &out_dir.join("index.html"))?;
    Ok(pages)
}
