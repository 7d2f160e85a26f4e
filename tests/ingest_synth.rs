//! The built-in synthetic campaign (`seakeep::synth`) read back by ingest: every run's
//! trial loads through the campaign manifest, and the quality report finds exactly the
//! faults the generator injected (kind, file, channel, row, length) and nothing else. The
//! truth is the generator's `truth.json`, written beside each run.

use std::path::Path;

use seakeep::ingest::{Campaign, Finding, FindingKind, load};
use seakeep::synth::{CampaignOptions, generate_campaign};

const FS_HZ: f64 = 200.0;
const DURATION_S: f64 = 60.0;

/// The finding kind ingest reports for a generator fault.
fn kind_of(fault: &str) -> FindingKind {
    match fault {
        "dropout" => FindingKind::Dropout,
        "gap" => FindingKind::Gap,
        "saturation" => FindingKind::Clipped,
        "spike" => FindingKind::Spike,
        "stuck_gps" => FindingKind::Stuck,
        other => panic!("unknown fault {other}"),
    }
}

/// Whether finding `f` reports fault record `rec` of the run in `dir`.
fn reports(f: &Finding, rec: &serde_json::Value, dir: &Path) -> bool {
    let file = rec["file"].as_str().unwrap();
    let sample = rec["sample"].as_u64().unwrap();
    let samples = rec["samples"].as_u64().unwrap();
    let kind = kind_of(rec["kind"].as_str().unwrap());
    // Rows are records of the file: NMEA rows are lines, three sentences per fix.
    let row = if file.ends_with(".nmea") {
        3 * sample
    } else {
        sample
    };
    let channel_ok = match kind {
        FindingKind::Dropout | FindingKind::Gap => f.channel.as_deref() == Some("t"),
        FindingKind::Stuck => f.channel.as_deref() == Some("lat"),
        _ => f.channel.as_deref() == rec["channel"].as_str(),
    };
    f.kind == kind
        && f.file == dir.join(file)
        && channel_ok
        && f.row == Some(row)
        && f.rows == samples
}

#[test]
fn synthetic_campaign_faults_are_found_exactly() {
    let out = std::env::temp_dir().join(format!("seakeep-ingest-synth-{}", std::process::id()));
    let opts = CampaignOptions {
        out_dir: out.clone(),
        runs: 40,
        duration_s: DURATION_S,
        seed: 7,
        fs_hz: FS_HZ,
        ..CampaignOptions::default()
    };
    generate_campaign(&opts).unwrap();
    let campaign = Campaign::from_path(out.join("campaign.toml")).unwrap();
    assert_eq!(campaign.runs.len(), 40);
    let mut faults_seen = 0;
    for run in &campaign.runs {
        let spec = &run.spec;
        let dir = out.join(&spec.id);
        let t = load(spec).unwrap();
        assert_eq!(
            t.frame.height(),
            (DURATION_S * FS_HZ) as usize,
            "{}",
            spec.id
        );
        assert!(
            (t.fs_hz() - FS_HZ).abs() < 1e-3,
            "{}: {}",
            spec.id,
            t.fs_hz()
        );
        assert!(!t.quality.resampled, "{}", spec.id);
        let truth: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("truth.json")).unwrap())
                .unwrap();
        let records = truth["faults"].as_array().unwrap();
        let findings = &t.quality.findings;
        for rec in records {
            let n = findings.iter().filter(|f| reports(f, rec, &dir)).count();
            assert_eq!(
                n, 1,
                "{}: fault {rec} reported {n} times:\n{}",
                spec.id, t.quality
            );
        }
        assert_eq!(
            findings.len(),
            records.len(),
            "{}: findings beyond the injected faults:\n{}",
            spec.id,
            t.quality
        );
        let mut kinds: Vec<&str> = records
            .iter()
            .map(|r| r["kind"].as_str().unwrap())
            .collect();
        kinds.sort_unstable();
        kinds.dedup();
        let expect = run.expect.as_ref().unwrap();
        assert_eq!(kinds, expect.faults, "{}", spec.id);
        faults_seen += records.len();
        // GNSS lands on the IMU's time base inside its coverage, less a stuck receiver's
        // repeated fixes (set to NaN).
        let stuck_s: f64 = records
            .iter()
            .filter(|r| r["kind"] == "stuck_gps")
            .map(|r| r["t_end_s"].as_f64().unwrap() - r["t_start_s"].as_f64().unwrap())
            .sum();
        let finite = t
            .channel("lat")
            .unwrap()
            .iter()
            .filter(|v| v.is_finite())
            .count();
        assert!(
            finite as f64 > 11_000.0 - stuck_s * FS_HZ,
            "{}: {finite} finite latitudes, {stuck_s} s stuck",
            spec.id
        );
    }
    assert!(
        faults_seen >= 7,
        "the plan injects faults into at least 7 runs: {faults_seen}"
    );
    std::fs::remove_dir_all(&out).ok();
}
