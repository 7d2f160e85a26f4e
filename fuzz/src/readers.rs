//! One function per reader of seakeep, each taking arbitrary bytes: the entry points of
//! the fuzz targets (`fuzz/fuzz_targets/*.rs`, coverage-guided by libFuzzer) and of the
//! structure-aware mutation tests (`tests/fuzz_readers.rs`, proptest), which include
//! this file as a module.
//!
//! Each function feeds the bytes through the reader's public entry point (a file in a
//! per-thread scratch directory under `/dev/shm` when the reader takes a path) and
//! panics when a promise of the README breaks:
//! - no input makes a reader panic (a panic inside is the fuzzer's crash);
//! - an error is one line (no `'\n'` in its Display), and so is every quality finding;
//! - what a reader returns is consistent: columns as long as the rows, a uniform time
//!   base, a decoded message that encodes and decodes to itself.

use std::cell::RefCell;
use std::fmt::Display;
use std::path::{Path, PathBuf};

use seakeep::checks::RequirementSet;
use seakeep::dsp::spec::FilterSpec;
use seakeep::ingest::numeric_csv;
use seakeep::ingest::ros2::{self, Imu, NavSatFix, TwistStamped, TwistWithCovarianceStamped};
use seakeep::ingest::{Campaign, Ingested, TrialSpec};
use seakeep::platform::{Platform, read_trajectory_csv};
use seakeep::washout::{BoatMotion, WashoutSpec};

thread_local! {
    static SCRATCH: RefCell<Option<PathBuf>> = const { RefCell::new(None) };
}

/// This thread's scratch directory: in memory (`/dev/shm`) where there is one.
pub fn scratch() -> PathBuf {
    SCRATCH.with(|s| {
        s.borrow_mut()
            .get_or_insert_with(|| {
                let shm = Path::new("/dev/shm");
                let base = if shm.is_dir() {
                    shm.to_path_buf()
                } else {
                    std::env::temp_dir()
                };
                let thread = format!("{:?}", std::thread::current().id());
                let thread: String = thread.chars().filter(char::is_ascii_digit).collect();
                let dir = base.join(format!("seakeep-fuzz-{}-{thread}", std::process::id()));
                std::fs::create_dir_all(&dir).expect("the scratch directory is created");
                dir
            })
            .clone()
    })
}

/// Writes `bytes` to `name` in the scratch directory; its path.
fn put(name: &str, bytes: &[u8]) -> PathBuf {
    let path = scratch().join(name);
    std::fs::write(&path, bytes).expect("the scratch file is written");
    path
}

/// Panics unless `err` displays as one line.
#[track_caller]
pub fn one_line(what: &str, err: impl Display) {
    let text = err.to_string();
    assert!(
        !text.contains('\n') && !text.contains('\r'),
        "{what}: an error of {} lines: {text:?}",
        text.lines().count()
    );
}

/// The bytes as text the way a TOML reader sees them (it refuses invalid UTF-8 itself).
fn text(data: &[u8]) -> String {
    String::from_utf8_lossy(data).into_owned()
}

// ---------------------------------------------------------------------------------------
// Jumped clocks: once an open bug the loaders' targets stepped around, fixed (the time
// base keeps the longest stretch that fills half its grid, `ingest::align::
// densest_stretch`), so they go through by default. The check stays for bisecting.

static JUMPS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Whether stamps put on one uniform grid stay a grid of at most 2e6 samples: finite,
/// spanning at most 2e6 median intervals. A clock that jumps past that makes
/// `ingest::load` allocate the whole grid (issue 15 item 1, open: an allocation of up to
/// 1e19 bytes, an abort) or overflow the grid index in `align::line_sums` (item 3): the
/// first inputs of every loader target. Skipping them lets the fuzzer look past them.
pub fn grid_bounded(times: &[f64]) -> bool {
    if JUMPS.load(std::sync::atomic::Ordering::Relaxed)
        || std::env::var_os("SEAKEEP_FUZZ_JUMPS").is_some()
    {
        return true;
    }
    if times.iter().any(|t| !t.is_finite()) {
        return false;
    }
    let mut dt: Vec<f64> = times.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    dt.sort_by(f64::total_cmp);
    let Some(&median) = dt.get(dt.len() / 2) else {
        return true;
    };
    let (lo, hi) = times
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| {
            (a.min(t), b.max(t))
        });
    median > 0.0 && (hi - lo) / median <= 2e6 || hi - lo == 0.0
}

