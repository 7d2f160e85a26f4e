//! Trial and campaign files: schema validation (unknown keys, wrong types, bad units name
//! the key and the file), `[defaults]` merge, path resolution, serialization round trip.

use std::path::{Path, PathBuf};

use seakeep::ingest::trial::{Band, Integration, WaveHeading};
use seakeep::ingest::{Campaign, IngestError, SourceSpec, TrialSpec, load};

use crate::common::ingest_fixture as fixture;

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("ingest-trial", name)
}

fn write(dir: &Path, file: &str, body: &str) -> PathBuf {
    let p = dir.join(file);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(&p, body).unwrap();
    p
}

fn rest_source() -> String {
    format!(
        r#"
[[source]]
path = "{}"
format = "csv"
frame = "FRD"
time = {{ column = "t_s", unit = "s" }}
channels.accel_z = {{ column = "az", unit = "g" }}
"#,
        fixture("imu_rest_frd.csv")
    )
}

/// `id = "a"`, `head`, then the rest-IMU source, read from `dir/t.toml`.
fn rest_trial(dir: &Path, head: &str) -> TrialSpec {
    let p = write(
        dir,
        "t.toml",
        &format!("id = \"a\"\n{head}{}", rest_source()),
    );
    TrialSpec::from_path(&p).unwrap()
}

fn err_text(body: &str, name: &str) -> (String, PathBuf) {
    let dir = scratch(name);
    let p = write(&dir, "trial.toml", body);
    let e = TrialSpec::from_path(&p).expect_err("must be rejected");
    (e.to_string(), p)
}

#[test]
fn unknown_top_level_key_names_key_and_file() {
    let (msg, p) = err_text(
        &format!("id = \"a\"\ncolour = 1\n{}", rest_source()),
        "unknown-top",
    );
    assert!(msg.contains("colour"), "{msg}");
    assert!(msg.contains(&p.display().to_string()), "{msg}");
}

#[test]
fn unknown_source_key_names_key() {
    let body = format!("id = \"a\"\n{}sensor_frame = \"FRD\"\n", rest_source());
    let (msg, _) = err_text(&body, "unknown-source");
    assert!(msg.contains("sensor_frame"), "{msg}");
}

#[test]
fn wrong_type_names_key() {
    let body = format!(
        "id = \"a\"\n[conditions]\nhs_m = \"high\"\n{}",
        rest_source()
    );
    let (msg, p) = err_text(&body, "wrong-type");
    assert!(msg.contains("hs_m"), "{msg}");
    assert_eq!(msg.lines().count(), 1, "{msg}");
    assert!(msg.contains(&p.display().to_string()), "{msg}");
}

#[test]
fn bad_units_are_rejected_with_key_path() {
    let body =
        format!("id = \"a\"\n{}", rest_source()).replace("unit = \"g\"", "unit = \"furlong\"");
    let (msg, _) = err_text(&body, "bad-unit");
    assert!(msg.contains("source[0].channels.accel_z.unit"), "{msg}");
    assert!(msg.contains("furlong") && msg.contains("m/s^2, g"), "{msg}");
    let body = format!("id = \"a\"\n{}", rest_source()).replace("unit = \"g\"", "unit = \"knots\"");
    let (msg, _) = err_text(&body, "unit-mismatch");
    assert!(msg.contains("does not measure"), "{msg}");
}

