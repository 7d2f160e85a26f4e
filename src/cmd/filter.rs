//! `seakeep filter design|apply|response`: maps flags or a filter file onto a design.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::{Args, Subcommand, ValueEnum};
use seakeep::dsp::design::{BandType, FamilyKind, IirSpec, Zpk};
use seakeep::dsp::integrate::{Phase, apply};
use seakeep::dsp::response::{Point, analog_response, log_grid, sos_response};
use seakeep::dsp::spec::FilterSpec;
use seakeep::table::NumericTable;
use serde_json::json;

#[derive(Debug, Subcommand)]
pub enum FilterCmd {
    /// Design a filter and print its sections (and zeros, poles, gain).
    Design {
        #[command(flatten)]
        design: DesignArgs,
        /// Also give the analog (s-domain) prototype of the same design.
        #[arg(long)]
        analog: bool,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Filter every column of a CSV except `t`.
    Apply {
        #[command(flatten)]
        design: DesignArgs,
        /// causal (one pass, as the paper's blocks) or zero-phase (forward-backward).
        #[arg(long, value_enum, default_value = "zero-phase")]
        mode: Mode,
        /// Input CSV with a header row.
        #[arg(long)]
        input: PathBuf,
        /// Output CSV (same header).
        #[arg(long)]
        output: PathBuf,
    },
    /// Print the frequency response as CSV: f_hz, magnitude (dB), phase (deg), group delay (s).
    Response {
        #[command(flatten)]
        design: DesignArgs,
        /// The analog design's response (beside the digital one when --fs is given).
        #[arg(long)]
        analog: bool,
        /// Number of log-spaced frequencies.
        #[arg(long, default_value_t = 200)]
        points: usize,
        /// Lowest frequency, Hz (default: a hundredth of the lowest cutoff).
        #[arg(long)]
        fmin: Option<f64>,
        /// Highest frequency, Hz (default: just below Nyquist, or 100 × the highest cutoff).
        #[arg(long)]
        fmax: Option<f64>,
    },
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Mode {
    Causal,
    ZeroPhase,
}

/// A design from flags, or from a filter file with `--spec`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// Filter file (filters/NAME.toml) instead of the design flags.
    #[arg(long, conflicts_with_all = ["family", "order", "btype", "cutoff", "ripple_db", "stopband_db"])]
    spec: Option<PathBuf>,
    /// butter, cheby1 or cheby2.
    #[arg(long)]
    family: Option<String>,
    /// Order N (band designs have 2N poles).
    #[arg(long)]
    order: Option<usize>,
    /// lowpass, highpass, bandpass or bandstop.
    #[arg(long)]
    btype: Option<String>,
    /// Cutoff frequency, Hz (two values for band types).
    #[arg(long, num_args = 1..=2, allow_negative_numbers = true)]
    cutoff: Vec<f64>,
    /// Pass-band ripple, dB (cheby1).
    #[arg(long, allow_negative_numbers = true)]
    ripple_db: Option<f64>,
    /// Stop-band attenuation, dB (cheby2).
    #[arg(long, allow_negative_numbers = true)]
    stopband_db: Option<f64>,
    /// Sample rate, Hz.
    #[arg(long, allow_negative_numbers = true)]
    fs: Option<f64>,
}

impl DesignArgs {
    fn spec(&self) -> anyhow::Result<IirSpec> {
        if let Some(path) = &self.spec {
            return Ok(FilterSpec::from_path(path)?.to_iir()?);
        }
        let (Some(family), Some(order), Some(btype)) = (&self.family, self.order, &self.btype)
        else {
            bail!("give --spec FILE, or all of --family, --order, --btype and --cutoff");
        };
        if self.cutoff.is_empty() {
            bail!("--cutoff is required (one value, or two for bandpass/bandstop)");
        }
        let family = family
            .parse::<FamilyKind>()?
            .with(self.ripple_db, self.stopband_db)?;
        let btype: BandType = btype.parse()?;
        Ok(IirSpec::new(family, order, btype, &self.cutoff))
    }

