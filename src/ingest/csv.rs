//! CSV sources, read by the numeric fast path (`numeric_csv`) when every column read is a
//! float and no field starts with a quote, else by polars' multi-threaded reader: any one-byte
//! delimiter, with or without a header, time in s/ms/us/ns or ISO 8601, or no time column
//! and a declared rate.
//! Units and frames are applied by `load`; checks are `quality`'s.

use std::io::{BufRead, BufReader};
use std::path::Path;

use polars::prelude::{
    CsvParseOptions, CsvReadOptions, DataFrame, DataType, Field, PlSmallStr, Schema, SerReader,
};

use super::quality::{FindingKind, Findings};
use super::source::{CsvSource, TimeUnit};
use super::units::Unit;
use super::{IngestError, RawChannel, RawSource, Records, RowLabel};

/// Column names of a CSV file: its header, or `column_1..column_N` without one.
///
/// # Errors
/// [`IngestError::Io`] when the file cannot be read; [`IngestError::Read`] when it is empty.
pub fn column_names(path: &Path, delimiter: u8, header: bool) -> Result<Vec<String>, IngestError> {
    let file = std::fs::File::open(path).map_err(|error| IngestError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let mut line = String::new();
    BufReader::new(file)
        .read_line(&mut line)
        .map_err(|error| IngestError::Io {
            path: path.to_path_buf(),
            error,
        })?;
    // A UTF-8 byte-order mark (spreadsheet exports) is not part of the first name.
    let line = line.strip_prefix('\u{feff}').unwrap_or(&line);
    let line = line.trim_end_matches(['\r', '\n']);
    if line.is_empty() {
        return Err(IngestError::Read {
            path: path.to_path_buf(),
            message: "the file is empty or its first line is blank".into(),
            hint: "a CSV log starts with its header (or its first record with header = false)"
                .into(),
        });
    }
    let fields = line.split(delimiter as char);
    Ok(if header {
        fields
            .map(|f| f.trim().trim_matches('"').to_string())
            .collect()
    } else {
        (1..=fields.count())
            .map(|i| format!("column_{i}"))
            .collect()
    })
}

fn polars_error(path: &Path, e: impl std::fmt::Display) -> IngestError {
    IngestError::Read {
        path: path.to_path_buf(),
        message: format!(
            "not readable as CSV: {}",
            crate::text::quote(&e.to_string(), 200)
        ),
        hint: "check delimiter and header in the trial file".into(),
    }
}

/// Silences polars' warnings, printed on stderr by default: the one its CSV reader gives
/// ("CSV malformed: expected N rows, actual M rows") is what [`report_joined_lines`]
/// reports as a finding naming the line, and a batch's stderr is for its own messages.
fn quiet_polars() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| polars::error::set_warning_function(|_, _| {}));
}

fn read_frame(path: &Path, spec: &CsvSource, fields: Vec<Field>) -> Result<DataFrame, IngestError> {
    quiet_polars();
    let names: Vec<PlSmallStr> = fields.iter().map(|f| f.name().clone()).collect();
    let schema = Schema::from_iter(fields);
    // polars 0.55's reader panics on some damaged files (`slice index starts at 1 but
    // ends at 0` in its CSV builder, found by the `csv_polars` fuzz target): the panic is
    // caught and becomes this file's error, so that a batch goes on.
    let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        CsvReadOptions::default()
            .with_has_header(spec.header.unwrap_or(true))
            .with_columns(Some(names.into()))
            .with_schema_overwrite(Some(schema.into()))
            .with_ignore_errors(true)
            .with_rechunk(false)
            .with_parse_options(
                CsvParseOptions::default()
                    .with_separator(spec.delimiter_byte())
                    .with_truncate_ragged_lines(true),
            )
            .try_into_reader_with_file_path(Some(path.to_path_buf()))
            .and_then(|r| r.finish())
    }));
    match read {
        Ok(frame) => frame.map_err(|e| polars_error(path, e)),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("a panic");
            Err(IngestError::Read {
                path: path.to_path_buf(),
                message: format!(
                    "the general CSV reader (polars) failed on this file: {}",
                    crate::text::quote(what, 200)
                ),
                hint: "check the file for binary content or a damaged line".into(),
            })
        }
    }
}

/// A float column as values (NaN for nulls) and the indices of the nulls.
fn floats(df: &DataFrame, name: &str, path: &Path) -> Result<(Vec<f64>, Vec<usize>), IngestError> {
    let ca = df
        .column(name)
        .and_then(|c| c.f64())
        .map_err(|e| polars_error(path, e))?;
    // One copy, chunk by chunk (the reader's chunks are not concatenated first).
    let mut values = Vec::with_capacity(ca.len());
    let mut nulls = Vec::new();
    for arr in ca.downcast_iter() {
        let start = values.len();
        values.extend_from_slice(arr.values().as_slice());
        if let Some(validity) = arr.validity().filter(|v| v.unset_bits() > 0) {
            for (i, valid) in validity.iter().enumerate() {
                if !valid {
                    values[start + i] = f64::NAN;
                    nulls.push(start + i);
                }
            }
        }
    }
    Ok((values, nulls))
}

