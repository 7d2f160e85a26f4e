//! MCAP ingest of files written by the official Python `mcap` / `mcap-ros2-support`
//! packages: ROS 2 Imu (zstd chunks) equal to the same trial from CSV, NavSatFix (lz4),
//! JSON messages with a field mapping, the log-time fallback, and a truncated file.

use seakeep::ingest::{Finding, FindingKind, Severity, TrialSpec, load};

use crate::common::{ingest_fixture as fixture, trial_in};

const T0_S: f64 = 1_780_308_000.0;

fn trial(name: &str, body: &str) -> TrialSpec {
    trial_in("ingest-mcap", name, body)
}

fn truth() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(fixture("truth.json")).unwrap()).unwrap()
}

fn series(v: &serde_json::Value, path: &[&str]) -> Vec<f64> {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_array()
        .unwrap()
        .iter()
        .map(|e| e.as_f64().unwrap())
        .collect()
}

fn mcap_source(file: &str, topic: &str, extra: &str) -> String {
    format!(
        "[[source]]\npath = \"{}\"\nformat = \"mcap\"\ntopic = \"{topic}\"\n{extra}\n",
        fixture(file)
    )
}

fn csv_source() -> String {
    crate::common::frd_imu_source("")
}

#[test]
fn same_trial_from_csv_and_from_zstd_mcap_gives_equal_frames() {
    let csv = load(&trial("eq-csv", &csv_source())).unwrap();
    let mcap = load(&trial(
        "eq-mcap",
        &mcap_source("imu_zstd.mcap", "/imu/data", ""),
    ))
    .unwrap();
    // Stamps are f64 Unix seconds (0.24 µs resolution in 2026): the two grids, fitted to
    // 2000 stamps each, agree to far better than that.
    assert_same_grid(&csv, &mcap);
    for name in csv.channel_names() {
        let (a, b) = (csv.channel(&name).unwrap(), mcap.channel(&name).unwrap());
        let e = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        // Vectors are bit-equal; attitude goes through a quaternion and back.
        let tol = if matches!(name.as_str(), "roll" | "pitch" | "yaw") {
            1e-12
        } else {
            0.0
        };
        assert!(e <= tol, "{name}: {e}");
    }
    assert!((csv.meta.origin_s - mcap.meta.origin_s).abs() < 1e-6);
    assert_eq!(mcap.quality.errors(), 0, "{}", mcap.quality);
    assert!(mcap.quality.sources[0].time_source.contains("header.stamp"));
}

#[test]
fn navsatfix_lz4_on_the_imu_time_base() {
    let t = load(&trial(
        "gps",
        &format!(
            "{}{}",
            csv_source(),
            mcap_source("gps_lz4.mcap", "/gps/fix", "position_m = [0.5, 0.0, 1.5]")
        ),
    ))
    .unwrap();
    let tr = truth();
    let lat_t = series(&tr, &["gps", "lat"]);
    let gps_t = series(&tr, &["gps", "t_s"]);
    let lat = t.channel("lat").unwrap();
    let fix = t.channel("gps_fix").unwrap();
    // GPS fix k at 0.2 k s is grid point 40 k (200 Hz).
    for k in [0usize, 5, 19, 30, 49] {
        assert!((lat[40 * k] - lat_t[k]).abs() < 1e-12, "k {k}");
        assert_eq!(fix[40 * k], 1.0);
    }
    // Midway between fixes 30 and 31: the linear average.
    // Within the time resolution of f64 Unix seconds: latitude changes by 1e-4 deg/s here,
    // so 1 µs of stamp error is 1e-10 deg.
    assert!((lat[40 * 30 + 20] - 0.5 * (lat_t[30] + lat_t[31])).abs() < 1e-10);
    // Messages 20..23 have no fix: NaN position, one finding naming the messages.
    assert!(lat[40 * 21].is_nan() && fix[40 * 21] == 0.0);
    let nf: Vec<_> = t.quality.of_kind(FindingKind::NoFix).collect();
    assert_eq!((nf.len(), nf[0].row, nf[0].rows), (1, Some(20), 3));
    // Never extrapolated: after the last fix (9.8 s) lat is NaN.
    let last = (gps_t[49] * 200.0).round() as usize;
    assert!(lat[last].is_finite() && lat[last + 1..].iter().all(|v| v.is_nan()));
    let m = &t.meta.channels["lat"];
    // Median interval of f64 Unix seconds, each good to 2.4e-7 s: 25 × 2.4e-7 = 6e-6 Hz.
    assert!(
        (m.original_rate_hz - 5.0).abs() < 1e-5 && m.interpolated,
        "{}",
        m.original_rate_hz
    );
    assert_eq!(m.position_m, [0.5, 0.0, 1.5]);
    assert!(!t.meta.channels["accel_z"].interpolated);
}

