//! The short fuzz run (issue 15): structure-aware mutation of the real fixtures through
//! the entry points of the fuzz targets (`fuzz/src/readers.rs`, included here as
//! `crate::fuzz_harness`). Byte flips, truncation, duplicated, deleted and swapped lines,
//! numeric cells and TOML values replaced by `inf`, `nan`, `1e400`, huge or empty, a
//! UTF-8 BOM, inserted bytes. Each harness function panics when a reader panics, returns
//! an error of more than one line, or returns something inconsistent.
//!
//! The readers that put records on a time base (`ingest::load`) are mutated everywhere
//! but in their clock: a mutated input whose clock jumps (a time span over ten times the
//! fixture's, a non-finite time, another date) is left out here, because an open bug
//! turns it into a grid of ~1e8-1e13 samples (issue 15 item 1, an abort or OOM; and item
//! 3, an overflow in `align::line_sums`): the fuzz targets mutate the clock too, and the
//! inputs they found are under `tests/fuzz_regressions/` with ignored tests until fixed.
//!
//! Bounded to a few seconds in `cargo test` (`CASES` cases per reader on the first lines
//! of each fixture); `SEAKEEP_FUZZ_CASES=N` runs N per reader (the long proptest run
//! beside `cargo fuzz`, see `fuzz/README.md`). Inputs that once crashed a target are under
//! `tests/fuzz_regressions/<target>/` and are fed by [`regressions_do_not_crash`].

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};

use crate::fuzz_harness as h;

/// Cases per reader in `cargo test`.
const CASES: u32 = 24;

fn config() -> Config {
    let cases = std::env::var("SEAKEEP_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES);
    Config {
        cases,
        max_shrink_iters: 256,
        failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel(
            "proptest-regressions",
        ))),
        ..Config::default()
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The first `lines` lines of a file of the repository (all of it with `usize::MAX`).
fn head(rel: &str, lines: usize) -> Vec<u8> {
    let bytes = std::fs::read(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let end = bytes
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .nth(lines.saturating_sub(1))
        .map_or(bytes.len(), |(i, _)| i + 1);
    bytes[..end].to_vec()
}

/// Texts that break numbers: non-finite, out of range, huge, empty, not a number.
const BAD_NUMBERS: &[&str] = &[
    "inf",
    "-inf",
    "nan",
    "NaN",
    "1e400",
    "-1e400",
    "1e308",
    "4.9e-324",
    "18446744073709551616",
    "99999999999999999999999999",
    "-0",
    "",
    "x",
    "\"",
    "\"1\"",
    "0x10",
    "1,5",
    "--1",
    "1e",
    "+",
];

/// One structure-aware edit of a text-like input.
#[derive(Debug, Clone)]
enum Edit {
    /// XOR a byte (index modulo the length).
    Flip(usize, u8),
    /// Cut the input at a fraction (per mille) of its length.
    Truncate(u16),
    /// Repeat a line (index modulo the line count).
    DuplicateLine(usize),
    /// Delete a line.
    DeleteLine(usize),
    /// Swap a line with the next.
    SwapLines(usize),
    /// Replace the `cell`th numeric token of a line by a bad number.
    Number(usize, usize, usize),
    /// A UTF-8 byte-order mark in front.
    Bom,
    /// Insert bytes at a position.
    Insert(usize, Vec<u8>),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1..=255u8).prop_map(|(i, m)| Edit::Flip(i, m)),
        (0..1000u16).prop_map(Edit::Truncate),
        any::<usize>().prop_map(Edit::DuplicateLine),
        any::<usize>().prop_map(Edit::DeleteLine),
        any::<usize>().prop_map(Edit::SwapLines),
        (any::<usize>(), any::<usize>(), 0..BAD_NUMBERS.len())
            .prop_map(|(l, c, k)| Edit::Number(l, c, k)),
        Just(Edit::Bom),
        (
            any::<usize>(),
            prop_oneof![
                proptest::collection::vec(any::<u8>(), 1..8),
                Just(b"\n".to_vec()),
                Just(b"\"".to_vec()),
                Just(b"\r\n".to_vec()),
                Just(b"\0".to_vec()),
            ]
        )
            .prop_map(|(i, b)| Edit::Insert(i, b)),
    ]
}

