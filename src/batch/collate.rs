//! The campaign's results gathered from its run directories (`OUT/runs/ID/summary.json`
//! or `error.json`), whoever processed them (one `batch`, or many shards), and the
//! campaign tables: `summary.csv` (one row per run), the same as `summary.parquet`, and
//! `summary.json`.

use std::path::Path;

use serde::{Deserialize, Serialize, Serializer};
use serde_json::Value;

use crate::checks::{CheckResult, Status};
use crate::error::{Error, Result};
use crate::ingest::campaign::RunExpect;
use crate::ingest::{Campaign, CampaignEntry, Severity};
use crate::platform::LegNeeds;

use super::campaign::run_dir;
use super::summary::{RunSummary, SCHEMA};

/// One run as the campaign report sees it.
#[derive(Debug, Clone, Serialize)]
pub struct RunEntry {
    /// Trial id.
    pub id: String,
    /// Its summary (schema [`SCHEMA`]), when it was processed.
    #[serde(serialize_with = "keys_sorted")]
    pub summary: Option<RunSummary>,
    /// Why it has no summary.
    pub error: Option<String>,
    /// What the manifest expects of it.
    pub expect: Option<RunExpect>,
}

/// The campaign's `summary.json` has always written each run's summary with its keys in
/// alphabetical order (it was read back as a `serde_json::Value`, whose maps sort): kept
/// so, since the file is compared byte for byte between versions.
fn keys_sorted<S: Serializer>(
    summary: &Option<RunSummary>,
    ser: S,
) -> std::result::Result<S::Ok, S::Error> {
    serde_json::to_value(summary)
        .map_err(serde::ser::Error::custom)?
        .serialize(ser)
}

/// Which of the three legs' values [`RunEntry::legs`] reduces to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extreme {
    /// The smallest over the legs.
    Min,
    /// The largest over the legs.
    Max,
}

impl RunEntry {
    /// `pass`, `fail`, `inconclusive`, or `error` (no summary).
    pub fn verdict(&self) -> &'static str {
        self.summary.as_ref().map_or("error", |s| s.verdict.name())
    }

    /// The run's verdict, `None` when it has no summary.
    pub fn status(&self) -> Option<Status> {
        self.summary.as_ref().map(|s| s.verdict)
    }

    /// The check of `channel`, when the run has one.
    pub fn check(&self, channel: &str) -> Option<&CheckResult> {
        self.summary
            .as_ref()?
            .checks
            .iter()
            .find(|c| c.channel == channel)
    }

    /// The run's washout analysis, when it ran.
    pub fn washout(&self) -> Option<&crate::washout::RunAnalysis> {
        self.summary.as_ref()?.washout.as_ref()
    }

    /// A leg-envelope value over the three legs: the `extreme` of `value` (e.g.
    /// `|l| l.force_max_n`); `None` when the platform stage did not run.
    pub fn legs(&self, value: impl Fn(&LegNeeds) -> f64, extreme: Extreme) -> Option<f64> {
        let legs = self.summary.as_ref()?.platform.legs.as_ref()?;
        let vals = legs.iter().map(value);
        match extreme {
            Extreme::Max => vals.reduce(f64::max),
            Extreme::Min => vals.reduce(f64::min),
        }
    }

    /// The range of actuator lengths over the three legs, m: `(shortest, longest)`.
    pub fn stroke_range(&self) -> Option<(f64, f64)> {
        Some((
            self.legs(|l| l.stroke_min_m, Extreme::Min)?,
            self.legs(|l| l.stroke_max_m, Extreme::Max)?,
        ))
    }
}

/// The whole campaign.
#[derive(Debug, Clone, Serialize)]
pub struct CampaignResult {
    /// Campaign name.
    pub name: String,
    /// The manifest.
    pub manifest: String,
    /// Runs in manifest order.
    pub runs: Vec<RunEntry>,
    /// Runs processed.
    pub processed: usize,
    /// Runs that failed processing (or were not processed yet).
    pub failed: usize,
    /// Runs that failed their requirement (a definite fail).
    pub requirement_failed: usize,
    /// Runs whose verdict is inconclusive (no check fails, one cannot be judged).
    pub inconclusive: usize,
    /// Runs whose motion the platform cannot follow within its limits.
    pub platform_misfits: usize,
    /// The campaign's washout answer over the runs that were analysed (`None`: none was):
    /// how many need washout, and what stroke would make them all fit raw.
    pub washout: Option<crate::washout::CampaignWashout>,
}

