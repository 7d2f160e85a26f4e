//! The campaign report: `report.pdf` and `index.html`, the same content: a cover with the
//! campaign's verdict, the table of runs, the campaign's envelope (which runs drive the
//! platform's stroke and force needs), the filters, then a section per run.

use std::path::Path;

use crate::dsp::response::{analog_response, log_grid, sos_response};
use crate::error::Result;
use crate::report::{
    self, Axis, BarGroup, Bars, Bode, Cell, Color, DocTable, Document, Figure, FigureBlock, HLine,
    LineStyle, Response, Tone,
};

use super::collate::{CampaignResult, Extreme, RunEntry, json_cell};
use super::figures::FIGURES;
use super::summary::{RunSummary, ValiditySummary};
use crate::checks::{CheckResult, Status};
use crate::ingest::units::Unit;
use crate::ingest::{Finding, Severity};
use crate::motion::{AttitudeMethod, MotionInfo};

/// `digits` decimals, `-` for none; a value that rounds to zero prints without a sign.
fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| {
        let s = format!("{x:.digits$}");
        match s.strip_prefix('-') {
            Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
            _ => s,
        }
    })
}

/// The tone of a run's verdict (a run without a summary warns).
fn tone_of(r: &RunEntry) -> Tone {
    r.status().map_or(Tone::Warn, tone_of_status)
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
    cover(&mut doc, result);
    doc.table(runs_table(result));
    doc.page_break();
    envelope_section(&mut doc, result)?;
    if let Some(w) = &result.washout {
        washout_section(&mut doc, result, w);
    }
    if !heave_filters.is_empty() {
        filters_section(&mut doc, heave_filters, fs_hz)?;
    }
    for r in &result.runs {
        run_section(&mut doc, r, out_dir);
    }
    Ok(doc)
}

/// The cover: the campaign's verdict in a sentence, its washout answer, where the numbers
/// come from.
fn cover(doc: &mut Document, result: &CampaignResult) {
    let n = result.runs.len();
    let tone = if result.failed > 0 {
        Tone::Warn
    } else if result.requirement_failed > 0 {
        Tone::Fail
    } else if result.inconclusive > 0 {
        Tone::Warn
    } else {
        Tone::Pass
    };
    doc.heading(1, "Verdict", Some("cover"));
    doc.verdict(
        tone,
        format!(
            "{} of {n} runs exceed the requirement; {} of {n} are inconclusive (no check fails on valid data, but faults or unobservable heave could change the outcome); {} of {n} need more than the platform allows; {} failed processing.",
            result.requirement_failed, result.inconclusive, result.platform_misfits, result.failed
        ),
    );
    if let Some(w) = &result.washout {
        doc.paragraph(washout_answer(w));
    }
    doc.paragraph(format!(
        "Manifest {}. Processed by seakeep {}. Requirement checks, actuator envelopes and quality findings per run below; summary.csv and summary.json hold the same numbers.",
        result.manifest,
        env!("CARGO_PKG_VERSION")
    ));
}

/// The tone of a check's or a run's status.
fn tone_of_status(status: Status) -> Tone {
    match status {
        Status::Pass => Tone::Pass,
        Status::Fail => Tone::Fail,
        Status::Inconclusive => Tone::Warn,
    }
}

/// The table of runs, one row each.
fn runs_table(result: &CampaignResult) -> DocTable {
    let mut table = DocTable::new(
        "Runs (click a column to sort)",
        &[
            "run",
            "verdict",
            "conditions",
            "heave mm",
            "roll deg",
            "pitch deg",
            "stroke m",
            "peak force kN",
            "platform",
            "washout",
            "quality",
        ],
    );
    table.sortable = true;
    for r in &result.runs {
        table.row(run_row(r));
    }
    table
}

/// A run's row of [`runs_table`].
fn run_row(r: &RunEntry) -> Vec<Cell> {
    let peak = |ch: &str| {
        let c = r.check(ch);
        let cell = Cell::new(fmt(c.map(|c| c.peak), 1));
        match c.map(|c| c.status) {
            Some(Status::Fail) => cell.tone(Tone::Fail),
            Some(Status::Inconclusive) => cell.tone(Tone::Warn),
            _ => cell,
        }
    };
    let s = r.summary.as_ref();
    let stroke = match r.stroke_range() {
        Some((a, b)) => format!("{a:.3}-{b:.3}"),
        None => "-".into(),
    };
    let findings = s.map_or(0, |s| s.quality.findings.len());
    vec![
        Cell::new(r.id.clone()).link(format!("#run-{}", r.id)),
        Cell::new(r.verdict()).tone(tone_of(r)),
        Cell::new(conditions_text(s)),
        peak("heave"),
        peak("roll"),
        peak("pitch"),
        Cell::new(stroke),
        Cell::new(peak_force_text(r)),
        match s.and_then(|s| s.platform.fits) {
            Some(true) => Cell::new("fits").tone(Tone::Pass),
            Some(false) => Cell::new("exceeds").tone(Tone::Fail),
            None => Cell::new("-"),
        },
        washout_cell(r),
        Cell::new(match findings {
            0 => "clean".into(),
            1 => "1 finding".into(),
            n => format!("{n} findings"),
        })
        .tone(if findings == 0 {
            Tone::Neutral
        } else {
            Tone::Warn
        }),
    ]
}