#[test]
fn per_format_keys_are_checked() {
    let body = format!("id = \"a\"\n{}topic = \"/imu\"\n", rest_source());
    let (msg, _) = err_text(&body, "csv-topic");
    assert!(
        msg.contains("source[0]: csv source: unknown field `topic`, expected one of"),
        "{msg}"
    );
    assert_eq!(msg.lines().count(), 1, "{msg}");
    let mcap = |extra: &str| {
        format!(
            "id = \"a\"\n[[source]]\npath = \"{}\"\nformat = \"mcap\"\ntopic = \"/imu\"\n{extra}",
            fixture("imu_zstd.mcap")
        )
    };
    // A key of another format on the second source: named with the source's index.
    let csv_with_topic = rest_source().replace("[[source]]", "[[source]]\ntopic = \"/x\"");
    let body = format!("{}\n{csv_with_topic}", mcap("time = \"log\""));
    let (msg, _) = err_text(&body, "csv-topic-second");
    assert!(
        msg.contains("source[1]: csv source: unknown field `topic`"),
        "{msg}"
    );
    let (msg, _) = err_text(&mcap("delimiter = \";\""), "mcap-delimiter");
    assert!(
        msg.contains("source[0]: mcap source: unknown field `delimiter`"),
        "{msg}"
    );
    let (msg, _) = err_text(&mcap("rate_hz = \"fast\""), "mcap-rate");
    assert!(msg.contains("unknown field `rate_hz`"), "{msg}");
    let body = rest_source().replace("unit = \"s\" }", "unit = \"s\", stamp = \"log\" }");
    let (msg, _) = err_text(&format!("id = \"a\"\n{body}"), "csv-stamp");
    assert!(
        msg.contains("source[0]: csv source: unknown field `stamp`") && msg.contains("time"),
        "{msg}"
    );
    let body = format!("id = \"a\"\n{}position_m = \"here\"\n", rest_source());
    let (msg, _) = err_text(&body, "csv-position-type");
    assert!(
        msg.contains("source[0]: csv source: invalid type")
            && msg.contains("in `position_m`")
            && !msg.contains("in `source`"),
        "{msg}"
    );
    let body = rest_source().replace("format = \"csv\"", "format = \"xls\"");
    let (msg, _) = err_text(&format!("id = \"a\"\n{body}"), "bad-format");
    assert!(msg.contains("source[0]") && msg.contains("`xls`"), "{msg}");
    let body = rest_source().replace("format = \"csv\"\n", "");
    let (msg, _) = err_text(&format!("id = \"a\"\n{body}"), "no-format");
    assert!(
        msg.contains("source[0]") && msg.contains("`format`"),
        "{msg}"
    );
    let body = format!("id = \"a\"\n{}rate_hz = 100.0\n", rest_source());
    let (msg, _) = err_text(&body, "csv-both-times");
    assert!(msg.contains("rate_hz"), "{msg}");
    let body = format!(
        "id = \"a\"\n[[source]]\npath = \"{}\"\nformat = \"mcap\"\n",
        fixture("imu_zstd.mcap")
    );
    let (msg, _) = err_text(&body, "mcap-no-topic");
    assert!(msg.contains("source[0].topic"), "{msg}");
    let body = format!("id = \"a b\"\n{}", rest_source());
    let (msg, _) = err_text(&body, "bad-id");
    assert!(msg.contains("`id`"), "{msg}");
}

#[test]
fn processing_choices_parse_and_default() {
    let spec = rest_trial(
        &scratch("processing"),
        "[processing]\nintegration = \"chain-causal\"\nband_hz = [0.5, 5.0]\n[conditions]\nheading = \"beam\"\n",
    );
    assert_eq!(spec.processing.integration, Integration::ChainCausal);
    assert_eq!(spec.processing.band_hz, Band::Range([0.5, 5.0]));
    assert_eq!(
        spec.processing.heave_filters,
        vec!["heave-highpass", "heave-lowpass"]
    );
    assert_eq!(spec.conditions.heading, Some(WaveHeading::Beam));
    let (msg, _) = err_text(
        &format!(
            "id = \"a\"\n[processing]\nband_hz = \"wide\"\n{}",
            rest_source()
        ),
        "band",
    );
    assert!(msg.contains("band_hz"), "{msg}");
}