/// The columns a CSV source reads: by the numeric fast path when every one is a float and
/// no field starts with a quote, else by polars.
enum Table {
    Fast {
        names: Vec<String>,
        columns: super::numeric_csv::NumericColumns,
    },
    Polars(DataFrame),
}

impl Table {
    fn read(
        path: &Path,
        spec: &CsvSource,
        header_names: &[String],
        fields: Vec<Field>,
    ) -> Result<Self, IngestError> {
        if fields.iter().all(|f| f.dtype() == &DataType::Float64) {
            let names: Vec<String> = fields.iter().map(|f| f.name().to_string()).collect();
            let wanted: Vec<usize> = names
                .iter()
                .filter_map(|n| header_names.iter().position(|h| h == n))
                .collect();
            if wanted.len() == names.len() {
                let header = spec.header.unwrap_or(true);
                if let Some(columns) =
                    super::numeric_csv::read(path, spec.delimiter_byte(), header, &wanted)?
                {
                    return Ok(Table::Fast { names, columns });
                }
            }
        }
        read_frame(path, spec, fields).map(Table::Polars)
    }

    fn height(&self) -> usize {
        match self {
            Table::Fast { columns, .. } => columns.rows,
            Table::Polars(df) => df.height(),
        }
    }

    /// A float column as values (NaN where unparsable) and the unparsable rows; with `take`
    /// the fast path's column is moved out (it cannot be asked for again).
    fn floats(
        &mut self,
        name: &str,
        take: bool,
        path: &Path,
    ) -> Result<(Vec<f64>, Vec<usize>), IngestError> {
        match self {
            Table::Fast { names, columns } => {
                let k = names
                    .iter()
                    .position(|n| n == name)
                    .ok_or_else(|| polars_error(path, format!("no column `{name}`")))?;
                Ok(if take {
                    (
                        std::mem::take(&mut columns.values[k]),
                        std::mem::take(&mut columns.failed[k]),
                    )
                } else {
                    (columns.values[k].clone(), columns.failed[k].clone())
                })
            }
            Table::Polars(df) => floats(df, name, path),
        }
    }
}

/// Strings of a column at `rows` (for messages about unparsable values); `None` where the
/// general reader has no such row (it can count records otherwise than the fast path: a
/// `"` inside a field, text to the fast path, may open a quote to polars).
fn texts(path: &Path, spec: &CsvSource, column: &str, rows: &[usize]) -> Vec<Option<String>> {
    let df = read_frame(
        path,
        spec,
        vec![Field::new(column.into(), DataType::String)],
    );
    let col = df
        .ok()
        .and_then(|df| df.column(column).ok().and_then(|c| c.str().ok().cloned()));
    rows.iter()
        .map(|&r| {
            let c = col.as_ref().filter(|c| r < c.len())?;
            Some(c.get(r).unwrap_or("").to_string())
        })
        .collect()
}

/// Epoch seconds of an ISO 8601 / RFC 3339 timestamp; no zone means UTC.
pub fn parse_iso_s(text: &str) -> Option<f64> {
    let text = text.trim();
    let dt = chrono::DateTime::parse_from_rfc3339(text)
        .map(|d| d.to_utc())
        .or_else(|_| {
            ["%Y-%m-%dT%H:%M:%S%.f", "%Y-%m-%d %H:%M:%S%.f"]
                .iter()
                .find_map(|f| chrono::NaiveDateTime::parse_from_str(text, f).ok())
                .map(|n| n.and_utc())
                .ok_or(())
        })
        .ok()?;
    Some(dt.timestamp() as f64 + f64::from(dt.timestamp_subsec_nanos()) * 1e-9)
}

/// The header's names for a message, as far as they look like one: a first line without
/// a single delimiter is not a CSV header (a system file named by mistake), and is not
/// echoed; long lists and names are cut.
fn column_list(names: &[String], delimiter: u8) -> String {
    const MAX_NAMES: usize = 40;
    const MAX_CHARS: usize = 40;
    if names.len() < 2 {
        return format!(
            "none: the first line has no `{}`, so this is not a CSV file with that delimiter",
            char::from(delimiter)
        );
    }
    // Names as the file spells them, control characters escaped (a stray CR stays
    // visible and the message one line).
    let cut = |n: &String| crate::text::quote(n, MAX_CHARS);
    let mut list: Vec<String> = names.iter().take(MAX_NAMES).map(cut).collect();
    if names.len() > MAX_NAMES {
        list.push(format!("and {} more", names.len() - MAX_NAMES));
    }
    list.join(", ")
}