/// The first field of each line after the header, as the trial reads times (numbers, or
/// ISO 8601 with `iso`); fields that are neither are left out.
fn first_fields(data: &[u8], delimiter: char, iso: bool) -> Vec<f64> {
    String::from_utf8_lossy(data)
        .lines()
        .skip(1)
        .filter_map(|l| l.split(delimiter).next())
        .map(|f| f.trim().trim_matches('"'))
        .filter_map(|f| {
            if iso {
                seakeep::ingest::csv::parse_iso_s(f)
            } else {
                f.parse::<f64>().ok()
            }
        })
        .collect()
}

/// The header stamp of a CDR message (every type here starts with one).
#[derive(serde::Deserialize)]
struct Stamped {
    header: ros2::Header,
}

// ---------------------------------------------------------------------------------------
// Trials: the log readers through `ingest::load`.

/// The `[source.channels]` of the FRD IMU CSV of the example trial
/// (`tests/fixtures/ingest/imu_frd.csv`: g, deg/s, deg) but its `yaw`; the ingest tests
/// use it too.
pub const FRD_IMU_CHANNELS: &str = r#"[source.channels]
accel_x = { column = "ax_g", unit = "g" }
accel_y = { column = "ay_g", unit = "g" }
accel_z = { column = "az_g", unit = "g" }
gyro_x = { column = "p_dps", unit = "deg/s" }
gyro_y = { column = "q_dps", unit = "deg/s" }
gyro_z = { column = "r_dps", unit = "deg/s" }
roll = { column = "roll_deg", unit = "deg" }
pitch = { column = "pitch_deg", unit = "deg" }
"#;

/// The trial of the FRD IMU CSV (`data.csv`).
fn csv_trial_toml() -> String {
    format!(
        "id = \"fuzz-csv\"\ndate = \"2026-06-01\"\n[[source]]\npath = \"data.csv\"\nformat = \"csv\"\ndelimiter = \";\"\nframe = \"FRD\"\ntime = {{ column = \"time_ms\", unit = \"ms\" }}\n{FRD_IMU_CHANNELS}"
    )
}

/// ISO 8601 times (`imu_iso.csv`): always the polars reader.
const CSV_ISO_TRIAL: &str = r#"id = "fuzz-csv-iso"
[[source]]
path = "data.csv"
format = "csv"
time = { column = "stamp", unit = "iso8601" }
[source.channels]
gyro_x = { column = "gx_dps", unit = "deg/s" }
"#;

const NMEA_TRIAL: &str = r#"id = "fuzz-nmea"
date = "2026-06-01"
[[source]]
path = "data.nmea"
format = "nmea"
"#;

/// The MCAP trials tried on every MCAP input: ROS 2 CDR IMU and NavSatFix topics of the
/// fixtures, and the JSON topic with a field mapping.
const MCAP_TRIALS: [&str; 3] = [
    "id = \"fuzz-mcap-imu\"\n[[source]]\npath = \"data.mcap\"\nformat = \"mcap\"\ntopic = \"/imu/data\"\n",
    "id = \"fuzz-mcap-gps\"\n[[source]]\npath = \"data.mcap\"\nformat = \"mcap\"\ntopic = \"/gps/fix\"\n",
    JSON_TRIAL,
];

const JSON_TRIAL: &str = r#"id = "fuzz-mcap-json"
[[source]]
path = "data.mcap"
format = "mcap"
topic = "/imu/json"
[source.channels]
accel_x = { field = "acc.x", unit = "m/s^2" }
accel_z = { field = "acc.z", unit = "m/s^2" }
gyro_y = { field = "gyr.y", unit = "rad/s" }
"#;

