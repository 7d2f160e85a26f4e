//! Writing the canonical frame to Parquet or CSV, chosen by the file's extension.

use std::path::Path;

use polars::prelude::{CsvWriter, DataFrame, ParquetWriter, SerWriter};

use super::IngestError;

/// Writes `frame` to `path`: Parquet for `.parquet`, CSV (comma, header) for `.csv`.
///
/// # Errors
/// [`IngestError::Write`] for another extension or a failed write; [`IngestError::Io`] when
/// the file cannot be created.
pub fn write_frame(frame: &mut DataFrame, path: &Path) -> Result<(), IngestError> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    let write_err = |e: polars::error::PolarsError| IngestError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
        hint: "check free space and permissions".into(),
    };
    if ext != "parquet" && ext != "csv" {
        return Err(IngestError::Write {
            path: path.to_path_buf(),
            message: format!("unknown output extension `.{ext}`"),
            hint: "use .parquet or .csv".into(),
        });
    }
    let mut file = std::fs::File::create(path).map_err(|e| IngestError::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
        hint: "check that the directory exists and is writable".into(),
    })?;
    if ext == "parquet" {
        ParquetWriter::new(&mut file)
            .finish(frame)
            .map(|_| ())
            .map_err(write_err)
    } else {
        CsvWriter::new(&mut file)
            .include_header(true)
            .finish(frame)
            .map_err(write_err)
    }
}
