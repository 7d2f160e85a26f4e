//! `seakeep export`: the series table and the replay of a run already processed, from its
//! directory, without reprocessing. The series come from `series.parquet` or, for a run
//! processed with `--series csv`, from its CSV files (then `series.parquet` is written
//! too); the logs as read come from the trial file the summary names (ingest only); the
//! platform from the summary's `methods.platform` or the one given.

use std::path::{Path, PathBuf};

use super::replay::{MessageCounts, REPLAY_FILE, ReplayInput, write_replay};
use super::series::{RunSeries, cue_columns, f32_column, platform_columns};
use super::summary::RunSummary;
use super::trial::{MOTION_COLUMNS, SERIES_FILE};
use crate::error::{Error, Result};
use crate::ingest::TrialSpec;
use crate::platform::Platform;
use polars::prelude::{
    BooleanChunked, Column, DataFrame, Float64Chunked, IntoSeries, NewChunkedArray, StringChunked,
};

/// What `export` writes beside the run's files.
#[derive(Debug, Clone, Default)]
pub struct ExportOptions {
    /// The platform for the 3D scene, overriding the summary's.
    pub platform: Option<Platform>,
    /// Skip the replay (write only `series.parquet`).
    pub no_replay: bool,
}

/// What `export` did.
#[derive(Debug, Clone)]
pub struct Exported {
    /// `series.parquet`, when this call wrote it (it was read from the CSV files).
    pub parquet: Option<PathBuf>,
    /// `replay.mcap` and its messages per topic, when written.
    pub replay: Option<(PathBuf, MessageCounts)>,
    /// Why the logs or the platform are absent from the replay, if they are.
    pub warnings: Vec<String>,
}

/// Exports the run in `dir`.
///
/// # Errors
/// No `summary.json`, no series (neither `series.parquet` nor `motion.csv`), a file that
/// does not parse (naming it), a platform file that cannot be read, an unwritable file.
pub fn export_run(dir: &Path, opts: &ExportOptions) -> Result<Exported> {
    let summary_path = dir.join("summary.json");
    if !summary_path.exists() {
        return Err(Error::input(
            dir,
            "no summary.json: not a processed run directory (OUT/runs/ID, or the --out of `seakeep process`)",
        ));
    }
    crate::ingest::check_regular_file(&summary_path)?;
    let summary = super::collate::read_summary(&summary_path)?
        .ok_or_else(|| Error::input(&summary_path, "cannot be read"))?;
    let id = summary.id.clone();
    let parquet = dir.join(SERIES_FILE);
    let mut out = Exported {
        parquet: None,
        replay: None,
        warnings: Vec::new(),
    };
    let series = if parquet.exists() {
        RunSeries::read_parquet(&parquet)?
    } else {
        let s = from_csv(dir, summary.fs_hz)?;
        s.write_parquet(&parquet, &id)?;
        out.parquet = Some(parquet);
        s
    };
    if opts.no_replay {
        return Ok(out);
    }
    let raw = match summary.trial_file.as_deref() {
        Some(file) => match TrialSpec::from_path(Path::new(file))
            .map_err(|e| e.to_string())
            .and_then(|spec| crate::ingest::load(&spec).map_err(|e| e.to_string()))
        {
            Ok(data) if data.frame.height() == series.frame.height() => Some(data.frame),
            Ok(data) => {
                out.warnings.push(format!(
                    "{file}: {} samples now, {} when processed: the logs changed; /imu and /gnss left out",
                    data.frame.height(),
                    series.frame.height()
                ));
                None
            }
            Err(e) => {
                out.warnings.push(format!("{e}; /imu and /gnss left out"));
                None
            }
        },
        None => {
            out.warnings
                .push("the summary names no trial file; /imu and /gnss left out".into());
            None
        }
    };
    let platform = match &opts.platform {
        Some(p) => Some(p.clone()),
        None => summary_platform(&summary, &mut out.warnings)?,
    };
    let path = dir.join(REPLAY_FILE);
    let input = ReplayInput {
        run_id: &id,
        series: &series,
        raw: raw.as_ref(),
        platform: platform.as_ref(),
    };
    let counts = write_replay(&path, &input)?;
    out.replay = Some((path, counts));
    Ok(out)
}

/// The platform the summary names: `built-in`, a file that exists, or none (`none`, or a
/// name that is not a file, with a warning).
fn summary_platform(summary: &RunSummary, warnings: &mut Vec<String>) -> Result<Option<Platform>> {
    match summary.methods.platform.as_str() {
        "none" => Ok(None),
        "built-in" => Ok(Some(Platform::default_paper())),
        file if Path::new(file).is_file() => Ok(Some(Platform::from_file(Path::new(file))?)),
        other => {
            warnings.push(format!(
                "platform '{other}' of the summary is not a file here (give --platform FILE); the 3D scene is left out"
            ));
            Ok(None)
        }
    }
}

/// The motion's time grid: where a time of `platform.csv` or `cues.csv` falls.
struct Grid {
    t0: f64,
    fs_hz: f64,
    n: usize,
}

impl Grid {
    /// The sample nearest `t_s`, when it is on the grid.
    fn index(&self, t_s: f64) -> Option<usize> {
        let k = ((t_s - self.t0) * self.fs_hz).round();
        (k >= 0.0 && (k as usize) < self.n).then_some(k as usize)
    }
}

