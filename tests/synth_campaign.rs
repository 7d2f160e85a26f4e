//! The built-in campaign (issue 5): the plan, the manifest and trial files in the format
//! of `trials/FORMAT.md`, the exceedance flags against the truth's peaks, the injected
//! faults as they appear in the files, and byte-for-byte determinism.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use seakeep::synth::boat::BoatParams;
use seakeep::synth::campaign::{GpsFormat, ImuFormat, RunSpec, plan};
use seakeep::synth::encounter::Heading;
use seakeep::synth::run::simulate_run;
use seakeep::synth::{Fault, generate_runs};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("seakeep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn read_toml(path: &Path) -> toml::Table {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    text.parse()
        .unwrap_or_else(|e| panic!("{}: not TOML: {e}", path.display()))
}

fn strings(v: &toml::Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn plan_spans_sea_state_speed_and_heading_with_mixed_formats_and_faults() {
    let runs = plan(40, 300.0, 200.0, 7);
    assert_eq!(runs.len(), 40);
    let ids: BTreeSet<_> = runs.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(ids.len(), 40, "ids are unique");
    let sea_states: BTreeSet<u8> = runs.iter().map(|r| r.sea_state).collect();
    assert_eq!(sea_states, (1..=5).collect());
    for h in Heading::ALL {
        assert!(runs.iter().filter(|r| r.heading == h).count() >= 4, "{h}");
    }
    assert!(runs.iter().all(|r| (10.0..=45.0).contains(&r.speed_kn)));
    assert!(runs.iter().any(|r| r.speed_kn <= 15.0) && runs.iter().any(|r| r.speed_kn >= 45.0));
    let mcap = runs
        .iter()
        .filter(|r| r.imu_format == ImuFormat::Mcap)
        .count();
    let nmea = runs
        .iter()
        .filter(|r| r.gps_format == GpsFormat::Nmea)
        .count();
    assert!(
        mcap >= 4 && 40 - mcap > 20,
        "CSV for most runs, MCAP for {mcap}"
    );
    assert!(nmea >= 4, "NMEA for {nmea}");
    assert!(runs.iter().all(|r| r.duration_s == 300.0));
    assert!(runs.iter().all(|r| (5.0..=10.0).contains(&r.gnss_hz)));
    let faults: BTreeSet<Fault> = runs.iter().flat_map(|r| r.faults.clone()).collect();
    assert_eq!(
        faults,
        [
            Fault::Dropout,
            Fault::Gap,
            Fault::Saturation,
            Fault::Spike,
            Fault::StuckGps
        ]
        .into_iter()
        .collect()
    );
    for r in &runs {
        // a dropout needs a time column to be seen; a stuck GPS needs a speed channel
        if r.faults
            .iter()
            .any(|f| matches!(f, Fault::Dropout | Fault::Gap))
        {
            assert_ne!(r.imu_format, ImuFormat::CsvNoTime, "{}", r.id);
        }
        if r.faults.contains(&Fault::StuckGps) {
            assert_ne!(r.gps_format, GpsFormat::Mcap, "{}", r.id);
        }
    }
}

#[test]
fn default_length_campaign_has_runs_beyond_the_requirement() {
    // the truth of all 40 five-minute runs (100 Hz to keep the test short: the motion
    // does not depend on the sample rate); the paper's limits, independent of the code
    let (roll_max, pitch_max, heave_max) = (15f64.to_radians(), 15f64.to_radians(), 0.25);
    let mut exceeding = BTreeMap::new();
    for spec in plan(40, 300.0, 100.0, 7) {
        let run = simulate_run(&spec, &BoatParams::default()).unwrap();
        let [h, r, p] = run.truth.peaks();
        let e: Vec<&str> = [
            (h > heave_max, "heave"),
            (r > roll_max, "roll"),
            (p > pitch_max, "pitch"),
        ]
        .into_iter()
        .filter_map(|(x, n)| x.then_some(n))
        .collect();
        if !e.is_empty() {
            exceeding.insert(spec.id.clone(), e);
        }
    }
    assert!(
        (3..=20).contains(&exceeding.len()),
        "some runs, not most, exceed: {exceeding:?}"
    );
    let channels: BTreeSet<&str> = exceeding.values().flatten().copied().collect();
    assert!(
        channels.contains("heave") && channels.len() >= 2,
        "{channels:?}"
    );
}

/// The faulty runs of the plan and two clean ones (MCAP and NMEA), 60 s each.
fn fault_specs() -> Vec<RunSpec> {
    let all = plan(40, 60.0, 200.0, 7);
    [3, 5, 6, 8, 9, 26, 27, 30, 33]
        .into_iter()
        .map(|i| all[i].clone())
        .collect()
}

#[test]
fn manifest_and_trials_follow_the_trial_format_and_flag_what_the_truth_shows() {
    let dir = tmp_dir("manifest");
    let specs = fault_specs();
    generate_runs(&specs, &dir, "test", 7).unwrap();
    let manifest = read_toml(&dir.join("campaign.toml"));
    let keys: BTreeSet<&str> = manifest.keys().map(String::as_str).collect();
    assert_eq!(keys, ["campaign", "run"].into_iter().collect());
    assert_eq!(manifest["campaign"]["seed"].as_integer(), Some(7));
    let runs = manifest["run"].as_array().unwrap();
    assert_eq!(runs.len(), specs.len());
    for (run, spec) in runs.iter().zip(&specs) {
        let run = run.as_table().unwrap();
        let trial_path = dir.join(run["trial"].as_str().unwrap());
        let trial = read_toml(&trial_path);
        let base = trial_path.parent().unwrap();
        assert_eq!(trial["id"].as_str(), Some(spec.id.as_str()));
        check_trial_keys(&trial, base);
        let expect = run["expect"].as_table().unwrap();
        // the truth file and its peaks, read back independently
        let truth = dir.join(expect["truth"].as_str().unwrap());
        let peaks = truth_peaks(&truth);
        let want: BTreeSet<String> = [
            (peaks[0] > 0.25, "heave"),
            (peaks[1] > 15f64.to_radians(), "roll"),
            (peaks[2] > 15f64.to_radians(), "pitch"),
        ]
        .into_iter()
        .filter(|(x, _)| *x)
        .map(|(_, n)| n.to_string())
        .collect();
        let got: BTreeSet<String> = strings(&expect["exceeds"]).into_iter().collect();
        assert_eq!(got, want, "{}: peaks {peaks:?}", spec.id);
        // faults: as planned, and listed with their place in truth.json
        let faults = strings(&expect["faults"]);
        let planned: Vec<String> = spec.faults.iter().map(|f| f.to_string()).collect();
        assert_eq!(faults, planned, "{}", spec.id);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(base.join("truth.json")).unwrap())
                .unwrap();
        let kinds: BTreeSet<String> = json["faults"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["kind"].as_str().unwrap().to_string())
            .collect();
        assert_eq!(kinds, faults.iter().cloned().collect(), "{}", spec.id);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The keys of `trials/FORMAT.md`, per source format, and files that exist.
fn check_trial_keys(trial: &toml::Table, base: &Path) {
    let top = [
        "id",
        "date",
        "description",
        "conditions",
        "reference",
        "source",
    ];
    for k in trial.keys() {
        assert!(top.contains(&k.as_str()), "unknown trial key {k}");
    }
    let cond = trial["conditions"].as_table().unwrap();
    for k in cond.keys() {
        let known = [
            "sea_state",
            "hs_m",
            "tp_s",
            "speed_kn",
            "heading",
            "wave_heading_deg",
            "notes",
        ];
        assert!(known.contains(&k.as_str()), "unknown condition {k}");
    }
    let sources = trial["source"].as_array().unwrap();
    assert!(!sources.is_empty());
    let (mut epoch, mut relative) = (false, false);
    for s in sources {
        let s = s.as_table().unwrap();
        let format = s["format"].as_str().unwrap();
        assert!(base.join(s["path"].as_str().unwrap()).is_file(), "{s:?}");
        let pos = s["position_m"].as_array().unwrap();
        assert_eq!(pos.len(), 3);
        let allowed: &[&str] = match format {
            "csv" => &[
                "path",
                "format",
                "frame",
                "position_m",
                "time_offset_s",
                "delimiter",
                "header",
                "rate_hz",
                "time",
                "channels",
            ],
            "mcap" => &["path", "format", "frame", "position_m", "topic", "time"],
            "nmea" => &["path", "format", "frame", "position_m"],
            other => panic!("format {other}"),
        };
        for k in s.keys() {
            assert!(allowed.contains(&k.as_str()), "{format} source key {k}");
        }
        if format == "csv" {
            assert!(s.contains_key("time") != s.contains_key("rate_hz"));
            for ch in s["channels"].as_table().unwrap().values() {
                let ch = ch.as_table().unwrap();
                assert!(ch.contains_key("column") && ch.contains_key("unit"));
            }
        }
        if format == "mcap" {
            assert_eq!(s["time"]["stamp"].as_str(), Some("header"));
        }
        // sources share a time base: NMEA and MCAP are UTC (epoch); a CSV clock is
        // relative unless shifted by time_offset_s
        if format == "csv" && !s.contains_key("time_offset_s") {
            relative = true;
        } else {
            epoch = true;
        }
    }
    assert!(!(epoch && relative), "mixed time bases: {sources:?}");
}

fn truth_peaks(path: &Path) -> [f64; 3] {
    let mut rdr = csv::Reader::from_path(path).unwrap();
    let h = rdr.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (ih, ir, ip) = (col("heave_m"), col("roll_rad"), col("pitch_rad"));
    let mut peaks = [0.0f64; 3];
    for rec in rdr.records() {
        let rec = rec.unwrap();
        for (p, i) in peaks.iter_mut().zip([ih, ir, ip]) {
            *p = p.max(rec[i].parse::<f64>().unwrap().abs());
        }
    }
    peaks
}

#[test]
fn injected_faults_are_in_the_written_files() {
    let dir = tmp_dir("faults");
    let specs = fault_specs();
    generate_runs(&specs, &dir, "test", 7).unwrap();
    let mut saturated = 0;
    let mut kinds = BTreeSet::new();
    for spec in &specs {
        let base = dir.join(&spec.id);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(base.join("truth.json")).unwrap())
                .unwrap();
        for f in json["faults"].as_array().unwrap() {
            kinds.insert(f["kind"].as_str().unwrap().to_string());
            let kind = f["kind"].as_str().unwrap();
            let file = base.join(f["file"].as_str().unwrap());
            let sample = f["sample"].as_u64().unwrap() as usize;
            let samples = f["samples"].as_u64().unwrap() as usize;
            match kind {
                "dropout" | "gap" => {
                    let t = if spec.imu_format == ImuFormat::Mcap {
                        mcap_times(&file, "/imu/data")
                    } else {
                        csv_column(&file, 0)
                    };
                    let n = (spec.duration_s * spec.fs_hz) as usize;
                    assert_eq!(t.len(), n - samples, "{}", spec.id);
                    let dt = t[sample] - t[sample - 1];
                    let period = t[1] - t[0];
                    assert!(
                        ((dt / period) - (samples + 1) as f64).abs() < 1e-3,
                        "{}",
                        spec.id
                    );
                    assert_eq!(samples < 10, kind == "dropout");
                }
                "spike" => {
                    // CSV SI: gyro_x is column 4, rad/s; the spike stands 3 rad/s out
                    if spec.imu_format == ImuFormat::CsvSi {
                        let g = csv_column(&file, 4);
                        let jump = g[sample] - 0.5 * (g[sample - 1] + g[sample + 1]);
                        assert!((jump - 3.0).abs() < 0.05, "spike of {jump}");
                    }
                }
                "saturation" => {
                    // CSV without time, FLU, g: accel_x..z are columns 0..2, clipped at ±2 g
                    assert_eq!(spec.imu_format, ImuFormat::CsvNoTime);
                    let axis = ["accel_x", "accel_y", "accel_z"]
                        .iter()
                        .position(|c| f["channel"] == *c)
                        .unwrap();
                    let x = csv_column(&file, axis);
                    assert!(x[sample..sample + samples].iter().all(|v| v.abs() == 2.0));
                    assert!(x.iter().all(|v| v.abs() <= 2.0));
                    saturated += samples;
                }
                "stuck_gps" => {
                    let fixes = gps_positions(&file);
                    let stuck = &fixes[sample..sample + samples];
                    assert!(stuck.iter().all(|p| *p == stuck[0]), "{}", spec.id);
                    assert!(samples as f64 / spec.gnss_hz >= 10.0);
                    assert_ne!(fixes[sample + samples], stuck[0]);
                }
                other => panic!("unknown fault {other}"),
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(kinds.len(), 5, "{kinds:?}");
    assert!(saturated >= 3, "{saturated} clipped samples");
}

/// Log times (s since the first) of the messages on `topic` of an MCAP file.
fn mcap_times(path: &Path, topic: &str) -> Vec<f64> {
    let bytes = std::fs::read(path).unwrap();
    let ns: Vec<u64> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| m.log_time)
        .collect();
    ns.iter().map(|t| (t - ns[0]) as f64 * 1e-9).collect()
}

fn csv_column(path: &Path, i: usize) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let delim = if text.lines().next().unwrap().contains(';') {
        ';'
    } else {
        ','
    };
    text.lines()
        .skip(1)
        .map(|l| l.split(delim).nth(i).unwrap().parse().unwrap())
        .collect()
}

/// (lat, lon) text of each fix: from GGA sentences or the CSV's columns.
fn gps_positions(path: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(path).unwrap();
    if path.extension().is_some_and(|e| e == "nmea") {
        text.lines()
            .filter(|l| l.starts_with("$GPGGA"))
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[2].to_string(), f[4].to_string())
            })
            .collect()
    } else {
        text.lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[1].to_string(), f[2].to_string())
            })
            .collect()
    }
}

