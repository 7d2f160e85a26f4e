//! Numeric tables in CSV: a header row and columns of f64, for the small tables the
//! command line and the layers exchange (signals to filter, trajectories, cue and sample
//! outputs, response tables). It owns the one loop over the `csv` crate that they share:
//! columns found by header name, each cell parsed as f64 with an error naming the file,
//! line and column ([`NumericReader`]), and numbers written in their shortest round-trip
//! form ([`NumericWriter`]). What a column means is the caller's; sensor logs with their
//! units and frames are `ingest`'s job. A bottom module beside `text`: the layers that read
//! tables (`platform`, `washout`) use it without depending on one another or on `ingest`,
//! and it has its own [`TableError`].
//!
//! ```
//! use seakeep::table::NumericTable;
//! let t = NumericTable::from_reader("t,a\n0,1.5\n0.1,2.5\n".as_bytes(), "inline.csv").unwrap();
//! assert_eq!(t.column("a").unwrap(), &[1.5, 2.5]);
//! let mut out = Vec::new();
//! t.write_to(&mut out).unwrap();
//! assert_eq!(String::from_utf8(out).unwrap(), "t,a\n0.0,1.5\n0.1,2.5\n");
//! ```

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Errors of reading or writing a numeric table.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system (or the CSV writer) said.
        source: std::io::Error,
    },
    /// The header row could not be read.
    #[error("{path}: cannot read the header: {message}")]
    Header {
        /// The file.
        path: PathBuf,
        /// What the CSV reader said.
        message: String,
    },
    /// The file has no header row (or only empty names).
    #[error("{path}: the file has no header row")]
    NoHeader {
        /// The file.
        path: PathBuf,
    },
    /// A record could not be read (a wrong number of fields, bad UTF-8).
    #[error("{path}: line {line}: {message}")]
    Record {
        /// The file.
        path: PathBuf,
        /// Line of the record, 1-based, the header being line 1.
        line: u64,
        /// What the CSV reader said.
        message: String,
    },
    /// A cell is not a number.
    #[error("{path}: line {line}, column '{column}': '{text}' is not a number")]
    NotANumber {
        /// The file.
        path: PathBuf,
        /// CSV line, 1-based, the header being line 1.
        line: u64,
        /// The column.
        column: String,
        /// The cell's text.
        text: String,
    },
    /// A cell is not a finite number (where the caller asked for one).
    #[error("{path}: line {line}, column '{column}': '{text}' is not a finite number")]
    NotFinite {
        /// The file.
        path: PathBuf,
        /// CSV line, 1-based, the header being line 1.
        line: u64,
        /// The column.
        column: String,
        /// The cell's text.
        text: String,
    },
    /// Names and columns that do not make a table.
    #[error("{0}")]
    Shape(String),
}

/// A CSV file of numeric columns read row by row (cells trimmed): find the columns by
/// name in [`NumericReader::header`], then take each row's cells as numbers.
pub struct NumericReader<R> {
    path: PathBuf,
    reader: csv::Reader<R>,
    header: Vec<String>,
    record: csv::StringRecord,
    records: u64,
}

impl NumericReader<std::fs::File> {
    /// Opens `path` and reads its header row.
    ///
    /// # Errors
    /// [`TableError::Io`] when the file cannot be opened, [`TableError::Header`] when its
    /// first row cannot be read.
    pub fn open(path: &Path) -> Result<Self, TableError> {
        let file = std::fs::File::open(path).map_err(|source| TableError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::new(file, path)
    }
}

impl<R: Read> NumericReader<R> {
    /// Reads the header row of `reader`; `path` names the source in errors.
    ///
    /// # Errors
    /// [`TableError::Header`] when the first row cannot be read.
    pub fn new(reader: R, path: impl AsRef<Path>) -> Result<Self, TableError> {
        let path = path.as_ref().to_path_buf();
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(reader);
        let header = match reader.headers() {
            Ok(h) => h.iter().map(str::to_owned).collect(),
            Err(e) => {
                let message = e.to_string();
                return Err(TableError::Header { path, message });
            }
        };
        Ok(NumericReader {
            path,
            reader,
            header,
            record: csv::StringRecord::new(),
            records: 0,
        })
    }

    /// The column names, in file order.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The index of the column called `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The next row, `None` at the end of the file.
    ///
    /// # Errors
    /// [`TableError::Record`] naming the line of a record the CSV reader refuses.
    pub fn next_row(&mut self) -> Result<Option<NumericRow<'_>>, TableError> {
        match self.reader.read_record(&mut self.record) {
            Ok(false) => return Ok(None),
            Ok(true) => {}
            Err(e) => {
                return Err(TableError::Record {
                    path: self.path.clone(),
                    line: self.records + 2,
                    message: e.to_string(),
                });
            }
        }
        self.records += 1;
        Ok(Some(NumericRow {
            path: &self.path,
            header: &self.header,
            line: self.record.position().map_or(0, |p| p.line()),
            record: &self.record,
        }))
    }
}

