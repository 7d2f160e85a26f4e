//! Requirement sets as data (`trials/requirements-*.toml`) and the check of a motion
//! against them: the peak, the limit, the margin, and the time and duration of every
//! exceedance.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::ChecksError;
use crate::ingest::units::Unit;

/// A named set of symmetric limits on motion channels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RequirementSet {
    /// Short name.
    pub name: String,
    /// Where the limits come from.
    #[serde(default)]
    pub description: Option<String>,
    /// The limits.
    #[serde(rename = "limit")]
    pub limits: Vec<Limit>,
}

/// `|channel| ≤ max_abs`, in `unit`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limit {
    /// Motion channel: `heave`, `roll`, `pitch`, `heave_velocity`, `roll_rate`,
    /// `pitch_rate`, `heave_accel`, `roll_accel`, `pitch_accel`.
    pub channel: String,
    /// Largest allowed magnitude, in `unit`.
    pub max_abs: f64,
    /// A unit of the channel's quantity: `m`, `mm`, `deg`, `rad`, `m/s`, `knots`, `km/h`,
    /// `deg/s`, `rad/s`, `m/s^2`, `g`, `deg/s^2`, `rad/s^2`.
    pub unit: Unit,
}

/// The channels a limit may name, with the SI unit of their series.
pub const CHANNELS: [(&str, Unit); 9] = [
    ("heave", Unit::Metre),
    ("roll", Unit::Rad),
    ("pitch", Unit::Rad),
    ("heave_velocity", Unit::MetrePerSecond),
    ("roll_rate", Unit::RadPerSecond),
    ("pitch_rate", Unit::RadPerSecond),
    ("heave_accel", Unit::MetrePerSecond2),
    ("roll_accel", Unit::RadPerSecond2),
    ("pitch_accel", Unit::RadPerSecond2),
];

/// Factor from `unit` to the SI unit `si`, if they measure the same quantity.
fn to_si(unit: Unit, si: Unit) -> Option<f64> {
    let (base, factor) = unit.si();
    (base == si).then_some(factor)
}

impl RequirementSet {
    /// The paper's requirement (section 3): roll ±15°, pitch ±15°, heave ±250 mm.
    pub fn paper() -> Self {
        let limit = |channel: &str, max_abs: f64, unit: Unit| Limit {
            channel: channel.into(),
            max_abs,
            unit,
        };
        RequirementSet {
            name: "paper".into(),
            description: Some(
                "The motion the HSB simulator must reach (seed paper, section 3)".into(),
            ),
            limits: vec![
                limit("roll", 15.0, Unit::Deg),
                limit("pitch", 15.0, Unit::Deg),
                limit("heave", 250.0, Unit::Millimetre),
            ],
        }
    }

    /// Reads and validates a requirement file.
    ///
    /// # Errors
    /// Unreadable file, invalid TOML, unknown key, unknown channel, a unit that does not
    /// fit the channel, a non-positive limit; each naming the file.
    pub fn from_path(path: &Path) -> Result<Self, ChecksError> {
        let text = std::fs::read_to_string(path).map_err(|e| ChecksError::io(path, e))?;
        let set: RequirementSet = toml::from_str(&text)
            .map_err(|e| ChecksError::input(path, crate::toml_error::one_line(&e, Some(&text))))?;
        set.validate().map_err(|m| ChecksError::input(path, m))?;
        Ok(set)
    }

    fn validate(&self) -> Result<(), String> {
        for (i, l) in self.limits.iter().enumerate() {
            let si = si_unit(&l.channel).ok_or_else(|| {
                format!(
                    "limit {i}: unknown channel '{}' (expected one of {})",
                    l.channel,
                    CHANNELS.map(|c| c.0).join(", ")
                )
            })?;
            to_si(l.unit, si).ok_or_else(|| {
                format!(
                    "limit {i}: unit '{}' does not fit channel '{}' ({si})",
                    l.unit, l.channel
                )
            })?;
            if !(l.max_abs > 0.0 && l.max_abs.is_finite()) {
                return Err(format!(
                    "limit {i} ({}): max_abs {} must be above 0",
                    l.channel, l.max_abs
                ));
            }
        }
        Ok(())
    }

    /// Checks every limit against the series `channel(name)` (SI units) on time base `t_s`.
    ///
    /// # Errors
    /// A limit names a channel that `channel` does not provide, or an invalid limit.
    pub fn check<'a>(
        &self,
        t_s: &[f64],
        channel: impl Fn(&str) -> Option<&'a [f64]>,
    ) -> Result<Vec<CheckResult>, String> {
        self.check_valid(t_s, channel, |_| ChannelValidity::default())
    }

    /// Like [`RequirementSet::check`], judging each channel with what `validity` says of
    /// its samples: an exceedance at a valid sample fails; otherwise the check is
    /// `inconclusive` when the channel is a lower bound (poor observability), or when
    /// invalid samples plus the error their faults can cause reach the limit; else it
    /// passes (and says so when it holds despite invalid samples).
    ///
    /// # Errors
    /// As [`RequirementSet::check`].
    pub fn check_valid<'a, 'v>(
        &self,
        t_s: &[f64],
        channel: impl Fn(&str) -> Option<&'a [f64]>,
        validity: impl Fn(&str) -> ChannelValidity<'v>,
    ) -> Result<Vec<CheckResult>, String> {
        self.validate()?;
        self.limits
            .iter()
            .map(|l| {
                let x = channel(&l.channel)
                    .ok_or_else(|| format!("the motion has no channel '{}'", l.channel))?;
                let si = si_unit(&l.channel).expect("validated");
                let factor = to_si(l.unit, si).expect("validated");
                Ok(judge(
                    check_one(l, t_s, x, factor, &validity(&l.channel)),
                    x,
                    factor,
                    &validity(&l.channel),
                ))
            })
            .collect()
    }
}

