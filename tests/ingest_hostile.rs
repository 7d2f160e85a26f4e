//! Hostile trial descriptions and manifests (issue 15, items 2 and 7): ids that would
//! write outside a run's directory, a campaign without runs, impossible conditions;
//! each a one-line error naming the file, key and value.

use std::path::PathBuf;

use seakeep::ingest::{Campaign, TrialSpec};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("seakeep-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("imu.csv"), "t,ax\n0,1\n").unwrap();
    dir
}

/// The scratch folder's `imu.csv` as a source: time `t`, `ax` as accel_x.
const IMU_SOURCE: &str = "[[source]]\npath = \"imu.csv\"\nformat = \"csv\"\n[source.time]\ncolumn = \"t\"\nunit = \"s\"\n[source.channels]\naccel_x = { column = \"ax\", unit = \"m/s^2\" }\n";

/// `text` written as the folder's `trial.toml`.
fn write_trial(dir: &std::path::Path, text: &str) -> PathBuf {
    let path = dir.join("trial.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn trial(dir: &std::path::Path, head: &str) -> String {
    match TrialSpec::from_path(write_trial(dir, &format!("{head}\n{IMU_SOURCE}"))) {
        Ok(_) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn ids_starting_with_a_dot_are_refused() {
    let dir = scratch("ids");
    for id in ["..", ".", ".hidden"] {
        let err = trial(&dir, &format!("id = \"{id}\""));
        assert!(
            err.contains("trial.toml") && err.contains("id"),
            "{id}: {err}"
        );
        assert!(err.contains("not starting with '.'"), "{id}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    assert_eq!(trial(&dir, "id = \"run-01.a\""), "");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn impossible_conditions_are_refused_naming_the_key() {
    let dir = scratch("conditions");
    for (key, value) in [
        ("hs_m", "-1.0"),
        ("tp_s", "0.0"),
        ("speed_kn", "-5.0"),
        ("sea_state", "12"),
        ("wave_heading_deg", "inf"),
    ] {
        let err = trial(&dir, &format!("id = \"r\"\n[conditions]\n{key} = {value}"));
        assert!(err.contains(&format!("conditions.{key}")), "{key}: {err}");
    }
    assert_eq!(
        trial(
            &dir,
            "id = \"r\"\n[conditions]\nhs_m = 0.0\ntp_s = 4.0\nspeed_kn = 0.0"
        ),
        ""
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_campaign_without_runs_is_an_error() {
    let dir = scratch("empty");
    let path = dir.join("campaign.toml");
    std::fs::write(&path, "[campaign]\nname = \"empty\"\n").unwrap();
    let err = Campaign::from_path(&path).unwrap_err().to_string();
    assert!(
        err.contains("campaign.toml") && err.contains("without runs"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn infinite_cells_are_out_of_range_and_set_to_nan_with_a_finding() {
    let dir = scratch("inf");
    let mut text = String::from("t,ax\n");
    for i in 0..200 {
        let v = match i {
            50 => "inf".to_string(),
            51 => "-inf".to_string(),
            120 => "1e400".to_string(),
            _ => format!("{:.3}", 0.1 * (i as f64 * 0.3).sin()),
        };
        text.push_str(&format!("{},{v}\n", i as f64 * 0.01));
    }
    std::fs::write(dir.join("imu.csv"), text).unwrap();
    assert_eq!(trial(&dir, "id = \"inf\""), "");
    let spec = TrialSpec::from_path(dir.join("trial.toml")).unwrap();
    let data = seakeep::ingest::load(&spec).unwrap();
    let ax = data.channel("accel_x").unwrap();
    assert_eq!(ax.len(), 200, "no record is dropped");
    for i in [50, 51, 120] {
        assert!(ax[i].is_nan(), "row {i}: {}", ax[i]);
    }
    assert!(
        ax.iter()
            .enumerate()
            .all(|(i, v)| [50, 51, 120].contains(&i) || v.is_finite())
    );
    let out_of_range: Vec<_> = data
        .quality
        .findings
        .iter()
        .filter(|f| f.kind == seakeep::ingest::FindingKind::OutOfRange)
        .collect();
    let rows: u64 = out_of_range.iter().map(|f| f.rows).sum();
    assert_eq!(rows, 3, "{out_of_range:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn nmea_checksum_findings_are_timed_on_the_trials_time_base() {
    // The shipped example's NMEA log has two sentences with a bad checksum; their times
    // were seconds of the day less the date's epoch (-1.78e9 s).
    let spec = TrialSpec::from_path(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/trials/example-csv-nmea.toml"
    ))
    .unwrap();
    let data = seakeep::ingest::load(&spec).unwrap();
    let times: Vec<f64> = data
        .quality
        .findings
        .iter()
        .filter(|f| f.kind == seakeep::ingest::FindingKind::BadChecksum)
        .filter_map(|f| f.t_start_s)
        .collect();
    assert_eq!(times.len(), 2, "{:?}", data.quality.findings);
    let duration = data.quality.duration_s;
    assert!(
        times.iter().all(|t| (0.0..=duration).contains(t)),
        "{times:?} outside 0..{duration} s"
    );
}

/// A 100-Hz CSV of `rows` records, `t(i)` giving each time.
fn imu_csv(dir: &std::path::Path, rows: usize, t: impl Fn(usize) -> String) {
    let mut text = String::from("t,ax\n");
    for i in 0..rows {
        text.push_str(&format!("{},{:.4}\n", t(i), 0.1 * (i as f64 * 0.3).sin()));
    }
    std::fs::write(dir.join("imu.csv"), text).unwrap();
}

fn load(dir: &std::path::Path) -> Result<seakeep::ingest::Ingested, String> {
    let spec = TrialSpec::from_path(dir.join("trial.toml")).map_err(|e| e.to_string())?;
    seakeep::ingest::load(&spec).map_err(|e| e.to_string())
}

fn findings_of(
    data: &seakeep::ingest::Ingested,
    kind: seakeep::ingest::FindingKind,
) -> Vec<&seakeep::ingest::Finding> {
    data.quality
        .findings
        .iter()
        .filter(|f| f.kind == kind)
        .collect()
}

#[test]
fn a_clock_jump_keeps_the_longest_stretch_not_a_grid_across_the_jump() {
    // 300 records, a 10⁶ s jump, 100 more: a grid across it would be 10⁸ samples (the
    // issue's 9.8 GB); the time base keeps the 300 and says it dropped the 100.
    let dir = scratch("jump");
    imu_csv(&dir, 400, |i| {
        let t = i as f64 * 0.01 + if i >= 300 { 1e6 } else { 0.0 };
        format!("{t}")
    });
    assert_eq!(trial(&dir, "id = \"jump\""), "");
    let data = load(&dir).unwrap();
    assert_eq!(data.t_s().len(), 300);
    let gaps = findings_of(&data, seakeep::ingest::FindingKind::Gap);
    let jump = gaps
        .iter()
        .find(|f| f.message.contains("clock jumps"))
        .unwrap_or_else(|| panic!("{gaps:?}"));
    assert_eq!(jump.severity, seakeep::ingest::Severity::Error);
    assert_eq!(jump.rows, 100);
    assert!(
        jump.message.contains("300 of 400 records") && jump.message.contains("row 300"),
        "{}",
        jump.message
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_wild_time_drops_one_record_not_the_rest() {
    // `1e400` reads as infinite, `1e30` is a finite leap: each was the issue's "82 % of
    // the records dropped" (every later time is below it).
    for (cell, kind) in [
        ("1e400", seakeep::ingest::FindingKind::ParseError),
        ("1e30", seakeep::ingest::FindingKind::NonMonotonic),
    ] {
        let dir = scratch("wild-time");
        imu_csv(&dir, 200, |i| {
            if i == 50 {
                cell.to_string()
            } else {
                format!("{}", i as f64 * 0.01)
            }
        });
        assert_eq!(trial(&dir, "id = \"wild\""), "");
        let data = load(&dir).unwrap();
        let t = data.t_s();
        // 199 records on a grid of 200 (the dropped one is a NaN hole).
        assert_eq!(t.len(), 200, "{cell}");
        let ax = data.channel("accel_x").unwrap();
        assert_eq!(ax.iter().filter(|v| v.is_nan()).count(), 1, "{cell}");
        assert!(ax[50].is_nan(), "{cell}");
        let found = findings_of(&data, kind);
        assert_eq!(found.len(), 1, "{cell}: {:?}", data.quality.findings);
        assert_eq!(found[0].rows, 1, "{cell}: {:?}", found[0]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn a_device_as_a_source_is_refused_before_reading() {
    // `/dev/zero` read until memory ran out.
    let dir = scratch("device");
    write_trial(
        &dir,
        &format!(
            "id = \"dev\"\n{}",
            IMU_SOURCE.replace("imu.csv", "/dev/zero")
        ),
    );
    let err = load(&dir).unwrap_err();
    assert!(
        err.contains("/dev/zero") && err.contains("not a regular file"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_byte_order_mark_does_not_hide_the_first_column() {
    let dir = scratch("bom");
    imu_csv(&dir, 100, |i| format!("{}", i as f64 * 0.01));
    let text = std::fs::read_to_string(dir.join("imu.csv")).unwrap();
    std::fs::write(dir.join("imu.csv"), format!("\u{feff}{text}")).unwrap();
    assert_eq!(trial(&dir, "id = \"bom\""), "");
    let data = load(&dir).unwrap();
    assert_eq!(data.t_s().len(), 100);
    assert!(data.channel("accel_x").unwrap()[1].is_finite());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_first_line_that_is_no_header_is_not_echoed() {
    // A system file named by mistake: its first line was printed as "columns are: ...".
    let dir = scratch("echo");
    std::fs::write(
        dir.join("imu.csv"),
        "root:x:0:0:secret:/root:/bin/bash\nx\n",
    )
    .unwrap();
    assert_eq!(trial(&dir, "id = \"echo\""), "");
    let err = load(&dir).unwrap_err();
    assert!(!err.contains("secret"), "{err}");
    assert!(err.contains("not a CSV file"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A trial of the 100-Hz CSV and an NMEA file holding `nmea`.
fn with_nmea(name: &str, nmea: &str) -> seakeep::ingest::Ingested {
    let dir = scratch(name);
    imu_csv(&dir, 200, |i| format!("{}", i as f64 * 0.01));
    std::fs::write(dir.join("gps.nmea"), nmea).unwrap();
    let nmea = "[[source]]\npath = \"gps.nmea\"\nformat = \"nmea\"\n";
    write_trial(&dir, &format!("id = \"nmea\"\n{IMU_SOURCE}{nmea}"));
    let data = load(&dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    data
}

#[test]
fn an_empty_nmea_log_is_a_finding_not_silence() {
    let data = with_nmea("nmea-empty", "");
    let missing = findings_of(&data, seakeep::ingest::FindingKind::Missing);
    assert_eq!(missing.len(), 1, "{:?}", data.quality.findings);
    assert!(
        missing[0].message.contains("the file is empty"),
        "{missing:?}"
    );
    assert_eq!(missing[0].severity, seakeep::ingest::Severity::Error);
}

#[test]
fn a_malformed_nmea_field_is_said_plainly() {
    // A GGA whose latitude is letters, with a correct checksum: the `nmea` crate's error
    // was printed with `{:?}` (`ParsingError(Error(Error { input: ...`).
    let body = "GPGGA,100000.00,27XX.01219,N,05612.01370,E,1,09,0.9,2.5,M,-28.0,M,,";
    let sum = body.bytes().fold(0u8, |c, b| c ^ b);
    let data = with_nmea("nmea-field", &format!("${body}*{sum:02X}\n"));
    let parse = findings_of(&data, seakeep::ingest::FindingKind::ParseError);
    assert_eq!(parse.len(), 1, "{:?}", data.quality.findings);
    let m = &parse[0].message;
    assert!(m.contains("line 1: a field is malformed"), "{m}");
    assert!(!m.contains("Error {") && !m.contains("ParsingError"), "{m}");
}

#[test]
fn toml_errors_are_one_line_with_the_line_and_column() {
    let dir = scratch("toml");
    let path = write_trial(&dir, "id = \"t\"\nthis is not toml\n");
    let err = TrialSpec::from_path(&path).unwrap_err().to_string();
    assert!(
        err.contains("trial.toml") && err.contains("line 2, column 6"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_filter_name_cannot_leave_the_filters_folder() {
    let filters = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/filters"));
    for name in [
        "../Cargo",
        "../filters/heave-highpass",
        "/etc/passwd",
        ".hidden",
    ] {
        let err = seakeep::dsp::spec::FilterSpec::by_name(filters, name)
            .unwrap_err()
            .to_string();
        assert!(err.contains("not a file name"), "{name}: {err}");
    }
    assert!(seakeep::dsp::spec::FilterSpec::by_name(filters, "heave-highpass").is_ok());
}

#[test]
fn an_unreadable_trial_is_set_aside_and_the_campaign_goes_on() {
    let dir = scratch("unreadable");
    assert_eq!(trial(&dir, "id = \"good\""), "");
    std::fs::create_dir_all(dir.join("bad")).unwrap();
    std::fs::write(dir.join("bad/trial.toml"), "id = \"bad\"\nnot toml\n").unwrap();
    let path = dir.join("campaign.toml");
    std::fs::write(
        &path,
        "[[run]]\ntrial = \"gone/trial.toml\"\n[[run]]\ntrial = \"trial.toml\"\n[[run]]\ntrial = \"bad/trial.toml\"\n",
    )
    .unwrap();
    let c = Campaign::from_path(&path).unwrap();
    assert_eq!(c.runs.len(), 1);
    assert_eq!(c.runs[0].index, 1);
    let bad: Vec<_> = c
        .unreadable
        .iter()
        .map(|u| (u.index, u.id.as_str()))
        .collect();
    assert_eq!(bad, [(0, "gone"), (2, "bad")]);
    assert!(c.unreadable[0].error.contains("gone/trial.toml"));
    assert!(c.unreadable[1].error.contains("line 2"));
    let ids: Vec<_> = c.entries().iter().map(|e| e.id().to_string()).collect();
    assert_eq!(ids, ["gone", "good", "bad"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_last_line_without_a_line_break_is_dropped_with_a_warning() {
    // A log cut while written: `-0.000479` cut to `-0` still parses.
    let dir = scratch("cut");
    imu_csv(&dir, 100, |i| format!("{}", i as f64 * 0.01));
    let mut text = std::fs::read_to_string(dir.join("imu.csv")).unwrap();
    text.push_str("1.00,-0");
    std::fs::write(dir.join("imu.csv"), &text).unwrap();
    assert_eq!(trial(&dir, "id = \"cut\""), "");
    let data = load(&dir).unwrap();
    assert_eq!(data.t_s().len(), 100);
    let cut = findings_of(&data, seakeep::ingest::FindingKind::Truncated);
    assert_eq!(cut.len(), 1, "{:?}", data.quality.findings);
    assert!(
        cut[0].message.contains("row 100 (line 102)"),
        "{}",
        cut[0].message
    );
    // With its line break the same file keeps all 101 records.
    text.push('\n');
    std::fs::write(dir.join("imu.csv"), &text).unwrap();
    assert_eq!(load(&dir).unwrap().t_s().len(), 101);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn csv_parse_errors_are_timed_on_the_trials_time_base() {
    // Epoch times in the file: a finding's time was the epoch's (-1.78e9 s) once.
    let dir = scratch("parse-time");
    imu_csv(&dir, 200, |i| {
        format!("{}", 1_780_308_000.0 + i as f64 * 0.01)
    });
    let text = std::fs::read_to_string(dir.join("imu.csv"))
        .unwrap()
        .replacen(",0.0565\n", ",abc\n", 1);
    std::fs::write(dir.join("imu.csv"), &text).unwrap();
    assert_eq!(trial(&dir, "id = \"pt\""), "");
    let data = load(&dir).unwrap();
    let parse = findings_of(&data, seakeep::ingest::FindingKind::ParseError);
    assert_eq!(parse.len(), 1, "{:?}", data.quality.findings);
    let t = parse[0].t_start_s.unwrap();
    assert!((0.0..=2.0).contains(&t), "{t}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_design_f64_cannot_hold_is_refused_not_all_zero() {
    // Ripple 1e6 dB gave an all-zero numerator and fs 1e300 poles at exactly 1, exit 0.
    use seakeep::dsp::design::{BandType, Family, IirSpec};
    let hp = |ripple_db| IirSpec::new(Family::Cheby1 { ripple_db }, 2, BandType::Highpass, &[0.5]);
    let err = hp(1e6).digital_sos(200.0).unwrap_err().to_string();
    assert!(err.contains("the gain is 0"), "{err}");
    let err = hp(0.5).digital_sos(1e300).unwrap_err().to_string();
    assert!(
        err.contains("fs = 1e300 Hz") && err.contains("unit circle"),
        "{err}"
    );
    assert!(hp(0.5).digital_sos(200.0).is_ok());
    // The lowest cutoff of the shipped designs' kind, 0.01 Hz at 200 Hz, is kept.
    assert!(hp(0.5).digital_sos(2e4).is_ok());
}

#[test]
fn two_channels_from_one_column_are_refused_naming_both() {
    // Was "cannot build the frame ... this is a bug".
    let dir = scratch("two-from-one");
    let accel_y = "accel_y = { column = \"ax\", unit = \"m/s^2\" }\n";
    let path = write_trial(&dir, &format!("id = \"two\"\n{IMU_SOURCE}{accel_y}"));
    let err = TrialSpec::from_path(&path).unwrap_err().to_string();
    assert!(
        err.contains("source[0].channels.accel_y")
            && err.contains("already mapped to channel accel_x"),
        "{err}"
    );
    assert!(!err.contains("bug"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
