//! A campaign: every run processed in parallel (rayon), each into `OUT/runs/ID/`, skipped
//! when its inputs and parameters are unchanged; a share of the runs with `--shard K/N`.

use std::io::Read;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::checks::RequirementSet;
use crate::error::{Error, Result};
use crate::ingest::{Campaign, Run, TrialSpec};
use crate::motion::{AttitudeMethod, Band, HeaveMethod};
use crate::platform::PlatformConfig;
use crate::washout::WashoutSpec;

use super::series::SeriesFormat;
use super::summary::Verdict;
use super::trial::{ProcessOptions, process, write_outputs};

/// Options of a campaign run.
#[derive(Debug, Clone)]
pub struct BatchOptions {
    /// How each run is processed.
    pub process: ProcessOptions,
    /// Output directory (runs go to `OUT/runs/ID/`).
    pub out_dir: PathBuf,
    /// `(k, n)`: process the runs whose 0-based index `i` has `i % n == k - 1`.
    pub shard: Option<(usize, usize)>,
    /// Re-run runs whose hash is unchanged.
    pub force: bool,
}

/// What happened to one run.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "snake_case", tag = "status")]
pub enum RunStatus {
    /// Processed now.
    Processed {
        /// Its verdict.
        verdict: Verdict,
    },
    /// Unchanged since the summary found in its directory.
    Unchanged {
        /// Its verdict.
        verdict: Verdict,
    },
    /// Processing failed.
    Failed {
        /// Why.
        error: String,
    },
}

/// One run's record.
#[derive(Debug, Clone, Serialize)]
pub struct RunRecord {
    /// Trial id.
    pub id: String,
    /// Its directory.
    pub dir: PathBuf,
    /// What happened.
    #[serde(flatten)]
    pub status: RunStatus,
}

impl RunRecord {
    /// Whether processing failed.
    pub fn failed(&self) -> bool {
        matches!(self.status, RunStatus::Failed { .. })
    }

    /// Whether the run failed its requirement.
    pub fn requirement_failed(&self) -> bool {
        matches!(
            self.status,
            RunStatus::Processed {
                verdict: Verdict::Fail
            } | RunStatus::Unchanged {
                verdict: Verdict::Fail
            }
        )
    }
}

/// Parses `K/N` (1 ≤ K ≤ N).
///
/// # Errors
/// Not two integers or out of range.
pub fn parse_shard(s: &str) -> std::result::Result<(usize, usize), String> {
    let bad = || format!("--shard {s}: expected K/N with 1 <= K <= N, e.g. 3/8");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The runs of the shard, with their manifest index.
pub fn shard_runs(campaign: &Campaign, shard: Option<(usize, usize)>) -> Vec<(usize, &Run)> {
    campaign
        .runs
        .iter()
        .map(|r| (r.index, r))
        .filter(|(i, _)| in_shard(*i, shard))
        .collect()
}

/// Whether the run at manifest index `i` belongs to `shard`.
pub fn in_shard(i: usize, shard: Option<(usize, usize)>) -> bool {
    shard.is_none_or(|(k, n)| i % n == k - 1)
}

/// The unreadable runs of the shard, as failed records.
fn unreadable_records(campaign: &Campaign, opts: &BatchOptions) -> Vec<RunRecord> {
    campaign
        .unreadable
        .iter()
        .filter(|u| in_shard(u.index, opts.shard))
        .map(|u| {
            let dir = run_dir(&opts.out_dir, &u.id);
            let status = failed(&dir, &u.id, u.error.clone());
            RunRecord {
                id: u.id.clone(),
                dir,
                status,
            }
        })
        .collect()
}

/// A failed run: its `error.json` written in its directory and an older `summary.json`
/// removed, so that `summarize` and a later batch see the failure.
fn failed(dir: &Path, id: &str, error: String) -> RunStatus {
    let _ = std::fs::create_dir_all(dir);
    let _ = std::fs::remove_file(dir.join("summary.json"));
    let body = serde_json::json!({ "id": id, "error": error });
    let _ = std::fs::write(dir.join("error.json"), body.to_string());
    RunStatus::Failed { error }
}

/// Directory of a run's outputs.
pub fn run_dir(out_dir: &Path, id: &str) -> PathBuf {
    out_dir.join("runs").join(id)
}

/// Hash of what a run's results depend on: the trial description, the bytes of every
/// source file, the processing options, the seakeep version and the build that runs
/// (see [`build_id`]).
///
/// # Errors
/// A source file cannot be read.
pub fn input_hash(run: &Run, opts: &ProcessOptions) -> Result<String> {
    let mut h = Sha256::new();
    h.update(env!("CARGO_PKG_VERSION").as_bytes());
    h.update(build_id().as_bytes());
    let key = serde_json::to_vec(&HashKey::new(run, opts)).map_err(|e| {
        Error::input(
            run.spec.file.as_deref().unwrap_or(Path::new(&run.spec.id)),
            format!("cannot serialise the run's parameters: {e}"),
        )
    })?;
    h.update(&key);
    for src in &run.spec.sources {
        // A device (`/dev/zero`) would be hashed forever: refused as ingest refuses it.
        crate::ingest::check_regular_file(src.path())?;
        let mut f = std::fs::File::open(src.path()).map_err(|e| Error::io(src.path(), e))?;
        let mut buf = vec![0u8; 1 << 16];
        loop {
            let n = f.read(&mut buf).map_err(|e| Error::io(src.path(), e))?;
            if n == 0 {
                break;
            }
            h.update(&buf[..n]);
        }
    }
    Ok(format!("{:x}", h.finalize()))
}

/// What a run's results depend on besides its source files' bytes, hashed as its JSON
/// text: a stable serialisation, where the `Debug` output it replaced is no contract (it
/// changes with a type's formatting, and prints floats in whatever way `Debug` does).
#[derive(Serialize)]
struct HashKey<'a> {
    spec: &'a TrialSpec,
    /// Not in the spec's serialisation (`serde(skip)`), but the summary names it.
    trial_file: Option<&'a Path>,
    requirements: &'a RequirementSet,
    /// The platform as configured (a [`crate::platform::Platform`] is derived from it) and
    /// the name of its file.
    platform: Option<(&'a PlatformConfig, &'a str)>,
    filters_dir: &'a Path,
    heave: Option<HeaveMethod>,
    band: Option<Band>,
    attitude: Option<AttitudeMethod>,
    washout: Option<(&'a WashoutSpec, &'a str)>,
    csv_series: bool,
    replay: bool,
}

