//! The fast path of CSV ingest: the float columns of a plain, unquoted numeric CSV read
//! straight into `Vec<f64>`, in parallel chunks of the memory-mapped file.
//!
//! Written by hand because no maintained crate does this job at the speed of the logs:
//! polars' reader (the general path, kept for quoted files and ISO timestamps) alone was
//! slower than `pandas.read_csv` on this project's 2-core machine, building typed Arrow
//! buffers with validity for every column it reads; the `csv` crate splits records but
//! leaves the numbers to `str::parse`. Here the file is split at line ends into chunks
//! (one per rayon task, each writing its rows in place), and each chunk is read in one
//! forward pass, each wanted field parsed where it lies: plain decimals (`-12.345678`, up to 19 digits, exponent within ±22) are
//! converted exactly by Clinger's fast path (an integer of at most 53 bits times or over an
//! exact power of ten is one correctly rounded operation), anything else by `fast-float2`
//! (Lemire's algorithm, the parser polars uses). The values are therefore the same f64
//! either way, bit for bit.
//!
//! Semantics match the general path: the header line (when declared) is skipped; blank
//! lines are not records; a `\r` before the line end is dropped; a line with fewer fields
//! leaves the missing ones unparsable, extra fields are ignored; a field that is not a
//! number (text, an empty cell) is NaN and its row is listed as failed. A `"` at the start
//! of any field read or skipped returns `None`: quoting is the general reader's job.

use std::path::Path;

use rayon::prelude::*;

use super::IngestError;

/// The wanted columns of a numeric CSV, in the order asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericColumns {
    /// Records read (blank lines are not records).
    pub rows: usize,
    /// One vector of `rows` values per wanted column; NaN where unparsable.
    pub values: Vec<Vec<f64>>,
    /// Per wanted column, the rows (0-based records) whose field was not a number.
    pub failed: Vec<Vec<usize>>,
}

