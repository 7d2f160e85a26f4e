//! The campaign's results gathered from its run directories (`OUT/runs/ID/summary.json`
//! or `error.json`), whoever processed them (one `batch`, or many shards), and the
//! campaign tables: `summary.csv` (one row per run), the same as `summary.parquet`, and
//! `summary.json`.

use std::path::Path;

use serde::Serialize;
use serde_json::Value;

use crate::error::{Error, Result};
use crate::ingest::campaign::RunExpect;
use crate::ingest::{Campaign, CampaignEntry};

use super::campaign::run_dir;

/// One run as the campaign report sees it.
#[derive(Debug, Clone, Serialize)]
pub struct RunEntry {
    /// Trial id.
    pub id: String,
    /// Its summary (schema `seakeep.run-summary/2`), when it was processed.
    pub summary: Option<Value>,
    /// Why it has no summary.
    pub error: Option<String>,
    /// What the manifest expects of it.
    pub expect: Option<RunExpect>,
}

impl RunEntry {
    /// `pass`, `fail`, or `error`.
    pub fn verdict(&self) -> &str {
        self.summary
            .as_ref()
            .and_then(|s| s["verdict"].as_str())
            .unwrap_or("error")
    }

    /// The check of `channel`, when the run has one.
    pub fn check(&self, channel: &str) -> Option<&Value> {
        self.summary.as_ref()?["checks"]
            .as_array()?
            .iter()
            .find(|c| c["channel"] == channel)
    }

    /// The run's washout analysis, when it ran and reads back.
    pub fn washout(&self) -> Option<crate::washout::RunAnalysis> {
        let v = self.summary.as_ref()?.get("washout")?;
        serde_json::from_value(v.clone()).ok()
    }

    /// A leg-envelope value over the three legs: `min` or `max` of `key` (e.g.
    /// `force_max_n`).
    pub fn legs(&self, key: &str, max: bool) -> Option<f64> {
        let legs = self.summary.as_ref()?["platform"]["legs"].as_array()?;
        let vals = legs.iter().filter_map(|l| l[key].as_f64());
        if max {
            vals.reduce(f64::max)
        } else {
            vals.reduce(f64::min)
        }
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

/// Reads every run's result from `out_dir`.
///
/// # Errors
/// A summary file exists but is not valid JSON.
pub fn collate(campaign: &Campaign, out_dir: &Path) -> Result<CampaignResult> {
    let entries = campaign.entries();
    let mut runs = Vec::with_capacity(entries.len());
    for entry in entries {
        let run = match entry {
            CampaignEntry::Run(run) => run,
            CampaignEntry::Unreadable(u) => {
                // Its trial is unreadable now, whatever an older directory holds.
                runs.push(RunEntry {
                    id: u.id.clone(),
                    summary: None,
                    error: Some(u.error.clone()),
                    expect: u.expect.clone(),
                });
                continue;
            }
        };
        let dir = run_dir(out_dir, &run.spec.id);
        let read = |name: &str| -> Result<Option<Value>> {
            let path = dir.join(name);
            match std::fs::read_to_string(&path) {
                Ok(text) => serde_json::from_str(&text)
                    .map(Some)
                    .map_err(|e| Error::input(&path, format!("not valid JSON: {e}"))),
                Err(_) => Ok(None),
            }
        };
        let summary = read("summary.json")?;
        let error = match (&summary, read("error.json")?) {
            (Some(_), _) => None,
            (None, Some(e)) => Some(e["error"].as_str().unwrap_or("unknown error").to_string()),
            (None, None) => Some(format!(
                "not processed: no {}",
                dir.join("summary.json").display()
            )),
        };
        runs.push(RunEntry {
            id: run.spec.id.clone(),
            summary,
            error,
            expect: run.expect.clone(),
        });
    }
    let count = |f: &dyn Fn(&RunEntry) -> bool| runs.iter().filter(|r| f(r)).count();
    let analysed: Vec<_> = runs.iter().filter_map(RunEntry::washout).collect();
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
        requirement_failed: count(&|r| r.verdict() == "fail"),
        inconclusive: count(&|r| r.verdict() == "inconclusive"),
        platform_misfits: count(&|r| {
            r.summary
                .as_ref()
                .is_some_and(|s| s["platform"]["fits"] == Value::Bool(false))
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

/// The `summary.csv` row of a run (empty cells where a value does not apply).
pub fn summary_row(r: &RunEntry) -> Vec<String> {
    let num = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.6}"));
    let s = r.summary.as_ref();
    let cond = |k: &str| s.map_or(String::new(), |s| value_cell(&s["conditions"][k]));
    let check = |ch: &str, k: &str| num(r.check(ch).and_then(|c| c[k].as_f64()));
    let status = |ch: &str| {
        r.check(ch)
            .map_or(String::new(), |c| value_cell(&c["status"]))
    };
    let quality = |k: &str| {
        s.and_then(|s| s["quality"]["findings"].as_array())
            .map_or(String::new(), |f| {
                f.iter().filter(|x| x["severity"] == k).count().to_string()
            })
    };
    vec![
        r.id.clone(),
        if s.is_some() {
            "ok".into()
        } else {
            "failed".into()
        },
        r.verdict().into(),
        cond("sea_state"),
        cond("hs_m"),
        cond("speed_kn"),
        cond("heading"),
        num(s.and_then(|s| s["duration_s"].as_f64())),
        check("heave", "peak"),
        check("heave", "margin"),
        status("heave"),
        check("roll", "peak"),
        check("roll", "margin"),
        status("roll"),
        check("pitch", "peak"),
        check("pitch", "margin"),
        status("pitch"),
        num(s.and_then(|s| s["validity"]["heave_coverage"]["from_conditions"].as_f64())),
        num(r.legs("stroke_min_m", false)),
        num(r.legs("stroke_max_m", true)),
        num(r.legs("velocity_peak_mps", true)),
        num(r.legs("force_min_n", false)),
        num(r.legs("force_max_n", true)),
        num(r.legs("power_max_w", true)),
        s.map_or(String::new(), |s| value_cell(&s["platform"]["fits"])),
        num(s.and_then(|s| s["platform"]["reachable_fraction"].as_f64())),
        num(s.and_then(|s| s["platform"]["unreachable_s"].as_f64())),
        s.map_or(String::new(), |s| value_cell(&s["washout"]["verdict"])),
        num(s.and_then(|s| s["washout"]["washout"]["params"]["scale"].as_f64())),
        num(s.and_then(|s| s["washout"]["washout"]["fidelity"]["score"].as_f64())),
        quality("error"),
        quality("warning"),
        r.error.clone().unwrap_or_default(),
    ]
}

fn value_cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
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
