//! A run's time series as one table (`series.parquet`), the CSV files of `--series csv`,
//! and reading either back (`seakeep export`).
//!
//! The table is on the run's time grid, every sample of the record:
//! - `t_s` (f64) and the motion ([`MOTION_COLUMNS`]) everywhere, then `valid` (boolean, as
//!   `motion.csv`'s column: inside the statistics window and free of input faults);
//! - the platform's columns ([`platform_columns`]: each actuator's length, speed,
//!   acceleration, force, revolute angle and slider, the condition number, the violated
//!   limit; power is force × speed) where the platform stage has a sample (inside the
//!   window and the mechanism's reach), null elsewhere;
//! - the washout cues ([`cue_columns`]) inside the window when the washout ran, null
//!   elsewhere.
//!
//! Values other than time are stored as f32 ([`Precision`]): a float's low mantissa bits
//! are noise to zstd, and f32 keeps 7 significant digits (0.03 µm of heave, 1e-7 rad of
//! roll, 1 mN of a 10 kN force), orders of magnitude below what the logs determine (the
//! estimates' 1-σ are cm and hundredths of a degree). The summary's numbers are computed
//! in f64 before this rounding; `--series csv` writes every value as its shortest f64.
//! Units are in the column names (`heave_m`, `force1_n`) and the file's key-value
//! metadata holds the schema name, the run id and the sample rate.

use std::path::Path;

use polars::prelude::{
    BooleanChunked, Column, DataFrame, DataType, Float32Chunked, Float64Chunked, IntoSeries,
    KeyValueMetadata, NewChunkedArray, ParquetCompression, ParquetReader, ParquetWriter, SerReader,
    StringChunked,
};

use super::trial::{MOTION_COLUMNS, RunOutput, motion_series};
use crate::error::{Error, Result};
use crate::platform::{LEG_COLUMNS, LegColumn, leg_column_names};

/// The schema name in the Parquet file's key-value metadata (`seakeep.schema`).
pub const SERIES_SCHEMA: &str = "seakeep.series/1";

/// How a run's series are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesFormat {
    /// `series.parquet`, one table (the default).
    #[default]
    Parquet,
    /// `motion.csv`, `platform.csv`, `cues.csv`, every value in full f64.
    Csv,
}

/// How the table's values other than time are stored (see the module doc for why f32).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    /// 4 bytes a value.
    F32,
}

/// The platform's leg quantities in the table: the platform layer's [`LEG_COLUMNS`] but
/// `power`, which is exactly `force × velocity` of the same leg (the platform layer
/// computes it so), and a float column costs 4 bytes a sample whatever it holds.
fn table_leg_columns() -> impl Iterator<Item = LegColumn> {
    LEG_COLUMNS
        .into_iter()
        .filter(|(group, _, _)| *group != "power")
}

/// The platform's columns of the table, in order (then `violation`, a string).
pub fn platform_columns() -> Vec<String> {
    let mut names: Vec<String> = table_leg_columns()
        .flat_map(|(group, unit, _)| leg_column_names(group, unit))
        .collect();
    names.push("condition_number".into());
    names
}

/// The washout cues' columns: the simulator's pose (`sim_heave_m`, `sim_roll_rad`,
/// `sim_pitch_rad`), then [`crate::washout::io::CUE_COLUMNS`].
pub fn cue_columns() -> Vec<&'static str> {
    let mut names = vec!["sim_heave_m", "sim_roll_rad", "sim_pitch_rad"];
    names.extend(crate::washout::io::CUE_COLUMNS);
    names
}

/// A run's series table (module doc), with the run's id and sample rate.
#[derive(Debug, Clone)]
pub struct RunSeries {
    /// The table.
    pub frame: DataFrame,
    /// Sample rate of the grid, Hz.
    pub fs_hz: f64,
}