/// `error.json` of a run that failed processing.
#[derive(Deserialize)]
struct RunError {
    error: Option<String>,
}

/// Only the schema of a summary, to say why one does not read.
#[derive(Deserialize)]
struct SchemaOnly {
    schema: Option<String>,
}

/// Reads a run's `summary.json`; `None` when there is none.
///
/// # Errors
/// The file exists but cannot be read (the operating system's error), or is not a
/// [`RunSummary`] of this version: one line naming the file, and either the schema it was
/// written with or serde's message (the field, line and column).
pub fn read_summary(path: &Path) -> Result<Option<RunSummary>> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::io(path, e)),
    };
    serde_json::from_str(&text).map(Some).map_err(|e| {
        let message = match serde_json::from_str::<SchemaOnly>(&text) {
            Ok(SchemaOnly { schema: Some(old) }) if old != SCHEMA => format!(
                "schema {old}, this seakeep reads {SCHEMA}: process the run again (batch --force)"
            ),
            _ => format!("not a run summary: {e}"),
        };
        Error::input(path, message)
    })
}

/// Why a run in `dir` has no summary: its `error.json`, or that it was not processed.
fn run_error(dir: &Path) -> Result<String> {
    let path = dir.join("error.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(format!(
            "not processed: no {}",
            dir.join("summary.json").display()
        ));
    };
    let e: RunError = serde_json::from_str(&text)
        .map_err(|e| Error::input(&path, format!("not valid JSON: {e}")))?;
    Ok(e.error.unwrap_or_else(|| "unknown error".into()))
}

/// One manifest entry's result in `out_dir`.
fn read_entry(entry: CampaignEntry<'_>, out_dir: &Path) -> Result<RunEntry> {
    let run = match entry {
        CampaignEntry::Run(run) => run,
        // Its trial is unreadable now, whatever an older directory holds.
        CampaignEntry::Unreadable(u) => {
            return Ok(RunEntry {
                id: u.id.clone(),
                summary: None,
                error: Some(u.error.clone()),
                expect: u.expect.clone(),
            });
        }
    };
    let dir = run_dir(out_dir, &run.spec.id);
    let summary = read_summary(&dir.join("summary.json"))?;
    let error = match summary {
        Some(_) => None,
        None => Some(run_error(&dir)?),
    };
    Ok(RunEntry {
        id: run.spec.id.clone(),
        summary,
        error,
        expect: run.expect.clone(),
    })
}

/// Reads every run's result from `out_dir`.
///
/// # Errors
/// A summary file exists but is not a run summary (see [`read_summary`]), or an
/// `error.json` is not valid JSON.
pub fn collate(campaign: &Campaign, out_dir: &Path) -> Result<CampaignResult> {
    let runs = campaign
        .entries()
        .into_iter()
        .map(|entry| read_entry(entry, out_dir))
        .collect::<Result<Vec<_>>>()?;
    let count = |f: &dyn Fn(&RunEntry) -> bool| runs.iter().filter(|r| f(r)).count();
    let analysed: Vec<_> = runs.iter().filter_map(RunEntry::washout).cloned().collect();
    let washout = (!analysed.is_empty()).then(|| crate::washout::campaign(&analysed));
    Ok(CampaignResult {
        name: campaign
            .header
            .name
            .clone()
            .unwrap_or_else(|| "campaign".into()),
        manifest: campaign.file.display().to_string(),
        processed: count(&|r| r.summary.is_some()),
        failed: count(&|r| r.summary.is_none()),
        requirement_failed: count(&|r| r.status() == Some(Status::Fail)),
        inconclusive: count(&|r| r.status() == Some(Status::Inconclusive)),
        platform_misfits: count(&|r| {
            r.summary
                .as_ref()
                .is_some_and(|s| s.platform.fits == Some(false))
        }),
        washout,
        runs,
    })
}

