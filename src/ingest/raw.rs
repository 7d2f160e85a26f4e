//! One source as a reader produced it, before units, frames, checks and the time base:
//! times, record indices and channels in the source's units. Readers fill it; `load`
//! converts it. Nothing here reads files.

use std::path::PathBuf;

use super::Format;
use super::units::Unit;

/// How records of a source are named in findings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RowLabel {
    /// CSV data rows; the value is the number of lines before the first data row.
    Csv(u64),
    /// Messages of one MCAP topic.
    Message,
    /// Lines of a text log.
    Line,
}

/// One channel as a reader produced it, in the source's unit and frame.
#[derive(Debug, Clone)]
pub(crate) struct RawChannel {
    /// Canonical name.
    pub name: String,
    /// Column, field or sentence it came from.
    pub source: String,
    /// Its unit.
    pub unit: Unit,
    /// Whether the reader already put it in FLU (NMEA heading → yaw).
    pub flu: bool,
    /// Values; NaN where not parsable.
    pub values: Vec<f64>,
    /// Indices (into `values`) the reader reported as parse errors.
    pub parse_failed: Vec<usize>,
}

/// The record index in its source of each sample: consecutive from 0 (a CSV read whole:
/// no 8 bytes per sample to hold that) or listed.
#[derive(Debug, Clone)]
pub(crate) enum Records {
    /// Sample `i` is record `i`, for this many samples.
    Consecutive(usize),
    Listed(Vec<u64>),
}

impl Records {
    /// Record of sample `i` (which must exist).
    pub fn get(&self, i: usize) -> u64 {
        match self {
            Records::Consecutive(n) => {
                debug_assert!(i < *n);
                i as u64
            }
            Records::Listed(rows) => rows[i],
        }
    }

    /// Samples.
    pub fn len(&self) -> usize {
        match self {
            Records::Consecutive(n) => *n,
            Records::Listed(rows) => rows.len(),
        }
    }
}

/// One source as a reader produced it.
#[derive(Debug, Clone)]
pub(crate) struct RawSource {
    pub file: PathBuf,
    pub format: Format,
    /// Source time, s (epoch or relative), NaN where not parsable.
    pub t_s: Vec<f64>,
    /// Record index of each sample in the source.
    pub rows: Records,
    pub channels: Vec<RawChannel>,
    /// Where the times came from.
    pub time_source: String,
    pub row_label: RowLabel,
    /// A declared uniform rate (CSV `rate_hz`), Hz.
    pub declared_rate_hz: Option<f64>,
}

impl RawSource {
    /// Human name of record `row` ("row 12 (line 14)", "message 3", "line 7").
    pub fn locate(&self, row: u64) -> String {
        match self.row_label {
            RowLabel::Csv(head) => format!("row {row} (line {})", row + head + 1),
            RowLabel::Message => format!("message {row}"),
            RowLabel::Line => format!("line {}", row + 1),
        }
    }

    /// Keeps the records where `keep` is true (parse-failure indices follow).
    pub fn retain(&mut self, keep: &[bool]) {
        fn filter<T: Copy>(v: &[T], keep: &[bool]) -> Vec<T> {
            v.iter()
                .zip(keep)
                .filter(|(_, k)| **k)
                .map(|(x, _)| *x)
                .collect()
        }
        let mut new_index = Vec::with_capacity(keep.len());
        let mut n = 0;
        for &k in keep {
            new_index.push(n);
            n += usize::from(k);
        }
        self.t_s = filter(&self.t_s, keep);
        let rows = (0..self.rows.len()).filter(|&i| keep.get(i).copied().unwrap_or(false));
        self.rows = Records::Listed(rows.map(|i| self.rows.get(i)).collect());
        for ch in &mut self.channels {
            ch.values = filter(&ch.values, keep);
            ch.parse_failed = ch
                .parse_failed
                .iter()
                .filter(|&&i| keep.get(i).copied().unwrap_or(false))
                .map(|&i| new_index[i])
                .collect();
        }
    }

    /// Values of a channel.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.values.as_slice())
    }
}