impl RunSeries {
    /// The table of a processed run.
    ///
    /// # Errors
    /// polars cannot build the table (a bug: the columns are built to one length).
    pub fn from_run(run: &RunOutput) -> Result<Self> {
        let n = run.t_s.len();
        let (t0, fs) = (run.t_s.first().copied().unwrap_or(0.0), run.motion.fs_hz);
        let index = |t: f64| {
            let k = ((t - t0) * fs).round();
            (k >= 0.0 && (k as usize) < n).then_some(k as usize)
        };
        let motion = motion_series(&run.motion);
        let mut cols = vec![Column::from(
            Float64Chunked::from_slice(MOTION_COLUMNS[0].into(), &run.t_s).into_series(),
        )];
        for (name, v) in MOTION_COLUMNS[1..].iter().zip(motion) {
            cols.push(f32_column(name, v.iter().map(|x| Some(*x))));
        }
        cols.push(Column::from(
            BooleanChunked::from_iter_values(
                "valid".into(),
                (0..n).map(|i| run.valid.get(i).copied().unwrap_or(false)),
            )
            .into_series(),
        ));

        let names = platform_columns();
        let mut plat = vec![vec![None; n]; names.len()];
        let mut violation: Vec<Option<String>> = vec![None; n];
        for s in &run.platform_samples {
            let Some(k) = index(s.row.t_s) else { continue };
            for (g, (_, _, get)) in table_leg_columns().enumerate() {
                for (i, d) in s.dynamics.legs.iter().enumerate() {
                    plat[3 * g + i][k] = Some(get(d));
                }
            }
            plat[names.len() - 1][k] = Some(s.condition_number);
            violation[k] = s.violation.map(|v| v.to_string());
        }
        for (name, v) in names.iter().zip(&plat) {
            cols.push(f32_column(name, v.iter().copied()));
        }
        cols.push(Column::from(
            StringChunked::from_iter_options("violation".into(), violation.into_iter())
                .into_series(),
        ));

        let cue_names = cue_columns();
        let mut cues = vec![vec![None; n]; cue_names.len()];
        if let Some(o) = &run.washout {
            for (i, r) in o.sim.rows.iter().enumerate() {
                let Some(k) = index(r.t_s) else { continue };
                let row = [r.heave_m, r.roll_rad, r.pitch_rad]
                    .into_iter()
                    .chain(crate::washout::io::cue_row(o, i));
                for (c, v) in row.enumerate() {
                    cues[c][k] = Some(v);
                }
            }
        }
        for (name, v) in cue_names.iter().zip(&cues) {
            cols.push(f32_column(name, v.iter().copied()));
        }
        let frame = DataFrame::new(n, cols).map_err(|e| {
            Error::input(
                Path::new(&run.summary.id),
                format!("cannot build the series table: {e}"),
            )
        })?;
        Ok(RunSeries { frame, fs_hz: fs })
    }

    /// Writes `path` as Parquet (zstd), with the schema, run id and rate as metadata.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_parquet(&self, path: &Path, run_id: &str) -> Result<()> {
        let mut file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        let meta = KeyValueMetadata::from_static(vec![
            ("seakeep.schema".into(), SERIES_SCHEMA.into()),
            ("seakeep.run".into(), run_id.into()),
            ("seakeep.fs_hz".into(), format!("{}", self.fs_hz)),
        ]);
        // zstd at its default level: level 9 saved 0.5 % more on these series (measured
        // with pyarrow on a demo run), for several times the time.
        let mut frame = self.frame.clone();
        // Serial encoding: the batch already runs a run per core, and polars' parallel
        // writer, called from the batch's threads, kept ~45 MB per run resident until
        // the process ended (measured: 12 runs 713 MB peak RSS, serial 182 MB, none
        // written 170 MB).
        ParquetWriter::new(&mut file)
            .with_compression(ParquetCompression::Zstd(None))
            .set_parallel(false)
            .with_key_value_metadata(Some(meta))
            .finish(&mut frame)
            .map(|_| ())
            .map_err(|e| Error::input(path, format!("cannot write: {e}")))
    }

    /// Reads `series.parquet` of a run directory.
    ///
    /// # Errors
    /// The file is missing or not a series table of this schema (naming the column).
    pub fn read_parquet(path: &Path) -> Result<Self> {
        crate::ingest::check_regular_file(path)?;
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let frame = ParquetReader::new(file)
            .finish()
            .map_err(|e| Error::input(path, format!("not a readable Parquet file: {e}")))?;
        for name in MOTION_COLUMNS {
            let ok = frame
                .column(name)
                .is_ok_and(|c| matches!(c.dtype(), DataType::Float32 | DataType::Float64));
            if !ok {
                return Err(Error::input(
                    path,
                    format!(
                        "column '{name}' is missing or not a float: not a seakeep series table"
                    ),
                ));
            }
        }
        let t = frame.column("t_s").ok().and_then(|c| c.f64().ok().cloned());
        let fs_hz = t
            .as_ref()
            .and_then(|t| Some(1.0 / (t.get(1)? - t.get(0)?)))
            .filter(|f| f.is_finite() && *f > 0.0)
            .ok_or_else(|| {
                Error::input(path, "column 't_s': fewer than two increasing f64 times")
            })?;
        Ok(RunSeries { frame, fs_hz })
    }

    /// A float column as f64, nulls as NaN (`None` when absent).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.frame.column(name).ok()?;
        let c = c.cast(&DataType::Float64).ok()?;
        let f = c.f64().ok()?;
        Some(f.iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }

    /// The `valid` column (false where absent or null).
    pub fn valid(&self) -> Vec<bool> {
        match self.frame.column("valid").ok().and_then(|c| c.bool().ok()) {
            Some(b) => b.iter().map(|x| x.unwrap_or(false)).collect(),
            None => vec![false; self.frame.height()],
        }
    }

    /// Whether the platform stage has samples in the table.
    pub fn has(&self, name: &str) -> bool {
        self.frame
            .column(name)
            .is_ok_and(|c| c.len() > c.null_count())
    }
}

/// A nullable f32 column of `values` (rounded from f64).
pub(crate) fn f32_column(name: &str, values: impl Iterator<Item = Option<f64>>) -> Column {
    let ca: Float32Chunked =
        Float32Chunked::from_iter_options(name.into(), values.map(|v| v.map(|x| x as f32)));
    Column::from(ca.into_series())
}
