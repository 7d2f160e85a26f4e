//! The fast path of CSV ingest: the float columns of a plain, unquoted numeric CSV read
//! straight into `Vec<f64>`, in parallel chunks of the memory-mapped file.
//!
//! Written by hand because no maintained crate does this job at the speed of the logs:
//! polars' reader (the general path, kept for quoted files and ISO timestamps) alone was
//! slower than `pandas.read_csv` on this project's 2-core machine, building typed Arrow
//! buffers with validity for every column it reads; the `csv` crate splits records but
//! leaves the numbers to `str::parse`. Here the file is split at line ends into chunks
//! (one per rayon task, each writing its rows in place into columns backed by huge pages
//! where the kernel offers them). A chunk is read 64 bytes at a time: one compare per
//! byte class gives the separators (delimiter, `\n`) as the bits of a mask, and each field
//! between two of them is converted on its own, so no field waits for the previous one to
//! be scanned. Plain decimals (`-12.345678`: digits and at most one point) are converted
//! exactly by Clinger's fast path (an integer of at most 53 bits over an exact power of
//! ten is one correctly rounded division): on x86-64 with SSE4.1 (detected at run time)
//! from one 16-byte load, the point squeezed out by a shuffle and the digits weighed by
//! multiply-adds; else by a digit loop. Anything else (exponents, many digits, `nan`, text)
//! goes to `fast-float2` (Lemire's algorithm, the parser polars uses). The values are
//! therefore the same f64 whichever way, bit for bit (tested against `str::parse`).
//!
//! Semantics match the general path: the header line (when declared) is skipped; blank
//! lines are not records; a `\r` before the line end is dropped; a line with fewer fields
//! leaves the missing ones unparsable, extra fields are ignored; a field that is not a
//! number (text, an empty cell) is NaN and its row is listed as failed. A field read or
//! skipped that starts with `"` returns `None`: quoting is the general reader's job (a `"`
//! inside a field is text).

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
/// Returns `Ok(None)` when the file needs the general reader (a field starts with `"`),
/// or when `wanted` names a field twice.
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
    #[cfg(target_arch = "x86_64")]
    let simd = std::is_x86_feature_detected!("sse4.1");
    #[cfg(not(target_arch = "x86_64"))]
    let simd = false;
    Ok(parse_with(bytes, delimiter, header, wanted, simd))
}

/// [`parse`], with the SSE4.1 conversion (`simd`, which the CPU must have) or without.
fn parse_with(
    bytes: &[u8],
    delimiter: u8,
    header: bool,
    wanted: &[usize],
    simd: bool,
) -> Option<NumericColumns> {
    if delimiter.is_ascii_digit() || b"+-.eE\r\n".contains(&delimiter) {
        return None;
    }
    let body = if header {
        memchr::memchr(b'\n', bytes).map_or(&[][..], |i| &bytes[i + 1..])
    } else {
        bytes
    };
    let layout = Layout::new(wanted)?;
    let tasks = (rayon::current_num_threads() * 4).max(1);
    let chunks = split_lines(body, body.len().div_ceil(tasks).max(1 << 16));
    // Lines per chunk first (a SIMD count), so that every chunk writes its rows in place:
    // no per-chunk buffers to gather. Blank lines, not records, are squeezed out after.
    let lines: Vec<usize> = chunks
        .par_iter()
        .map(|c| memchr::memchr_iter(b'\n', c).count() + usize::from(!c.ends_with(b"\n")))
        .collect();
    let capacity: usize = lines.iter().sum();
    let mut values: Vec<Vec<f64>> = (0..wanted.len()).map(|_| zeroed(capacity)).collect();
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
        .map(|(chunk, mut out)| parse_chunk(chunk, delimiter, &layout, &mut out, simd))
        .collect();
    Some(gather(values, &lines, parts?))
}

