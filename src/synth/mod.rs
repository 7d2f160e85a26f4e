//! Synthetic seakeeping trials with known truth: `seakeep synth`. Owns the sea
//! ([`sea`]), the encounter ([`encounter`]), the boat's response ([`boat`], [`slam`],
//! [`kinematics`]),
//! the sensors ([`sensors`]), the 40-run campaign ([`campaign`]), the simulation of one
//! run ([`run`]) and writing it in the trial format of `trials/FORMAT.md` ([`write`],
//! [`logs`], [`mcap_log`]). It does not
//! read logs back (that is `ingest`'s job) nor process them (`dsp`, `motion`).
//! The physics and its references are in `src/synth/PHYSICS.md`.
//!
//! ```
//! use seakeep::synth::{boat::BoatParams, campaign, run};
//! let spec = &campaign::plan(1, 20.0, 100.0, 7)[0];
//! let run = run::simulate_run(spec, &BoatParams::default()).unwrap();
//! assert_eq!(run.truth.heave[0].len(), 2000);
//! // the accelerometer reads about +g on z (FLU)
//! let mean_az = run.accel.values.iter().map(|v| v[2]).sum::<f64>() / 2000.0;
//! assert!((mean_az - 9.80665).abs() < 0.2);
//! ```

pub mod boat;
pub mod campaign;
pub mod encounter;
pub mod kinematics;
pub mod logs;
pub mod mcap_log;
pub mod run;
pub mod sea;
pub mod sensors;
pub mod slam;
pub mod write;

use std::path::{Path, PathBuf};

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rayon::prelude::*;

pub use campaign::{Fault, RunSpec};

/// The random generator of every stream: ChaCha8, a fixed algorithm, so that the
/// same seed gives the same files on every platform and crate update.
pub type SynthRng = ChaCha8Rng;

/// Errors of the synthesis layer.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A parameter is out of its valid range.
    #[error("synth parameter `{name}` = {value} is invalid: {hint}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What would be valid.
        hint: String,
    },
    /// A named choice is not one of the known ones.
    #[error("synth parameter `{name}` = {value:?} is not known: expected {expected}")]
    Choice {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: String,
        /// The valid choices.
        expected: &'static str,
    },
    /// A file could not be written.
    #[error("{}: {source} (check that the output directory is writable)", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer failed.
    #[error("{}: MCAP writer: {message}", path.display())]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What the writer said.
        message: String,
    },
    /// The requirement set cannot be checked against the truth.
    #[error("requirement set: {0}")]
    Requirements(String),
    /// A message could not be encoded or decoded.
    #[error("CDR encoding: {0}")]
    Encode(String),
}

impl SynthError {
    pub(crate) fn invalid(name: &'static str, value: f64, hint: &str) -> Self {
        SynthError::InvalidParameter {
            name,
            value,
            hint: hint.to_string(),
        }
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        SynthError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The generator of one random stream: seeded from (campaign seed, run, stream)
/// through SplitMix64 so that nearby seeds give unrelated streams.
pub fn seeded_rng(seed: u64, run: u64, stream: u64) -> SynthRng {
    let mut x = seed;
    for v in [run, stream] {
        x = splitmix64(x ^ splitmix64(v.wrapping_add(0x5EAC_EE95)));
    }
    ChaCha8Rng::seed_from_u64(x)
}

/// SplitMix64 (Steele, Lea & Flood 2014), a bijective 64-bit mixer.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignOptions {
    /// Output directory (created); `trials/generated` by default.
    pub out_dir: PathBuf,
    /// Number of runs (the plan repeats after 40).
    pub runs: usize,
    /// Duration of each run, s.
    pub duration_s: f64,
    /// Campaign seed.
    pub seed: u64,
    /// IMU sample rate, Hz (100–400).
    pub fs_hz: f64,
    /// GNSS receiver of every run (`standalone` by default).
    pub gnss: sensors::GnssKind,
    /// IMU grade of every run (`mems` by default: the campaign as it always was).
    pub imu: sensors::ImuGrade,
}

impl Default for CampaignOptions {
    fn default() -> Self {
        CampaignOptions {
            out_dir: PathBuf::from("trials/generated"),
            runs: 40,
            duration_s: 300.0,
            seed: 7,
            fs_hz: 200.0,
            gnss: sensors::GnssKind::default(),
            imu: sensors::ImuGrade::default(),
        }
    }
}

/// Generates the campaign: every run's files and `campaign.toml` in the output
/// directory. Runs are computed in parallel and independently; the output is the
/// same byte for byte whatever the number of threads.
///
/// # Errors
/// [`SynthError::InvalidParameter`] for bad options, [`SynthError::Io`] or
/// [`SynthError::Mcap`] when a file cannot be written.
pub fn generate_campaign(opts: &CampaignOptions) -> Result<Vec<write::ManifestEntry>, SynthError> {
    if opts.runs == 0 || opts.runs > 1000 {
        return Err(SynthError::invalid(
            "runs",
            opts.runs as f64,
            "give 1..1000 runs",
        ));
    }
    let mut specs = campaign::plan(opts.runs, opts.duration_s, opts.fs_hz, opts.seed);
    for s in &mut specs {
        (s.gnss, s.imu) = (opts.gnss, opts.imu);
    }
    generate_runs(&specs, &opts.out_dir, "Built-in HSB campaign", opts.seed)
}

/// Simulates and writes the given runs and their manifest into `out_dir`.
///
/// # Errors
/// As [`generate_campaign`].
pub fn generate_runs(
    specs: &[RunSpec],
    out_dir: &Path,
    name: &str,
    seed: u64,
) -> Result<Vec<write::ManifestEntry>, SynthError> {
    specs.iter().try_for_each(RunSpec::validate)?;
    std::fs::create_dir_all(out_dir).map_err(|e| SynthError::io(out_dir, e))?;
    let boat = boat::BoatParams::default();
    let entries = specs
        .par_iter()
        .map(|spec| {
            let run = run::simulate_run(spec, &boat)?;
            write::write_run(&run, out_dir)
        })
        .collect::<Result<Vec<_>, _>>()?;
    write::write_manifest(out_dir, name, seed, &entries)?;
    Ok(entries)
}