/// One row of a [`NumericReader`].
pub struct NumericRow<'a> {
    path: &'a Path,
    header: &'a [String],
    record: &'a csv::StringRecord,
    line: u64,
}

impl NumericRow<'_> {
    /// Line of the row in the file, 1-based, the header being line 1.
    pub fn line(&self) -> u64 {
        self.line
    }

    /// The cells, as text.
    pub fn cells(&self) -> impl Iterator<Item = &str> {
        self.record.iter()
    }

    /// Cell `column` as a number (NaN and infinities included; an absent cell is empty).
    ///
    /// # Errors
    /// [`TableError::NotANumber`] naming the file, line, column and text.
    pub fn number(&self, column: usize) -> Result<f64, TableError> {
        let text = self.record.get(column).unwrap_or("");
        text.parse().map_err(|_| TableError::NotANumber {
            path: self.path.to_path_buf(),
            line: self.line,
            column: self.name(column),
            text: text.to_string(),
        })
    }

    /// Cell `column` as a finite number.
    ///
    /// # Errors
    /// [`TableError::NotFinite`] naming the file, line, column and text.
    pub fn finite(&self, column: usize) -> Result<f64, TableError> {
        let text = self.record.get(column).unwrap_or("");
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(TableError::NotFinite {
                path: self.path.to_path_buf(),
                line: self.line,
                column: self.name(column),
                text: text.to_string(),
            }),
        }
    }

    fn name(&self, column: usize) -> String {
        self.header.get(column).cloned().unwrap_or_default()
    }
}

/// A CSV writer of numeric rows: numbers in their shortest round-trip form (`ryu`; `NaN`,
/// `inf`, `-inf` for the others), text fields where a row needs them.
pub struct NumericWriter<W: Write> {
    path: PathBuf,
    writer: csv::Writer<W>,
    buf: ryu::Buffer,
}

impl NumericWriter<std::fs::File> {
    /// Creates (or truncates) `path`.
    ///
    /// # Errors
    /// [`TableError::Io`] when the file cannot be created.
    pub fn create(path: &Path) -> Result<Self, TableError> {
        let file = std::fs::File::create(path).map_err(|source| TableError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Self::new(file, path))
    }
}

impl<W: Write> NumericWriter<W> {
    /// A writer onto `writer`; `path` names it in errors.
    pub fn new(writer: W, path: impl AsRef<Path>) -> Self {
        NumericWriter {
            path: path.as_ref().to_path_buf(),
            writer: csv::Writer::from_writer(writer),
            buf: ryu::Buffer::new(),
        }
    }

    /// Writes the header row.
    ///
    /// # Errors
    /// [`TableError::Io`] when the writer fails.
    pub fn header<I: AsRef<[u8]>>(
        &mut self,
        names: impl IntoIterator<Item = I>,
    ) -> Result<(), TableError> {
        let r = self.writer.write_record(names);
        r.map_err(|e| self.io(e))
    }

    /// Appends `values` to the current row.
    ///
    /// # Errors
    /// [`TableError::Io`] when the writer fails.
    pub fn numbers(&mut self, values: impl IntoIterator<Item = f64>) -> Result<(), TableError> {
        for v in values {
            let r = self.writer.write_field(self.buf.format(v));
            r.map_err(|e| self.io(e))?;
        }
        Ok(())
    }

    /// Appends a text field to the current row.
    ///
    /// # Errors
    /// [`TableError::Io`] when the writer fails.
    pub fn text(&mut self, field: &str) -> Result<(), TableError> {
        let r = self.writer.write_field(field);
        r.map_err(|e| self.io(e))
    }

    /// Ends the current row.
    ///
    /// # Errors
    /// [`TableError::Io`] when the writer fails.
    pub fn end_row(&mut self) -> Result<(), TableError> {
        let r = self.writer.write_record(None::<&[u8]>);
        r.map_err(|e| self.io(e))
    }

    /// Flushes what is buffered.
    ///
    /// # Errors
    /// [`TableError::Io`] when the writer fails.
    pub fn finish(mut self) -> Result<(), TableError> {
        let r = self.writer.flush();
        r.map_err(|source| TableError::Io {
            path: self.path.clone(),
            source,
        })
    }

    fn io(&self, e: csv::Error) -> TableError {
        TableError::Io {
            path: self.path.clone(),
            source: e.into(),
        }
    }
}

