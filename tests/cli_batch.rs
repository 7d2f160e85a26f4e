//! `seakeep synth` → `seakeep batch` → `seakeep summarize` end to end on a small campaign:
//! every run processed, the tables and reports written, unchanged runs skipped, shards
//! merged.

use crate::common::seakeep;
use std::path::Path;

/// `seakeep batch MANIFEST --out OUT`.
fn batch(manifest: &Path, out: &Path) -> std::process::Output {
    seakeep(&[
        "batch",
        manifest.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

fn csv_rows(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count() - 1
}

#[test]
fn a_small_campaign_is_batched_skipped_and_sharded() {
    let dir = std::env::temp_dir().join(format!("seakeep-batch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let camp = dir.join("camp");
    let out = dir.join("out");
    let (camp_s, out_s) = (camp.to_str().unwrap(), out.to_str().unwrap());
    let o = seakeep(&["synth", "--out", camp_s, "--runs", "4", "--duration", "60"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let manifest = camp.join("campaign.toml");
    let m = manifest.to_str().unwrap();

    let o = seakeep(&["batch", m, "--out", out_s, "--jobs", "2"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "exit {:?}: {stderr}",
        o.status.code()
    );
    assert_eq!(csv_rows(&out.join("summary.csv")), 4);
    for f in ["summary.json", "report.pdf", "index.html"] {
        assert!(out.join(f).metadata().unwrap().len() > 1000, "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["processed"], 4);
    assert_eq!(summary["failed"], 0);
    let run = &summary["runs"][0]["summary"];
    assert_eq!(run["schema"], "seakeep.run-summary/3");
    assert_eq!(run["checks"].as_array().unwrap().len(), 3);
    assert!(run["input_hash"].as_str().unwrap().len() == 64);
    // The washout analysis ran (filters/washout-classical.toml is the batch default):
    // these calm runs fit raw and need none, and the campaign's answer counts them.
    assert_eq!(run["methods"]["washout"], "filters/washout-classical.toml");
    assert_eq!(run["washout"]["verdict"], "fits_raw");
    assert!(run["washout"]["washout"].is_null());
    assert_eq!(summary["washout"]["runs"], 4);
    assert_eq!(summary["washout"]["fit_raw"], 4);
    let table = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "washout").unwrap();
    let first: Vec<&str> = table.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(first[col], "fits_raw");
    let id = summary["runs"][0]["id"].as_str().unwrap();
    for f in [
        "series.parquet",
        "replay.mcap",
        "figures/cues.svg",
        "figures/heave.png",
        "figures/heave.svg",
        "figures/actuators.svg",
    ] {
        assert!(out.join("runs").join(id).join(f).exists(), "{f}");
    }
    // Every figure of every run: the PNG decodes at the report's width, the SVG parses.
    let mut figures = 0;
    for r in summary["runs"].as_array().unwrap() {
        let fig_dir = out
            .join("runs")
            .join(r["id"].as_str().unwrap())
            .join("figures");
        for (stem, _) in seakeep::batch::figures::FIGURES {
            let png = fig_dir.join(format!("{stem}.png"));
            let decoder = png::Decoder::new(std::io::BufReader::new(
                std::fs::File::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display())),
            ));
            let info = decoder.read_info().unwrap();
            assert_eq!(
                info.info().width,
                seakeep::report::DEFAULT_WIDTH_PX,
                "{}",
                png.display()
            );
            assert!(info.info().height > 200);
            let svg = std::fs::read_to_string(fig_dir.join(format!("{stem}.svg"))).unwrap();
            usvg::Tree::from_str(&svg, &usvg::Options::default()).unwrap();
            figures += 1;
        }
    }
    assert_eq!(figures, 4 * seakeep::batch::figures::FIGURES.len());
    // The PDF: a cover and tables, then at least two pages per run.
    let pdf = std::fs::read(out.join("report.pdf")).unwrap();
    assert!(seakeep::report::pdf::count_pages(&pdf) >= 2 + 4 * 2);
    // The HTML table's numbers are the summaries' (heave peak in mm to 0.1, verdict).
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for r in summary["runs"].as_array().unwrap() {
        let id = r["id"].as_str().unwrap();
        let start = html
            .find(&format!("<tr><td><a href=\"#run-{id}\">"))
            .unwrap_or_else(|| panic!("{id} row"));
        let row = &html[start..start + html[start..].find("</tr>").unwrap()];
        let checks = r["summary"]["checks"].as_array().unwrap();
        let heave = checks.iter().find(|c| c["channel"] == "heave").unwrap();
        let peak = format!(">{:.1}<", heave["peak"].as_f64().unwrap());
        assert!(row.contains(&peak), "{row} lacks {peak}");
        let verdict = format!(">{}<", r["summary"]["verdict"].as_str().unwrap());
        assert!(row.contains(&verdict), "{row} lacks {verdict}");
    }

    // 60 s at 200 Hz: the series table has one row per sample.
    let series = out.join("runs").join(id).join("series.parquet");
    use polars::prelude::SerReader;
    let df = polars::prelude::ParquetReader::new(std::fs::File::open(&series).unwrap())
        .finish()
        .unwrap();
    assert_eq!(df.height(), 12_000);

    // Unchanged inputs: skipped.
    let o = seakeep(&["batch", m, "--out", out_s]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(stderr.matches("unchanged, skipped").count(), 4, "{stderr}");

    // Two shards into a fresh directory, then summarize: the same four rows.
    let out2 = dir.join("out2");
    let o2 = out2.to_str().unwrap();
    for k in ["1/2", "2/2"] {
        let o = seakeep(&["batch", m, "--out", o2, "--shard", k]);
        assert!(
            matches!(o.status.code(), Some(0 | 1)),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!out2.join("summary.csv").exists() || k == "2/2");
    }
    let o = seakeep(&["summarize", m, "--out", o2]);
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(csv_rows(&out2.join("summary.csv")), 4);

    // A bad shard is a one-line error, exit 2.
    let o = seakeep(&["batch", m, "--out", o2, "--shard", "3/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--shard"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_campaign_with_unreadable_trials_processes_the_others_and_exits_3() {
    // One missing and one invalid trial file stopped the whole campaign with exit 2.
    let (dir, manifest) = crate::common::small_campaign("broken", "2", "30");
    let (camp, out) = (dir.join("camp"), dir.join("out"));
    let mut text = std::fs::read_to_string(&manifest).unwrap();
    text.push_str(
        "\n[[run]]\ntrial = \"gone/trial.toml\"\n\n[[run]]\ntrial = \"bad/trial.toml\"\n",
    );
    std::fs::write(&manifest, text).unwrap();
    std::fs::create_dir_all(camp.join("bad")).unwrap();
    std::fs::write(camp.join("bad/trial.toml"), "id = \"bad\"\nnot toml\n").unwrap();
    let o = batch(&manifest, &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["processed"], 2);
    assert_eq!(summary["failed"], 2);
    let runs = summary["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    assert_eq!(runs[2]["id"], "gone");
    assert!(
        runs[2]["error"]
            .as_str()
            .unwrap()
            .contains("gone/trial.toml"),
        "{}",
        runs[2]
    );
    assert!(
        runs[3]["error"]
            .as_str()
            .unwrap()
            .contains("line 2, column")
    );
    assert!(stderr.contains("run bad failed"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The fault campaign of issue 15: a clean campaign of 31 runs, then the same with nine
/// more broken in the ways the issue lists, 40 in all. The batch finishes with exit 3,
/// every good run's outputs are byte-identical to the clean batch's, a run that cannot be
/// read or processed has its error in the report, and a run with damaged records is
/// processed with its findings.
#[test]
fn a_fault_campaign_keeps_the_good_runs_byte_identical_and_reports_the_broken() {
    let (dir, manifest) = crate::common::small_campaign("faults", "31", "20");
    let camp = dir.join("camp");
    let clean_out = dir.join("clean");
    let o = batch(&manifest, &clean_out);
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );

    // Broken copies of the first run, each in its own folder with its own id.
    let first = std::fs::read_to_string(&manifest).unwrap();
    let first_dir = first
        .lines()
        .find_map(|l| l.strip_prefix("trial = \""))
        .and_then(|l| l.strip_suffix("/trial.toml\""))
        .unwrap()
        .to_string();
    let src = camp.join(&first_dir);
    let imu = std::fs::read_to_string(src.join("imu.csv")).unwrap();
    let lines: Vec<&str> = imu.lines().collect();
    let edit_imu = |f: &dyn Fn(usize, &str) -> String| {
        let mut s: String = lines
            .iter()
            .enumerate()
            .map(|(i, l)| f(i, l) + "\n")
            .collect();
        if s.is_empty() {
            s.push('\n');
        }
        s
    };
    let with_time = |i: usize, l: &str, t: &str| {
        if i == 0 {
            l.to_string()
        } else {
            format!("{t},{}", l.split_once(',').unwrap().1)
        }
    };
    let jump = edit_imu(&|i, l| {
        if i > lines.len() / 10 {
            let t: f64 = l.split(',').next().unwrap().parse().unwrap();
            with_time(i, l, &format!("{:.6}", t + 1e6))
        } else {
            l.to_string()
        }
    });
    let wild = edit_imu(&|i, l| {
        if i == 500 {
            with_time(i, l, "1e400")
        } else {
            l.to_string()
        }
    });
    let inf = edit_imu(&|i, l| {
        if i == 700 {
            let (t, rest) = l.split_once(',').unwrap();
            format!("{t},inf,{}", rest.split_once(',').unwrap().1)
        } else {
            l.to_string()
        }
    });
    let cut = imu[..imu.len() - 4].to_string();
    let bom = format!("\u{feff}{imu}");
    let trial = std::fs::read_to_string(src.join("trial.toml")).unwrap();
    let id_line = trial
        .lines()
        .find(|l| l.starts_with("id = "))
        .unwrap()
        .to_string();
    let mut extra = String::new();
    let mut broken = |name: &str, trial_text: Option<String>, imu_text: Option<&str>| {
        let d = camp.join(name);
        std::fs::create_dir_all(&d).unwrap();
        for f in ["gps.csv", "gps.nmea"] {
            if src.join(f).exists() {
                std::fs::copy(src.join(f), d.join(f)).unwrap();
            }
        }
        if let Some(t) = imu_text {
            std::fs::write(d.join("imu.csv"), t).unwrap();
        }
        let t = trial_text.unwrap_or_else(|| trial.replace(&id_line, &format!("id = \"{name}\"")));
        std::fs::write(d.join("trial.toml"), t).unwrap();
        extra.push_str(&format!("\n[[run]]\ntrial = \"{name}/trial.toml\"\n"));
    };
    // Cannot be read or processed: an error each.
    broken(
        "bad-toml",
        Some("id = \"bad-toml\"\nnot toml\n".into()),
        Some(&imu),
    );
    broken(
        "device",
        Some(trial.replace(&id_line, "id = \"device\"").replacen(
            "path = \"imu.csv\"",
            "path = \"/dev/zero\"",
            1,
        )),
        None,
    );
    broken("no-imu", None, None);
    // Damaged records: processed, with findings.
    broken("jump", None, Some(&jump));
    broken("wild-time", None, Some(&wild));
    broken("inf-cell", None, Some(&inf));
    broken("cut-line", None, Some(&cut));
    broken("bom", None, Some(&bom));
    extra.push_str("\n[[run]]\ntrial = \"missing/trial.toml\"\n");
    std::fs::write(&manifest, first + &extra).unwrap();

    let out = dir.join("faults");
    let o = batch(&manifest, &out);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let runs = summary["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 31 + 8 + 1);
    let by_id = |id: &str| {
        runs.iter()
            .find(|r| r["id"] == id)
            .unwrap_or_else(|| panic!("{id}"))
    };
    for id in ["bad-toml", "device", "no-imu", "missing"] {
        let e = by_id(id)["error"]
            .as_str()
            .unwrap_or_else(|| panic!("{id}: {}", by_id(id)));
        assert!(!e.is_empty() && !e.contains('\n'), "{id}: {e}");
    }
    for id in ["jump", "wild-time", "inf-cell", "cut-line", "bom"] {
        let r = by_id(id);
        assert!(r["error"].is_null(), "{id}: {r}");
        assert!(r["summary"]["verdict"].is_string(), "{id}");
    }
    assert_eq!(summary["failed"], 4);
    assert_eq!(summary["processed"], 31 + 5);

    // The good runs: byte for byte what the clean batch wrote.
    let clean = crate::common::all_files(&clean_out.join("runs"));
    let faulty = crate::common::all_files(&out.join("runs"));
    let mut compared = 0;
    for (path, bytes) in &clean {
        assert!(
            faulty.get(path) == Some(bytes),
            "{} differs",
            path.display()
        );
        compared += 1;
    }
    assert!(compared >= 31 * 3, "{compared} files");
    let _ = std::fs::remove_dir_all(&dir);
}
