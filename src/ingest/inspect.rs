//! `seakeep inspect`: what a log file holds before anyone writes a trial for it: CSV
//! columns and types, MCAP topics and schemas, NMEA sentence types; counts, rates, time
//! spans and gaps. It maps nothing onto canonical channels (that is `load`'s job).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use polars::prelude::{CsvParseOptions, CsvReadOptions, DataType, SerReader};
use serde::Serialize;

use super::quality::median_dt;
use super::{IngestError, mcap as mcap_source, nmea as nmea_source};

/// One column, topic or sentence type.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stream {
    /// Column name, topic or sentence type (`GPGGA`).
    pub name: String,
    /// Data type, or schema and encoding.
    pub kind: String,
    /// Values or messages.
    pub count: u64,
    /// Empty or unparsable cells, bad checksums, undecodable messages.
    pub bad: u64,
    /// Smallest and largest value of a numeric column.
    pub range: Option<[f64; 2]>,
    /// Rate from the median interval, Hz, when the stream has times.
    pub rate_hz: Option<f64>,
    /// First time, s (epoch for absolute stamps).
    pub t_start_s: Option<f64>,
    /// Last time, s.
    pub t_end_s: Option<f64>,
    /// Intervals longer than 1.5 median intervals.
    pub gaps: u64,
    /// Longest interval, s.
    pub longest_gap_s: Option<f64>,
}

/// What a file holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// The file.
    pub file: PathBuf,
    /// `csv`, `mcap` or `nmea`.
    pub format: String,
    /// Size, bytes.
    pub size_bytes: u64,
    /// Its columns, topics or sentence types.
    pub streams: Vec<Stream>,
    /// Anything else worth saying (truncation, which column looks like time).
    pub notes: Vec<String>,
}

impl std::fmt::Display for Inspection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{} ({}, {} bytes)",
            self.file.display(),
            self.format,
            self.size_bytes
        )?;
        for s in &self.streams {
            write!(f, "  {:<28} {:<40} {:>9}", s.name, s.kind, s.count)?;
            if s.bad > 0 {
                write!(f, "  bad {}", s.bad)?;
            }
            if let Some([lo, hi]) = s.range {
                write!(f, "  range [{lo}, {hi}]")?;
            }
            if let Some(r) = s.rate_hz {
                write!(f, "  {r:.3} Hz")?;
            }
            if let (Some(a), Some(b)) = (s.t_start_s, s.t_end_s) {
                write!(f, "  t {a:.3}..{b:.3} s ({:.3} s)", b - a)?;
            }
            if s.gaps > 0 {
                write!(
                    f,
                    "  {} gaps, longest {:.3} s",
                    s.gaps,
                    s.longest_gap_s.unwrap_or(0.0)
                )?;
            }
            writeln!(f)?;
        }
        for n in &self.notes {
            writeln!(f, "  note: {n}")?;
        }
        Ok(())
    }
}

/// Rate, span and gaps of increasing times, s.
fn timing(t: &[f64], s: &mut Stream) {
    let t: Vec<f64> = t.iter().copied().filter(|x| x.is_finite()).collect();
    let Some(dt) = median_dt(&t) else {
        return;
    };
    s.rate_hz = Some(1.0 / dt);
    s.t_start_s = t.first().copied();
    s.t_end_s = t.last().copied();
    let steps = t.windows(2).map(|w| w[1] - w[0]);
    s.gaps = steps.clone().filter(|d| *d > 1.5 * dt).count() as u64;
    s.longest_gap_s = steps.fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
}

fn stream(name: &str, kind: &str) -> Stream {
    Stream {
        name: name.into(),
        kind: kind.into(),
        count: 0,
        bad: 0,
        range: None,
        rate_hz: None,
        t_start_s: None,
        t_end_s: None,
        gaps: 0,
        longest_gap_s: None,
    }
}

/// Inspects a file; the format comes from the extension (`.mcap`, `.nmea`/`.nmea0183`/
/// `.gps`, else CSV), or `$` sentences at its start.
///
/// # Errors
/// [`IngestError`] when the file cannot be read as the format it looks like.
pub fn inspect(path: &Path, delimiter: u8) -> Result<Inspection, IngestError> {
    super::check_regular_file(path)?;
    let size_bytes = std::fs::metadata(path)
        .map_err(|error| IngestError::Io {
            path: path.to_path_buf(),
            error,
        })?
        .len();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let (format, streams, notes) = if ext == "mcap" {
        let (s, n) = inspect_mcap(path)?;
        ("mcap", s, n)
    } else if matches!(ext.as_str(), "nmea" | "nmea0183" | "gps") || nmea_source::sniff(path) {
        ("nmea", inspect_nmea(path)?, Vec::new())
    } else {
        let (s, n) = inspect_csv(path, delimiter)?;
        ("csv", s, n)
    };
    Ok(Inspection {
        file: path.to_path_buf(),
        format: format.into(),
        size_bytes,
        streams,
        notes,
    })
}