    fn fs(&self) -> anyhow::Result<f64> {
        self.fs
            .context("--fs (the sample rate, Hz) is required for a digital design")
    }
}

pub fn run(cmd: FilterCmd) -> anyhow::Result<()> {
    match cmd {
        FilterCmd::Design {
            design,
            analog,
            json,
        } => run_design(&design, analog, json),
        FilterCmd::Apply {
            design,
            mode,
            input,
            output,
        } => run_apply(&design, mode, &input, &output),
        FilterCmd::Response {
            design,
            analog,
            points,
            fmin,
            fmax,
        } => run_response(&design, analog, points, fmin, fmax),
    }
}

/// `filter design`: the sections and zeros/poles/gain, as text or JSON.
fn run_design(design: &DesignArgs, analog: bool, json: bool) -> anyhow::Result<()> {
    let spec = design.spec()?;
    let fs = design.fs()?;
    let zpk = spec.digital_zpk(fs)?;
    let sos = spec.digital_sos(fs)?;
    let analog_zpk = if analog {
        Some(spec.analog_zpk()?)
    } else {
        None
    };
    if json {
        let mut out = json!({
            "family": spec.family.name(), "order": spec.order, "btype": spec.btype.name(),
            "cutoff_hz": spec.cutoff_hz, "fs_hz": fs, "family_params": spec.family,
            "sos": sos, "zpk": zpk_json(&zpk),
        });
        if let Some(a) = &analog_zpk {
            out["analog_zpk_radps"] = zpk_json(a);
        }
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{} order {} {} {:?} Hz at fs = {fs} Hz",
            spec.family.name(),
            spec.order,
            spec.btype,
            spec.cutoff_hz
        );
        println!("sections [b0, b1, b2, a0, a1, a2]:");
        for s in sos.sections() {
            println!("  {}", s.map(|c| format!("{c:+.12e}")).join("  "));
        }
        print_zpk("digital (z-plane)", &zpk);
        if let Some(a) = &analog_zpk {
            print_zpk("analog (s-plane, rad/s)", a);
        }
    }
    Ok(())
}

/// `filter apply`: every column but `t` of a CSV filtered.
fn run_apply(design: &DesignArgs, mode: Mode, input: &Path, output: &Path) -> anyhow::Result<()> {
    let sos = design.spec()?.digital_sos(design.fs()?)?;
    let phase = match mode {
        Mode::Causal => Phase::Causal,
        Mode::ZeroPhase => Phase::ZeroPhase,
    };
    let mut table = NumericTable::read_csv(input)?;
    let names = table.names().to_vec();
    for (name, col) in names.iter().zip(table.columns_mut()) {
        if name != "t" {
            *col = apply(std::slice::from_ref(&sos), col, phase)
                .with_context(|| format!("{}: column '{name}'", input.display()))?;
        }
    }
    table.write_csv(output)?;
    eprintln!(
        "wrote {} ({} rows, {} columns)",
        output.display(),
        table.n_rows(),
        names.len()
    );
    Ok(())
}

/// `filter response`: the frequency response on a log grid, as CSV on stdout.
fn run_response(
    design: &DesignArgs,
    analog: bool,
    points: usize,
    fmin: Option<f64>,
    fmax: Option<f64>,
) -> anyhow::Result<()> {
    let spec = design.spec()?;
    let fs = if analog {
        design.fs
    } else {
        Some(design.fs()?)
    };
    let lo = spec.cutoff_hz.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = spec.cutoff_hz.iter().cloned().fold(0.0, f64::max);
    let fmin = fmin.unwrap_or(lo / 100.0);
    let fmax = fmax.unwrap_or(fs.map_or(hi * 100.0, |fs| 0.499 * fs));
    if !(fmin > 0.0 && fmin < fmax) || points < 2 {
        bail!(
            "the grid needs 0 < --fmin < --fmax and at least 2 --points (got {fmin}, {fmax}, {points})"
        );
    }
    let grid = log_grid(fmin, fmax, points);
    let digital = fs
        .map(|fs| Ok::<_, anyhow::Error>(sos_response(&spec.digital_sos(fs)?, &grid, fs)))
        .transpose()?;
    let analog = analog
        .then(|| spec.analog_zpk().map(|z| analog_response(&z, &grid)))
        .transpose()?;
    let mut names = vec!["f_hz".to_string()];
    let mut cols = vec![grid];
    for (label, resp) in [("digital", &digital), ("analog", &analog)] {
        if let Some(r) = resp {
            push_response(label, r, &mut names, &mut cols);
        }
    }
    NumericTable::new(names, cols)
        .map_err(anyhow::Error::msg)?
        .write_to(std::io::stdout().lock())?;
    Ok(())
}

fn push_response(label: &str, r: &[Point], names: &mut Vec<String>, cols: &mut Vec<Vec<f64>>) {
    names.extend(["mag_db", "phase_deg", "group_delay_s"].map(|n| format!("{label}_{n}")));
    cols.push(r.iter().map(Point::mag_db).collect());
    cols.push(r.iter().map(|p| p.phase_rad().to_degrees()).collect());
    cols.push(r.iter().map(|p| p.group_delay_s).collect());
}

fn zpk_json(z: &Zpk) -> serde_json::Value {
    let pairs = |v: &[num_complex::Complex64]| v.iter().map(|c| [c.re, c.im]).collect::<Vec<_>>();
    json!({ "zeros": pairs(&z.z), "poles": pairs(&z.p), "gain": z.k })
}

fn print_zpk(label: &str, z: &Zpk) {
    let fmt = |v: &[num_complex::Complex64]| {
        v.iter()
            .map(|c| format!("{:.6}{:+.6}j", c.re, c.im))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!(
        "{label}:\n  zeros: [{}]\n  poles: [{}]\n  gain:  {:.12e}",
        fmt(&z.z),
        fmt(&z.p),
        z.k
    );
}