/// The trial file `name` (written once per scratch directory) read back.
fn trial(name: &str, toml: &str) -> TrialSpec {
    let path = scratch().join(name);
    if !path.exists() {
        std::fs::write(&path, toml).expect("the trial is written");
    }
    TrialSpec::from_path(&path).expect("the harness's own trial is valid")
}

/// Loads a trial and checks what came back.
fn load_checked(what: &str, spec: &TrialSpec) {
    match seakeep::ingest::load(spec) {
        Ok(ingested) => check_ingested(what, &ingested),
        Err(e) => one_line(what, e),
    }
}

/// An ingested trial is consistent: one uniform, finite, increasing time base at a finite
/// positive rate, every channel as long, every finding one line.
pub fn check_ingested(what: &str, t: &Ingested) {
    let n = t.frame.height();
    let ts = t.t_s();
    assert_eq!(
        ts.len(),
        n,
        "{what}: time base of {} for {n} rows",
        ts.len()
    );
    assert!(n >= 1, "{what}: an empty frame returned as Ok");
    let fs = t.fs_hz();
    assert!(fs.is_finite() && fs > 0.0, "{what}: {fs} Hz");
    assert!(
        ts.iter().all(|x| x.is_finite()),
        "{what}: a non-finite time in the time base"
    );
    assert!(
        ts.windows(2).all(|w| w[1] > w[0]),
        "{what}: the time base does not increase"
    );
    for name in t.channel_names() {
        if let Some(c) = t.channel(&name) {
            assert_eq!(c.len(), n, "{what}: channel {name} of {} for {n}", c.len());
        }
    }
    for f in &t.quality.findings {
        one_line(what, &f.message);
    }
}

/// The CSV reader as the example trial uses it: the numeric fast path, and polars when a
/// field starts with a quote.
pub fn csv_trial(data: &[u8]) {
    if !grid_bounded(&first_fields(data, ';', false)) {
        return;
    }
    put("data.csv", data);
    load_checked("csv", &trial("csv.toml", &csv_trial_toml()));
}

/// The CSV reader's polars path (ISO 8601 time column).
pub fn csv_polars(data: &[u8]) {
    if !grid_bounded(&first_fields(data, ',', true)) {
        return;
    }
    put("data.csv", data);
    load_checked("csv (polars)", &trial("csv-iso.toml", CSV_ISO_TRIAL));
}

/// The numeric CSV fast path on bytes: the first byte picks the delimiter and header, the
/// second the columns wanted.
pub fn csv_fast(data: &[u8]) {
    let [a, b, rest @ ..] = data else {
        return;
    };
    let delimiter = match a % 8 {
        0 => b',',
        1 => b';',
        2 => b'\t',
        3 => b' ',
        4 => b'|',
        _ => *a,
    };
    let header = a & 0x80 == 0;
    // Up to 4 column indices from the bits of `b` (2 bits each, offset by position).
    let count = usize::from(b & 3) + 1;
    let wanted: Vec<usize> = (0..count)
        .map(|k| usize::from((b >> (2 * k)) & 3) + k)
        .collect();
    match numeric_csv::parse(rest, delimiter, header, &wanted) {
        Ok(Some(cols)) => {
            assert_eq!(cols.values.len(), wanted.len(), "csv_fast: columns");
            assert_eq!(cols.failed.len(), wanted.len(), "csv_fast: failures");
            for (v, f) in cols.values.iter().zip(&cols.failed) {
                assert_eq!(v.len(), cols.rows, "csv_fast: a column's length");
                assert!(
                    f.windows(2).all(|w| w[0] < w[1]),
                    "csv_fast: failed rows out of order"
                );
                assert!(f.iter().all(|&r| r < cols.rows && v[r].is_nan()));
            }
        }
        Ok(None) => {}
        Err(e) => one_line("csv_fast", e),
    }
}

/// The MCAP reader (chunks, compression, CDR and JSON messages) on a whole file, read
/// with each of the fixtures' topic mappings.
pub fn mcap(data: &[u8]) {
    put("data.mcap", data);
    for (k, toml) in MCAP_TRIALS.iter().enumerate() {
        load_checked("mcap", &trial(&format!("mcap-{k}.toml"), toml));
    }
}

