//! seakeep: from the sensor logs of a high-speed boat's seakeeping trial to the
//! requirements of the motion simulator that reproduces it.
//!
//! Data flows one way, one module per layer:
//! [`ingest`] → [`dsp`] → [`motion`] → [`platform`] → [`checks`] → report, with batch on top;
//! [`washout`] (motion cueing) sits on [`platform`].
//! The `seakeep` binary is a thin shell over this library.

pub mod batch;
pub mod checks;
pub mod dsp;
pub mod error;
pub mod ingest;
pub mod motion;
pub mod platform;
pub mod report;
pub mod synth;
pub mod table;
pub mod text;
pub mod toml_error;
pub mod washout;

pub use error::{Error, Result};
