//! The figures of one run (the paper's Figs. 5–14 and 21 and more), rendered as PNG and
//! SVG into `OUT/runs/ID/figures/` while the run's series are in memory.

use std::path::{Path, PathBuf};

use crate::checks::CheckResult;
use crate::dsp::spectral::welch;
use crate::error::Result;
use crate::ingest::units::Unit;
use crate::report::{
    Axis, Envelope, Figure, HLine, Panel, Requirement, Series, Span, Spectrum, SpectrumBand,
    TimeSeries,
};

use super::trial::RunOutput;

/// Figure stems, in report order, with their captions.
pub const FIGURES: [(&str, &str); 8] = [
    (
        "heave-accel",
        "World-vertical acceleration: raw and band-limited (paper Figs. 5-6)",
    ),
    (
        "heave",
        "Heave velocity and position at the reference point (Figs. 7-8)",
    ),
    ("roll", "Roll rate and angle (Figs. 9-11)"),
    ("pitch", "Pitch rate and angle (Figs. 12-14)"),
    (
        "spectrum",
        "Welch spectrum of the vertical acceleration with the integration band",
    ),
    (
        "actuators",
        "Actuator lengths and forces with the platform's limits (Fig. 21)",
    ),
    (
        "envelope",
        "Roll against pitch: the trial's poses and the requirement box",
    ),
    (
        "cues",
        "Cues at the rider's head, boat against simulator (washed out when the raw motion does not fit)",
    ),
];

fn series(name: &str, t: &[f64], y: &[f64], scale: f64) -> Series {
    Series::new(name, t.to_vec(), y.iter().map(|v| v * scale).collect())
}

/// A series drawn only inside the statistics window `w` (the transients at the ends are
/// not trial motion; their time is shaded grey instead).
fn windowed(name: &str, t: &[f64], y: &[f64], scale: f64, w: &std::ops::Range<usize>) -> Series {
    let y = y
        .iter()
        .enumerate()
        .map(|(i, v)| if w.contains(&i) { v * scale } else { f64::NAN })
        .collect();
    Series::new(name, t.to_vec(), y)
}

/// The spans of `t` where `valid` is false.
fn invalid_spans(t: &[f64], valid: &[bool]) -> Vec<Span> {
    let mut out: Vec<Span> = Vec::new();
    let mut open: Option<usize> = None;
    for (i, ok) in valid.iter().chain(std::iter::once(&true)).enumerate() {
        match (open, *ok) {
            (None, false) => open = Some(i),
            (Some(s), true) => {
                let end = t.get(i).or(t.last()).copied().unwrap_or(0.0);
                out.push(Span { t0: t[s], t1: end });
                open = None;
            }
            _ => {}
        }
    }
    out
}

/// Greys `spans` on every panel of a figure.
fn grey(mut fig: Figure, spans: &[Span], label: &str) -> Figure {
    if let Figure::TimeSeries(ts) = &mut fig {
        for p in &mut ts.panels {
            p.invalid = spans.to_vec();
            p.invalid_label = label.into();
        }
    }
    fig
}

fn limit_of(checks: &[CheckResult], channel: &str) -> (Vec<HLine>, Vec<Span>) {
    let Some(c) = checks.iter().find(|c| c.channel == channel) else {
        return (vec![], vec![]);
    };
    let lines = vec![
        HLine {
            label: format!("+{} {}", c.limit, c.unit),
            y: c.limit,
        },
        HLine {
            label: format!("-{} {}", c.limit, c.unit),
            y: -c.limit,
        },
    ];
    let spans = c
        .exceedances
        .iter()
        .map(|e| Span {
            t0: e.start_s,
            t1: e.start_s + e.duration_s,
        })
        .collect();
    (lines, spans)
}

/// Scale from SI to the unit of `channel`'s check, and that unit; `fallback` when the
/// channel has no check or its unit is not a length or angle.
fn check_scale(checks: &[CheckResult], channel: &str, fallback: Unit) -> (f64, Unit) {
    let unit = checks
        .iter()
        .find(|c| c.channel == channel)
        .map(|c| c.unit)
        .filter(|u| matches!(u, Unit::Millimetre | Unit::Metre | Unit::Rad | Unit::Deg))
        .unwrap_or(fallback);
    let scale = match unit {
        Unit::Millimetre => 1e3,
        Unit::Deg => DEG,
        _ => 1.0,
    };
    (scale, unit)
}