fn si_unit(channel: &str) -> Option<Unit> {
    CHANNELS.iter().find(|c| c.0 == channel).map(|c| c.1)
}

/// One interval where `|x| > limit`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Exceedance {
    /// Start, s.
    pub start_s: f64,
    /// Duration, s (one sample period for a single sample).
    pub duration_s: f64,
    /// Largest magnitude inside, in the limit's unit.
    pub peak: f64,
}

/// The outcome of one limit.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct CheckResult {
    /// The channel.
    pub channel: String,
    /// The limit's unit (peak, limit and margin are in it).
    pub unit: Unit,
    /// The limit.
    pub limit: f64,
    /// Largest magnitude of the channel.
    pub peak: f64,
    /// Time of the peak, s.
    pub peak_time_s: f64,
    /// `limit − peak` (negative when exceeded).
    pub margin: f64,
    /// `peak / limit`: the fraction of the limit used.
    pub utilisation: f64,
    /// Every interval beyond the limit.
    pub exceedances: Vec<Exceedance>,
    /// Total time beyond the limit, s.
    pub time_exceeded_s: f64,
    /// No exceedance on the samples judged valid.
    pub pass: bool,
    /// The outcome: `fail` on an exceedance at valid samples, `inconclusive` when the
    /// samples that could change the outcome are invalid (see `reasons`), else `pass`.
    pub status: Status,
    /// Why the outcome is inconclusive (or what it holds despite); empty for a plain
    /// pass or fail.
    pub reasons: Vec<String>,
    /// Fraction of the samples judged that are invalid.
    pub invalid_fraction: f64,
}

/// The outcome of a check or of a run: three-valued (conventions, section Validity).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Every limit kept, on valid data.
    Pass,
    /// A limit exceeded at valid samples.
    Fail,
    /// No limit exceeded at valid samples, but invalid samples could change that.
    Inconclusive,
}

impl Status {
    /// `fail` if any is, else `inconclusive` if any is, else `pass` (also for none).
    pub fn combine(all: impl IntoIterator<Item = Status>) -> Status {
        all.into_iter().fold(Status::Pass, |acc, s| match (acc, s) {
            (Status::Fail, _) | (_, Status::Fail) => Status::Fail,
            (Status::Inconclusive, _) | (_, Status::Inconclusive) => Status::Inconclusive,
            _ => Status::Pass,
        })
    }

    /// `pass`, `fail` or `inconclusive`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "fail",
            Status::Inconclusive => "inconclusive",
        }
    }
}

/// What is known about the validity of one channel's samples, for
/// [`RequirementSet::check_valid`].
#[derive(Debug, Clone, Default)]
pub struct ChannelValidity<'a> {
    /// Per sample: valid (`None`: every sample is).
    pub valid: Option<&'a [bool]>,
    /// Worst error the invalid samples can carry, SI (infinite when unbounded).
    pub error_bound: f64,
    /// What made samples invalid (faults found), for the reasons.
    pub faults: Vec<String>,
    /// Set when the channel is a lower bound of the motion (poor observability): why.
    pub lower_bound: Option<String>,
}