/// Splits `data` into length-prefixed records (u16 little-endian length, then bytes); a
/// short last record takes what is left.
fn records(mut data: &[u8]) -> Vec<&[u8]> {
    let mut out = Vec::new();
    while let [lo, hi, rest @ ..] = data {
        let len = usize::from(u16::from_le_bytes([*lo, *hi])).min(rest.len());
        out.push(&rest[..len]);
        data = &rest[len..];
    }
    out
}

/// An MCAP written with the mcap crate (as a recorder would) holding `payloads` on one
/// channel, 10 ms apart from 1.78e9 s; chunks zstd-compressed or not.
pub fn write_mcap(
    topic: &str,
    schema: &str,
    schema_enc: &str,
    enc: &str,
    payloads: &[&[u8]],
    compressed: bool,
) -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let compression = compressed.then_some(mcap::Compression::Zstd);
        let mut w = mcap::WriteOptions::new()
            .compression(compression)
            .create(&mut buf)
            .expect("an MCAP writer");
        let sid = w
            .add_schema(schema, schema_enc, b"")
            .expect("a schema is added");
        let cid = w
            .add_channel(sid, topic, enc, &Default::default())
            .expect("a channel is added");
        for (i, p) in payloads.iter().enumerate() {
            let t = 1_780_308_000_000_000_000 + i as u64 * 10_000_000;
            let header = mcap::records::MessageHeader {
                channel_id: cid,
                sequence: i as u32,
                log_time: t,
                publish_time: t,
            };
            w.write_to_known_channel(&header, p)
                .expect("a message is written");
        }
        w.finish().expect("the MCAP is finished");
    }
    buf.into_inner()
}

/// ROS 2 CDR messages inside a well-formed MCAP: the first byte picks the message type,
/// the rest is length-prefixed message payloads.
pub fn mcap_cdr(data: &[u8]) {
    let [kind, rest @ ..] = data else {
        return;
    };
    let (schema, topic, toml) = match kind % 4 {
        0 => (ros2::IMU_SCHEMA, "/imu/data", MCAP_TRIALS[0]),
        1 => (ros2::NAVSATFIX_SCHEMA, "/gps/fix", MCAP_TRIALS[1]),
        2 => (
            ros2::TWIST_STAMPED_SCHEMA,
            "/vel",
            "id = \"fuzz-mcap-twist\"\n[[source]]\npath = \"data.mcap\"\nformat = \"mcap\"\ntopic = \"/vel\"\n",
        ),
        _ => (
            ros2::TWIST_COV_STAMPED_SCHEMA,
            "/velcov",
            "id = \"fuzz-mcap-twistcov\"\n[[source]]\npath = \"data.mcap\"\nformat = \"mcap\"\ntopic = \"/velcov\"\n",
        ),
    };
    let payloads = records(rest);
    let stamps: Vec<f64> = payloads
        .iter()
        .filter_map(|p| ros2::decode_cdr::<Stamped>(p).ok())
        .map(|m| m.header.stamp.seconds())
        .collect();
    if !grid_bounded(&stamps) {
        return;
    }
    let bytes = write_mcap(topic, schema, "ros2msg", "cdr", &payloads, true);
    put("data.mcap", &bytes);
    load_checked(
        "mcap_cdr",
        &trial(&format!("mcap-cdr-{}.toml", kind % 4), toml),
    );
}

/// JSON messages (one per line of `data`) on an MCAP JSON topic, mapped by fields as
/// the fixture's trial maps them.
pub fn json_messages(data: &[u8]) {
    let payloads: Vec<&[u8]> = data.split(|&b| b == b'\n').collect();
    let stamps: Vec<f64> = payloads
        .iter()
        .filter_map(|p| serde_json::from_slice::<serde_json::Value>(p).ok())
        .filter_map(|v| {
            let s = &v["header"]["stamp"];
            Some(s["sec"].as_f64()? + s["nanosec"].as_f64().unwrap_or(0.0) * 1e-9)
        })
        .collect();
    if !grid_bounded(&stamps) {
        return;
    }
    let bytes = write_mcap(
        "/imu/json",
        "seakeep.ImuJson",
        "jsonschema",
        "json",
        &payloads,
        true,
    );
    put("data.mcap", &bytes);
    load_checked("json_messages", &trial("mcap-json.toml", JSON_TRIAL));
}

