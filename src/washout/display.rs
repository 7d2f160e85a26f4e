//! Plain-text rendering of a run's washout analysis (the CLI's default output).

use std::fmt;

use super::analysis::{RunAnalysis, Verdict};
use super::fidelity::Fidelity;
use super::fit::{LimitSummary, Margins};

fn fidelity_table(f: &mut fmt::Formatter<'_>, fid: &Fidelity) -> fmt::Result {
    writeln!(
        f,
        "  fidelity in {}-{} Hz: score {:.3}",
        fid.band_hz[0], fid.band_hz[1], fid.score
    )?;
    writeln!(
        f,
        "    {:<24} {:>8} {:>12} {:>12}",
        "channel", "corr", "rms_error", "rms_boat"
    )?;
    for c in &fid.channels {
        let corr = c.correlation.map_or("-".to_string(), |r| format!("{r:.3}"));
        writeln!(
            f,
            "    {:<24} {:>8} {:>12.4e} {:>12.4e}",
            c.channel, corr, c.rms_error, c.rms_boat
        )?;
    }
    Ok(())
}

fn exceeded(f: &mut fmt::Formatter<'_>, limits: &[LimitSummary]) -> fmt::Result {
    for s in limits {
        writeln!(
            f,
            "    {}: {} samples ({:.1} % of the run), worst leg {} at {:.4} against {:.4} (by {:.4}, SI)",
            s.limit.key(),
            s.samples,
            100.0 * s.time_fraction,
            s.worst_leg,
            s.worst_value,
            s.bound,
            s.worst_excess
        )?;
    }
    Ok(())
}

fn margins(f: &mut fmt::Formatter<'_>, m: &Margins) -> fmt::Result {
    let show = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
    writeln!(
        f,
        "  margins: stroke {} / {} m, velocity {} m/s, force {} / {} N",
        show(m.stroke_low_m),
        show(m.stroke_high_m),
        show(m.velocity_mps),
        show(m.force_low_n),
        show(m.force_high_n)
    )
}

impl fmt::Display for RunAnalysis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = match self.verdict {
            Verdict::FitsRaw => "fits raw: no washout needed",
            Verdict::FitsWithWashout => "needs washout: fits with it",
            Verdict::DoesNotFit => "does not fit, even washed out",
        };
        writeln!(
            f,
            "{verdict} (margin {:.0} % of each limit's range; {} Hz)",
            100.0 * self.margin,
            self.fs_hz
        )?;
        if !self.raw.fits {
            writeln!(f, "  raw motion exceeds:")?;
            exceeded(f, &self.raw.exceeded)?;
        }
        if let Some(m) = &self.raw.margins {
            write!(f, "  raw")?;
            margins(f, m)?;
        }
        fidelity_table(f, &self.raw_fidelity)?;
        if let Some(w) = &self.washout {
            writeln!(
                f,
                "washout: scale {:.3}, heave high-pass {} Hz, roll/pitch high-pass {} Hz ({} runs searched; heave limiter on {} samples)",
                w.params.scale,
                w.params.heave_cutoff_hz,
                w.params.rotation_cutoff_hz,
                w.evaluations,
                w.heave_limited_samples
            )?;
            margins(f, &w.margins)?;
            fidelity_table(f, &w.fidelity)?;
        }
        Ok(())
    }
}