/// Reads one CSV source: times in s (as written: relative or epoch) and the mapped channels
/// in their declared units. A mapped column the file lacks is an error finding and the
/// channel is absent; a value that is not a number is an error finding and NaN.
///
/// # Errors
/// [`IngestError`] when the file cannot be read as CSV or lacks its time column.
pub(crate) fn read(spec: &CsvSource, out: &mut Findings) -> Result<RawSource, IngestError> {
    let path = spec.path.as_path();
    let header = spec.header.unwrap_or(true);
    let names = column_names(path, spec.delimiter_byte(), header)?;
    let time = spec.time.as_ref().map(|t| (t.column.clone(), t.unit));
    let (fields, mapped) = columns_to_read(spec, &names, time.as_ref(), out)?;
    let mut table = Table::read(path, spec, &names, fields)?;
    let n = table.height();
    if matches!(table, Table::Polars(_)) {
        report_joined_lines(path, header, n, out);
    }
    let (t_s, time_source) = match &time {
        Some((column, unit)) => {
            // A time column also mapped as a channel is read twice: copy it there.
            let shared = mapped.iter().any(|(_, c, _)| c == column);
            read_times(&mut table, column, *unit, !shared, path)?
        }
        None => {
            let rate = spec.rate_hz.unwrap_or(1.0);
            (
                (0..n).map(|i| i as f64 / rate).collect(),
                format!("declared rate_hz = {rate}"),
            )
        }
    };
    let mut channels = Vec::with_capacity(mapped.len());
    for (channel, column, unit) in mapped {
        let (values, nulls) = table.floats(&column, true, path)?;
        if !nulls.is_empty() {
            report_unparsable(path, spec, &channel, &column, &nulls, header, &t_s, out);
        }
        channels.push(RawChannel {
            name: channel,
            source: column,
            unit,
            flu: false,
            values,
            parse_failed: nulls,
        });
    }
    let mut raw = RawSource {
        file: path.to_path_buf(),
        format: super::Format::Csv,
        t_s,
        rows: Records::Consecutive(n),
        channels,
        time_source,
        row_label: RowLabel::Csv(u64::from(header)),
        declared_rate_hz: spec.rate_hz,
    };
    drop_unterminated_last(&mut raw, out);
    Ok(raw)
}

/// A mapped channel: its name, its column and the column's unit.
type Mapped = (String, String, Unit);

/// The columns to read (the time column first, as text for ISO times) and the mapped
/// channels as (channel, column, unit); a mapped column the file lacks is an error
/// finding and no channel.
///
/// # Errors
/// [`IngestError::Read`] when the time column is not in the file.
fn columns_to_read(
    spec: &CsvSource,
    names: &[String],
    time: Option<&(String, TimeUnit)>,
    out: &mut Findings,
) -> Result<(Vec<Field>, Vec<Mapped>), IngestError> {
    let path = spec.path.as_path();
    let has = |c: &str| names.iter().any(|n| n == c);
    let list = column_list(names, spec.delimiter_byte());
    let mut fields = Vec::new();
    if let Some((column, unit)) = time {
        if !has(column) {
            return Err(IngestError::Read {
                path: path.to_path_buf(),
                message: format!("time column `{column}` not in the file"),
                hint: format!("columns are: {list}"),
            });
        }
        let dtype = if *unit == TimeUnit::Iso8601 {
            DataType::String
        } else {
            DataType::Float64
        };
        fields.push(Field::new(column.as_str().into(), dtype));
    }
    let mut mapped = Vec::new();
    for (channel, ch) in &spec.channels {
        let column = ch.column.clone();
        if !has(&column) {
            out.error(FindingKind::Missing, path)
                .channel(channel)
                .message(format!(
                    "mapped column `{column}` is not in the file (columns: {list}); \
                     channel {channel} absent"
                ));
            continue;
        }
        if !fields.iter().any(|f: &Field| f.name().as_str() == column) {
            fields.push(Field::new(column.as_str().into(), DataType::Float64));
        }
        let unit = Unit::parse(&ch.unit).unwrap_or(Unit::One);
        mapped.push((channel.clone(), column, unit));
    }
    Ok((fields, mapped))
}

/// The time column in seconds and the time source's description; with `take` the fast
/// path's column is moved out.
fn read_times(
    table: &mut Table,
    column: &str,
    unit: TimeUnit,
    take: bool,
    path: &Path,
) -> Result<(Vec<f64>, String), IngestError> {
    if unit == TimeUnit::Iso8601 {
        let Table::Polars(df) = &*table else {
            unreachable!("ISO times are read by polars")
        };
        let ca = df
            .column(column)
            .and_then(|c| c.str())
            .map_err(|e| polars_error(path, e))?;
        let t = ca
            .iter()
            .map(|s| s.and_then(parse_iso_s).unwrap_or(f64::NAN))
            .collect();
        return Ok((t, format!("column `{column}` [iso8601]")));
    }
    let (mut t, _) = table.floats(column, take, path)?;
    let k = unit.seconds().unwrap_or(1.0);
    if k != 1.0 {
        t.iter_mut().for_each(|x| *x *= k);
    }
    let u = serde_json::to_value(unit)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    Ok((t, format!("column `{column}` [{u}]")))
}

