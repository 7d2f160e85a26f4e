//! Processing on top of the layers: one trial end to end ([`trial`]: ingest → motion →
//! platform → checks, the files of `seakeep process`), its figures ([`figures`]), the run
//! summary's schema ([`summary`], documented in `trials/SUMMARY.md`), whole campaigns in
//! parallel with shards and skipping of unchanged runs ([`campaign`]), the campaign's
//! tables ([`collate`]) and its PDF/HTML report ([`document`]).

pub mod campaign;
pub mod collate;
pub mod document;
pub mod figures;
pub mod summary;
pub mod trial;

pub use campaign::{BatchOptions, RunRecord, RunStatus, parse_shard, run_campaign, shard_runs};
pub use collate::{CampaignResult, RunEntry, collate, write_tables};
pub use document::{campaign_document, write_reports};
pub use summary::{RunSummary, Verdict};
pub use trial::{ProcessOptions, RunOutput, process, write_outputs};
