//! seakeep: from the sensor logs of a high-speed boat's seakeeping trial to the
//! requirements of the motion simulator that reproduces it.
//!
//! Data flows one way, one module per layer, each with its own typed error:
//!
//! ```text
//!            cmd (the `seakeep` binary: a thin shell over this library)
//!             |
//!      batch     synth        on top: compose the layers; crate::Error gathers their errors
//!        |         |           (synth is the inverse of ingest: it writes trials with
//!        |         |            ingest's types, and checks its truth against checks)
//!   ingest → dsp → motion → platform → checks → report
//!                              |
//!                           washout    (motion cueing, on platform)
//! ```
//!
//! [`ingest`] reads trial files into channels in SI units (and owns the units, gravity
//! and the ROS 2 messages), [`dsp`] filters and integrates, [`motion`] reconstructs the
//! motion, [`platform`] sizes the simulator, [`checks`] judges requirements, [`report`]
//! draws; [`washout`] cues the motion on a [`platform`]. [`batch`] runs a campaign and
//! [`synth`] generates one; only they (and `cmd`) use [`error`]. [`table`], [`text`] and
//! [`toml_error`] are small helpers at the bottom.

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