fn panel(title: &str, axis: Axis, series: Vec<Series>, limits: (Vec<HLine>, Vec<Span>)) -> Panel {
    Panel {
        title: title.into(),
        y_axis: axis,
        series,
        limits: limits.0,
        spans: limits.1,
        ..Panel::default()
    }
}

/// Degrees per radian: the figures draw angles in degrees.
const DEG: f64 = 180.0 / std::f64::consts::PI;

/// What every figure of a run draws from: its time base, checks, invalid spans and
/// statistics window.
struct RunFigures<'a> {
    run: &'a RunOutput,
    id: &'a str,
    t: &'a [f64],
    checks: &'a [CheckResult],
    invalid: Vec<Span>,
}

impl<'a> RunFigures<'a> {
    fn new(run: &'a RunOutput) -> Self {
        RunFigures {
            run,
            id: &run.summary.id,
            t: &run.t_s,
            checks: &run.summary.checks,
            invalid: invalid_spans(&run.t_s, &run.valid),
        }
    }

    /// A time-series figure of `panels`, with the invalid samples greyed.
    fn ts(&self, title: String, panels: Vec<Panel>) -> Figure {
        grey(
            Figure::TimeSeries(TimeSeries {
                title,
                x_axis: Axis::new("time", "s"),
                panels,
            }),
            &self.invalid,
            "not valid (ends, faults)",
        )
    }

    /// `y × scale` on the run's time base, inside the statistics window.
    fn series(&self, name: &str, y: &[f64], scale: f64) -> Series {
        windowed(name, self.t, y, scale, &self.run.window)
    }

    /// The world-vertical acceleration, raw and band-limited.
    fn heave_accel(&self) -> Figure {
        let m = &self.run.motion;
        self.ts(
            format!("{}: vertical acceleration", self.id),
            vec![
                panel(
                    "raw (world vertical)",
                    Axis::new("a_up", Unit::MetrePerSecond2.symbol()),
                    vec![self.series("a_up", &m.a_up_mps2, 1.0)],
                    (vec![], vec![]),
                ),
                panel(
                    "band-limited",
                    Axis::new("heave acceleration", Unit::MetrePerSecond2.symbol()),
                    vec![self.series("heave accel", &m.heave.accel_mps2, 1.0)],
                    (vec![], vec![]),
                ),
            ],
        )
    }

    /// Heave velocity, and position in the check's unit with its limits.
    fn heave(&self) -> Figure {
        let m = &self.run.motion;
        let (hs, hu) = check_scale(self.checks, "heave", Unit::Millimetre);
        self.ts(
            format!("{}: heave", self.id),
            vec![
                panel(
                    "velocity",
                    Axis::new("heave velocity", Unit::MetrePerSecond.symbol()),
                    vec![self.series("velocity", &m.heave.velocity_mps, 1.0)],
                    (vec![], vec![]),
                ),
                panel(
                    "position",
                    Axis::new("heave", hu.symbol()),
                    vec![self.series("heave", &m.heave.position_m, hs)],
                    limit_of(self.checks, "heave"),
                ),
            ],
        )
    }

    /// Rate and angle of `name` (`roll`, `pitch`), the angle in the check's unit.
    fn attitude(&self, name: &str, rate: &[f64], angle: &[f64]) -> Figure {
        let (s, u) = check_scale(self.checks, name, Unit::Deg);
        self.ts(
            format!("{}: {name}", self.id),
            vec![
                panel(
                    "rate",
                    Axis::new(format!("{name} rate"), Unit::DegPerSecond.symbol()),
                    vec![self.series("rate", rate, DEG)],
                    (vec![], vec![]),
                ),
                panel(
                    "angle",
                    Axis::new(name, u.symbol()),
                    vec![self.series(name, angle, s)],
                    limit_of(self.checks, name),
                ),
            ],
        )
    }