/// Reads the columns `wanted` (0-based field indices, distinct) of the CSV file `path`.
///
/// Returns `Ok(None)` when the file needs the general reader (a quoted field), or when
/// `wanted` names a field twice.
///
/// # Errors
/// [`IngestError::Io`] when the file cannot be opened or mapped.
///
/// # Example
/// ```
/// use seakeep::ingest::numeric_csv::read;
/// let path = std::env::temp_dir().join("seakeep-numeric-csv-doctest.csv");
/// std::fs::write(&path, "t,a,b\n0.0,1.5,x\n0.01,-2e-3,4\n").unwrap();
/// let cols = read(&path, b',', true, &[2, 0]).unwrap().unwrap();
/// assert_eq!(cols.rows, 2);
/// assert_eq!(cols.values[1], [0.0, 0.01]);
/// assert!(cols.values[0][0].is_nan() && cols.values[0][1] == 4.0);
/// assert_eq!(cols.failed[0], [0]);
/// ```
pub fn read(
    path: &Path,
    delimiter: u8,
    header: bool,
    wanted: &[usize],
) -> Result<Option<NumericColumns>, IngestError> {
    let io = |error| IngestError::Io {
        path: path.to_path_buf(),
        error,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    if len == 0 {
        // An empty file cannot be mapped; it has no records either way.
        return parse(&[], delimiter, header, wanted);
    }
    // SAFETY: the map is read-only and lives only for this call. A log file truncated by
    // another process while it is read would fault (SIGBUS), as with any memory-mapped
    // reader (polars' included); sea-trial exports are finished files.
    let map = unsafe { memmap2::Mmap::map(&file) }.map_err(io)?;
    #[cfg(unix)]
    let _ = map.advise(memmap2::Advice::Sequential);
    parse(&map, delimiter, header, wanted)
}

/// [`read`] of bytes in memory.
///
/// # Errors
/// None today (the signature leaves room for limits); `Ok(None)` as [`read`].
pub fn parse(
    bytes: &[u8],
    delimiter: u8,
    header: bool,
    wanted: &[usize],
) -> Result<Option<NumericColumns>, IngestError> {
    if delimiter.is_ascii_digit() || b"+-.eE\r\n".contains(&delimiter) {
        return Ok(None);
    }
    let body = if header {
        memchr::memchr(b'\n', bytes).map_or(&[][..], |i| &bytes[i + 1..])
    } else {
        bytes
    };
    let Some(layout) = Layout::new(wanted) else {
        return Ok(None);
    };
    let tasks = (rayon::current_num_threads() * 4).max(1);
    let chunks = split_lines(body, body.len().div_ceil(tasks).max(1 << 16));
    // Lines per chunk first (a SIMD count), so that every chunk writes its rows in place:
    // no per-chunk buffers to gather. Blank lines, not records, are squeezed out after.
    let lines: Vec<usize> = chunks
        .par_iter()
        .map(|c| memchr::memchr_iter(b'\n', c).count() + usize::from(!c.ends_with(b"\n")))
        .collect();
    let capacity: usize = lines.iter().sum();
    // Zeroed allocations: the pages are mapped as the chunks write them.
    let mut values: Vec<Vec<f64>> = (0..wanted.len()).map(|_| vec![0.0; capacity]).collect();
    let mut regions: Vec<Vec<&mut [f64]>> = (0..chunks.len()).map(|_| Vec::new()).collect();
    for column in &mut values {
        let mut rest: &mut [f64] = column;
        for (region, &n) in regions.iter_mut().zip(&lines) {
            let (head, tail) = rest.split_at_mut(n);
            region.push(head);
            rest = tail;
        }
    }
    let parts: Option<Vec<Part>> = chunks
        .par_iter()
        .zip(regions.into_par_iter())
        .map(|(chunk, mut out)| parse_chunk(chunk, delimiter, &layout, &mut out))
        .collect();
    let Some(parts) = parts else {
        return Ok(None);
    };
    Ok(Some(gather(values, &lines, parts)))
}

/// Where each field of a line goes: `slot[j]` is the output column of field `j`.
struct Layout {
    slot: Vec<Option<usize>>,
    count: usize,
}

impl Layout {
    /// `None` when a field is wanted twice.
    fn new(wanted: &[usize]) -> Option<Self> {
        let fields = wanted.iter().max().map_or(0, |m| m + 1);
        let mut slot = vec![None; fields];
        for (k, &j) in wanted.iter().enumerate() {
            if slot[j].replace(k).is_some() {
                return None;
            }
        }
        Some(Layout {
            slot,
            count: wanted.len(),
        })
    }
}

/// `bytes` cut into pieces of about `size` bytes, each ending after a `\n` (the last at
/// the end of the input).
fn split_lines(bytes: &[u8], size: usize) -> Vec<&[u8]> {
    let mut out = Vec::new();
    let mut rest = bytes;
    while rest.len() > size {
        match memchr::memchr(b'\n', &rest[size..]) {
            Some(i) => {
                let (head, tail) = rest.split_at(size + i + 1);
                out.push(head);
                rest = tail;
            }
            None => break,
        }
    }
    if !rest.is_empty() {
        out.push(rest);
    }
    out
}

/// What a chunk found: its records and, per column, its unparsable rows (chunk-local).
struct Part {
    rows: usize,
    failed: Vec<Vec<usize>>,
}

/// Parses the lines of `chunk` into `out` (one slice per wanted column, a row per line);
/// `None` at a quoted field.
///
/// One forward pass: each field is parsed where it starts and the byte that ends it (the
/// delimiter or the line end) says what comes next, so lines are not searched for first.
fn parse_chunk(
    chunk: &[u8],
    delimiter: u8,
    layout: &Layout,
    out: &mut [&mut [f64]],
) -> Option<Part> {
    let mut failed: Vec<Vec<usize>> = vec![Vec::new(); layout.count];
    let cursor = Cursor {
        buf: chunk,
        delimiter,
    };
    let n = chunk.len();
    let mut row = 0;
    let mut pos = 0;
    while pos < n {
        // A blank line (`\n` or `\r\n`) is no record.
        match chunk[pos] {
            b'\n' => {
                pos += 1;
                continue;
            }
            b'\r' if chunk.get(pos + 1).is_none_or(|b| *b == b'\n') => {
                pos += 2;
                continue;
            }
            _ => {}
        }
        // `open`: the line has fields left at `pos`.
        let mut open = true;
        for slot in &layout.slot {
            match *slot {
                Some(k) => {
                    let value = if open {
                        let (value, end) = cursor.field(pos)?;
                        open = cursor.is_delimiter(end);
                        pos = end + usize::from(open);
                        value
                    } else {
                        None
                    };
                    out[k][row] = value.unwrap_or_else(|| {
                        failed[k].push(row);
                        f64::NAN
                    });
                }
                None if open => {
                    let end = cursor.skip(pos)?;
                    open = cursor.is_delimiter(end);
                    pos = end + usize::from(open);
                }
                None => {}
            }
        }
        // `pos` is at the line end, or at the first field not read.
        pos = match (chunk.get(pos), chunk.get(pos + 1)) {
            (Some(b'\n'), _) => pos + 1,
            (Some(b'\r'), Some(b'\n')) => pos + 2,
            _ => memchr::memchr(b'\n', &chunk[pos.min(n)..]).map_or(n, |i| pos + i + 1),
        };
        row += 1;
    }
    Some(Part { rows: row, failed })
}

/// Reads fields of a chunk from a position. A field ends at the delimiter, at `\r\n` or
/// `\n`, or at the end of the chunk.
struct Cursor<'a> {
    buf: &'a [u8],
    delimiter: u8,
}

