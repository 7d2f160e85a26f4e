//! Processing on top of the layers: one trial end to end ([`trial`]: ingest → motion →
//! platform → checks, the files of `seakeep process`), its figures ([`figures`]), its
//! series table ([`series`]: Parquet or CSV) and replay ([`replay`]: MCAP for Foxglove),
//! both also written later from a processed run ([`export`]), the run
//! summary's schema ([`summary`], documented in `trials/SUMMARY.md`), whole campaigns in
//! parallel with shards and skipping of unchanged runs ([`campaign`]), the campaign's
//! tables ([`collate`]) and its PDF/HTML report ([`document`]).

pub mod campaign;
pub mod collate;
pub mod document;
pub mod export;
pub mod figures;
pub mod replay;
pub mod series;
pub mod summary;
pub mod trial;
pub mod validity;

pub use campaign::{
    BatchOptions, RunRecord, RunStatus, in_shard, parse_shard, run_campaign, shard_runs,
};
pub use collate::{CampaignResult, Extreme, RunEntry, collate, read_summary, write_tables};
pub use document::{campaign_document, write_reports};
pub use figures::write_figures;
pub use series::{RunSeries, SeriesFormat};
pub use summary::{RunSummary, Verdict};
pub use trial::{Outputs, ProcessOptions, RunOutput, StageTimes, process, write_outputs};

use std::path::Path;

use crate::error::Result;
use crate::ingest::Campaign;

/// The sample rate the filter figure's digital responses are drawn at when no run of the
/// campaign was processed (there is no run's rate to take): the demo campaign's IMU rate,
/// Hz.
const FILTER_FS_HZ_WITHOUT_RUNS: f64 = 200.0;

/// The campaign report from the run directories in `out`: `summary.csv`, `summary.json`,
/// `report.pdf`, `index.html` (the filter figure from the first run's heave filters in
/// `filters`).
///
/// # Errors
/// A summary is not a run summary; a report cannot be rendered or written.
pub fn summarize(campaign: &Campaign, out: &Path, filters: &Path) -> Result<CampaignResult> {
    let result = collate(campaign, out)?;
    write_tables(&result, out)?;
    let heave_filters = campaign
        .runs
        .first()
        .map(|r| r.spec.processing.heave_filters.clone())
        .unwrap_or_default()
        .into_iter()
        .filter_map(|n| {
            let spec = crate::dsp::spec::FilterSpec::by_name(filters, &n)
                .ok()?
                .to_iir()
                .ok()?;
            Some((n, spec))
        })
        .collect::<Vec<_>>();
    let fs = result
        .runs
        .iter()
        .find_map(|r| r.summary.as_ref().map(|s| s.fs_hz))
        .unwrap_or(FILTER_FS_HZ_WITHOUT_RUNS);
    let doc = campaign_document(&result, out, &heave_filters, fs)?;
    write_reports(&doc, out)?;
    Ok(result)
}