#[test]
fn trial_round_trips_through_toml() {
    let dir = scratch("roundtrip");
    let spec = rest_trial(
        &dir,
        "date = \"2026-06-01\"\n[conditions]\nsea_state = 3\nhs_m = 1.0\n",
    );
    let text = toml::to_string(&spec).unwrap();
    let p2 = write(&dir, "t2.toml", &text);
    let mut back = TrialSpec::from_path(&p2).unwrap();
    back.file = spec.file.clone();
    assert_eq!(back, spec);
}

#[test]
fn campaign_merges_defaults_and_resolves_paths() {
    let dir = scratch("campaign");
    // Copy a fixture so relative paths can be checked from two places.
    std::fs::create_dir_all(dir.join("run-01")).unwrap();
    std::fs::copy(fixture("imu_rest_frd.csv"), dir.join("run-01/imu.csv")).unwrap();
    std::fs::copy(fixture("imu_rest_frd.csv"), dir.join("shared.csv")).unwrap();
    write(
        &dir,
        "run-01/trial.toml",
        r#"
id = "run-01"
[conditions]
sea_state = 4
[[source]]
path = "imu.csv"
format = "csv"
frame = "FRD"
time = { column = "t_s", unit = "s" }
channels.accel_z = { column = "az", unit = "g" }
"#,
    );
    let manifest = write(
        &dir,
        "campaign.toml",
        r#"
[campaign]
name = "test"
seed = 7
platform = "platform.toml"

[defaults]
conditions = { sea_state = 3, hs_m = 1.25 }
processing = { integration = "chain" }
quality = { spike_z = 6.0 }

[[run]]
trial = "run-01/trial.toml"
[run.expect]
faults = ["dropout"]
truth = "run-01/truth.csv"

[[run]]
[run.inline]
id = "run-02"
[[run.inline.source]]
path = "shared.csv"
format = "csv"
frame = "FRD"
time = { column = "t_s", unit = "s" }
channels.accel_z = { column = "az", unit = "g" }
"#,
    );
    let c = Campaign::from_path(&manifest).unwrap();
    assert_eq!(c.header.seed, Some(7));
    assert_eq!(c.header.platform, Some(dir.join("platform.toml")));
    assert_eq!(c.runs.len(), 2);
    let r1 = &c.runs[0].spec;
    assert_eq!(r1.conditions.sea_state, Some(4), "the run's own value wins");
    assert_eq!(r1.conditions.hs_m, Some(1.25), "tables merge key by key");
    assert_eq!(r1.processing.integration, Integration::Chain);
    assert_eq!(r1.quality.spike_z, 6.0);
    assert_eq!(r1.sources[0].path(), dir.join("run-01").join("imu.csv"));
    assert_eq!(
        c.runs[0].expect.as_ref().unwrap().truth,
        Some(dir.join("run-01/truth.csv"))
    );
    let r2 = &c.runs[1].spec;
    assert_eq!(r2.conditions.sea_state, Some(3));
    assert_eq!(r2.sources[0].path(), dir.join("shared.csv"));
    for run in &c.runs {
        let t = load(&run.spec).unwrap();
        assert_eq!(t.channel("accel_z").unwrap()[0], 9.80665);
    }
}

#[test]
fn campaign_rejects_duplicate_ids_and_bad_runs() {
    let dir = scratch("campaign-dup");
    let src = rest_source().replace("[[source]]", "[[run.inline.source]]");
    let m = write(
        &dir,
        "c.toml",
        &format!(
            "[[run]]\n[run.inline]\nid = \"x\"\n{src}\n[[run]]\n[run.inline]\nid = \"x\"\n{src}"
        ),
    );
    let e = Campaign::from_path(&m).unwrap_err();
    assert!(
        matches!(e, IngestError::Spec { .. }) && e.to_string().contains("duplicated"),
        "{e}"
    );
    let m = write(&dir, "c2.toml", "[[run]]\nexpect = { faults = [] }\n");
    let e = Campaign::from_path(&m).unwrap_err();
    assert!(e.to_string().contains("run[0]"), "{e}");
    let m = write(&dir, "c3.toml", "[campaign]\nnmae = \"typo\"\n");
    let e = Campaign::from_path(&m).unwrap_err();
    assert!(e.to_string().contains("nmae"), "{e}");
}