/// `n` zeros, the pages not yet mapped (the chunks map them as they write). On Linux the
/// kernel is asked for transparent huge pages: a 2 MiB page is mapped (and zeroed) at
/// once instead of 512 faults of 4 KiB, which measured half the cost of the column writes.
fn zeroed(n: usize) -> Vec<f64> {
    let column = vec![0.0; n];
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let start = (column.as_ptr() as usize).next_multiple_of(HUGE);
        let end =
            (column.as_ptr() as usize + std::mem::size_of_val(column.as_slice())) & !(HUGE - 1);
        if end > start {
            // SAFETY: advice on whole pages inside the column's own allocation; it changes
            // no content (MADV_HUGEPAGE never discards data). A refusal (no THP) is harmless.
            unsafe { libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE) };
        }
    }
    column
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
/// `None` when a field starts with `"` (quoting is the general reader's). With `simd` (the
/// CPU has SSE4.1) the common fields are converted 16 bytes at a time; the values are the
/// same either way.
fn parse_chunk(
    chunk: &[u8],
    delimiter: u8,
    layout: &Layout,
    out: &mut [&mut [f64]],
    simd: bool,
) -> Option<Part> {
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: `simd` says the CPU has the features `parse_chunk_sse41` is compiled for.
        return unsafe { parse_chunk_sse41(chunk, delimiter, layout, out) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = simd;
    parse_rows::<false>(chunk, delimiter, layout, out)
}

/// [`parse_rows`] compiled with SSSE3 and SSE4.1.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "ssse3,sse4.1")]
fn parse_chunk_sse41(
    chunk: &[u8],
    delimiter: u8,
    layout: &Layout,
    out: &mut [&mut [f64]],
) -> Option<Part> {
    parse_rows::<true>(chunk, delimiter, layout, out)
}

/// The rows of `chunk`, field by field: the separators (delimiters and `\n`) of each 64
/// bytes are found at once as the bits of a mask, and each field between two of them is
/// converted on its own, so that no field waits for the one before it to be read.
/// `SIMD`: the caller runs with SSSE3 and SSE4.1.
#[inline(always)]
fn parse_rows<const SIMD: bool>(
    chunk: &[u8],
    delimiter: u8,
    layout: &Layout,
    out: &mut [&mut [f64]],
) -> Option<Part> {
    let mut rows = Rows {
        chunk,
        layout,
        failed: vec![Vec::new(); layout.count],
        row: 0,
        field: 0,
        start: 0,
    };
    // Whether the byte before the block ends a field (the chunk starts a line).
    let mut after_separator = true;
    for (b, block) in chunk.chunks(64).enumerate() {
        let (mut separators, newlines, quotes) = separators(block, delimiter);
        // A `"` that starts a field quotes it; inside a field it is text, as in RFC 4180.
        if quotes & (separators << 1 | u64::from(after_separator)) != 0 {
            return None;
        }
        after_separator = separators >> 63 != 0;
        while separators != 0 {
            let bit = separators.trailing_zeros();
            rows.field::<SIMD>(64 * b + bit as usize, newlines >> bit & 1 != 0, out);
            separators &= separators - 1;
        }
    }
    rows.field::<SIMD>(chunk.len(), true, out);
    Some(Part {
        rows: rows.row,
        failed: rows.failed,
    })
}

/// The bits of the separators (delimiters and `\n`s) of a block of at most 64 bytes, of
/// its `\n`s and of its `"`s.
#[inline(always)]
fn separators(block: &[u8], delimiter: u8) -> (u64, u64, u64) {
    let mut padded = [0u8; 64];
    let bytes: &[u8; 64] = match block.try_into() {
        Ok(full) => full,
        Err(_) => {
            padded[..block.len()].copy_from_slice(block);
            &padded
        }
    };
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        let (mut delimiters, mut newlines, mut quotes) = (0u64, 0u64, 0u64);
        for (i, lane) in bytes.chunks_exact(16).enumerate() {
            // SAFETY: SSE2 is part of x86-64; `lane` holds 16 bytes (an unaligned load).
            let [d, n, q] = unsafe {
                let v = _mm_loadu_si128(lane.as_ptr().cast());
                [delimiter, b'\n', b'"']
                    .map(|b| _mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_set1_epi8(b as i8))))
            };
            delimiters |= u64::from(d as u16) << (16 * i);
            newlines |= u64::from(n as u16) << (16 * i);
            quotes |= u64::from(q as u16) << (16 * i);
        }
        (delimiters | newlines, newlines, quotes)
    }
    #[cfg(not(target_arch = "x86_64"))]
    separators_bytewise(bytes, delimiter)
}