/// Re-encodes a decoded message and decodes it again: it must come back bit for bit.
fn cdr_roundtrip<T>(what: &str, data: &[u8])
where
    T: serde::Serialize + for<'de> serde::Deserialize<'de>,
{
    match ros2::decode_cdr::<T>(data) {
        Ok(msg) => {
            let once = ros2::encode_cdr(&msg).expect("a decoded message encodes");
            let again: T = ros2::decode_cdr(&once).expect("an encoded message decodes");
            let twice = ros2::encode_cdr(&again).expect("it encodes again");
            assert_eq!(
                once, twice,
                "{what}: the CDR round trip changed the message"
            );
        }
        Err(e) => one_line(what, e),
    }
}

/// The ROS 2 CDR decoders of the four message types on the bytes.
pub fn cdr(data: &[u8]) {
    cdr_roundtrip::<Imu>("cdr Imu", data);
    cdr_roundtrip::<NavSatFix>("cdr NavSatFix", data);
    cdr_roundtrip::<TwistStamped>("cdr TwistStamped", data);
    cdr_roundtrip::<TwistWithCovarianceStamped>("cdr TwistWithCovarianceStamped", data);
}

/// The NMEA reader (GGA, RMC, VTG, HDT) on a log.
pub fn nmea(data: &[u8]) {
    put("data.nmea", data);
    load_checked("nmea", &trial("nmea.toml", NMEA_TRIAL));
}

// ---------------------------------------------------------------------------------------
// Configuration files.

/// A small valid CSV beside the fuzzed trial and campaign files.
const SMALL_CSV: &str = "t,ax\n0,0.1\n0.01,0.2\n0.02,0.3\n0.03,0.2\n";

/// A trial file. One that reads and only names the CSV beside it is loaded too.
pub fn trial_toml(data: &[u8]) {
    let csv = put("imu.csv", SMALL_CSV.as_bytes());
    let path = put("fuzzed-trial.toml", text(data).as_bytes());
    match TrialSpec::from_path(&path) {
        Ok(spec) => {
            if !spec.sources.is_empty() && spec.sources.iter().all(|s| s.path() == csv) {
                load_checked("trial_toml", &spec);
            }
        }
        Err(e) => one_line("trial_toml", e),
    }
}

/// A campaign manifest, with a valid trial file and its CSV beside it.
pub fn campaign_toml(data: &[u8]) {
    put("imu.csv", SMALL_CSV.as_bytes());
    put(
        "run.toml",
        b"id = \"run\"\n[[source]]\npath = \"imu.csv\"\nformat = \"csv\"\ntime = { column = \"t\", unit = \"s\" }\n[source.channels]\naccel_x = { column = \"ax\", unit = \"m/s^2\" }\n",
    );
    let path = put("campaign.toml", text(data).as_bytes());
    match Campaign::from_path(&path) {
        Ok(c) => {
            // Unreadable runs are set aside with a one-line error; ids stay unique.
            let mut ids: Vec<&str> = c.runs.iter().map(|r| r.spec.id.as_str()).collect();
            ids.extend(c.unreadable.iter().map(|u| u.id.as_str()));
            for u in &c.unreadable {
                assert!(!u.error.contains('\n'), "campaign_toml: {}", u.error);
            }
            let n = ids.len();
            assert!(n > 0, "campaign_toml: a campaign without runs read as Ok");
            ids.sort_unstable();
            ids.dedup();
            assert_eq!(ids.len(), n, "campaign_toml: duplicated run ids accepted");
        }
        Err(e) => one_line("campaign_toml", e),
    }
}

