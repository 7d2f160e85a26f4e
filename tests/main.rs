//! The integration tests, one binary.
//!
//! Each file under `tests/` is a module here rather than its own test binary: every
//! binary links the whole library (polars included), and thirty of them cost minutes of
//! linking and gigabytes of disk. `cargo test` runs them all; `cargo test --test
//! integration MODULE::` runs one file.

mod common;
// The fuzz targets' entry points, shared with `fuzz/` (see tests/fuzz_readers.rs).
#[path = "../fuzz/src/readers.rs"]
mod fuzz_harness;
mod ins_support;
mod report_common;
mod washout_support;

mod cli_batch;
mod cli_filter;
mod cli_synth;
mod cli_validity;
mod cli_washout;
mod dsp_golden;
mod dsp_properties;
mod fuzz_readers;
mod ingest_cli;
mod ingest_csv;
mod ingest_gnss;
mod ingest_hostile;
mod ingest_mcap;
mod ingest_nmea;
mod ingest_quality;
mod ingest_synth;
mod ingest_trial;
mod ins_golden;
mod ins_synth;
mod motion_reconstruct;
mod motion_synth;
mod motion_verdicts;
mod platform_dynamics;
mod platform_kinematics;
mod platform_reach;
mod platform_spans;
mod platform_workspace;
mod report_figures;
mod report_html;
mod report_pdf;
mod results_export;
mod synth_campaign;
mod synth_gnss;
mod synth_physics;
mod synth_truth;
mod washout_campaign;
mod washout_channels;
mod washout_fit;