/// `SS3 35.0 kn head`; `-` for what the trial does not say.
fn conditions_text(s: Option<&RunSummary>) -> String {
    let [sea_state, _, speed_kn, heading] =
        super::collate::condition_cells(s).map(|t| if t.is_empty() { "-".into() } else { t });
    format!("SS{sea_state} {speed_kn} kn {heading}")
}

/// The largest actuator force magnitude over the legs, kN; `-` without a platform stage.
fn peak_force_text(r: &RunEntry) -> String {
    match (
        r.legs(|l| l.force_min_n, Extreme::Min),
        r.legs(|l| l.force_max_n, Extreme::Max),
    ) {
        (Some(a), Some(b)) => {
            // Past 10 MN a force only says the motion went through a singular pose.
            let peak = a.abs().max(b.abs()) / 1e3;
            if peak < 1e4 {
                format!("{peak:.2}")
            } else {
                format!("{peak:.1e}")
            }
        }
        _ => "-".into(),
    }
}

/// The height of a run's bar: a run without the value (it failed processing, has no such
/// check, or its platform stage did not run) draws no bar, so its height is zero.
fn bar_height(v: Option<f64>) -> f64 {
    v.unwrap_or(0.0)
}

/// The axis unit of each channel's peak bars: the paper's requirement units, the units of
/// the runs table's columns.
const PEAK_BARS: [(&str, Unit); 3] = [
    ("heave", Unit::Millimetre),
    ("roll", Unit::Deg),
    ("pitch", Unit::Deg),
];