/// Exact powers of ten as f64 (10^0 ..= 10^22).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

impl Cursor<'_> {
    #[inline(always)]
    fn at(&self, i: usize) -> u8 {
        self.buf.get(i).copied().unwrap_or(b'\n')
    }

    /// Whether the field that ended at `i` has another after it on its line.
    #[inline(always)]
    fn is_delimiter(&self, i: usize) -> bool {
        i < self.buf.len() && self.buf[i] == self.delimiter
    }

    /// Digits from `i`: (their value appended to `mantissa`, how many, the next position).
    /// Past 19 digits the value wraps; the caller then takes the slow path. (A plain loop:
    /// 8-byte SWAR conversion measured 30 % slower on these short numbers.)
    #[inline(always)]
    fn digits(&self, mut i: usize, mut mantissa: u64) -> (u64, usize, usize) {
        let start = i;
        while let Some(&b) = self.buf.get(i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
            i += 1;
        }
        (mantissa, i - start, i)
    }

    /// The field at `pos`: its value (`None` when it is not a number) and the position of
    /// the byte that ends it; `None` overall for a quoted field.
    #[inline(always)]
    fn field(&self, pos: usize) -> Option<(Option<f64>, usize)> {
        // The sign without a branch: it is as random as the data.
        let first = self.at(pos);
        let negative = first == b'-';
        let mut i = pos + usize::from(negative | (first == b'+'));
        let (mut mantissa, mut digits, next) = self.digits(i, 0);
        i = next;
        let mut exponent: i64 = 0;
        if self.at(i) == b'.' {
            let (m, d, next) = self.digits(i + 1, mantissa);
            mantissa = m;
            digits += d;
            exponent -= d as i64;
            i = next;
        }
        if digits > 0 && (self.at(i) | 0x20) == b'e' {
            i += 1;
            let negative_exp = self.at(i) == b'-';
            i += usize::from(negative_exp | (self.at(i) == b'+'));
            let e0 = i;
            let mut e: i64 = 0;
            while self.at(i).is_ascii_digit() && e < 10_000 {
                e = e * 10 + i64::from(self.at(i) - b'0');
                i += 1;
            }
            if i == e0 {
                return self.slow(pos);
            }
            exponent += if negative_exp { -e } else { e };
        }
        // A `\r` ends the field only before `\n`; a stray one is the slow path's (it trims).
        let ends = match self.at(i) {
            b'\n' => true,
            b'\r' => self.at(i + 1) == b'\n',
            b => b == self.delimiter,
        };
        if ends && digits > 0 && digits <= 19 && mantissa <= 1 << 53 && exponent.abs() <= 22 {
            let m = mantissa as f64;
            let p = POW10[exponent.unsigned_abs() as usize];
            let v = if exponent < 0 { m / p } else { m * p };
            // The sign bit set without a branch.
            let v = f64::from_bits(v.to_bits() | (u64::from(negative) << 63));
            return Some((Some(v), i));
        }
        self.slow(pos)
    }

    /// The end of the field at `pos`: its delimiter, `\r\n`, `\n` or the chunk's end.
    #[inline(always)]
    fn end(&self, pos: usize) -> usize {
        let rest = &self.buf[pos.min(self.buf.len())..];
        let i = memchr::memchr2(self.delimiter, b'\n', rest).map_or(self.buf.len(), |i| pos + i);
        if i > pos && self.buf[i - 1] == b'\r' && self.at(i) == b'\n' {
            i - 1
        } else {
            i
        }
    }

    /// A field the fast path does not take (many digits, a large exponent, `nan`, text):
    /// parsed whole by `fast-float2`, surrounding spaces ignored.
    #[cold]
    fn slow(&self, pos: usize) -> Option<(Option<f64>, usize)> {
        let end = self.end(pos);
        let text = self.buf[pos..end].trim_ascii();
        if text.first() == Some(&b'"') {
            return None;
        }
        let value = if text.is_empty() {
            None
        } else {
            fast_float2::parse::<f64, _>(text).ok()
        };
        Some((value, end))
    }

    /// The end of the field at `pos` (not read); `None` for a quoted field.
    #[inline(always)]
    fn skip(&self, pos: usize) -> Option<usize> {
        (self.at(pos) != b'"').then(|| self.end(pos))
    }
}