fn inspect_csv(path: &Path, delimiter: u8) -> Result<(Vec<Stream>, Vec<String>), IngestError> {
    let df = CsvReadOptions::default()
        .with_infer_schema_length(Some(1000))
        .with_ignore_errors(true)
        .with_parse_options(
            CsvParseOptions::default()
                .with_separator(delimiter)
                .with_truncate_ragged_lines(true),
        )
        .try_into_reader_with_file_path(Some(path.to_path_buf()))
        .and_then(|r| r.finish())
        .map_err(|e| IngestError::Read {
            path: path.to_path_buf(),
            message: format!("not readable as CSV: {e}"),
            hint: "pass --delimiter for files not separated by commas".into(),
        })?;
    let mut streams = Vec::new();
    let mut notes = Vec::new();
    for col in df.columns() {
        let name = col.name().to_string();
        let mut s = stream(&name, &col.dtype().to_string());
        s.count = col.len() as u64;
        s.bad = col.null_count() as u64;
        let values: Option<Vec<f64>> = match col.dtype() {
            DataType::String => col.str().ok().map(|c| {
                c.iter()
                    .map(|v| v.and_then(super::csv::parse_iso_s).unwrap_or(f64::NAN))
                    .collect()
            }),
            d if d.is_primitive_numeric() => col.cast(&DataType::Float64).ok().and_then(|c| {
                c.f64()
                    .ok()
                    .map(|c| c.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
            }),
            _ => None,
        };
        if let Some(v) = values {
            let finite: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
            if col.dtype() != &DataType::String && !finite.is_empty() {
                let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                s.range = Some([lo, hi]);
            }
            let increasing = finite.len() > 2 && finite.windows(2).all(|w| w[1] > w[0]);
            if increasing {
                let lower = name.to_ascii_lowercase();
                let k = if lower.contains("ns") {
                    1e-9
                } else if lower.contains("us") {
                    1e-6
                } else if lower.contains("ms") {
                    1e-3
                } else {
                    1.0
                };
                let t: Vec<f64> = finite.iter().map(|x| x * k).collect();
                timing(&t, &mut s);
                notes.push(format!(
                    "column `{name}` increases strictly: a time column? rate assumes {}",
                    if k == 1.0 {
                        "seconds"
                    } else if k == 1e-3 {
                        "milliseconds"
                    } else {
                        "the unit in its name"
                    }
                ));
            }
        }
        streams.push(s);
    }
    notes.push(format!("{} rows, {} columns", df.height(), df.width()));
    Ok((streams, notes))
}

fn inspect_mcap(path: &Path) -> Result<(Vec<Stream>, Vec<String>), IngestError> {
    let bytes = mcap_source::read_bytes(path)?;
    let mut notes = Vec::new();
    if !bytes.ends_with(mcap::MAGIC) {
        notes.push(
            "the file does not end with the MCAP magic: truncated or still being written".into(),
        );
    }
    let mut topics: BTreeMap<String, (Stream, Vec<u64>)> = BTreeMap::new();
    let mut total = 0u64;
    for item in mcap_source::walk::Messages::new(&bytes) {
        match item {
            Ok(m) => {
                total += 1;
                let ch = &m.channel;
                let entry = topics.entry(ch.topic.clone()).or_insert_with(|| {
                    let schema = ch
                        .schema
                        .as_ref()
                        .map(|s| format!("{} ({})", s.name, s.encoding))
                        .unwrap_or_else(|| "no schema".into());
                    (
                        stream(&ch.topic, &format!("{schema}, {}", ch.message_encoding)),
                        Vec::new(),
                    )
                });
                entry.0.count += 1;
                entry.1.push(m.log_time);
            }
            Err(mcap_source::walk::Damage::Skipped(lost)) => notes.push(format!(
                "after {total} messages, bytes {}..{} skipped: {}",
                lost.offset, lost.resumed_at, lost.cause
            )),
            Err(mcap_source::walk::Damage::Rest(e)) => {
                notes.push(format!("reading stopped after {total} messages: {e}"));
                break;
            }
        }
    }
    notes.push("times are MCAP log times (s since the Unix epoch)".into());
    let streams = topics
        .into_values()
        .map(|(mut s, mut ns)| {
            // Intervals from integer nanoseconds: epoch seconds in f64 resolve only 0.24 µs.
            ns.sort_unstable();
            let first = ns.first().copied().unwrap_or(0);
            let t: Vec<f64> = ns.iter().map(|x| (x - first) as f64 * 1e-9).collect();
            timing(&t, &mut s);
            let t0 = first as f64 * 1e-9;
            s.t_start_s = s.t_start_s.map(|t| t + t0);
            s.t_end_s = s.t_end_s.map(|t| t + t0);
            s
        })
        .collect();
    Ok((streams, notes))
}

fn inspect_nmea(path: &Path) -> Result<Vec<Stream>, IngestError> {
    let bytes = std::fs::read(path).map_err(|error| IngestError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    let mut types: BTreeMap<String, (Stream, Vec<f64>)> = BTreeMap::new();
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let Ok((sentence, body, stated)) = nmea_source::split_sentence(line) else {
            types
                .entry("(not a sentence)".into())
                .or_insert_with(|| (stream("(not a sentence)", "text"), Vec::new()))
                .0
                .bad += 1;
            continue;
        };
        let name: String = body.split(',').next().unwrap_or("").to_string();
        let entry = types
            .entry(name.clone())
            .or_insert_with(|| (stream(&name, "NMEA 0183"), Vec::new()));
        entry.0.count += 1;
        if nmea_source::checksum(body) != stated {
            entry.0.bad += 1;
            continue;
        }
        // Time of day of sentences that carry one (field 1 of GGA, RMC, GLL's field 5 aside).
        let field = body.split(',').nth(1).unwrap_or("");
        if (name.ends_with("GGA") || name.ends_with("RMC") || name.ends_with("ZDA"))
            && field.len() >= 6
            && let (Ok(h), Ok(m), Ok(s)) = (
                field[0..2].parse::<f64>(),
                field[2..4].parse::<f64>(),
                field[4..].parse::<f64>(),
            )
        {
            entry.1.push(h * 3600.0 + m * 60.0 + s);
        }
        let _ = sentence;
    }
    Ok(types
        .into_values()
        .map(|(mut s, t)| {
            timing(&t, &mut s);
            s
        })
        .collect())
}
