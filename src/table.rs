//! Numeric tables in CSV: a header row and columns of f64, for the small tables the
//! command line exchanges (signals to filter, trajectories, response tables). Sensor logs
//! with their units and frames are `ingest`'s job.
//!
//! ```
//! use seakeep::table::Table;
//! let t = Table::from_reader("t,a\n0,1.5\n0.1,2.5\n".as_bytes(), "inline.csv").unwrap();
//! assert_eq!(t.column("a").unwrap(), &[1.5, 2.5]);
//! ```

use std::io::{Read, Write};
use std::path::Path;

use crate::Error;

/// Named columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Table {
    /// A table from names and columns.
    ///
    /// # Errors
    /// Columns of unequal length or a name count that differs from the column count.
    pub fn new(names: Vec<String>, columns: Vec<Vec<f64>>) -> Result<Self, String> {
        if names.len() != columns.len() {
            return Err(format!(
                "{} names for {} columns",
                names.len(),
                columns.len()
            ));
        }
        if let Some(c) = columns.iter().find(|c| c.len() != columns[0].len()) {
            return Err(format!(
                "columns of unequal length ({} and {})",
                columns[0].len(),
                c.len()
            ));
        }
        Ok(Table { names, columns })
    }

    /// Reads a CSV file with a header row; every cell must be a number.
    ///
    /// # Errors
    /// The file cannot be read; a row has the wrong number of fields; a cell is not a
    /// number (the message names the file, the row as a line number, and the column).
    pub fn read_csv(path: &Path) -> Result<Self, Error> {
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        Self::from_reader(file, path)
    }

    /// As [`Table::read_csv`], from any reader; `path` names the source in errors.
    ///
    /// # Errors
    /// As [`Table::read_csv`].
    pub fn from_reader(reader: impl Read, path: impl AsRef<Path>) -> Result<Self, Error> {
        let path = path.as_ref();
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(reader);
        let names: Vec<String> = rdr
            .headers()
            .map_err(|e| Error::input(path, format!("cannot read the header: {e}")))?
            .iter()
            .map(str::to_owned)
            .collect();
        if names.is_empty() || names.iter().all(String::is_empty) {
            return Err(Error::input(path, "the file has no header row"));
        }
        let mut columns = vec![Vec::new(); names.len()];
        for (i, rec) in rdr.records().enumerate() {
            let line = i + 2;
            let rec = rec.map_err(|e| Error::input(path, format!("line {line}: {e}")))?;
            for ((col, name), cell) in columns.iter_mut().zip(&names).zip(rec.iter()) {
                let v: f64 = cell.parse().map_err(|_| {
                    Error::input(
                        path,
                        format!("line {line}, column '{name}': '{cell}' is not a number"),
                    )
                })?;
                col.push(v);
            }
        }
        Ok(Table { names, columns })
    }

    /// Writes the table as CSV with a header row; numbers in their shortest round-trip form.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_csv(&self, path: &Path) -> Result<(), Error> {
        let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        self.write_to(std::io::BufWriter::new(file))
            .map_err(|e| Error::io(path, e))
    }

    /// Writes the table as CSV to any writer.
    ///
    /// # Errors
    /// The writer fails.
    pub fn write_to(&self, mut w: impl Write) -> std::io::Result<()> {
        writeln!(w, "{}", self.names.join(","))?;
        let mut line = String::new();
        let mut buf = ryu::Buffer::new();
        for row in 0..self.n_rows() {
            line.clear();
            for (j, c) in self.columns.iter().enumerate() {
                if j > 0 {
                    line.push(',');
                }
                line.push_str(buf.format(c[row]));
            }
            writeln!(w, "{line}")?;
        }
        w.flush()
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

/// Writes `values` as the fields of one CSV record, in their shortest round-trip form
/// (`ryu`; `NaN`, `inf`, `-inf` for the others), without allocating per number, then
/// ends the record when `end` (pass `false` to append text fields first).
///
/// # Errors
/// The writer fails.
pub fn write_f64_fields<W: Write>(
    w: &mut csv::Writer<W>,
    values: impl IntoIterator<Item = f64>,
    end: bool,
) -> csv::Result<()> {
    let mut buf = ryu::Buffer::new();
    for v in values {
        w.write_field(buf.format(v))?;
    }
    if end {
        w.write_record(None::<&[u8]>)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::write_f64_fields;

    #[test]
    fn fields_round_trip_bit_for_bit_and_text_fields_can_follow() {
        let values = [
            0.1,
            1e-7,
            -0.0,
            123456789.125,
            f64::MIN_POSITIVE,
            2.0f64.sqrt(),
        ];
        let mut w = csv::WriterBuilder::new()
            .flexible(true)
            .from_writer(Vec::new());
        write_f64_fields(&mut w, values, true).unwrap();
        write_f64_fields(&mut w, [f64::NAN, f64::INFINITY], false).unwrap();
        w.write_field("stroke_max").unwrap();
        w.write_record(None::<&[u8]>).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let back: Vec<f64> = lines[0].split(',').map(|s| s.parse().unwrap()).collect();
        for (a, b) in values.iter().zip(&back) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a} -> {b}");
        }
        assert_eq!(lines[1], "NaN,inf,stroke_max");
    }
}
