//! The HTML page: structure without a browser, then rendered by headless Chromium
//! (`/usr/bin/chromium`): all rows present after the scripts ran, and clicking a
//! column header (driven by the page's `#sort=` hook) sorts the rows. The browser
//! checks skip, saying so, when Chromium is not installed.

use crate::report_common;

use std::path::{Path, PathBuf};
use std::process::Command;

use report_common as common;
use seakeep::report::html;

fn chromium() -> Option<PathBuf> {
    let found = ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists());
    if found.is_none() {
        eprintln!(
            "SKIPPED: chromium is not installed (apt-get install -y chromium) — the browser checks did not run"
        );
    }
    found
}

fn page() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-html");
    let figures: Vec<_> = common::sample_figures().into_iter().take(2).collect();
    let mut doc = common::sample_document(40, &figures);
    // Inline the first run's figures, link the second's: both paths are exercised.
    let mut k = 0;
    for b in &mut doc.blocks {
        if let seakeep::report::Block::Figure(f) = b {
            if k < 2 {
                f.href = None;
            }
            k += 1;
        }
    }
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("index.html");
    html::write(&doc, &path).unwrap();
    path
}

/// The DOM after the page's scripts ran, with `fragment` in the URL.
fn dump_dom(browser: &Path, page: &Path, fragment: &str) -> String {
    let url = format!("file://{}{fragment}", page.display());
    let out = Command::new(browser)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--dump-dom"])
        .arg(&url)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The text of column `col` of the sortable table's body rows, in DOM order.
fn column(dom: &str, col: usize) -> Vec<String> {
    let body = dom
        .split("<tbody>")
        .nth(1)
        .unwrap()
        .split("</tbody>")
        .next()
        .unwrap();
    body.split("<tr>")
        .skip(1)
        .map(|row| {
            let cell = row.split("<td").nth(col + 1).unwrap();
            let inner = cell
                .split_once('>')
                .unwrap()
                .1
                .split("</td>")
                .next()
                .unwrap();
            // Strip a link.
            let inner = inner.rsplit_once("\">").map_or(inner, |(_, t)| t);
            inner.trim_end_matches("</a>").to_owned()
        })
        .collect()
}

#[test]
fn the_page_is_self_contained() {
    let text = std::fs::read_to_string(page()).unwrap();
    for remote in [
        "src=\"http",
        "href=\"http",
        "src=\"//",
        "href=\"//",
        "url(http",
    ] {
        assert!(!text.contains(remote), "a remote resource: {remote}");
    }
    assert!(!text.contains("<script src"), "scripts are inline");
    assert_eq!(text.matches("<svg").count(), 2, "two figures inlined");
    assert_eq!(
        text.matches("<img src=\"figures/").count(),
        2,
        "two figures linked"
    );
    assert_eq!(text.matches("<tr>").count(), 41, "header and 40 runs");
    assert!(text.contains("<div class=\"verdict fail\">FAIL: 3 of 40 runs"));
    assert!(text.contains("<a href=\"#run-01\">run-01</a>") && text.contains("<h2 id=\"run-01\">"));
}

#[test]
fn chromium_renders_every_row_and_sorts_on_click() {
    let Some(browser) = chromium() else { return };
    let path = page();
    let dom = dump_dom(&browser, &path, "");
    let runs = column(&dom, 0);
    assert_eq!(runs.len(), 40);
    assert_eq!(runs[0], "run-01");
    assert!(
        !dom.contains("data-sorted=\""),
        "unsorted without a fragment"
    );

    // Column 3 (peak roll) descending: two clicks on its header.
    let dom = dump_dom(&browser, &path, "#sort=0.3.desc");
    assert!(dom.contains("data-sorted=\"3:desc\""));
    assert!(dom.contains("aria-sort=\"descending\""));
    let roll: Vec<f64> = column(&dom, 3).iter().map(|v| v.parse().unwrap()).collect();
    assert_eq!(roll.len(), 40);
    assert!(roll.windows(2).all(|w| w[0] >= w[1]), "{roll:?}");
    // The largest peak roll of the sample campaign (6 + 9.6 × 10/10).
    assert!((roll[0] - 15.6).abs() < 1e-9);

    // Verdict column ascending (text): every "fail" before every "pass".
    let dom = dump_dom(&browser, &path, "#sort=0.6.asc");
    let verdicts = column(&dom, 6);
    let fails = verdicts.iter().filter(|v| *v == "fail").count();
    assert!(
        fails > 0 && verdicts[..fails].iter().all(|v| v == "fail"),
        "{verdicts:?}"
    );
    assert!(verdicts[fails..].iter().all(|v| v == "pass"));
}

#[test]
fn chromium_screenshot_is_not_blank() {
    let Some(browser) = chromium() else { return };
    let path = page();
    let shot = path.with_file_name("index.png");
    let status = Command::new(&browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--window-size=1100,1400",
        ])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", path.display()))
        .output()
        .unwrap();
    assert!(status.status.success());
    let png = std::fs::read(&shot).unwrap();
    let (size, dark) = common::count_pixels(png, |p| p[..3].iter().all(|&v| v < 100));
    assert_eq!(size, (1100, 1400));
    assert!(dark > 5000, "only {dark} dark pixels: the page looks empty");
}
