//! A run's results as other tools read them (issue 16): `series.parquet` read back with
//! polars (columns, nulls outside the stages' windows, values equal to the CSV series to
//! f32 rounding), `replay.mcap` read back with the mcap crate (schemas, channels, message
//! counts, first and last values equal to the run's series, the chunk index), and
//! `seakeep export` from a `--series csv` run giving the same table and a byte-identical
//! replay. `tests/scripts/read_results.py` checks the same files with pandas/pyarrow and
//! the official Python `mcap` reader.

use std::collections::BTreeMap;
use std::path::Path;

use polars::prelude::{DataType, ParquetReader, SerReader};
use seakeep::batch::replay::{SCENE_HZ, SERIES_HZ, TOPICS};

use crate::common::seakeep;

fn read_parquet(path: &Path) -> polars::prelude::DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap())
        .finish()
        .unwrap()
}

fn column(df: &polars::prelude::DataFrame, name: &str) -> Vec<Option<f64>> {
    let c = df.column(name).unwrap().cast(&DataType::Float64).unwrap();
    c.f64().unwrap().iter().collect()
}

fn csv_column(path: &Path, name: &str) -> Vec<f64> {
    let t = seakeep::table::NumericTable::read_csv(path);
    match t {
        Ok(t) => t.column(name).unwrap().to_vec(),
        // platform.csv has a text column (violation): read the named one by hand.
        Err(_) => {
            let mut r = csv::Reader::from_path(path).unwrap();
            let k = r.headers().unwrap().iter().position(|h| h == name).unwrap();
            r.records()
                .map(|rec| rec.unwrap()[k].parse().unwrap())
                .collect()
        }
    }
}