fn check_one(l: &Limit, t: &[f64], x: &[f64], factor: f64, v: &ChannelValidity) -> CheckResult {
    let ok = |i: usize| v.valid.is_none_or(|m| m.get(i).copied().unwrap_or(true));
    let dt = if t.len() > 1 {
        (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
    } else {
        0.0
    };
    let limit_si = l.max_abs * factor;
    let (mut peak, mut peak_i) = (0.0f64, 0);
    let mut exceedances = Vec::new();
    let mut open: Option<(usize, f64)> = None;
    for (i, v) in x.iter().enumerate() {
        let a = if ok(i) { v.abs() } else { 0.0 };
        if a > peak {
            peak = a;
            peak_i = i;
        }
        if a > limit_si {
            open = Some(open.map_or((i, a), |(s, p)| (s, p.max(a))));
        } else if let Some((s, p)) = open.take() {
            exceedances.push(Exceedance {
                start_s: t[s],
                duration_s: (i - s) as f64 * dt,
                peak: p / factor,
            });
        }
    }
    if let Some((s, p)) = open {
        exceedances.push(Exceedance {
            start_s: t[s],
            duration_s: (x.len() - s) as f64 * dt,
            peak: p / factor,
        });
    }
    let peak_u = peak / factor;
    CheckResult {
        channel: l.channel.clone(),
        unit: l.unit,
        limit: l.max_abs,
        peak: peak_u,
        peak_time_s: t.get(peak_i).copied().unwrap_or(0.0),
        margin: l.max_abs - peak_u,
        utilisation: peak_u / l.max_abs,
        time_exceeded_s: exceedances.iter().map(|e| e.duration_s).sum(),
        pass: exceedances.is_empty(),
        status: if exceedances.is_empty() {
            Status::Pass
        } else {
            Status::Fail
        },
        reasons: Vec::new(),
        invalid_fraction: 0.0,
        exceedances,
    }
}

/// A fraction as a percentage with one decimal, or two below 0.1 % (a few invalid samples
/// of a long record are not "0.0 %"), or "< 0.01 %" below that.
///
/// ```text
/// 0.237 -> "23.7 %", 0.00015 -> "0.01 %", 0.00002 -> "< 0.01 %"
/// ```
fn percent(fraction: f64) -> String {
    let p = 100.0 * fraction;
    if p >= 0.095 || p == 0.0 {
        format!("{p:.1} %")
    } else if p >= 0.005 {
        format!("{p:.2} %")
    } else {
        "< 0.01 %".to_string()
    }
}

/// The three-valued outcome of a check computed on the valid samples (see
/// [`RequirementSet::check_valid`]).
fn judge(mut r: CheckResult, x: &[f64], factor: f64, v: &ChannelValidity) -> CheckResult {
    // Count and peak of the invalid samples, in one pass.
    let (invalid, worst) = v.valid.map_or((0, 0.0f64), |m| {
        x.iter()
            .zip(m)
            .filter(|(_, ok)| !**ok)
            .fold((0usize, 0.0f64), |(k, w), (x, _)| {
                (k + 1, w.max(x.abs() / factor))
            })
    });
    r.invalid_fraction = invalid as f64 / x.len().max(1) as f64;
    if r.status == Status::Fail {
        return r;
    }
    if let Some(why) = &v.lower_bound {
        r.status = Status::Inconclusive;
        r.reasons.push(format!(
            "{} is a lower bound of the motion: {why}",
            r.channel
        ));
    }
    if invalid > 0 {
        let bound = v.error_bound / factor;
        let what = if v.faults.is_empty() {
            String::new()
        } else {
            format!(" ({})", v.faults.join("; "))
        };
        let share = percent(r.invalid_fraction);
        if worst + bound <= r.limit {
            r.reasons.push(format!(
                "holds despite {share} invalid samples{what}: their peak {worst:.3} {u} plus the worst error they can cause {bound:.3} {u} stays within {} {u}",
                r.limit,
                u = r.unit
            ));
        } else {
            r.status = Status::Inconclusive;
            let cause = if bound.is_finite() {
                format!("the worst error they can cause is {bound:.3} {}", r.unit)
            } else {
                "the error a clipped input can cause is unbounded (the pulse beyond the clip is unknown)".to_string()
            };
            r.reasons.push(format!(
                "{share} of the samples are invalid{what}; {cause}, so the limit of {} {} may be exceeded there",
                r.limit, r.unit
            ));
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_invalid_shares_are_not_zero_percent() {
        assert_eq!(percent(0.237), "23.7 %");
        assert_eq!(percent(0.001), "0.1 %");
        assert_eq!(percent(7.0 / 48000.0), "0.01 %");
        assert_eq!(percent(0.0004), "0.04 %");
        assert_eq!(percent(1.0 / 480000.0), "< 0.01 %");
        assert_eq!(percent(0.0), "0.0 %");
    }

    #[test]
    fn exceedances_are_timed() {
        let fs = 100.0;
        let t: Vec<f64> = (0..1000).map(|i| i as f64 / fs).collect();
        // Heave 0.3 m sine at 0.5 Hz: above 0.25 m where |sin| > 5/6.
        let h: Vec<f64> = t
            .iter()
            .map(|t| 0.3 * (std::f64::consts::PI * t).sin())
            .collect();
        let set = RequirementSet::paper();
        let heave_only = RequirementSet {
            limits: vec![set.limits[2].clone()],
            ..set
        };
        let r = &heave_only
            .check(&t, |c| (c == "heave").then_some(h.as_slice()))
            .unwrap()[0];
        assert!(!r.pass);
        assert!((r.peak - 300.0).abs() < 0.1, "{}", r.peak);
        assert!((r.margin + 50.0).abs() < 0.1);
        // 10 s at 0.5 Hz: 10 crests (5 up, 5 down), each beyond the limit for
        // 2·acos(5/6)/π s.
        assert_eq!(r.exceedances.len(), 10);
        let each = 2.0 * (5.0f64 / 6.0).acos() / std::f64::consts::PI;
        for e in &r.exceedances {
            assert!(
                (e.duration_s - each).abs() <= 0.011,
                "{} vs {each}",
                e.duration_s
            );
        }
    }

    #[test]
    fn a_missing_channel_is_named() {
        let err = RequirementSet::paper().check(&[0.0], |_| None).unwrap_err();
        assert!(err.contains("'roll'"), "{err}");
    }
}