/// Byte ranges of the lines (without their `\n`).
fn lines(data: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, b) in data.iter().enumerate() {
        if *b == b'\n' {
            out.push((start, i));
            start = i + 1;
        }
    }
    if start < data.len() {
        out.push((start, data.len()));
    }
    out
}

/// Byte ranges of the numeric tokens of `line` (digits with sign, point and exponent).
fn numbers(line: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < line.len() {
        let starts = line[i].is_ascii_digit()
            || (matches!(line[i], b'-' | b'+' | b'.')
                && line.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && (i == 0 || !line[i - 1].is_ascii_alphanumeric()) {
            let s = i;
            i += 1;
            while i < line.len()
                && (line[i].is_ascii_digit()
                    || matches!(line[i], b'.' | b'e' | b'E')
                    || (matches!(line[i], b'-' | b'+') && matches!(line[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

fn apply(data: &mut Vec<u8>, e: &Edit) {
    let ls = lines(data);
    match e {
        Edit::Flip(i, m) if !data.is_empty() => {
            let n = data.len();
            data[i % n] ^= m;
        }
        Edit::Truncate(per_mille) => {
            let at = data.len() * usize::from(*per_mille) / 1000;
            data.truncate(at);
        }
        Edit::DuplicateLine(i) if !ls.is_empty() => {
            let (s, e) = ls[i % ls.len()];
            let mut line = data[s..e].to_vec();
            line.push(b'\n');
            data.splice(s..s, line);
        }
        Edit::DeleteLine(i) if !ls.is_empty() => {
            let (s, e) = ls[i % ls.len()];
            data.drain(s..(e + 1).min(data.len()));
        }
        Edit::SwapLines(i) if ls.len() >= 2 => {
            let k = i % (ls.len() - 1);
            let ((s0, e0), (s1, e1)) = (ls[k], ls[k + 1]);
            let mut both = data[s1..e1].to_vec();
            both.push(b'\n');
            both.extend_from_slice(&data[s0..e0]);
            data.splice(s0..e1, both);
        }
        Edit::Number(l, c, k) if !ls.is_empty() => {
            let (s, e) = ls[l % ls.len()];
            let nums = numbers(&data[s..e]);
            if !nums.is_empty() {
                let (a, b) = nums[c % nums.len()];
                data.splice(s + a..s + b, BAD_NUMBERS[*k].bytes());
            }
        }
        Edit::Bom => {
            data.splice(0..0, [0xEF, 0xBB, 0xBF]);
        }
        Edit::Insert(i, bytes) => {
            let at = i % (data.len() + 1);
            data.splice(at..at, bytes.iter().copied());
        }
        _ => {}
    }
}

/// Up to four edits of one of `seeds`.
fn mutated(seeds: Vec<Vec<u8>>) -> impl Strategy<Value = Vec<u8>> {
    let n = seeds.len();
    (0..n, proptest::collection::vec(edit(), 1..=4)).prop_map(move |(k, edits)| {
        let mut data = seeds[k].clone();
        for e in &edits {
            apply(&mut data, e);
        }
        data
    })
}

/// Byte-level edits only (flips, truncation, inserted bytes): binary formats.
fn mutated_bytes(seeds: Vec<Vec<u8>>) -> impl Strategy<Value = Vec<u8>> {
    let n = seeds.len();
    let byte_edit = prop_oneof![
        4 => (any::<usize>(), 1..=255u8).prop_map(|(i, m)| Edit::Flip(i, m)),
        1 => (0..1000u16).prop_map(Edit::Truncate),
        1 => (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(i, b)| Edit::Insert(i, b)),
    ];
    (0..n, proptest::collection::vec(byte_edit, 1..=10)).prop_map(move |(k, edits)| {
        let mut data = seeds[k].clone();
        for e in &edits {
            apply(&mut data, e);
        }
        data
    })
}

/// A trajectory CSV as `seakeep platform` and `washout` read it, `rows` rows at 100 Hz.
pub fn trajectory_csv(rows: usize, surge_sway: bool) -> Vec<u8> {
    let mut s = String::from("t_s,heave_m,roll_rad,pitch_rad");
    if surge_sway {
        s.push_str(",surge_mps2,sway_mps2");
    }
    s.push('\n');
    for i in 0..rows {
        let t = i as f64 * 0.01;
        let w = std::f64::consts::TAU * 0.5 * t;
        s.push_str(&format!(
            "{t},{},{},{}",
            0.1 * w.sin(),
            0.05 * w.cos(),
            0.03 * (2.0 * w).sin()
        ));
        if surge_sway {
            s.push_str(&format!(",{},{}", 0.5 * w.sin(), 0.2 * w.cos()));
        }
        s.push('\n');
    }
    s.into_bytes()
}

/// ROS 2 IMU messages as CDR, 100 Hz from the fixtures' start.
fn cdr_imu_messages(n: usize) -> Vec<Vec<u8>> {
    (0..n)
        .map(|i| {
            let mut msg = seakeep::ingest::ros2::Imu::default();
            msg.header.stamp =
                seakeep::ingest::ros2::Time::from_seconds(1_780_308_000.0 + i as f64 * 0.01);
            msg.header.frame_id = "imu".into();
            msg.linear_acceleration.z = 9.81 + 0.01 * i as f64;
            msg.angular_velocity.x = 0.001 * i as f64;
            msg.orientation.w = 1.0;
            seakeep::ingest::ros2::encode_cdr(&msg).unwrap()
        })
        .collect()
}

/// Messages length-prefixed for `mcap_cdr`, after its first byte (the message type).
fn records_of(kind: u8, msgs: &[Vec<u8>]) -> Vec<u8> {
    let mut out = vec![kind];
    for m in msgs {
        out.extend_from_slice(&(m.len() as u16).to_le_bytes());
        out.extend_from_slice(m);
    }
    out
}

/// JSON IMU messages, one a line, as the fixture's `/imu/json` topic holds them.
pub fn json_lines(n: usize) -> Vec<u8> {
    let mut s = String::new();
    for i in 0..n {
        let t = 1_780_308_000 + i / 100; // T0_S
        let ns = (i % 100) * 10_000_000;
        s.push_str(&format!(
            "{{\"header\":{{\"stamp\":{{\"sec\":{t},\"nanosec\":{ns}}},\"frame_id\":\"imu\"}},\"acc\":{{\"x\":{},\"y\":0.0,\"z\":9.81}},\"gyr\":{{\"x\":0.0,\"y\":{},\"z\":0.0}}}}\n",
            0.01 * i as f64,
            -0.002 * i as f64
        ));
    }
    s.into_bytes()
}

/// A campaign manifest over the harness's `run.toml`, one inline run and defaults.
const CAMPAIGN: &str = r#"[campaign]
name = "fuzz"
[defaults]
date = "2026-06-01"
[defaults.conditions]
hs_m = 1.0
speed_kn = 30.0
[[run]]
trial = "run.toml"
[[run]]
[run.inline]
id = "inline"
[[run.inline.source]]
path = "imu.csv"
format = "csv"
time = { column = "t", unit = "s" }
[run.inline.source.channels]
accel_x = { column = "ax", unit = "m/s^2" }
"#;

/// The times of the first field of a CSV's data lines (after a header line), parsed.
fn csv_times(data: &[u8], delimiter: u8) -> Vec<f64> {
    let text = String::from_utf8_lossy(data);
    text.lines()
        .skip(1)
        .filter_map(|l| l.split(delimiter as char).next())
        .filter_map(|t| t.trim().parse::<f64>().ok())
        .collect()
}

/// Whether a mutated CSV keeps its clock: finite times spanning at most ten times the
/// seed's (ISO times: the same date).
fn csv_clock_kept(data: &[u8], seed: &[u8], delimiter: u8) -> bool {
    if seed.starts_with(b"stamp") {
        let date = |d: &[u8]| -> Vec<String> {
            let mut v: Vec<String> = String::from_utf8_lossy(d)
                .lines()
                .skip(1)
                .filter_map(|l| l.get(..13).map(str::to_string))
                .collect();
            v.sort();
            v.dedup();
            v
        };
        let (a, b) = (date(data), date(seed));
        return a.iter().all(|d| b.contains(d) || !d.starts_with("20"));
    }
    let span = |t: &[f64]| {
        t.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - t.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let t = csv_times(data, delimiter);
    t.iter().all(|x| x.is_finite()) && span(&t) <= 10.0 * span(&csv_times(seed, delimiter))
}

/// Whether a mutated NMEA log keeps its clock: every RMC date is the fixture's.
fn nmea_clock_kept(data: &[u8]) -> bool {
    String::from_utf8_lossy(data)
        .lines()
        .filter(|l| l.contains("RMC"))
        .all(|l| {
            l.split(',')
                .nth(9)
                .is_none_or(|d| d == "010626" || d.len() != 6)
        })
}

/// Whether mutated JSON messages keep their clock: every `"sec":` within a minute of
/// the fixtures' start and every `"nanosec":` under 1e10.
fn json_clock_kept(data: &[u8]) -> bool {
    let text = String::from_utf8_lossy(data);
    let values = |key: &'static str| {
        text.match_indices(key).map(|(i, m)| {
            let rest = &text[i + m.len()..];
            let end = rest
                .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
                .unwrap_or(rest.len());
            rest[..end].parse::<f64>().ok()
        })
    };
    values("\"sec\":").all(|s| s.is_none_or(|s| (s - T0_S).abs() <= 60.0))
        && values("\"nanosec\":").all(|s| s.is_none_or(|s| s.abs() < 1e10))
}

/// Byte edits of CDR IMU records that keep each message's stamp (its first 12 bytes:
/// encapsulation header, sec, nanosec): the rest of every message is flipped, cut or
/// grown, the records' lengths too.
fn mutated_cdr_records(n: usize) -> impl Strategy<Value = Vec<u8>> {
    (
        proptest::collection::vec((any::<usize>(), any::<usize>(), 1..=255u8), 1..=12),
        proptest::collection::vec((any::<usize>(), 0..3u8), 0..=3),
    )
        .prop_map(move |(flips, resizes)| {
            let mut msgs = cdr_imu_messages(n);
            for (m, i, x) in flips {
                let k = m % msgs.len();
                let tail = msgs[k].len() - 12;
                msgs[k][12 + i % tail] ^= x;
            }
            for (m, how) in resizes {
                let k = m % msgs.len();
                match how {
                    0 => {
                        let keep = 12 + m % (msgs[k].len() - 11);
                        msgs[k].truncate(keep);
                    }
                    1 => msgs[k].extend_from_slice(&[0xff; 7]),
                    _ => msgs[k].insert(12, 0x80),
                }
            }
            records_of(0, &msgs)
        })
}

/// The fixtures' start, s.
const T0_S: f64 = 1_780_308_000.0;

/// Uncompressed MCAPs of 40 CDR IMU messages (`/imu/data`) and of 40 JSON ones
/// (`/imu/json`): the seeds of the short `mcap` run. Compressed chunks are left to the
/// fuzz target: a byte flipped inside one makes the mcap crate (0.26) reserve the
/// record length it decompresses unchecked, an abort (see `fuzz/README.md`).
fn uncompressed_mcaps() -> Vec<Vec<u8>> {
    let cdr = cdr_imu_messages(40);
    let cdr: Vec<&[u8]> = cdr.iter().map(Vec::as_slice).collect();
    let json = json_lines(40);
    let json: Vec<&[u8]> = json
        .split(|&b| b == b'\n')
        .filter(|l| !l.is_empty())
        .collect();
    vec![
        h::write_mcap(
            "/imu/data",
            seakeep::ingest::ros2::IMU_SCHEMA,
            "ros2msg",
            "cdr",
            &cdr,
            false,
        ),
        h::write_mcap(
            "/imu/json",
            "seakeep.ImuJson",
            "jsonschema",
            "json",
            &json,
            false,
        ),
    ]
}

/// Whether a mutated MCAP keeps its clock: every message's log time and header stamp
/// within a minute of the fixtures' start (read as far as the file reads).
fn mcap_clock_kept(data: &[u8]) -> bool {
    let near = |t: f64| (t - T0_S).abs() <= 60.0;
    let Ok(stream) =
        mcap::MessageStream::new_with_options(data, mcap::read::Options::IgnoreEndMagic.into())
    else {
        return true;
    };
    for m in stream {
        let Ok(m) = m else { break };
        let stamp = match m.channel.message_encoding.as_str() {
            "cdr" => seakeep::ingest::ros2::decode_cdr::<seakeep::ingest::ros2::Imu>(&m.data)
                .ok()
                .map(|x| x.header.stamp.seconds()),
            _ => serde_json::from_slice::<serde_json::Value>(&m.data)
                .ok()
                .and_then(|v| v["header"]["stamp"]["sec"].as_f64()),
        };
        if !near(m.log_time as f64 * 1e-9)
            || !near(m.publish_time as f64 * 1e-9)
            || stamp.is_some_and(|t| !near(t))
        {
            return false;
        }
    }
    true
}

fn fixture(name: &str, lines: usize) -> Vec<u8> {
    head(&format!("tests/fixtures/ingest/{name}"), lines)
}

/// The CSV seeds of the trial readers, read once.
fn frd_seed() -> &'static [u8] {
    static SEED: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    SEED.get_or_init(|| fixture("imu_frd.csv", 200))
}

fn iso_seed() -> &'static [u8] {
    static SEED: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    SEED.get_or_init(|| fixture("imu_iso.csv", 200))
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn csv_fast_path(data in mutated(vec![
        [vec![1u8, 0b1110_0100], fixture("imu_frd.csv", 60)].concat(),
        [vec![0u8, 0b0000_0011], fixture("imu_faults.csv", 60)].concat(),
        [vec![0x82u8, 0b0000_0010], fixture("imu_rate_noheader.tsv", 60)].concat(),
    ])) {
        h::csv_fast(&data);
    }

    #[test]
    fn csv_trial(data in mutated(vec![frd_seed().to_vec()])
        .prop_filter("clock kept", |d| csv_clock_kept(d, frd_seed(), b';'))) {
        h::csv_trial(&data);
    }

    #[test]
    fn csv_polars(data in mutated(vec![iso_seed().to_vec()])
        .prop_filter("clock kept", |d| csv_clock_kept(d, iso_seed(), b','))) {
        h::csv_polars(&data);
    }

    #[test]
    fn nmea(data in mutated(vec![fixture("gps.nmea", 80), fixture("gps_stuck.nmea", 80)])
        .prop_filter("clock kept", |d| nmea_clock_kept(d))) {
        h::nmea(&data);
    }

    #[test]
    fn mcap(data in mutated_bytes(uncompressed_mcaps()).prop_filter("clock kept", |d| mcap_clock_kept(d))) {
        h::mcap(&data);
    }

    #[test]
    fn mcap_cdr(data in mutated_cdr_records(60)) {
        h::mcap_cdr(&data);
    }

    #[test]
    fn cdr(data in mutated_bytes(cdr_imu_messages(3))) {
        h::cdr(&data);
    }

    #[test]
    fn json_messages(data in mutated(vec![json_lines(60)]).prop_filter("clock kept", |d| json_clock_kept(d))) {
        h::json_messages(&data);
    }

    #[test]
    fn trial_toml(data in mutated(vec![
        head("trials/example-csv-nmea.toml", usize::MAX),
        head("trials/example-mcap.toml", usize::MAX),
        b"id = \"t\"\ndate = \"2026-06-01\"\n[conditions]\nhs_m = 1.0\ntp_s = 4.0\n[[source]]\npath = \"imu.csv\"\nformat = \"csv\"\ntime = { column = \"t\", unit = \"s\" }\n[source.channels]\naccel_x = { column = \"ax\", unit = \"m/s^2\" }\n[quality]\njitter_tolerance = 0.2\n".to_vec(),
    ])) {
        h::trial_toml(&data);
    }

    #[test]
    fn campaign_toml(data in mutated(vec![CAMPAIGN.as_bytes().to_vec()])) {
        h::campaign_toml(&data);
    }

    #[test]
    fn platform_toml(data in mutated(vec![head("trials/hsb-platform.toml", usize::MAX)])) {
        h::platform_toml(&data);
    }

    #[test]
    fn filter_toml(data in mutated(vec![
        head("filters/heave-bandpass.toml", usize::MAX),
        head("filters/angle-highpass.toml", usize::MAX),
        head("filters/heave-lowpass.toml", usize::MAX),
    ])) {
        h::filter_toml(&data);
    }

    #[test]
    fn requirement_toml(data in mutated(vec![head("trials/requirements-paper.toml", usize::MAX)])) {
        h::requirement_toml(&data);
    }

    #[test]
    fn washout_toml(data in mutated(vec![head("filters/washout-classical.toml", usize::MAX)])) {
        h::washout_toml(&data);
    }

    #[test]
    fn trajectory(data in mutated(vec![
        [vec![5u8], trajectory_csv(40, false)].concat(),
        [vec![2u8], trajectory_csv(40, true)].concat(),
    ])) {
        h::trajectory(&data);
    }

    #[test]
    fn washout_csv(data in mutated(vec![trajectory_csv(200, true)])) {
        h::washout_csv(&data);
    }
}

/// The harness function of a fuzz target, by the target's name.
fn target(name: &str) -> Option<fn(&[u8])> {
    Some(match name {
        "csv_fast" => h::csv_fast,
        "csv_trial" => h::csv_trial,
        "csv_polars" => h::csv_polars,
        "mcap" => h::mcap,
        "mcap_cdr" => h::mcap_cdr,
        "cdr" => h::cdr,
        "json_messages" => h::json_messages,
        "nmea" => h::nmea,
        "trial_toml" => h::trial_toml,
        "campaign_toml" => h::campaign_toml,
        "platform_toml" => h::platform_toml,
        "filter_toml" => h::filter_toml,
        "requirement_toml" => h::requirement_toml,
        "washout_toml" => h::washout_toml,
        "trajectory" => h::trajectory,
        "washout_csv" => h::washout_csv,
        _ => return None,
    })
}

/// Feeds every input under `dir/<target>/` to its target; how many.
fn feed(dir: &Path) -> usize {
    let Ok(targets) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut fed = 0;
    for t in targets.flatten() {
        let name = t.file_name().to_string_lossy().into_owned();
        if !t.path().is_dir() || name == "open" {
            continue;
        }
        let run = target(&name).unwrap_or_else(|| panic!("{name}: no such fuzz target"));
        for input in std::fs::read_dir(t.path()).unwrap().flatten() {
            let bytes = std::fs::read(input.path()).unwrap();
            eprintln!("{}", input.path().display());
            run(&bytes);
            fed += 1;
        }
    }
    fed
}

/// Every input under `tests/fuzz_regressions/<target>/` (a crash the fuzzers found, its
/// bug fixed) goes through its target without a panic.
#[test]
fn regressions_do_not_crash() {
    assert!(feed(&root().join("tests/fuzz_regressions")) >= 8);
}

/// A CDR header whose `frame_id` claims 4 GiB (found by `cdr`; the input is
/// `tests/fuzz_regressions/cdr/frame_id_4gib.cdr`): the decoder allocated and zeroed the
/// length it read before finding the bytes missing, 4 GiB per message. Now an error.
#[test]
fn a_cdr_string_longer_than_its_message_is_an_error() {
    let bytes = std::fs::read(root().join("tests/fuzz_regressions/cdr/frame_id_4gib.cdr")).unwrap();
    let err = seakeep::ingest::ros2::decode_cdr::<seakeep::ingest::ros2::Imu>(&bytes).unwrap_err();
    assert!(err.contains("frame_id of 4294967280 bytes"), "{err}");
    h::cdr(&bytes);
    h::mcap_cdr(
        &[
            [0u8].as_slice(),
            &(bytes.len() as u16).to_le_bytes(),
            &bytes,
        ]
        .concat(),
    );
}

/// The mutations are what they say (so the tests above mutate what they claim).
#[test]
fn edits_do_what_they_say() {
    let mut d = b"t,a\n0,1.5e3\n1,-2\n".to_vec();
    apply(&mut d, &Edit::Number(1, 1, 4));
    assert_eq!(d, b"t,a\n0,1e400\n1,-2\n");
    apply(&mut d, &Edit::DuplicateLine(2));
    assert_eq!(d, b"t,a\n0,1e400\n1,-2\n1,-2\n");
    apply(&mut d, &Edit::DeleteLine(0));
    assert_eq!(d, b"0,1e400\n1,-2\n1,-2\n");
    apply(&mut d, &Edit::SwapLines(0));
    assert_eq!(d, b"1,-2\n0,1e400\n1,-2\n");
    apply(&mut d, &Edit::Bom);
    assert_eq!(&d[..4], b"\xEF\xBB\xBF1");
    apply(&mut d, &Edit::Truncate(500));
    assert_eq!(d.len(), 10);
    assert_eq!(numbers(b"x1,-2.5e-3,a7,+4"), [(3, 10), (14, 16)]);
}