/// A platform configuration; one that reads has a finite home height and solves its
/// home pose.
pub fn platform_toml(data: &[u8]) {
    let path = Path::new("fuzzed-platform.toml");
    match Platform::from_toml_str(&text(data), path) {
        Ok(p) => {
            let h = p.home_height_m();
            assert!(h.is_finite(), "platform_toml: home height {h}");
            let pose = p.pose_from_heave(0.0, 0.0, 0.0);
            if let Err(e) = p.inverse_kinematics(&pose) {
                one_line("platform_toml (home pose)", e);
            }
        }
        Err(e) => one_line("platform_toml", e),
    }
}

/// A filter design file (read, checked and designed by `FilterSpec::from_path`).
pub fn filter_toml(data: &[u8]) {
    let path = put("fuzzed-filter.toml", text(data).as_bytes());
    match FilterSpec::from_path(&path) {
        Ok(spec) => {
            spec.to_iir().expect("a filter that read designs again");
        }
        Err(e) => one_line("filter_toml", e),
    }
}

/// A requirement set; one that reads is checked against a short motion.
pub fn requirement_toml(data: &[u8]) {
    let path = put("fuzzed-requirements.toml", text(data).as_bytes());
    match RequirementSet::from_path(&path) {
        Ok(set) => {
            let t: Vec<f64> = (0..50).map(|i| f64::from(i) * 0.01).collect();
            let x: Vec<f64> = t.iter().map(|t| (6.0 * t).sin()).collect();
            if let Err(e) = set.check(&t, |_| Some(&x[..])) {
                one_line("requirement_toml (check)", e);
            }
        }
        Err(e) => one_line("requirement_toml", e),
    }
}

/// A washout (motion cueing) spec.
pub fn washout_toml(data: &[u8]) {
    let path = Path::new("fuzzed-washout.toml");
    match WashoutSpec::from_toml_str(&text(data), path) {
        Ok(spec) => {
            if let Err(e) = spec.validate(path) {
                one_line("washout_toml (validate)", e);
            }
        }
        Err(e) => one_line("washout_toml", e),
    }
}

/// A trajectory CSV of `seakeep platform` (the first byte is the smoothing half-window),
/// run through the paper's platform.
pub fn trajectory(data: &[u8]) {
    let [half, rest @ ..] = data else {
        return;
    };
    let path = put("trajectory.csv", rest);
    match read_trajectory_csv(&path, usize::from(half % 16)) {
        Ok(traj) => {
            let mut samples = Vec::new();
            match Platform::default_paper().run_trajectory(&traj, None, &mut samples) {
                Ok(()) => assert_eq!(samples.len(), traj.rows.len(), "trajectory: samples"),
                Err(e) => one_line("trajectory (run)", e),
            }
        }
        Err(e) => one_line("trajectory", e),
    }
}

/// A trajectory CSV of `seakeep washout` (its optional surge and sway columns), run
/// through the classical washout of `filters/washout-classical.toml`.
pub fn washout_csv(data: &[u8]) {
    let path = put("trajectory.csv", data);
    let traj = match read_trajectory_csv(&path, 5) {
        Ok(t) => t,
        Err(e) => return one_line("washout_csv (trajectory)", e),
    };
    let surge_sway = match seakeep::washout::io::read_surge_sway_csv(&path, &traj) {
        Ok(s) => s,
        Err(e) => return one_line("washout_csv", e),
    };
    if let Some(s) = &surge_sway {
        assert_eq!(s.len(), traj.rows.len(), "washout_csv: surge/sway rows");
    }
    let boat = BoatMotion {
        trajectory: &traj,
        surge_sway_mps2: surge_sway.as_deref(),
    };
    let spec = WashoutSpec::from_toml_str(WASHOUT_SPEC, Path::new("washout-classical.toml"))
        .expect("the shipped washout spec reads");
    let platform = Platform::default_paper();
    match seakeep::washout::run_spec(&boat, &platform, &spec) {
        Ok(_) => {}
        Err(e) => one_line("washout_csv (run)", e),
    }
}

const WASHOUT_SPEC: &str = include_str!("../../filters/washout-classical.toml");