/// [`separators`] byte by byte: the other architectures' (left to the compiler to
/// vectorise), and the x86-64 one's reference in the tests.
#[cfg(any(test, not(target_arch = "x86_64")))]
fn separators_bytewise(bytes: &[u8; 64], delimiter: u8) -> (u64, u64, u64) {
    let bit = |i: usize, yes: bool| u64::from(yes) << i;
    bytes
        .iter()
        .enumerate()
        .fold((0, 0, 0), |(s, n, q), (i, &b)| {
            (
                s | bit(i, b == delimiter || b == b'\n'),
                n | bit(i, b == b'\n'),
                q | bit(i, b == b'"'),
            )
        })
}

/// Where the rows of a chunk stand: the field of the current line that starts at `start`.
struct Rows<'a> {
    chunk: &'a [u8],
    layout: &'a Layout,
    failed: Vec<Vec<usize>>,
    row: usize,
    field: usize,
    start: usize,
}

impl Rows<'_> {
    /// The field that ends at the separator `sep` (the chunk's length at its end), a line
    /// end or not.
    #[inline(always)]
    fn field<const SIMD: bool>(&mut self, sep: usize, line_ends: bool, out: &mut [&mut [f64]]) {
        let chunk = self.chunk;
        // A `\r` before the line end belongs to it.
        let end = if line_ends && sep > self.start && chunk[sep - 1] == b'\r' {
            sep - 1
        } else {
            sep
        };
        let start = std::mem::replace(&mut self.start, sep + 1);
        if line_ends && self.field == 0 && end == start {
            // A blank line (or the end after the last one) is no record.
            return;
        }
        let row = self.row;
        if let Some(&Some(k)) = self.layout.slot.get(self.field) {
            out[k][row] = number::<SIMD>(chunk, start, end).unwrap_or_else(|| {
                self.failed[k].push(row);
                f64::NAN
            });
        }
        self.field += 1;
        if line_ends {
            // The wanted fields a short line lacks are not numbers.
            for &k in self.layout.slot.iter().skip(self.field).flatten() {
                out[k][row] = f64::NAN;
                self.failed[k].push(row);
            }
            self.row += 1;
            self.field = 0;
        }
    }
}

/// Exact powers of ten as f64 (10^0 ..= 10^22).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The value of the field `buf[start..end]`; `None` when it is not a number.
#[inline(always)]
fn number<const SIMD: bool>(buf: &[u8], start: usize, end: usize) -> Option<f64> {
    // The sign bit set without a branch: the sign is as random as the data.
    let exact = |mantissa: u64, scale: usize, negative: bool| {
        let v = mantissa as f64 / POW10[scale];
        f64::from_bits(v.to_bits() | (u64::from(negative) << 63))
    };
    #[cfg(target_arch = "x86_64")]
    if SIMD {
        // SAFETY: `SIMD` is only set by a caller compiled with these features.
        if let Some((mantissa, scale, negative)) = unsafe { decimal_sse41(buf, start, end) } {
            return Some(exact(mantissa, scale, negative));
        }
    }
    let first = buf.get(start).copied().filter(|_| start < end);
    let negative = first == Some(b'-');
    let from = start + usize::from(negative | (first == Some(b'+')));
    match decimal(&buf[from..end]) {
        Some((mantissa, scale)) => Some(exact(mantissa, scale, negative)),
        None => slow(&buf[start..end]),
    }
}

