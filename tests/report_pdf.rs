//! The PDF: page count from our layout, from the file itself and from poppler's pdfinfo;
//! a long table continues on the next page under its repeated header; page 1 rendered
//! by pdftoppm is not blank. Poppler checks skip, saying so, when it is not installed.

use crate::report_common;

use std::path::Path;
use std::process::Command;

use report_common as common;
use seakeep::report::{Cell, DocTable, Document, FigureBlock, Tone, pdf};

fn tool(name: &str) -> bool {
    let found = Command::new(name).arg("-v").output().is_ok();
    if !found {
        eprintln!(
            "SKIPPED: `{name}` (poppler-utils) is not installed; install it to run this check"
        );
    }
    found
}

/// Title, verdict, paragraph and a 70-row table (pages 1–2), then a figure (page 3).
fn three_pages() -> Document {
    let mut doc = Document::new("Three-page test report");
    doc.verdict(Tone::Pass, "PASS: every run within the platform's envelope")
        .paragraph("A paragraph long enough to wrap onto a second line, so that the line breaking is exercised by the test as well as the pagination of the table below it.");
    let mut t = DocTable::new("Runs", &["run", "peak roll [°]", "verdict"]);
    for i in 0..70 {
        t.row([
            Cell::new(format!("run-{i:02}")),
            Cell::new(format!("{:.2}", i as f64 * 0.2)),
            Cell::new("pass").tone(Tone::Pass),
        ]);
    }
    doc.table(t).page_break();
    doc.heading(1, "Filter", Some("filter"));
    doc.figure(FigureBlock::from_figure(&common::bode(), "the heave band-pass").unwrap());
    doc
}

fn write(doc: &Document, name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-pdf");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    pdf::write(doc, &path).unwrap();
    path
}

#[test]
fn three_page_document_has_three_pages() {
    let doc = three_pages();
    let out = pdf::render(&doc).unwrap();
    assert_eq!(out.pages, 3);
    assert!(out.bytes.starts_with(b"%PDF-1."));
    assert!(out.bytes.trim_ascii_end().ends_with(b"%%EOF"));
    assert_eq!(pdf::count_pages(&out.bytes), 3);
    let path = write(&doc, "three.pdf");
    if tool("pdfinfo") {
        let info = Command::new("pdfinfo").arg(&path).output().unwrap();
        let info = String::from_utf8_lossy(&info.stdout);
        assert!(
            info.lines()
                .any(|l| l.split_whitespace().eq(["Pages:", "3"])),
            "{info}"
        );
        assert!(info.contains("595.28 x 841.89 pts (A4)"), "{info}");
        assert!(info.contains("Three-page test report"), "{info}");
    }
}

#[test]
fn a_long_table_repeats_its_header_and_keeps_every_row() {
    let path = write(&three_pages(), "table.pdf");
    if !tool("pdftotext") {
        return;
    }
    let page_text = |p: u32| {
        let out = Command::new("pdftotext")
            .args(["-layout", "-f", &p.to_string(), "-l", &p.to_string()])
            .arg(&path)
            .arg("-")
            .output()
            .unwrap();
        String::from_utf8(out.stdout).unwrap()
    };
    let (p1, p2, p3) = (page_text(1), page_text(2), page_text(3));
    assert!(
        p1.contains("peak roll [°]") && p2.contains("peak roll [°]"),
        "header on both pages"
    );
    let rows = |t: &str| {
        t.lines()
            .filter(|l| l.trim_start().starts_with("run-"))
            .count()
    };
    assert_eq!(rows(&p1) + rows(&p2), 70, "every row, once");
    assert!(rows(&p1) > 30 && rows(&p2) > 0);
    assert!(p1.contains("page 1 of 3") && p3.contains("page 3 of 3"));
    // The figure's text is real text: its axis label is extractable.
    assert!(p3.contains("frequency [Hz]"), "{p3}");
}

#[test]
fn page_one_renders_and_is_not_blank() {
    let path = write(&three_pages(), "page1.pdf");
    if !tool("pdftoppm") {
        return;
    }
    let prefix = path.with_extension("");
    let status = Command::new("pdftoppm")
        .args(["-png", "-r", "60", "-f", "1", "-l", "1", "-singlefile"])
        .arg(&path)
        .arg(&prefix)
        .status()
        .unwrap();
    assert!(status.success());
    let png = std::fs::read(prefix.with_extension("png")).unwrap();
    let ((width, height), inked) = common::count_pixels(png, |p| p[..3].iter().any(|&v| v < 200));
    // A4 at 60 dpi: 595.28 pt × 841.89 pt → 496.07 × 701.6 px, which pdftoppm rounds up.
    assert_eq!((width, height), (497, 702));
    let share = inked as f64 / (width * height) as f64;
    assert!((0.02..0.5).contains(&share), "{share:.3} of page 1 inked");
}

#[test]
fn bad_tables_and_svgs_are_errors_naming_them() {
    let mut doc = Document::new("bad");
    let mut t = DocTable::new("Runs", &["run", "peak"]);
    t.row(["r1", "1.0"]).row(["r2"]);
    doc.table(t);
    let err = pdf::render(&doc).unwrap_err();
    assert_eq!(
        err.to_string(),
        "table 'Runs': row 2 has 1 cells but the header has 2"
    );
    let mut doc = Document::new("bad svg");
    doc.figure(FigureBlock {
        caption: "broken".into(),
        svg: "<svg".into(),
        href: None,
    });
    let err = pdf::render(&doc).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("figure 'broken': SVG does not parse"),
        "{err}"
    );
}

#[test]
fn the_demo_report_has_cover_table_and_run_pages() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-demo");
    let files = common::write_demo(&dir).unwrap();
    assert_eq!(files.len(), 2 * common::sample_figures().len() + 2);
    let bytes = std::fs::read(dir.join("report.pdf")).unwrap();
    // The runs table links each run id to its section; the demo has sections for two.
    let links = bytes.windows(13).filter(|w| w == b"/Subtype/Link").count();
    assert_eq!(links, 2, "one link per run section");
    // Cover and 40-row table: 2 pages; two runs of 6 figures, one to three a page.
    let pages = pdf::count_pages(&bytes);
    assert!((2 + 2 * 2..=2 + 2 * 6).contains(&pages), "{pages} pages");
    if tool("pdfinfo") {
        let info = Command::new("pdfinfo")
            .arg(dir.join("report.pdf"))
            .output()
            .unwrap();
        let info = String::from_utf8_lossy(&info.stdout);
        assert!(
            info.lines().any(|l| l
                .split_whitespace()
                .eq(["Pages:".to_owned(), pages.to_string()])),
            "{info}"
        );
    }
}