#[test]
fn mcap_time_shorthand_equals_the_table_form() {
    let dir = scratch("time-shorthand");
    let source = |time: &str| {
        format!(
            "id = \"s\"\n[[source]]\npath = \"{}\"\nformat = \"mcap\"\ntopic = \"/imu/data\"\ntime = {time}\n",
            fixture("imu_zstd.mcap")
        )
    };
    let short = TrialSpec::from_path(write(&dir, "short.toml", &source("\"log\""))).unwrap();
    let table =
        TrialSpec::from_path(write(&dir, "table.toml", &source("{ stamp = \"log\" }"))).unwrap();
    assert_eq!(short.sources, table.sources);
    let header = TrialSpec::from_path(write(&dir, "header.toml", &source("\"header\""))).unwrap();
    let SourceSpec::Mcap(mcap) = &header.sources[0] else {
        panic!("an MCAP source: {:?}", header.sources[0]);
    };
    assert_eq!(
        mcap.time.as_ref().unwrap().stamp,
        Some(seakeep::ingest::source::Stamp::Header)
    );
    // Log time is 3 ms after the header stamps in this fixture.
    let (a, b) = (load(&short).unwrap(), load(&header).unwrap());
    assert!((a.meta.origin_s - b.meta.origin_s - 0.003).abs() < 1e-6);
    let (msg, p) = err_text(&source("\"stamp\""), "time-bad-shorthand");
    assert!(
        msg.contains("time") && msg.contains("stamp") && msg.contains(&p.display().to_string()),
        "{msg}"
    );
}

/// A trial as `seakeep synth` writes it: a date-time, a relative-clock CSV IMU and an NMEA
/// log in UTC; the CSV clock counts from the date, so the two share the time base.
#[test]
fn relative_clock_counts_from_a_date_time() {
    let dir = scratch("date-time");
    let body = format!(
        "id = \"dt\"\ndate = \"2026-06-01T10:00:00Z\"\n{}\n[[source]]\npath = \"{}\"\nformat = \"nmea\"\n",
        rest_source(),
        fixture("gps.nmea")
    );
    let t = load(&TrialSpec::from_path(write(&dir, "t.toml", &body)).unwrap()).unwrap();
    assert_eq!(
        t.meta.start_utc.as_deref(),
        Some("2026-06-01T10:00:00.000000Z")
    );
    assert_eq!(
        t.quality
            .of_kind(seakeep::ingest::FindingKind::TimeBase)
            .count(),
        0,
        "{}",
        t.quality
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("truth.json")).unwrap()).unwrap();
    let lat: Vec<f64> = v["gps"]["lat"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // 100 Hz IMU over 3 s; GPS fix k at 0.2 k s is grid point 20 k.
    let got = t.channel("lat").unwrap();
    assert_eq!(got.len(), 300);
    for k in [0, 5, 14] {
        assert!((got[20 * k] - lat[k]).abs() < 2e-7, "fix {k}");
    }
    assert!(t.quality.sources[0].time_source.contains("trial's date"));
    // With a plain date the clocks cannot be combined, and the report says why.
    let plain = body.replace("2026-06-01T10:00:00Z", "2026-06-01");
    let t = load(&TrialSpec::from_path(write(&dir, "p.toml", &plain)).unwrap()).unwrap();
    let f: Vec<_> = t
        .quality
        .of_kind(seakeep::ingest::FindingKind::TimeBase)
        .collect();
    assert_eq!(f.len(), 1, "{}", t.quality);
    assert!(f[0].file.ends_with("gps.nmea") && f[0].message.contains("time_offset_s"));
    assert!(t.channel("lat").is_none());
}