/// One 60-s run of the built-in campaign (a head sea with platform and washout), batched
/// as the demo does and again with `--series csv --no-replay`.
#[test]
fn parquet_and_replay_read_back_and_export_matches_the_batch() {
    let (dir, manifest) = crate::common::small_campaign("results", "1", "60");
    let camp = manifest.parent().unwrap();
    let (a, b) = (dir.join("a"), dir.join("b"));
    for (out, extra) in [(&a, &[][..]), (&b, &["--series", "csv", "--no-replay"][..])] {
        let mut args = vec![
            "batch",
            manifest.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        let o = seakeep(&args);
        assert!(
            matches!(o.status.code(), Some(0 | 1)),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let id = std::fs::read_dir(a.join("runs"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .file_name();
    let (run_a, run_b) = (a.join("runs").join(&id), b.join("runs").join(&id));
    for f in ["motion.csv", "platform.csv", "cues.csv"] {
        assert!(!run_a.join(f).exists(), "{f} beside series.parquet");
        assert!(run_b.join(f).exists(), "{f}");
    }
    assert!(!run_b.join("series.parquet").exists());
    assert!(!run_b.join("replay.mcap").exists());

    // The table: one row per sample, the CSV values to f32 rounding, nulls where the
    // platform and the cues have no sample.
    let df = read_parquet(&run_a.join("series.parquet"));
    let motion_csv = run_b.join("motion.csv");
    let t_csv = csv_column(&motion_csv, "t_s");
    assert_eq!(df.height(), t_csv.len());
    assert_eq!(df.height(), 12_000);
    assert_eq!(df.column("t_s").unwrap().dtype(), &DataType::Float64);
    assert_eq!(df.column("heave_m").unwrap().dtype(), &DataType::Float32);
    let t = column(&df, "t_s");
    assert!(t.iter().zip(&t_csv).all(|(a, b)| a.unwrap() == *b));
    for name in ["heave_m", "roll_rate_radps", "a_up_mps2"] {
        let (pq, csv) = (column(&df, name), csv_column(&motion_csv, name));
        for (p, c) in pq.iter().zip(&csv) {
            let p = p.unwrap();
            assert!(
                (p - c).abs() <= 6e-8 * c.abs() + 1e-30,
                "{name}: {p} vs {c}"
            );
        }
    }
    let valid_csv = csv_column(&motion_csv, "valid");
    let valid: Vec<bool> = df
        .column("valid")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .map(Option::unwrap)
        .collect();
    assert!(valid.iter().zip(&valid_csv).all(|(v, c)| *v == (*c == 1.0)));
    let platform_csv = run_b.join("platform.csv");
    let tp = csv_column(&platform_csv, "t_s");
    let force = csv_column(&platform_csv, "force2_n");
    let f_pq = column(&df, "force2_n");
    assert_eq!(f_pq.iter().filter(|x| x.is_some()).count(), tp.len());
    for (tp, f) in tp.iter().zip(&force) {
        let k = ((tp - t[0].unwrap()) * 200.0).round() as usize;
        let p = f_pq[k].unwrap();
        assert!(
            (p - f).abs() <= 6e-8 * f.abs(),
            "force2 at {tp}: {p} vs {f}"
        );
    }
    assert!(f_pq[0].is_none(), "no platform sample in the edge");
    let cues_csv = run_b.join("cues.csv");
    let sim_heave = column(&df, "sim_heave_m");
    assert_eq!(
        sim_heave.iter().filter(|x| x.is_some()).count(),
        csv_column(&cues_csv, "t_s").len()
    );

    // The replay: its topics, schemas, counts and values.
    let bytes = std::fs::read(run_a.join("replay.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    assert!(!summary.chunk_indexes.is_empty());
    let topics: BTreeMap<String, (u16, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let s = c.schema.as_ref().unwrap();
            (c.topic.clone(), (c.id, s.name.clone(), s.encoding.clone()))
        })
        .collect();
    for (topic, schema) in TOPICS {
        let (_, name, encoding) = &topics[topic];
        assert_eq!(name, schema, "{topic}");
        assert_eq!(encoding, "jsonschema");
    }
    let counts = &summary.stats.as_ref().unwrap().channel_message_counts;
    let count = |topic: &str| counts[&topics[topic].0] as usize;
    let n = df.height();
    let every = (200.0 / SERIES_HZ) as usize;
    let scene_every = (200.0 / SCENE_HZ) as usize;
    assert_eq!(count("/imu"), n);
    assert_eq!(count("/motion"), n.div_ceil(every));
    assert_eq!(count("/platform/pose"), n.div_ceil(every));
    assert_eq!(count("/platform/scene"), n.div_ceil(scene_every));
    // GNSS only where the frame has a fix: its first comes up to a fix period (0.1 s)
    // after the IMU's first sample, so the first 10-Hz slot may have none.
    let gnss = count("/gnss");
    assert!(
        (n.div_ceil(scene_every) - 1..=n.div_ceil(scene_every)).contains(&gnss),
        "{gnss}"
    );
    let legs_due = (0..n).step_by(every).filter(|&k| f_pq[k].is_some()).count();
    assert_eq!(count("/platform/legs"), legs_due);
    let cues_due = (0..n)
        .step_by(every)
        .filter(|&k| sim_heave[k].is_some())
        .count();
    assert_eq!(count("/washout/cues"), cues_due);

    let mut first_last: BTreeMap<String, (serde_json::Value, serde_json::Value)> = BTreeMap::new();
    let mut last_time: BTreeMap<String, u64> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let last = last_time.entry(m.channel.topic.clone()).or_insert(0);
        assert!(
            m.log_time >= *last,
            "{}: messages in time order",
            m.channel.topic
        );
        *last = m.log_time;
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        first_last
            .entry(m.channel.topic.clone())
            .and_modify(|e| e.1 = v.clone())
            .or_insert((v.clone(), v));
    }
    // The replay writes 6 significant digits: equal to the table's values within 5e-6
    // relative (half a unit of the sixth digit).
    let six_digits = |got: f64, want: f64| (got - want).abs() <= 5e-6 * want.abs();
    let heave = column(&df, "heave_m");
    let (first, last) = &first_last["/motion"];
    let k_last = (n - 1) / every * every;
    for (msg, k) in [(first, 0), (last, k_last)] {
        let (got, want) = (msg["heave_m"].as_f64().unwrap(), heave[k].unwrap());
        assert!(
            six_digits(got, want),
            "/motion heave at {k}: {got} vs {want}"
        );
    }
    let expect_ns = (t[k_last].unwrap() - t[0].unwrap()) * 1e9;
    let got_ns = last_time["/motion"] as f64;
    assert!((got_ns - expect_ns).abs() < 1.0, "{got_ns} vs {expect_ns}");
    let k0 = (0..n).step_by(every).find(|&k| f_pq[k].is_some()).unwrap();
    let (legs_first, _) = &first_last["/platform/legs"];
    let (got, want) = (legs_first["force2_n"].as_f64().unwrap(), f_pq[k0].unwrap());
    assert!(
        six_digits(got, want),
        "/platform/legs force2 {got} vs {want}"
    );
    // The pose moves the platform: heave + h0 up, a unit quaternion.
    let (pose, _) = &first_last["/platform/pose"];
    assert_eq!(pose["parent_frame_id"], "base");
    assert_eq!(pose["child_frame_id"], "platform");
    let q: f64 = ["x", "y", "z", "w"]
        .iter()
        .map(|c| pose["rotation"][c].as_f64().unwrap().powi(2))
        .sum();
    assert!((q - 1.0).abs() < 1e-6, "{q}");
    let (scene, _) = &first_last["/platform/scene"];
    let ids: Vec<&str> = scene["entities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["base", "legs", "platform"]);
    // The IMU as read: its first message is the frame's first accel_z (CSV input, g → m/s²).
    let (imu, _) = &first_last["/imu"];
    let az = imu["accel_z_mps2"].as_f64().unwrap();
    assert!((az - 9.8).abs() < 1.0, "{az}");

    // The campaign table as Parquet: summary.csv's row, typed.
    let runs = read_parquet(&a.join("summary.parquet"));
    assert_eq!(runs.height(), 1);
    let csv_text = std::fs::read_to_string(a.join("summary.csv")).unwrap();
    let mut lines = csv_text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let names: Vec<String> = runs
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    assert_eq!(names, header);
    let at = |name: &str| row[header.iter().position(|h| *h == name).unwrap()];
    let peak = column(&runs, "heave_peak_mm")[0].unwrap();
    assert_eq!(peak, at("heave_peak_mm").parse::<f64>().unwrap());
    assert_eq!(
        runs.column("id").unwrap().str().unwrap().get(0),
        Some(at("id"))
    );
    assert_eq!(
        runs.column("platform_fits").unwrap().dtype(),
        &DataType::Boolean
    );
    assert_eq!(
        runs.column("quality_errors").unwrap().dtype(),
        &DataType::Int64
    );

    // export from the CSV run: the same table, the same replay byte for byte.
    let o = seakeep(&["export", run_b.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let df_b = read_parquet(&run_b.join("series.parquet"));
    assert!(df.equals_missing(&df_b), "the tables differ");
    let bytes_b = std::fs::read(run_b.join("replay.mcap")).unwrap();
    assert!(bytes == bytes_b, "the replays differ");
    // And again from the Parquet table: the same replay.
    std::fs::remove_file(run_b.join("replay.mcap")).unwrap();
    let o = seakeep(&["export", run_b.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(run_b.join("replay.mcap")).unwrap() == bytes);

    // A directory that is not a processed run: a one-line error, exit 2.
    let o = seakeep(&["export", camp.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("summary.json"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 10-s example processed without platform or washout: the replay holds only the topics
/// the run has samples for (no channel without messages), every one with messages, and
/// the summary gives no platform verdict.
#[test]
fn a_replay_leaves_out_the_topics_a_run_has_nothing_for() {
    let out = std::env::temp_dir().join(format!("seakeep-replay-10s-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = seakeep(&[
        "process",
        "trials/example-csv-nmea.toml",
        "--out",
        out.to_str().unwrap(),
        "--no-platform",
        "--no-fail",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(out.join("replay.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let counts = &summary.stats.as_ref().unwrap().channel_message_counts;
    let mut topics: Vec<(String, u64)> = summary
        .channels
        .values()
        .map(|c| (c.topic.clone(), counts.get(&c.id).copied().unwrap_or(0)))
        .collect();
    topics.sort();
    let names: Vec<&str> = topics.iter().map(|(t, _)| t.as_str()).collect();
    assert_eq!(names, ["/gnss", "/imu", "/motion"]);
    // 10 s at 200 Hz: every IMU sample, the motion at 25 Hz.
    assert_eq!(topics[1].1, 2000);
    assert_eq!(topics[2].1, 250);
    assert!(topics[0].1 > 0);
    // Without a platform stage the summary says nothing about the fit (it said `true`).
    let text = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(summary["platform"]["fits"], serde_json::Value::Null);
    assert_eq!(summary["platform"]["samples"], 0);
    // The typed summary reads back and writes the same bytes.
    let typed = seakeep::batch::read_summary(&out.join("summary.json"))
        .unwrap()
        .unwrap();
    assert_eq!(typed.platform.fits, None);
    assert_eq!(serde_json::to_string_pretty(&typed).unwrap() + "\n", text);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_summary_that_is_not_a_run_summary_is_a_one_line_error_naming_file_and_field() {
    let dir = std::env::temp_dir().join(format!("seakeep-badsummary-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("summary.json");
    std::fs::write(&path, r#"{"schema": "seakeep.run-summary/3", "id": "x"}"#).unwrap();
    let e = seakeep::batch::read_summary(&path).unwrap_err().to_string();
    assert!(!e.contains('\n'), "{e}");
    assert!(
        e.contains("summary.json") && e.contains("missing field"),
        "{e}"
    );
    std::fs::write(&path, r#"{"schema": "seakeep.run-summary/2", "id": "x"}"#).unwrap();
    let e = seakeep::batch::read_summary(&path).unwrap_err().to_string();
    assert!(
        e.contains("schema seakeep.run-summary/2") && e.contains("/3"),
        "{e}"
    );
    assert!(
        seakeep::batch::read_summary(&dir.join("none.json"))
            .unwrap()
            .is_none()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