/// A plain decimal (digits with at most one `.`, at least one digit): its digits as an
/// integer (at most 2^53, so exact in f64) and the number of digits after the point. `None`
/// for anything else.
#[inline(always)]
fn decimal(field: &[u8]) -> Option<(u64, usize)> {
    let digits = |from: usize, mut mantissa: u64| {
        let mut i = from;
        while let Some(d) = field
            .get(i)
            .map(|b| b.wrapping_sub(b'0'))
            .filter(|d| *d <= 9)
        {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
            i += 1;
        }
        (mantissa, i)
    };
    let (mut mantissa, mut i) = digits(0, 0);
    let mut count = i;
    let mut scale = 0;
    if field.get(i) == Some(&b'.') {
        let (m, next) = digits(i + 1, mantissa);
        mantissa = m;
        scale = next - i - 1;
        count += scale;
        i = next;
    }
    (i == field.len() && count > 0 && count <= 19 && mantissa <= 1 << 53 && scale <= 22)
        .then_some((mantissa, scale))
}

/// The signed plain decimal `buf[start..end]` from one 16-byte load at `start`: (its
/// digits as an integer, the digits after the point, whether it is negative), as
/// [`decimal`] gives them after the sign. The digits are found by a compare, a sign in
/// the first lane counts as a leading 0, the point is squeezed out and the digits
/// right-aligned by one shuffle (from [`SQUEEZE`]), and the 16 digits are weighed in three
/// multiply-adds. `None` for a field of more than 16 bytes, too near the end of `buf` to
/// load 16, or not a plain decimal.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "ssse3,sse4.1")]
#[inline]
fn decimal_sse41(buf: &[u8], start: usize, end: usize) -> Option<(u64, usize, bool)> {
    use std::arch::x86_64::*;
    let len = end.checked_sub(start).filter(|n| (1..=16).contains(n))?;
    let bytes = buf.get(start..start + 16)?;
    // SAFETY: `bytes` holds 16 bytes; the load is unaligned.
    let v = unsafe { _mm_loadu_si128(bytes.as_ptr().cast()) };
    let eq = |b: u8| _mm_cmpeq_epi8(v, _mm_set1_epi8(b as i8));
    let d = _mm_sub_epi8(v, _mm_set1_epi8(b'0' as i8));
    let is_digit = _mm_cmpeq_epi8(_mm_min_epu8(d, _mm_set1_epi8(9)), d);
    let lanes = (1u32 << len) - 1;
    let digits = _mm_movemask_epi8(is_digit) as u32 & lanes;
    let dots = _mm_movemask_epi8(eq(b'.')) as u32 & lanes;
    let minus = eq(b'-');
    let sign = _mm_and_si128(_mm_or_si128(minus, eq(b'+')), _mm_cvtsi32_si128(0xff));
    let signs = _mm_movemask_epi8(sign) as u32;
    if digits | dots | signs != lanes || dots.count_ones() > 1 || digits == 0 {
        return None;
    }
    let negative = _mm_movemask_epi8(minus) & 1 != 0;
    let point = if dots == 0 {
        len
    } else {
        dots.trailing_zeros() as usize
    };
    // SAFETY: `SQUEEZE[len][point]` holds 16 bytes.
    let mask = unsafe { _mm_loadu_si128(SQUEEZE[len][point].as_ptr().cast()) };
    let d = _mm_shuffle_epi8(_mm_andnot_si128(sign, d), mask);
    // Pairs, quads, octets: 10 a + b, 100 ab + cd, 10^4 abcd + efgh.
    let pairs = _mm_maddubs_epi16(d, _mm_set1_epi16(0x010a));
    let quads = _mm_madd_epi16(pairs, _mm_set1_epi32(0x0001_0064));
    let quads = _mm_packus_epi32(quads, quads);
    let octets = _mm_madd_epi16(quads, _mm_set1_epi32(0x0001_2710));
    let high = _mm_cvtsi128_si32(octets) as u64;
    let low = _mm_extract_epi32::<1>(octets) as u64;
    let mantissa = high * 100_000_000 + low;
    let scale = len - point - usize::from(dots != 0);
    (mantissa <= 1 << 53).then_some((mantissa, scale, negative))
}