/// Squeezes the blank lines' rows out of `values` (chunk `c` wrote `parts[c].rows` rows at
/// the start of its `lines[c]`) and makes the failed rows global.
fn gather(mut values: Vec<Vec<f64>>, lines: &[usize], parts: Vec<Part>) -> NumericColumns {
    let rows: usize = parts.iter().map(|p| p.rows).sum();
    if rows < lines.iter().sum() {
        for column in &mut values {
            let (mut from, mut to) = (0, 0);
            for (p, &n) in parts.iter().zip(lines) {
                column.copy_within(from..from + p.rows, to);
                from += n;
                to += p.rows;
            }
            column.truncate(rows);
        }
    }
    let count = values.len();
    let mut failed: Vec<Vec<usize>> = vec![Vec::new(); count];
    let mut offset = 0;
    for p in &parts {
        for (k, f) in p.failed.iter().enumerate() {
            failed[k].extend(f.iter().map(|r| r + offset));
        }
        offset += p.rows;
    }
    NumericColumns {
        rows,
        values,
        failed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The reference: lines split with `str::lines`-like rules, fields with `split`, numbers
    /// with the standard library's correctly rounded `f64::from_str`.
    fn reference(text: &str, delimiter: char, header: bool, wanted: &[usize]) -> NumericColumns {
        let mut values = vec![Vec::new(); wanted.len()];
        let mut failed = vec![Vec::new(); wanted.len()];
        let mut rows = 0;
        let lines = text.split('\n').skip(usize::from(header));
        for line in lines {
            let line = line.strip_suffix('\r').unwrap_or(line);
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line.split(delimiter).collect();
            for (k, &j) in wanted.iter().enumerate() {
                let v = fields
                    .get(j)
                    .map(|f| f.trim())
                    .filter(|f| !f.is_empty())
                    .and_then(|f| f.parse::<f64>().ok());
                if v.is_none() {
                    failed[k].push(rows);
                }
                values[k].push(v.unwrap_or(f64::NAN));
            }
            rows += 1;
        }
        NumericColumns {
            rows,
            values,
            failed,
        }
    }

    fn same(a: &NumericColumns, b: &NumericColumns) -> bool {
        a.rows == b.rows
            && a.failed == b.failed
            && a.values.iter().zip(&b.values).all(|(x, y)| {
                x.len() == y.len()
                    && x.iter()
                        .zip(y)
                        .all(|(p, q)| p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan()))
            })
    }

    fn cell() -> impl Strategy<Value = String> {
        prop_oneof![
            4 => any::<f64>().prop_map(|v| format!("{v:.9}")),
            3 => (-1e6..1e6f64).prop_map(|v| format!("{v:.9}")),
            2 => any::<f64>().prop_map(|v| format!("{v}")),
            2 => any::<f64>().prop_map(|v| format!("{v:e}")),
            1 => (-1e3..1e3f64).prop_map(|v| format!("{v:+.3E}")),
            1 => any::<i64>().prop_map(|v| v.to_string()),
            1 => "[0-9]{15,30}(\\.[0-9]{0,30})?",
            1 => Just(String::new()),
            1 => prop::sample::select(vec!["abc", " 1.5 ", "2.5\r", "\r", "nan", "-inf", ".5", "5.", "-", ".", "1e", "1.5e-", "+2", "-0", "1e400", "0x1F"]).prop_map(String::from),
        ]
    }

    prop_compose! {
        fn table()(
            rows in prop::collection::vec(prop::collection::vec(cell(), 0..7), 0..40),
            crlf in any::<bool>(),
            blank in prop::collection::vec(any::<bool>(), 40),
            trailing in any::<bool>(),
        ) -> String {
            let end = if crlf { "\r\n" } else { "\n" };
            let mut text = format!("a,b,c,d,e{end}");
            for (i, r) in rows.iter().enumerate() {
                if blank[i] {
                    text.push_str(end);
                }
                text.push_str(&r.join(","));
                text.push_str(end);
            }
            if !trailing && text.ends_with(end) {
                text.truncate(text.len() - end.len());
            }
            text
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        /// Every value, failure and row equals the reference's, bit for bit, whatever the
        /// mix of formats, ragged lines, blank lines and line ends.
        #[test]
        fn equals_std_parse(text in table(), wanted in prop::sample::subsequence(vec![0usize, 1, 2, 3, 4, 5], 1..6)) {
            let ours = parse(text.as_bytes(), b',', true, &wanted).unwrap().unwrap();
            let want = reference(&text, ',', true, &wanted);
            prop_assert!(same(&ours, &want), "{ours:?}\n{want:?}\n{text:?}");
        }
    }

    #[test]
    fn large_input_splits_into_chunks_and_agrees() {
        // Over 64 KiB per task: several chunks, their rows and failures joined in order.
        let mut text = String::from("t;x;y\n");
        for i in 0..60_000 {
            let x = if i % 7919 == 0 {
                "bad".to_string()
            } else {
                format!("{:.6}", (i as f64 * 0.37).sin())
            };
            text.push_str(&format!("{:.3};{x};{}\n", i as f64 * 0.005, -(i as i64)));
        }
        let ours = parse(text.as_bytes(), b';', true, &[1, 0, 2])
            .unwrap()
            .unwrap();
        let want = reference(&text, ';', true, &[1, 0, 2]);
        assert_eq!(ours.rows, 60_000);
        assert_eq!(
            ours.failed[0],
            (0..60_000).step_by(7919).collect::<Vec<_>>()
        );
        assert!(same(&ours, &want));
    }

    #[test]
    fn quoted_fields_go_to_the_general_reader() {
        let read =
            |text: &str, wanted: &[usize]| parse(text.as_bytes(), b',', true, wanted).unwrap();
        assert!(read("a,b\n1,\"x\"\n", &[0, 1]).is_none());
        // Skipped, not read: still a quote, still the general reader's.
        assert!(read("a,b,c\n1,\"x,y\",2\n", &[0, 2]).is_none());
        assert!(read("a,b\n1,2\n", &[0, 1]).is_some());
        // A field asked for twice: the general reader's.
        assert!(read("a,b\n1,2\n", &[1, 1]).is_none());
        // A digit as delimiter cannot be told from the numbers.
        assert!(parse(b"a1b\n213\n", b'1', true, &[0]).unwrap().is_none());
    }
}