#[test]
fn same_seed_gives_byte_identical_files_on_any_thread_count() {
    // the first six runs hold every format: CSV in three styles, MCAP, NMEA
    let specs = plan(6, 15.0, 200.0, 42);
    let (a, b, c) = (tmp_dir("det-a"), tmp_dir("det-b"), tmp_dir("det-c"));
    generate_runs(&specs, &a, "det", 42).unwrap();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    one.install(|| generate_runs(&specs, &b, "det", 42))
        .unwrap();
    let (fa, fb) = (crate::common::all_files(&a), crate::common::all_files(&b));
    assert_eq!(
        fa.len(),
        5 * 5 + 4 + 1,
        "{:?}",
        fa.keys().collect::<Vec<_>>()
    );
    assert!(fa.keys().any(|p| p.ends_with("log.mcap")));
    assert!(fa.keys().any(|p| p.ends_with("gps.nmea")));
    for (p, bytes) in &fa {
        assert!(fb.get(p) == Some(bytes), "{} differs", p.display());
    }
    // and another seed gives other data
    let other = plan(6, 15.0, 200.0, 43);
    generate_runs(&other, &c, "det", 43).unwrap();
    let fc = crate::common::all_files(&c);
    let imu = fa.keys().find(|p| p.ends_with("imu.csv")).unwrap();
    assert_ne!(fa.get(imu), fc.get(imu));
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).unwrap();
    }
}