/// `SQUEEZE[len][point]`: the shuffle that takes a decimal of `len` bytes with its point at
/// `point` (`point == len`: none) to its digits right-aligned in 16 lanes, the lanes before
/// them zero (0x80 selects zero).
#[cfg(target_arch = "x86_64")]
static SQUEEZE: [[[u8; 16]; 17]; 17] = {
    let mut table = [[[0x80u8; 16]; 17]; 17];
    let mut len = 1;
    while len <= 16 {
        let mut point = 0;
        while point <= len {
            let digits = if point < len { len - 1 } else { len };
            let mut k = 0;
            while k < digits {
                let source = if k < point { k } else { k + 1 };
                table[len][point][16 - digits + k] = source as u8;
                k += 1;
            }
            point += 1;
        }
        len += 1;
    }
    table
};

/// A field the fast paths do not take (many digits, an exponent, `nan`, text, spaces):
/// parsed whole by `fast-float2`, surrounding spaces ignored; `None` when it is no number.
#[cold]
fn slow(field: &[u8]) -> Option<f64> {
    let text = field.trim_ascii();
    if text.is_empty() {
        None
    } else {
        fast_float2::parse::<f64, _>(text).ok()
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
            // Around the 16 bytes of one SSE load, and 2^53 (9007199254740992).
            2 => "-?[0-9]{0,9}\\.?[0-9]{0,9}",
            1 => "-?900719925474099[0-9]{1,2}",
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
            // The scalar conversion too (the CPUs without SSE4.1 take it).
            let scalar = parse_with(text.as_bytes(), b',', true, &wanted, false).unwrap();
            prop_assert!(same(&scalar, &want), "{scalar:?}\n{want:?}\n{text:?}");
        }
    }

    proptest! {
        /// The separator masks of 64 bytes (and of a shorter, padded tail) equal a byte
        /// by byte reading.
        #[test]
        fn separator_masks(block in prop::collection::vec(prop::sample::select(b",;\t\n\r\"0123456789.-e ".to_vec()), 0..=64), delimiter in prop::sample::select(b",;\t ".to_vec())) {
            let mut padded = [0u8; 64];
            padded[..block.len()].copy_from_slice(&block);
            prop_assert_eq!(separators(&block, delimiter), separators_bytewise(&padded, delimiter));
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
        // In a line after many plain ones (another 64-byte block), and just after a
        // separator that ends a block.
        assert!(read(&format!("a,b\n{}3,\"4\"\n", "1,2\n".repeat(40)), &[0]).is_none());
        let edge = format!("a,b\n{}333,\"4\"\n", "1,2\n".repeat(15));
        assert_eq!(edge.find('"'), Some(4 + 64));
        assert!(read(&edge, &[0]).is_none());
        // Inside a field a quote is text: the fast path reads the line.
        let inside = read("a,b,c\n1,x\"y,2\n", &[0, 1, 2]).unwrap();
        assert_eq!((inside.rows, inside.values[2][0]), (1, 2.0));
        assert_eq!(inside.failed[1], [0]);
        assert!(read("a,b\n1,2\n", &[0, 1]).is_some());
        // A field asked for twice: the general reader's.
        assert!(read("a,b\n1,2\n", &[1, 1]).is_none());
        // A digit as delimiter cannot be told from the numbers.
        assert!(parse(b"a1b\n213\n", b'1', true, &[0]).unwrap().is_none());
    }
}