impl<'a> HashKey<'a> {
    fn new(run: &'a Run, opts: &'a ProcessOptions) -> Self {
        HashKey {
            spec: &run.spec,
            trial_file: run.spec.file.as_deref(),
            requirements: &opts.requirements,
            platform: opts
                .platform
                .as_ref()
                .map(|(p, name)| (&p.config, name.as_str())),
            filters_dir: &opts.filters_dir,
            heave: opts.heave,
            band: opts.band,
            attitude: opts.attitude,
            washout: opts.washout.as_ref().map(|(w, name)| (w, name.as_str())),
            csv_series: opts.outputs.series == SeriesFormat::Csv,
            replay: opts.outputs.replay,
        }
    }
}

/// SHA-256 of the running executable, read once per process: code changed between two
/// builds of one version (a development checkout) must not leave results of the old code
/// standing as "unchanged". Empty when the executable cannot be read (the version alone
/// then keys the build).
pub fn build_id() -> &'static str {
    static ID: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    ID.get_or_init(|| {
        std::env::current_exe()
            .and_then(std::fs::read)
            .map(|bytes| format!("{:x}", Sha256::digest(&bytes)))
            .unwrap_or_default()
    })
}

/// What the skip test reads of a summary already written.
#[derive(serde::Deserialize)]
struct Previous {
    input_hash: String,
    verdict: Verdict,
}

/// Verdict and hash of the summary already in `dir`, if any (a summary that does not read
/// is no reason to skip: the run is processed again).
fn previous(dir: &Path) -> Option<(String, Verdict)> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let p: Previous = serde_json::from_str(&text).ok()?;
    Some((p.input_hash, p.verdict))
}

/// Processes one run into its directory (or finds it unchanged). A failure is recorded in
/// `error.json` beside where the summary would be, so `summarize` reports it.
pub fn process_run(run: &Run, opts: &BatchOptions) -> RunRecord {
    let id = run.spec.id.clone();
    let dir = run_dir(&opts.out_dir, &id);
    let status = match run_once(run, opts, &dir) {
        Ok(status) => status,
        Err(e) => failed(&dir, &id, format!("{e:#}")),
    };
    RunRecord { id, dir, status }
}

fn run_once(run: &Run, opts: &BatchOptions, dir: &Path) -> Result<RunStatus> {
    let hash = input_hash(run, &opts.process)?;
    if !opts.force
        && let Some((old, verdict)) = previous(dir)
        && old == hash
    {
        return Ok(RunStatus::Unchanged { verdict });
    }
    let mut out = process(&run.spec, &opts.process)?;
    if let Some(w) = &out.summary.methods.motion.band_fallback {
        // Also in the run's summary (methods.motion.band_fallback).
        eprintln!("warning: {}: {w}", run.spec.id);
    }
    out.summary.input_hash = hash;
    write_outputs(dir, &out)?;
    super::figures::write_figures(dir, &out)?;
    let _ = std::fs::remove_file(dir.join("error.json"));
    Ok(RunStatus::Processed {
        verdict: out.summary.verdict,
    })
}

/// Processes the shard's runs in parallel; `on_done` is called as each finishes. The
/// shard's unreadable runs come first, as failed records.
pub fn run_campaign(
    campaign: &Campaign,
    opts: &BatchOptions,
    on_done: impl Fn(&RunRecord) + Sync,
) -> Vec<RunRecord> {
    let mut records = unreadable_records(campaign, opts);
    records.iter().for_each(&on_done);
    let processed: Vec<RunRecord> = shard_runs(campaign, opts.shard)
        .into_par_iter()
        .map(|(_, run)| {
            let rec = process_run(run, opts);
            on_done(&rec);
            rec
        })
        .collect();
    records.extend(processed);
    records
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_build_id_is_the_executables_sha256() {
        let id = super::build_id();
        assert_eq!(id.len(), 64, "{id}");
        assert!(id.bytes().all(|b| b.is_ascii_hexdigit()));
        assert!(std::ptr::eq(id, super::build_id()), "read once per process");
    }
}