/// Named columns of equal length (the command line's signal and response tables; the
/// report's text tables are `report::doc`'s).
#[derive(Debug, Clone, PartialEq)]
pub struct NumericTable {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl NumericTable {
    /// A table from names and columns.
    ///
    /// # Errors
    /// [`TableError::Shape`] for columns of unequal length or a name count that differs
    /// from the column count.
    pub fn new(names: Vec<String>, columns: Vec<Vec<f64>>) -> Result<Self, TableError> {
        if names.len() != columns.len() {
            return Err(TableError::Shape(format!(
                "{} names for {} columns",
                names.len(),
                columns.len()
            )));
        }
        if let Some(c) = columns.iter().find(|c| c.len() != columns[0].len()) {
            return Err(TableError::Shape(format!(
                "columns of unequal length ({} and {})",
                columns[0].len(),
                c.len()
            )));
        }
        Ok(NumericTable { names, columns })
    }

    /// Reads a CSV file with a header row; every cell must be a number.
    ///
    /// # Errors
    /// The file cannot be read; a row has the wrong number of fields; a cell is not a
    /// number (the message names the file, the row as a line number, and the column).
    pub fn read_csv(path: &Path) -> Result<Self, TableError> {
        Self::read(NumericReader::open(path)?)
    }

    /// As [`NumericTable::read_csv`], from any reader; `path` names the source in errors.
    ///
    /// # Errors
    /// As [`NumericTable::read_csv`].
    pub fn from_reader(reader: impl Read, path: impl AsRef<Path>) -> Result<Self, TableError> {
        Self::read(NumericReader::new(reader, path)?)
    }

    fn read<R: Read>(mut reader: NumericReader<R>) -> Result<Self, TableError> {
        let names = reader.header().to_vec();
        if names.is_empty() || names.iter().all(String::is_empty) {
            let path = reader.path.clone();
            return Err(TableError::NoHeader { path });
        }
        let mut columns = vec![Vec::new(); names.len()];
        while let Some(row) = reader.next_row()? {
            for (k, col) in columns.iter_mut().enumerate() {
                col.push(row.number(k)?);
            }
        }
        Ok(NumericTable { names, columns })
    }

    /// Writes the table as CSV with a header row; numbers in their shortest round-trip form.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_csv(&self, path: &Path) -> Result<(), TableError> {
        let file = std::fs::File::create(path).map_err(|source| TableError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        self.write(NumericWriter::new(std::io::BufWriter::new(file), path))
    }

    /// Writes the table as CSV to any writer.
    ///
    /// # Errors
    /// The writer fails.
    pub fn write_to(&self, w: impl Write) -> Result<(), TableError> {
        self.write(NumericWriter::new(w, "(output)"))
    }

    fn write<W: Write>(&self, mut w: NumericWriter<W>) -> Result<(), TableError> {
        w.header(&self.names)?;
        for row in 0..self.n_rows() {
            w.numbers(self.columns.iter().map(|c| c[row]))?;
            w.end_row()?;
        }
        w.finish()
    }

    /// Column names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[i])
    }

    /// All columns, in order.
    pub fn columns(&self) -> &[Vec<f64>] {
        &self.columns
    }

    /// Mutable access to the columns (their lengths must stay equal).
    pub fn columns_mut(&mut self) -> &mut [Vec<f64>] {
        &mut self.columns
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_bit_for_bit_and_text_fields_can_follow() {
        let values = [
            0.1,
            1e-7,
            -0.0,
            123456789.125,
            f64::MIN_POSITIVE,
            2.0f64.sqrt(),
        ];
        let mut out = Vec::new();
        let mut w = NumericWriter::new(&mut out, "test.csv");
        w.numbers(values).unwrap();
        w.end_row().unwrap();
        w.numbers([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1.0, 2.5])
            .unwrap();
        w.text("stroke_max").unwrap();
        w.end_row().unwrap();
        w.finish().unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let back: Vec<f64> = lines[0].split(',').map(|s| s.parse().unwrap()).collect();
        for (a, b) in values.iter().zip(&back) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a} -> {b}");
        }
        assert_eq!(lines[1], "NaN,inf,-inf,1.0,2.5,stroke_max");
    }

    #[test]
    fn a_bad_cell_names_the_file_line_and_column() {
        let text = "t, a\n0, 1\n1, x\n";
        let err = NumericTable::from_reader(text.as_bytes(), "in.csv").unwrap_err();
        assert_eq!(
            err.to_string(),
            "in.csv: line 3, column 'a': 'x' is not a number"
        );
        let mut r = NumericReader::new("a\ninf\n".as_bytes(), "f.csv").unwrap();
        let row = r.next_row().unwrap().unwrap();
        assert_eq!(row.number(0).unwrap(), f64::INFINITY);
        let err = row.finite(0).unwrap_err().to_string();
        assert_eq!(
            err,
            "f.csv: line 2, column 'a': 'inf' is not a finite number"
        );
    }
}