    /// The Welch spectrum of the vertical acceleration with the integration band; `None`
    /// when the record is too short for one.
    fn spectrum(&self) -> Option<Figure> {
        let m = &self.run.motion;
        let t = self.t;
        let nperseg = ((t.len() / 8).max(256)).next_power_of_two().min(t.len());
        let psd = welch(&m.a_up_mps2, m.fs_hz, Some(nperseg)).ok()?;
        let keep: Vec<usize> = (1..psd.freq_hz.len())
            .filter(|&i| psd.psd[i] > 0.0)
            .collect();
        let s = Series::new(
            "a_up",
            keep.iter().map(|&i| psd.freq_hz[i]).collect(),
            keep.iter().map(|&i| psd.psd[i]).collect(),
        );
        let band = m.info.band_hz.map(|[f1, f2]| SpectrumBand {
            f1_hz: f1,
            f2_hz: f2,
            label: "integration band".into(),
        });
        Some(Figure::Spectrum(Spectrum {
            title: format!("{}: spectrum of the vertical acceleration", self.id),
            x_axis: Axis::new("frequency", "Hz"),
            y_axis: Axis::new("PSD", format!("({})²/Hz", Unit::MetrePerSecond2.symbol())),
            series: vec![s],
            band,
        }))
    }

    /// Actuator lengths and forces with the platform's limits, the poses out of reach
    /// greyed; `None` when the platform stage did not run.
    fn actuators(&self) -> Option<Figure> {
        let ps = &self.run.platform_samples;
        if ps.is_empty() {
            return None;
        }
        let tt: Vec<f64> = ps.iter().map(|s| s.row.t_s).collect();
        let legs = |name: &str, f: &dyn Fn(&crate::platform::LegDynamics) -> f64| {
            (0..3)
                .map(|k| {
                    let y = ps.iter().map(|s| f(&s.dynamics.legs[k])).collect();
                    Series::new(format!("{name}{}", k + 1), tt.clone(), y)
                })
                .collect()
        };
        let lim = &self.run.platform_limits;
        let out_of_reach: Vec<Span> = self
            .run
            .summary
            .platform
            .unreachable
            .iter()
            .map(|u| Span {
                t0: u.start_s,
                t1: u.start_s + u.duration_s.max(1.0 / self.run.motion.fs_hz),
            })
            .collect();
        let fig = Figure::TimeSeries(TimeSeries {
            title: format!("{}: actuators", self.id),
            x_axis: Axis::new("time", "s"),
            panels: vec![
                panel(
                    "lengths",
                    Axis::new("length", Unit::Metre.symbol()),
                    legs("l", &|d| d.length_m),
                    (
                        lines(&[("stroke min", lim[0]), ("stroke max", lim[1])], 1.0),
                        vec![],
                    ),
                ),
                panel(
                    "forces",
                    Axis::new("force", "kN"),
                    legs("F", &|d| d.force_n / 1e3),
                    (
                        lines(&[("force min", lim[2]), ("force max", lim[3])], 1e-3),
                        vec![],
                    ),
                ),
            ],
        });
        Some(grey(fig, &out_of_reach, "out of the mechanism's reach"))
    }

    /// Roll against pitch: the valid poses (about [`MAX_POSES`]), the platform's
    /// reachable outline and the requirement box when roll and pitch are limited in
    /// degrees.
    fn envelope(&self) -> Figure {
        let (m, t) = (&self.run.motion, self.t);
        let step = (t.len() / MAX_POSES).max(1);
        let valid_poses = (0..t.len()).step_by(step).filter(|&i| self.run.valid[i]);
        let (px, py): (Vec<f64>, Vec<f64>) = valid_poses
            .map(|i| (m.attitude.pitch_rad[i] * DEG, m.attitude.roll_rad[i] * DEG))
            .unzip();
        let pts = Series::new("trial poses (valid samples)", px, py);
        let req = |ch: &str| {
            self.checks
                .iter()
                .find(|c| c.channel == ch && c.unit == Unit::Deg)
                .map(|c| c.limit)
        };
        let requirement = match (req("pitch"), req("roll")) {
            (Some(p), Some(r)) => Some(Requirement {
                label: "requirement".into(),
                x: [-p, p],
                y: [-r, r],
            }),
            _ => None,
        };
        Figure::Envelope(Envelope {
            title: format!("{}: roll against pitch", self.id),
            x_axis: Axis::new("pitch", Unit::Deg.symbol()),
            y_axis: Axis::new("roll", Unit::Deg.symbol()),
            polygons: self.run.platform_envelope.clone().into_iter().collect(),
            points: vec![pts],
            requirement,
        })
    }
}