/// A column of a table read with [`crate::table::NumericTable::read_csv`], naming the file when
/// it is absent.
fn column(t: &crate::table::NumericTable, path: &Path, name: &str) -> Result<Vec<f64>> {
    t.column(name)
        .map(<[f64]>::to_vec)
        .ok_or_else(|| Error::input(path, format!("no column '{name}'")))
}

/// The table from `motion.csv`, `platform.csv` and `cues.csv` (the latter two optional),
/// placed on the motion's grid by time.
fn from_csv(dir: &Path, fs_hz: f64) -> Result<RunSeries> {
    let (grid, mut cols) = motion_from_csv(dir, fs_hz)?;
    cols.extend(platform_from_csv(&dir.join("platform.csv"), &grid)?);
    cols.extend(cues_from_csv(&dir.join("cues.csv"), &grid)?);
    let frame = DataFrame::new(grid.n, cols)
        .map_err(|e| Error::input(dir, format!("cannot build the series table: {e}")))?;
    Ok(RunSeries { frame, fs_hz })
}

/// The columns of `motion.csv` (time, the motion, `valid`) and its grid.
fn motion_from_csv(dir: &Path, fs_hz: f64) -> Result<(Grid, Vec<Column>)> {
    let motion_path = dir.join("motion.csv");
    if !motion_path.exists() {
        return Err(Error::input(
            dir,
            "no series.parquet and no motion.csv: not a processed run directory",
        ));
    }
    let motion = crate::table::NumericTable::read_csv(&motion_path)?;
    let t = column(&motion, &motion_path, "t_s")?;
    let n = t.len();
    if !(fs_hz.is_finite() && fs_hz > 0.0) || n == 0 {
        return Err(Error::input(
            &motion_path,
            "no samples, or the summary has no fs_hz",
        ));
    }
    let grid = Grid { t0: t[0], fs_hz, n };
    let mut cols = vec![Column::from(
        Float64Chunked::from_vec("t_s".into(), t).into_series(),
    )];
    for name in &MOTION_COLUMNS[1..] {
        let v = column(&motion, &motion_path, name)?;
        cols.push(f32_column(name, v.into_iter().map(Some)));
    }
    let valid = column(&motion, &motion_path, "valid")?;
    cols.push(Column::from(
        BooleanChunked::from_iter_values("valid".into(), valid.iter().map(|v| *v == 1.0))
            .into_series(),
    ));
    Ok((grid, cols))
}

/// The platform's columns from `platform.csv` on `grid` (empty where it has no row, all
/// empty without the file), then `violation`, which the file holds as text.
fn platform_from_csv(path: &Path, grid: &Grid) -> Result<Vec<Column>> {
    let names = platform_columns();
    let mut plat = vec![vec![None; grid.n]; names.len()];
    let mut violation: Vec<Option<String>> = vec![None; grid.n];
    if path.exists() {
        let mut rdr =
            csv::Reader::from_path(path).map_err(|e| Error::input(path, e.to_string()))?;
        let header = rdr
            .headers()
            .map_err(|e| Error::input(path, e.to_string()))?
            .clone();
        let pos = |name: &str| {
            header
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| Error::input(path, format!("no column '{name}'")))
        };
        let t_col = pos("t_s")?;
        let v_col = pos("violation")?;
        let cols_at: Vec<usize> = names.iter().map(|n| pos(n)).collect::<Result<_>>()?;
        for (row, rec) in rdr.records().enumerate() {
            let line = row + 2;
            let rec = rec.map_err(|e| Error::input(path, format!("line {line}: {e}")))?;
            let num = |c: usize| -> Result<f64> {
                rec.get(c).and_then(|s| s.parse().ok()).ok_or_else(|| {
                    Error::input(
                        path,
                        format!("line {line}, column '{}': not a number", &header[c]),
                    )
                })
            };
            let Some(k) = grid.index(num(t_col)?) else {
                continue;
            };
            for (j, &c) in cols_at.iter().enumerate() {
                plat[j][k] = Some(num(c)?);
            }
            violation[k] = rec.get(v_col).filter(|s| !s.is_empty()).map(str::to_string);
        }
    }
    let mut cols: Vec<Column> = names
        .iter()
        .zip(plat)
        .map(|(name, v)| f32_column(name, v.into_iter()))
        .collect();
    cols.push(Column::from(
        StringChunked::from_iter_options("violation".into(), violation.into_iter()).into_series(),
    ));
    Ok(cols)
}

/// The cue columns from `cues.csv` on `grid` (all empty without the file).
fn cues_from_csv(path: &Path, grid: &Grid) -> Result<Vec<Column>> {
    let mut cues = vec![vec![None; grid.n]; cue_columns().len()];
    if path.exists() {
        let table = crate::table::NumericTable::read_csv(path)?;
        let tc = column(&table, path, "t_s")?;
        // cues.csv names the simulator's pose heave_m, roll_rad, pitch_rad.
        let csv_name = |c: &'static str| match c {
            "sim_heave_m" => "heave_m",
            "sim_roll_rad" => "roll_rad",
            "sim_pitch_rad" => "pitch_rad",
            other => other,
        };
        let sources: Vec<Vec<f64>> = cue_columns()
            .iter()
            .map(|c| column(&table, path, csv_name(c)))
            .collect::<Result<_>>()?;
        for (row, &x) in tc.iter().enumerate() {
            let Some(k) = grid.index(x) else { continue };
            for (j, src) in sources.iter().enumerate() {
                cues[j][k] = Some(src[row]);
            }
        }
    }
    Ok(cue_columns()
        .iter()
        .zip(cues)
        .map(|(name, v)| f32_column(name, v.into_iter()))
        .collect())
}