/// Columns of `summary.csv`.
pub const SUMMARY_COLUMNS: [&str; 33] = [
    "id",
    "status",
    "verdict",
    "sea_state",
    "hs_m",
    "speed_kn",
    "heading",
    "duration_s",
    "heave_peak_mm",
    "heave_margin_mm",
    "heave_status",
    "roll_peak_deg",
    "roll_margin_deg",
    "roll_status",
    "pitch_peak_deg",
    "pitch_margin_deg",
    "pitch_status",
    "heave_coverage",
    "stroke_min_m",
    "stroke_max_m",
    "velocity_peak_mps",
    "force_min_n",
    "force_max_n",
    "power_max_w",
    "platform_fits",
    "reachable_fraction",
    "unreachable_s",
    "washout",
    "washout_scale",
    "washout_fidelity",
    "quality_errors",
    "quality_warnings",
    "error",
];

/// A number as `summary.csv` writes it (six decimals), empty for none.
fn num(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:.6}"))
}

/// The `summary.csv` row of a run (empty cells where a value does not apply).
pub fn summary_row(r: &RunEntry) -> Vec<String> {
    let s = r.summary.as_ref();
    let mut row = vec![
        r.id.clone(),
        if s.is_some() { "ok" } else { "failed" }.into(),
        r.verdict().into(),
    ];
    row.extend(condition_cells(s));
    row.push(num(s.map(|s| s.duration_s)));
    for ch in ["heave", "roll", "pitch"] {
        let c = r.check(ch);
        row.push(num(c.map(|c| c.peak)));
        row.push(num(c.map(|c| c.margin)));
        row.push(c.map_or(String::new(), |c| c.status.name().into()));
    }
    row.push(num(
        s.and_then(|s| s.validity.heave_coverage.from_conditions)
    ));
    row.extend(leg_cells(r));
    row.extend(platform_cells(s));
    row.extend(washout_cells(s));
    for severity in [Severity::Error, Severity::Warning] {
        row.push(s.map_or(String::new(), |s| {
            let n = s.quality.findings.iter().filter(|f| f.severity == severity);
            n.count().to_string()
        }));
    }
    row.push(r.error.clone().unwrap_or_default());
    row
}

/// `sea_state`, `hs_m`, `speed_kn`, `heading`.
pub(super) fn condition_cells(s: Option<&RunSummary>) -> [String; 4] {
    let Some(c) = s.map(|s| &s.conditions) else {
        return Default::default();
    };
    [
        json_cell(&c.sea_state),
        json_cell(&c.hs_m),
        json_cell(&c.speed_kn),
        json_cell(&c.heading),
    ]
}

/// `stroke_min_m` .. `power_max_w`: the legs' envelope.
fn leg_cells(r: &RunEntry) -> [String; 6] {
    use Extreme::{Max, Min};
    [
        num(r.legs(|l| l.stroke_min_m, Min)),
        num(r.legs(|l| l.stroke_max_m, Max)),
        num(r.legs(|l| l.velocity_peak_mps, Max)),
        num(r.legs(|l| l.force_min_n, Min)),
        num(r.legs(|l| l.force_max_n, Max)),
        num(r.legs(|l| l.power_max_w, Max)),
    ]
}

/// `platform_fits`, `reachable_fraction`, `unreachable_s`.
fn platform_cells(s: Option<&RunSummary>) -> [String; 3] {
    let p = s.map(|s| &s.platform);
    [
        json_cell(&p.and_then(|p| p.fits)),
        num(p.map(|p| p.reachable_fraction)),
        num(p.map(|p| p.unreachable_s)),
    ]
}

/// `washout`, `washout_scale`, `washout_fidelity`.
fn washout_cells(s: Option<&RunSummary>) -> [String; 3] {
    let a = s.and_then(|s| s.washout.as_ref());
    let washed = a.and_then(|a| a.washout.as_ref());
    [
        json_cell(&a.map(|a| a.verdict)),
        num(washed.map(|w| w.params.scale)),
        num(washed.map(|w| w.fidelity.score)),
    ]
}