/// Drops the last record when the file does not end with a line break: a log cut while
/// written ends inside a number, and a cut number still parses (`-0.000479` cut to `-0`),
/// so that record cannot be trusted. A warning says so.
fn drop_unterminated_last(raw: &mut RawSource, out: &mut Findings) {
    use std::io::{Read, Seek, SeekFrom};
    let n = raw.t_s.len();
    let Ok(mut file) = std::fs::File::open(&raw.file) else {
        return;
    };
    let mut last = [0u8; 1];
    let ends_in_newline = file
        .seek(SeekFrom::End(-1))
        .and_then(|_| file.read_exact(&mut last))
        .map_or(true, |()| last[0] == b'\n');
    if ends_in_newline || n == 0 {
        return;
    }
    let row = raw.rows.get(n - 1);
    let t = raw.t_s[n - 1];
    out.warning(FindingKind::Truncated, &raw.file)
        .row(row)
        .rows(1)
        .t_start_s(t.is_finite().then_some(t))
        .message(format!(
            "the file ends without a line break, inside {}: the log was cut while written \
             and that record is dropped (a cut number still parses)",
            raw.locate(row)
        ));
    raw.t_s.pop();
    raw.rows = Records::Consecutive(n - 1);
    for ch in &mut raw.channels {
        ch.values.pop();
        ch.parse_failed.retain(|&i| i < n - 1);
    }
}

/// A warning when the general reader found fewer records than the file has non-blank
/// lines after its header: a quoted field spans lines, or a stray `"` opened one and the
/// lines up to the next `"` became part of it. Names the first line whose `"`s are odd.
fn report_joined_lines(path: &Path, header: bool, records: usize, out: &mut Findings) {
    let Ok(file) = std::fs::File::open(path) else {
        return;
    };
    let (mut lines, mut odd) = (0usize, None);
    let mut line = Vec::new();
    let mut reader = BufReader::new(file);
    let mut number = 0usize;
    while reader
        .read_until(b'\n', &mut line)
        .is_ok_and(|read| read > 0)
    {
        number += 1;
        let text = line.trim_ascii_end();
        if number > usize::from(header) && !text.is_empty() {
            lines += 1;
        }
        if odd.is_none() && memchr::memchr_iter(b'"', text).count() % 2 == 1 {
            odd = Some(number);
        }
        line.clear();
    }
    if records >= lines {
        return;
    }
    let joined = lines - records;
    let at = odd.map_or(String::new(), |l| {
        format!("; the first line with an odd number of `\"` is line {l}")
    });
    out.warning(FindingKind::ParseError, path)
        .rows(joined as u64)
        .message(format!(
            "{lines} non-blank lines after the header were read as {records} records: \
             quoted fields span {joined} line ends{at}"
        ));
}

/// One error finding per run of unparsable cells, quoting the first cell's text.
#[allow(clippy::too_many_arguments)]
fn report_unparsable(
    path: &Path,
    spec: &CsvSource,
    channel: &str,
    column: &str,
    nulls: &[usize],
    header: bool,
    t_s: &[f64],
    out: &mut Findings,
) {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for &i in nulls {
        match runs.last_mut() {
            Some((s, len)) if *s + *len == i => *len += 1,
            _ => runs.push((i, 1)),
        }
    }
    let shown = &runs[..runs.len().min(super::quality::MAX_FINDINGS_PER_KIND)];
    let firsts: Vec<usize> = shown.iter().map(|r| r.0).collect();
    let text = texts(path, spec, column, &firsts);
    for (k, &(s, len)) in runs.iter().enumerate() {
        let what = match text.get(k).and_then(Option::as_deref) {
            Some("") => "an empty cell".to_string(),
            Some(t) => format!("`{}`", crate::text::quote(t, 40)),
            None => "a value that is not a number".to_string(),
        };
        let line = s + 1 + usize::from(header);
        let more = if len > 1 {
            format!(" and the next {} rows", len - 1)
        } else {
            String::new()
        };
        out.error(FindingKind::ParseError, path)
            .channel(channel)
            .row(s as u64)
            .rows(len as u64)
            .t_start_s(t_s.get(s).copied().filter(|t| t.is_finite()))
            .message(format!(
                "column `{column}` holds {what} at row {s} (line {line}){more}; set to NaN, \
                 the rest of the record kept"
            ));
    }
}