#[test]
fn json_messages_with_field_mapping() {
    let fields = r#"[source.channels]
accel_x = { field = "acc.x", unit = "m/s^2" }
accel_z = { field = "acc.z", unit = "m/s^2" }
gyro_y = { field = "gyr.y", unit = "rad/s" }
"#;
    let t = load(&trial(
        "json",
        &mcap_source("imu_json.mcap", "/imu/json", fields),
    ))
    .unwrap();
    let tr = truth();
    assert_eq!(t.frame.height(), 400);
    for (name, key) in [
        ("accel_x", "accel_x"),
        ("accel_z", "accel_z"),
        ("gyro_y", "gyro_y"),
    ] {
        let want = series(&tr, &["imu_si_flu", key]);
        let got = t.channel(name).unwrap();
        let e = got
            .iter()
            .zip(&want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // serde_json parses floats to within an ulp (no float_roundtrip feature).
        assert!(e < 1e-12, "{name}: {e}");
    }
    assert!((t.meta.origin_s - T0_S).abs() < 1e-6);
    assert!(t.quality.of_kind(FindingKind::TimeSource).next().is_none());

    // The same messages without header stamps: log time (2 ms later), and said so.
    let t = load(&trial(
        "json-log",
        &mcap_source("imu_json.mcap", "/imu/json_nostamp", fields),
    ))
    .unwrap();
    assert!(
        (t.meta.origin_s - (T0_S + 0.002)).abs() < 1e-6,
        "{}",
        t.meta.origin_s
    );
    let f: Vec<_> = t.quality.of_kind(FindingKind::TimeSource).collect();
    assert_eq!(f.len(), 1);
    assert!(f[0].message.contains("log time"));
    assert!(t.quality.sources[0].time_source.contains("log_time"));
}

#[test]
fn log_time_on_request() {
    let t = load(&trial(
        "logtime",
        &mcap_source("imu_zstd.mcap", "/imu/data", "time = { stamp = \"log\" }"),
    ))
    .unwrap();
    assert!((t.meta.origin_s - (T0_S + 0.003)).abs() < 1e-6);
    assert!(t.quality.of_kind(FindingKind::TimeSource).next().is_none());
}

#[test]
fn truncated_mcap_keeps_the_messages_before_the_cut() {
    let full = load(&trial(
        "full",
        &mcap_source("imu_zstd.mcap", "/imu/data", ""),
    ))
    .unwrap();
    let t = load(&trial(
        "trunc",
        &mcap_source("imu_truncated.mcap", "/imu/data", ""),
    ))
    .unwrap();
    let f: Vec<_> = t.quality.of_kind(FindingKind::Truncated).collect();
    assert_eq!(f.len(), 1, "{}", t.quality);
    assert_eq!(f[0].severity, Severity::Error);
    assert!(f[0].file.ends_with("imu_truncated.mcap"));
    let n = t.frame.height();
    // 60 % of the bytes; the writer flushed 4 kB chunks, so all but the last partial one.
    assert!((1000..2000).contains(&n), "{n}");
    for name in full.channel_names() {
        assert_eq!(
            &full.channel(&name).unwrap()[..n],
            t.channel(&name).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn absent_topic_lists_the_topics() {
    let e = load(&trial(
        "topic",
        &mcap_source("imu_zstd.mcap", "/imu/nope", ""),
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("/imu/nope") && e.contains("/imu/data (sensor_msgs/msg/Imu, cdr)"),
        "{e}"
    );
}

#[test]
fn a_json_field_no_message_has_is_an_error_and_no_channel() {
    // A misspelt field was only a `nan_run` warning and an all-NaN channel.
    let fields = r#"[source.channels]
accel_x = { field = "acc.x", unit = "m/s^2" }
accel_z = { field = "acc.zz", unit = "m/s^2" }
"#;
    let t = load(&trial(
        "json-missing",
        &mcap_source("imu_json.mcap", "/imu/json", fields),
    ))
    .unwrap();
    assert!(t.channel("accel_x").is_some());
    assert!(t.channel("accel_z").is_none());
    let f: Vec<_> = t.quality.of_kind(FindingKind::Missing).collect();
    assert_eq!(f.len(), 1, "{}", t.quality);
    assert_eq!(f[0].severity, Severity::Error);
    assert!(
        f[0].message
            .contains("`acc.zz` is in no message of topic /imu/json"),
        "{}",
        f[0].message
    );
    assert!(t.quality.of_kind(FindingKind::NanRun).next().is_none());
}

/// A chunk: offset, end of the record, log-time span (ns), messages.
type Chunk = (usize, usize, u64, u64, u64);

/// The chunks of an intact MCAP: offset, end of the record, log-time span (ns) and the
/// messages its message index records list, read from the framing (opcode, u64 length).
fn chunks(bytes: &[u8]) -> Vec<Chunk> {
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap());
    let mut out: Vec<Chunk> = Vec::new();
    let mut pos = 8;
    while bytes[pos] != 0x0F {
        let end = pos + 9 + u64_at(pos + 1) as usize;
        match bytes[pos] {
            0x06 => out.push((pos, end, u64_at(pos + 9), u64_at(pos + 17), 0)),
            // Channel ID (2 bytes), the entries' byte length (4), entries of 16 bytes.
            0x07 => out.last_mut().unwrap().4 += (end - pos - 9 - 6) as u64 / 16,
            _ => {}
        }
        pos = end;
    }
    out
}

/// Loads `bytes` as the `/imu/data` source of a trial `name`.
fn load_damaged(name: &str, bytes: &[u8]) -> seakeep::ingest::Ingested {
    let file = crate::common::scratch("ingest-mcap", name).join("damaged.mcap");
    std::fs::write(&file, bytes).unwrap();
    let body = format!(
        "[[source]]\npath = \"{}\"\nformat = \"mcap\"\ntopic = \"/imu/data\"\n",
        file.display()
    );
    load(&trial(name, &body)).unwrap()
}

/// The zstd IMU fixture: its bytes, its trial `name` loaded, and its chunks.
fn intact_zstd(name: &str) -> (Vec<u8>, seakeep::ingest::Ingested, Vec<Chunk>) {
    let bytes = std::fs::read(fixture("imu_zstd.mcap")).unwrap();
    let source = mcap_source("imu_zstd.mcap", "/imu/data", "");
    let intact = load(&trial(name, &source)).unwrap();
    let all = chunks(&bytes);
    (bytes, intact, all)
}

/// The same channels on the same grid: as many samples, times within 10 ns.
fn assert_same_grid(a: &seakeep::ingest::Ingested, b: &seakeep::ingest::Ingested) {
    assert_eq!(a.channel_names(), b.channel_names());
    assert_eq!(a.frame.height(), b.frame.height());
    let dt = a
        .t_s()
        .iter()
        .zip(b.t_s())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(dt < 1e-8, "t differs by {dt} s");
}

/// The damaged trial against the intact one: the same grid; every sample equal, or NaN
/// inside `lost_s` (s since the start, widened by a sample). Returns the NaN samples.
fn compare_with_intact(
    intact: &seakeep::ingest::Ingested,
    t: &seakeep::ingest::Ingested,
    lost_s: (f64, f64),
) -> usize {
    // The grid is fitted to the stamps: the lost ones move it by far less than their
    // 0.24 µs resolution.
    assert_same_grid(intact, t);
    let mut nan = 0;
    for name in intact.channel_names() {
        let (a, b) = (intact.channel(&name).unwrap(), t.channel(&name).unwrap());
        for ((x, y), ts) in a.iter().zip(b).zip(t.t_s()) {
            if y.is_nan() && !x.is_nan() {
                assert!(
                    (lost_s.0 - 0.01..=lost_s.1 + 0.01).contains(ts),
                    "{name} NaN at {ts} s, outside {lost_s:?}"
                );
                nan += usize::from(name == "accel_x");
            } else {
                assert_eq!(x.to_bits(), y.to_bits(), "{name} at {ts} s");
            }
        }
    }
    nan
}

#[test]
fn ten_flipped_bytes_in_one_chunk_lose_that_chunk_only() {
    let (bytes, intact, all) = intact_zstd("flip-intact");
    assert!(all.len() > 100, "{}", all.len());
    // Ten bytes in the middle of the compressed data (zstd decodes them, the chunk CRC
    // does not match; MessageStream without ValidateChunkCrcs kept the garbage), and ten
    // over its start (the zstd frame header: decompression fails; MessageStream lost the
    // rest of the file).
    for (case, k) in [
        ("flip-mid", all.len() / 2),
        ("flip-head", all.len() / 2 + 20),
    ] {
        let (offset, end, t0_ns, t1_ns, held) = all[k];
        let data = offset + 9 + 44;
        let first = if case == "flip-mid" {
            (data + end) / 2
        } else {
            data
        };
        let mut damaged = bytes.clone();
        for i in 0..10 {
            damaged[first + 7 * i] ^= 0x5A;
        }
        let t = load_damaged(case, &damaged);

        let f = chunk_error(&t, offset, held);
        assert!(
            !f.message.contains("rest of the file is lost"),
            "{case}: {}",
            f.message
        );
        let origin = intact.meta.origin_s;
        let (start, duration) = (f.t_start_s.unwrap(), f.duration_s.unwrap());
        assert!(
            (start - (t0_ns as f64 * 1e-9 - origin)).abs() < 1e-6,
            "{start}"
        );
        assert!(
            (duration - (t1_ns - t0_ns) as f64 * 1e-9).abs() < 1e-9,
            "{duration}"
        );

        // Every other chunk kept: the intact frame, NaN only over the lost chunk's
        // messages (header stamps 3 ms before their log times).
        let nan = compare_with_intact(&intact, &t, (start - 0.003, start + duration));
        assert_eq!(nan as u64, held, "{case}: {}", t.quality);
    }
}

#[test]
fn a_flipped_chunk_length_resumes_at_the_next_chunk() {
    let (bytes, intact, all) = intact_zstd("len-intact");
    let (offset, _, t0_ns, t1_ns, held) = all[all.len() / 3];
    let mut damaged = bytes.clone();
    // The length's sixth byte: 2^40 more than the file holds.
    damaged[offset + 1 + 5] ^= 0x01;
    let origin = intact.meta.origin_s;
    let lost = (
        t0_ns as f64 * 1e-9 - origin - 0.003,
        t1_ns as f64 * 1e-9 - origin,
    );

    // With the summary's chunk index: the chunk's span and messages from the index.
    let t = load_damaged("len-index", &damaged);
    let error = chunk_error(&t, offset, held);
    assert!(
        error.message.contains("runs past the end of the file"),
        "{}",
        error.message
    );
    assert!((error.t_start_s.unwrap() - (lost.0 + 0.003)).abs() < 1e-6);
    assert_eq!(compare_with_intact(&intact, &t, lost) as u64, held);

    // Without a summary (the footer's offsets zeroed): the next chunk found by its opcode,
    // the messages from the message indexes after the chunk's data.
    let footer = damaged.len() - 8 - 20;
    damaged[footer..footer + 16].fill(0);
    let t = load_damaged("len-scan", &damaged);
    chunk_error(&t, offset, held);
    assert_eq!(compare_with_intact(&intact, &t, lost) as u64, held);
}

/// The one error finding of a damaged trial: it names the chunk at byte `offset` and
/// counts the `held` messages lost with it.
fn chunk_error(t: &seakeep::ingest::Ingested, offset: usize, held: u64) -> &Finding {
    let errors: Vec<_> = t
        .quality
        .findings
        .iter()
        .filter(|f| f.severity == Severity::Error)
        .collect();
    assert_eq!(errors.len(), 1, "{}", t.quality);
    let error = errors[0];
    assert!(
        error
            .message
            .contains(&format!("the chunk at byte {offset} ")),
        "{}",
        error.message
    );
    assert_eq!(error.rows, held, "{}", error.message);
    error
}