/// The envelope figure draws every n-th pose, n = samples / `MAX_POSES` (at least 1): a
/// few thousand dots fill the plot and keep the SVG small.
const MAX_POSES: usize = 4000;

/// Labelled horizontal lines at the limits that are set, `× scale`.
fn lines(pairs: &[(&str, Option<f64>)], scale: f64) -> Vec<HLine> {
    pairs
        .iter()
        .filter_map(|(l, v)| {
            v.map(|y| HLine {
                label: (*l).into(),
                y: y * scale,
            })
        })
        .collect()
}

/// Builds the run's figures (the actuator figure only when the platform stage ran).
pub fn run_figures(run: &RunOutput) -> Vec<(&'static str, Figure)> {
    let f = RunFigures::new(run);
    let m = &run.motion;
    let mut figs = vec![
        ("heave-accel", f.heave_accel()),
        ("heave", f.heave()),
        (
            "roll",
            f.attitude("roll", &m.roll_rate_radps, &m.attitude.roll_rad),
        ),
        (
            "pitch",
            f.attitude("pitch", &m.pitch_rate_radps, &m.attitude.pitch_rad),
        ),
    ];
    figs.extend(f.spectrum().map(|s| ("spectrum", s)));
    figs.extend(f.actuators().map(|a| ("actuators", a)));
    if let Some(o) = &run.washout {
        figs.push(("cues", cue_figure(&run.summary.id, o)));
    }
    figs.push(("envelope", f.envelope()));
    figs
}

/// Boat against simulator cues: surge and vertical specific force, roll and pitch rate.
fn cue_figure(id: &str, o: &crate::washout::Outcome) -> Figure {
    let t: Vec<f64> = o.sim.rows.iter().map(|r| r.t_s).collect();
    let deg = DEG;
    let how = match &o.analysis.washout {
        Some(w) => format!("washout scale {:.2}", w.params.scale),
        None => "raw replay".into(),
    };
    let pair = |c: usize, scale: f64| {
        vec![
            series("boat", &t, &o.boat_cues.channel(c), scale),
            series("simulator", &t, &o.sim_cues.channel(c), scale),
        ]
    };
    let none = || (vec![], vec![]);
    Figure::TimeSeries(TimeSeries {
        title: format!("{id}: cues at the head ({how})"),
        x_axis: Axis::new("time", "s"),
        panels: vec![
            panel(
                "specific force, vertical",
                Axis::new("f_z", Unit::MetrePerSecond2.symbol()),
                pair(2, 1.0),
                none(),
            ),
            panel(
                "specific force, surge",
                Axis::new("f_x", Unit::MetrePerSecond2.symbol()),
                pair(0, 1.0),
                none(),
            ),
            panel(
                "roll rate",
                Axis::new("ω_x", Unit::DegPerSecond.symbol()),
                pair(3, deg),
                none(),
            ),
            panel(
                "pitch rate",
                Axis::new("ω_y", Unit::DegPerSecond.symbol()),
                pair(4, deg),
                none(),
            ),
        ],
    })
}

/// Renders the run's figures into `dir/figures/`; returns the written SVG paths by stem.
///
/// # Errors
/// A figure cannot be rendered or written.
pub fn write_figures(dir: &Path, run: &RunOutput) -> Result<Vec<(String, PathBuf)>> {
    let fig_dir = dir.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|e| crate::Error::io(&fig_dir, e))?;
    let mut out = Vec::new();
    for (stem, fig) in run_figures(run) {
        let files = fig.write(&fig_dir, stem)?;
        out.push((stem.to_string(), files.svg));
    }
    Ok(out)
}