/// The campaign envelope: each channel's peaks against the requirement, the stroke and
/// force each run needs.
fn envelope_section(doc: &mut Document, result: &CampaignResult) -> Result<()> {
    doc.heading(2, "Campaign envelope", Some("envelope"));
    doc.paragraph("Peaks of every run against the requirement; and the actuator stroke and force each run needs: the tallest bars are the runs that size the platform.");
    let ids: Vec<String> = result.runs.iter().map(|r| r.id.clone()).collect();
    for (ch, unit) in PEAK_BARS {
        let vals: Vec<f64> = result
            .runs
            .iter()
            .map(|r| bar_height(r.check(ch).map(|c| c.peak)))
            .collect();
        let limit = result
            .runs
            .iter()
            .find_map(|r| r.check(ch).map(|c| c.limit));
        let fig = Figure::Bars(Bars {
            title: format!("Peak {ch} per run"),
            y_axis: Axis::new(format!("peak {ch}"), unit.symbol()),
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
    actuator_bars(doc, result, &ids)
}

/// The stroke used and the largest force of each run, as bars (forces of near-singular
/// runs clipped, see [`clip_outliers`]).
fn actuator_bars(doc: &mut Document, result: &CampaignResult, ids: &[String]) -> Result<()> {
    let strokes: Vec<f64> = result
        .runs
        .iter()
        .map(|r| bar_height(r.stroke_range().map(|(a, b)| b - a)))
        .collect();
    let forces: Vec<f64> = result
        .runs
        .iter()
        .map(|r| bar_height(r.legs(|l| l.force_max_n, Extreme::Max)) / 1e3)
        .collect();
    let (forces, clipped) = clip_outliers(ids, forces);
    let force_caption = if clipped.is_empty() {
        "Largest actuator force per run".to_string()
    } else {
        format!(
            "Largest actuator force per run; bars at ten times the median are clipped there (motion through near-singular poses): {}",
            clipped.join(", ")
        )
    };
    for (title, unit, vals, caption) in [
        (
            "Actuator stroke used per run",
            Unit::Metre.symbol(),
            strokes,
            "Actuator stroke used per run".to_string(),
        ),
        (
            "Largest actuator force per run",
            "kN",
            forces,
            force_caption,
        ),
    ] {
        let fig = Figure::Bars(Bars {
            title: title.into(),
            y_axis: Axis::new(title, unit),
            categories: ids.to_vec(),
            groups: vec![BarGroup {
                name: title.into(),
                values: vals,
                color: Some(Color(40, 90, 160)),
            }],
            limits: vec![],
        });
        doc.figure(FigureBlock::from_figure(&fig, caption)?);
    }
    Ok(())
}

/// The heave filters as analog blocks and their digital versions at `fs_hz`.
fn filters_section(
    doc: &mut Document,
    heave_filters: &[(String, crate::dsp::IirSpec)],
    fs_hz: f64,
) -> Result<()> {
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
    Ok(())
}

/// A run's section: verdict, method, checks, quality findings, washout and its figures.
fn run_section(doc: &mut Document, r: &RunEntry, out_dir: &Path) {
    doc.page_break();
    doc.heading(2, format!("Run {}", r.id), Some(&format!("run-{}", r.id)));
    let Some(s) = &r.summary else {
        doc.verdict(
            Tone::Warn,
            format!("not processed: {}", r.error.clone().unwrap_or_default()),
        );
        return;
    };
    doc.verdict(tone_of(r), format!("verdict: {}", r.verdict()));
    doc.paragraph(motion_method(&s.methods.motion, &s.validity));
    doc.table(checks_table(&s.checks));
    if !s.quality.findings.is_empty() {
        doc.table(findings_table(&s.quality.findings));
    }
    if let Some(w) = r.washout() {
        doc.table(run_washout_table(w));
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

/// A run's requirement checks.
fn checks_table(checks: &[CheckResult]) -> DocTable {
    let mut t = DocTable::new(
        "Requirement checks",
        &[
            "channel",
            "peak",
            "limit",
            "margin",
            "time exceeded s",
            "result",
            "why",
        ],
    );
    for c in checks {
        let unit = &c.unit;
        t.row(vec![
            Cell::new(c.channel.clone()),
            Cell::new(format!("{} {unit}", fmt(Some(c.peak), 2))),
            Cell::new(format!("{} {unit}", fmt(Some(c.limit), 1))),
            Cell::new(fmt(Some(c.margin), 2)),
            Cell::new(fmt(Some(c.time_exceeded_s), 2)),
            Cell::new(c.status.name()).tone(tone_of_status(c.status)),
            Cell::new(c.reasons.join("; ")),
        ]);
    }
    t
}

/// The findings of a run's ingest quality report shown in the report (the first ones;
/// `summary.json` holds them all).
const FINDINGS_SHOWN: usize = 20;

/// A run's quality findings.
fn findings_table(findings: &[Finding]) -> DocTable {
    let mut q = DocTable::new(
        "Quality findings",
        &["severity", "kind", "channel", "row", "t s", "message"],
    );
    for f in findings.iter().take(FINDINGS_SHOWN) {
        q.row(vec![
            Cell::new(json_cell(&f.severity)).tone(if f.severity == Severity::Error {
                Tone::Fail
            } else {
                Tone::Warn
            }),
            Cell::new(json_cell(&f.kind)),
            Cell::new(f.channel.clone().unwrap_or_else(|| "-".into())),
            Cell::new(f.row.map_or("-".into(), |r| r.to_string())),
            Cell::new(fmt(f.t_start_s, 2)),
            Cell::new(f.message.clone()),
        ]);
    }
    q
}

/// Bars above ten times the median are clipped to it (a run whose motion passes near a
/// singular pose needs forces of meganewtons and would flatten every other bar); returns
/// the values and, for each clipped run, `id = value` to name in the title.
fn clip_outliers(ids: &[String], vals: Vec<f64>) -> (Vec<f64>, Vec<String>) {
    let mut sorted: Vec<f64> = vals.iter().copied().filter(|v| *v > 0.0).collect();
    sorted.sort_by(f64::total_cmp);
    let Some(&median) = sorted.get(sorted.len() / 2) else {
        return (vals, Vec::new());
    };
    let cap = 10.0 * median;
    let mut clipped = Vec::new();
    let vals = vals
        .into_iter()
        .zip(ids)
        .map(|(v, id)| {
            if v > cap {
                clipped.push(format!("{id} {v:.2e} kN"));
                cap
            } else {
                v
            }
        })
        .collect();
    (vals, clipped)
}

/// How a run's motion was estimated: the attitude method, the INS's aiding, the heave's
/// band and whether it is a lower bound.
fn motion_method(m: &MotionInfo, v: &ValiditySummary) -> String {
    let method = attitude_name(&m.attitude);
    let aiding = match &m.aiding {
        Some(a) => format!(", aided by {a}"),
        None => String::new(),
    };
    let band = match m.band_hz {
        Some([lo, hi]) => format!("; heave band {lo:.3}-{hi:.2} Hz"),
        None => String::new(),
    };
    let coverage = &v.heave_coverage;
    let observed = match (&coverage.observed_by, coverage.poor) {
        (Some(by), _) => format!(", heave observed to zero frequency by {by}"),
        (None, true) => ", heave a lower bound (poorly observed below the band)".into(),
        _ => String::new(),
    };
    format!("Motion: attitude by {method}{aiding}{band}{observed}.")
}

/// The attitude method's name, as `summary.json` writes it (`methods.motion.attitude.method`).
fn attitude_name(a: &AttitudeMethod) -> &'static str {
    match a {
        AttitudeMethod::Complementary(_) => "complementary",
        AttitudeMethod::Gyro => "gyro",
        AttitudeMethod::Ins(_) => "ins",
    }
}

/// The campaign's washout answer in a sentence or two.
fn washout_answer(w: &crate::washout::CampaignWashout) -> String {
    let stroke = match (w.stroke_needed_m, w.stroke_with_margin_m) {
        (Some([a, b]), Some([am, bm])) => format!(
            " To fit every run raw the actuators would have to range over {a:.3} to {b:.3} m in length{}{}{}.",
            if w.runs_leaving_reach > 0 {
                " at the poses inside the mechanism's reach"
            } else {
                ""
            },
            if am > 0.0 {
                format!(" ({am:.3} to {bm:.3} m with the margin kept free at each end)")
            } else {
                " (no stroke can keep the margin below a length of zero: the largest runs need washout whatever the stroke)".into()
            },
            if w.other_limits_exceeded.is_empty() {
                String::new()
            } else {
                format!(
                    ", if the other limits they exceed ({}) were raised too",
                    w.other_limits_exceeded
                        .iter()
                        .map(|k| limit_name(*k))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        ),
        _ => " No run's raw poses are inside the mechanism's reach: no stroke alone makes one fit raw.".into(),
    };
    let reach = match w.runs_leaving_reach {
        0 => String::new(),
        n => format!(
            " {n} run{} leave{} the mechanism's reach raw ({:.1} s in all): no actuator lets {} fit raw.",
            if n == 1 { "" } else { "s" },
            if n == 1 { "s" } else { "" },
            w.unreachable_s,
            if n == 1 { "it" } else { "them" }
        ),
    };
    format!(
        "Washout: {} of {} analysed runs fit the platform raw, {} fit only washed out, {} do not fit even washed out.{stroke}{reach}",
        w.fit_raw, w.runs, w.need_washout, w.do_not_fit
    )
}

fn washout_cell(r: &RunEntry) -> Cell {
    use crate::washout::Verdict as W;
    match r.washout() {
        Some(a) => match (a.verdict, &a.washout) {
            (W::FitsRaw, _) => Cell::new("none").tone(Tone::Pass),
            (W::FitsWithWashout, Some(x)) => {
                Cell::new(format!("scale {:.2}", x.params.scale)).tone(Tone::Warn)
            }
            _ => Cell::new("does not fit").tone(Tone::Fail),
        },
        None => Cell::new("-"),
    }
}

/// The washout section: the campaign's answer and the parameters of every run.
fn washout_section(
    doc: &mut Document,
    result: &CampaignResult,
    w: &crate::washout::CampaignWashout,
) {
    doc.heading(2, "Washout", Some("washout"));
    doc.paragraph(format!(
        "{} Classical washout (Reid and Nahon 1985): the heave specific force scaled, limited and high-pass filtered, the roll and pitch rates scaled and high-pass filtered, tilt coordination of the low-frequency surge and sway. For a run that does not fit raw, the search picks the scale and cut-offs that keep every actuator limit with the margin and give the best cue fidelity at the rider's head (1 is perfect).",
        washout_answer(w)
    ));
    let mut t = DocTable::new(
        "Washout per run",
        &[
            "run",
            "verdict",
            "limits exceeded raw",
            "scale",
            "heave HP Hz",
            "rotation HP Hz",
            "fidelity",
            "stroke margin m",
        ],
    );
    t.sortable = true;
    for r in &result.runs {
        let Some(a) = r.washout() else { continue };
        let exceeded = a
            .raw
            .exceeded
            .iter()
            .map(|s| limit_name(s.limit))
            .collect::<Vec<_>>()
            .join(", ");
        let (scale, hc, rc, fid, m) = match &a.washout {
            Some(x) => (
                Some(x.params.scale),
                Some(x.params.heave_cutoff_hz),
                Some(x.params.rotation_cutoff_hz),
                Some(x.fidelity.score),
                stroke_margin(&x.margins),
            ),
            None => (
                None,
                None,
                None,
                Some(a.raw_fidelity.score),
                a.raw.margins.as_ref().and_then(stroke_margin),
            ),
        };
        t.row(vec![
            Cell::new(r.id.clone()).link(format!("#run-{}", r.id)),
            washout_cell(r),
            Cell::new(if exceeded.is_empty() {
                "-".into()
            } else {
                exceeded
            }),
            Cell::new(fmt(scale, 2)),
            Cell::new(fmt(hc, 2)),
            Cell::new(fmt(rc, 2)),
            Cell::new(fmt(fid, 3)),
            Cell::new(fmt(m, 3)),
        ]);
    }
    doc.table(t);
}

/// A limit's name as `summary.json` writes it (`stroke_max`, `velocity`, ...).
fn limit_name(k: crate::platform::LimitKind) -> String {
    json_cell(&k)
}

/// The smaller of the two stroke margins, m.
fn stroke_margin(m: &crate::washout::Margins) -> Option<f64> {
    match (m.stroke_low_m, m.stroke_high_m) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// A run's washout: the verdict, parameters, fidelity per cue and margins.
fn run_washout_table(a: &crate::washout::RunAnalysis) -> DocTable {
    let title = match &a.washout {
        Some(w) => format!(
            "Washout needed: scale {:.2}, heave high-pass {} Hz, rotation high-pass {} Hz; cue fidelity {:.3} at the rider's head",
            w.params.scale, w.params.heave_cutoff_hz, w.params.rotation_cutoff_hz, w.fidelity.score
        ),
        None if a.verdict == crate::washout::Verdict::FitsRaw => format!(
            "No washout needed: the raw motion fits; cue fidelity of the raw replay {:.3}",
            a.raw_fidelity.score
        ),
        None => {
            "Does not fit the platform even washed out at the smallest scale; raw replay".into()
        }
    };
    let mut t = DocTable::new(
        title,
        &[
            "cue",
            "correlation",
            "RMS error",
            "RMS boat",
            "RMS simulator",
        ],
    );
    let fid = a.washout.as_ref().map_or(&a.raw_fidelity, |w| &w.fidelity);
    for c in &fid.channels {
        t.row(vec![
            Cell::new(c.channel.clone()),
            Cell::new(fmt(c.correlation, 3)),
            Cell::new(fmt(Some(c.rms_error), 3)),
            Cell::new(fmt(Some(c.rms_boat), 3)),
            Cell::new(fmt(Some(c.rms_sim), 3)),
        ]);
    }
    t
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

#[cfg(test)]
mod tests {
    use super::{attitude_name, clip_outliers, fmt};
    use crate::motion::AttitudeMethod;

    #[test]
    fn attitude_names_are_the_summary_s() {
        for m in [
            AttitudeMethod::Gyro,
            AttitudeMethod::Complementary(Default::default()),
            AttitudeMethod::Ins(Default::default()),
        ] {
            let v = serde_json::to_value(m).unwrap();
            assert_eq!(v["method"], attitude_name(&m));
        }
    }

    #[test]
    fn numbers_that_round_to_zero_have_no_sign() {
        assert_eq!(fmt(Some(-0.0), 2), "0.00");
        assert_eq!(fmt(Some(-0.004), 2), "0.00");
        assert_eq!(fmt(Some(-0.006), 2), "-0.01");
        assert_eq!(fmt(Some(-12.5), 1), "-12.5");
        assert_eq!(fmt(None, 1), "-");
    }

    #[test]
    fn bars_beyond_ten_medians_are_clipped_and_named() {
        let ids: Vec<String> = ["a", "b", "c", "d"].map(String::from).to_vec();
        let (v, clipped) = clip_outliers(&ids, vec![4.0, 5.0, 6.0, 8.0e6]);
        // Median of the four (upper middle) is 6: the cap is 60.
        assert_eq!(v, vec![4.0, 5.0, 6.0, 60.0]);
        assert_eq!(clipped, vec!["d 8.00e6 kN".to_string()]);
        let (v, clipped) = clip_outliers(&ids, vec![4.0, 5.0, 6.0, 7.0]);
        assert_eq!(v, vec![4.0, 5.0, 6.0, 7.0]);
        assert!(clipped.is_empty());
    }
}