/// A value as its JSON text shows it, strings unquoted and `null` empty: the cell
/// `summary.csv` has always written (`25.0` for a speed, `head` for a heading).
pub(crate) fn json_cell<T: Serialize>(v: &T) -> String {
    match serde_json::to_value(v) {
        Ok(Value::Null) | Err(_) => String::new(),
        Ok(Value::String(s)) => s,
        Ok(other) => other.to_string(),
    }
}

/// Columns of `summary.csv` that are text in `summary.parquet` (the others are numbers,
/// but [`BOOL_COLUMNS`] and [`INT_COLUMNS`]).
const TEXT_COLUMNS: [&str; 9] = [
    "id",
    "status",
    "verdict",
    "heading",
    "heave_status",
    "roll_status",
    "pitch_status",
    "washout",
    "error",
];
const BOOL_COLUMNS: [&str; 1] = ["platform_fits"];
const INT_COLUMNS: [&str; 3] = ["sea_state", "quality_errors", "quality_warnings"];

/// `summary.csv`'s table as Parquet: the same columns and rows, typed (text, boolean,
/// integer, f64; an empty cell is null), zstd.
///
/// # Errors
/// The file cannot be written.
pub fn write_summary_parquet(rows: &[Vec<String>], path: &Path) -> Result<()> {
    use polars::prelude::{
        BooleanChunked, Column, DataFrame, Float64Chunked, Int64Chunked, IntoSeries,
        NewChunkedArray, ParquetCompression, ParquetWriter, StringChunked,
    };
    let cells = |k: usize| {
        rows.iter()
            .map(move |r| Some(r[k].as_str()).filter(|c| !c.is_empty()))
    };
    let columns: Vec<Column> = SUMMARY_COLUMNS
        .iter()
        .enumerate()
        .map(|(k, &name)| {
            let series = if TEXT_COLUMNS.contains(&name) {
                StringChunked::from_iter_options(name.into(), cells(k)).into_series()
            } else if BOOL_COLUMNS.contains(&name) {
                BooleanChunked::from_iter_options(
                    name.into(),
                    cells(k).map(|c| c.map(|c| c == "true")),
                )
                .into_series()
            } else if INT_COLUMNS.contains(&name) {
                Int64Chunked::from_iter_options(
                    name.into(),
                    cells(k).map(|c| c.and_then(|c| c.parse().ok())),
                )
                .into_series()
            } else {
                Float64Chunked::from_iter_options(
                    name.into(),
                    cells(k).map(|c| c.and_then(|c| c.parse().ok())),
                )
                .into_series()
            };
            Column::from(series)
        })
        .collect();
    let mut frame = DataFrame::new(rows.len(), columns)
        .map_err(|e| Error::input(path, format!("cannot build the table: {e}")))?;
    let mut file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
    ParquetWriter::new(&mut file)
        .with_compression(ParquetCompression::Zstd(None))
        .set_parallel(false)
        .finish(&mut frame)
        .map(|_| ())
        .map_err(|e| Error::input(path, format!("cannot write: {e}")))
}

/// Writes `summary.csv`, `summary.parquet` and `summary.json` into `out_dir`.
///
/// # Errors
/// A file cannot be written.
pub fn write_tables(result: &CampaignResult, out_dir: &Path) -> Result<()> {
    std::fs::create_dir_all(out_dir).map_err(|e| Error::io(out_dir, e))?;
    let path = out_dir.join("summary.csv");
    let err = |e: csv::Error| Error::input(&path, format!("cannot write: {e}"));
    let mut w = csv::Writer::from_path(&path).map_err(err)?;
    w.write_record(SUMMARY_COLUMNS).map_err(err)?;
    let rows: Vec<Vec<String>> = result.runs.iter().map(summary_row).collect();
    for row in &rows {
        w.write_record(row).map_err(err)?;
    }
    w.flush().map_err(|e| Error::io(&path, e))?;
    write_summary_parquet(&rows, &out_dir.join("summary.parquet"))?;
    let path = out_dir.join("summary.json");
    let json =
        serde_json::to_string_pretty(result).map_err(|e| Error::input(&path, e.to_string()))?;
    std::fs::write(&path, json + "\n").map_err(|e| Error::io(&path, e))
}
