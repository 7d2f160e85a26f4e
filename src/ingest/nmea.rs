//! NMEA 0183 text logs: GGA, RMC, VTG and HDT sentences (parsed by the `nmea` crate),
//! checksums verified here first so that a bad one is named by line; sentences of one fix
//! (same UTC time; VTG and HDT join the fix before them) make one record. Gives `lat`,
//! `lon` (deg), `sog` (knots), `cog` (deg, clockwise from true north), `yaw` (from HDT:
//! `-heading`, FLU), `alt` (m: GGA altitude above mean sea level plus the geoid
//! separation, i.e. the WGS 84 ellipsoidal height, when every GGA gives the separation;
//! else the MSL altitude, and the channel's `source` says which) and `gps_fix` (GGA
//! quality). NMEA 0183 has no vertical velocity, so `vel_u` never comes from here. Units
//! are applied by `load`.

use std::path::Path;

use chrono::{NaiveDate, Timelike};
use nmea::ParseResult;
use nmea::sentences::FixType;

use super::quality::{Finding, FindingKind, Findings, Severity};
use super::units::Unit;
use super::{Format, IngestError, RawChannel, RawSource, Records, RowLabel};

/// The checksum of a sentence: XOR of the bytes between `$` (or `!`) and `*`.
///
/// # Example
/// ```
/// use seakeep::ingest::nmea::checksum;
/// assert_eq!(checksum("GPVTG,360.0,T,348.7,M,000.0,N,000.0,K"), 0x43);
/// ```
pub fn checksum(body: &str) -> u8 {
    body.bytes().fold(0, |a, b| a ^ b)
}

/// Splits a line into (sentence from `$`, body, stated checksum).
///
/// # Errors
/// A message saying what is missing.
pub fn split_sentence(line: &str) -> Result<(&str, &str, u8), String> {
    let start = line.find(['$', '!']).ok_or("no `$` starts a sentence")?;
    let sentence = line[start..].trim_end();
    let star = sentence.rfind('*').ok_or("no `*` checksum")?;
    let hex = sentence
        .get(star + 1..star + 3)
        .ok_or("checksum shorter than two hex digits")?;
    let stated = u8::from_str_radix(hex, 16).map_err(|_| format!("checksum `{hex}` is not hex"))?;
    Ok((&sentence[..star + 3], &sentence[1..star], stated))
}

#[derive(Debug, Clone)]
struct Fix {
    tod_s: f64,
    date: Option<NaiveDate>,
    lat: f64,
    lon: f64,
    sog_kn: f64,
    cog_deg: f64,
    heading_deg: f64,
    quality: f64,
    /// GGA altitude above mean sea level, m.
    alt_msl_m: f64,
    /// GGA geoid separation (ellipsoid above geoid), m.
    geoid_sep_m: f64,
    line: u64,
}

impl Fix {
    fn new(tod_s: f64, line: u64) -> Fix {
        Fix {
            tod_s,
            date: None,
            lat: f64::NAN,
            lon: f64::NAN,
            sog_kn: f64::NAN,
            cog_deg: f64::NAN,
            heading_deg: f64::NAN,
            quality: f64::NAN,
            alt_msl_m: f64::NAN,
            geoid_sep_m: f64::NAN,
            line,
        }
    }
}

fn gga_code(f: FixType) -> f64 {
    match f {
        FixType::Invalid => 0.0,
        FixType::Gps => 1.0,
        FixType::DGps => 2.0,
        FixType::Pps => 3.0,
        FixType::Rtk => 4.0,
        FixType::FloatRtk => 5.0,
        FixType::Estimated => 6.0,
        FixType::Manual => 7.0,
        FixType::Simulation => 8.0,
    }
}

/// GGA fields 9 (altitude, m above mean sea level) and 11 (geoid separation, m), read
/// from the sentence's text so that the decimals written are the values kept (the parser
/// holds them as f32); NaN when empty or not a number.
fn gga_heights(body: &str) -> (f64, f64) {
    let fields: Vec<&str> = body.split(',').collect();
    let num = |i: usize| {
        fields
            .get(i)
            .and_then(|f| f.trim().parse::<f64>().ok())
            .filter(|v| v.is_finite())
            .unwrap_or(f64::NAN)
    };
    (num(9), num(11))
}

fn tod(t: chrono::NaiveTime) -> f64 {
    f64::from(t.num_seconds_from_midnight()) + f64::from(t.nanosecond()) * 1e-9
}

/// Line `n` (from 0) does not parse, for `why`: an error finding quoting `text`; the
/// line is dropped.
fn dropped(out: &mut Findings, path: &Path, n: u64, why: &str, text: &str) {
    out.error(FindingKind::ParseError, path)
        .row(n)
        .rows(1)
        .message(format!(
            "line {}: {why}: `{}`; dropped",
            n + 1,
            crate::text::quote(text, 120)
        ));
}

/// The `nmea` crate's error in a few words: its `ParsingError` displays the parser's
/// internal state (`Parsing Error: Error { input: ..., code: ... }`), so that one is said
/// plainly; the others' own messages are clear.
fn describe(e: &nmea::Error) -> String {
    match e {
        nmea::Error::ParsingError(_) => {
            "a field is malformed (not the number, time or letter the sentence type has there)"
                .into()
        }
        other => other.to_string(),
    }
}

/// Reads an NMEA log. Times are UTC: epoch seconds when a date is known (RMC, else the
/// trial's `date`), else seconds of the day (a warning says so); midnight rollovers add a day.
///
/// # Errors
/// [`IngestError::Io`] when the file cannot be read.
pub(crate) fn read(
    spec: &super::source::NmeaSource,
    trial_date: Option<&str>,
    out: &mut Findings,
) -> Result<RawSource, IngestError> {
    let path = spec.path.as_path();
    let bytes = std::fs::read(path).map_err(|error| IngestError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let mut log = Sentences::default();
    for (n, line) in text.lines().enumerate() {
        log.line(n as u64, line, path, out);
    }
    let Sentences {
        mut fixes,
        current,
        no_fix_lines,
        dated,
    } = log;
    fixes.extend(current);
    report_no_fix(&no_fix_lines, path, out);

    let trial_date = trial_date
        .and_then(|d| NaiveDate::parse_from_str(d.get(..10).unwrap_or(d), "%Y-%m-%d").ok());
    let first_date = fixes.iter().find_map(|f| f.date).or(trial_date);
    let t_s = fix_times(&fixes, first_date);
    for (mut finding, fix) in dated {
        finding.t_start_s = fix.and_then(|k| t_s.get(k)).copied();
        out.push(finding);
    }
    let time_source = if first_date.is_some() {
        "NMEA UTC time".to_string()
    } else {
        if !fixes.is_empty() {
            out.warning(FindingKind::TimeSource, path)
                .channel("t")
                .message(
                    "no date in the log (no RMC) and no trial date: \
                     times are seconds of the UTC day; set the trial's `date`",
                );
        }
        "NMEA UTC time of day".to_string()
    };
    let channels = fix_channels(&fixes, path, out);
    if channels.is_empty() {
        let what = if bytes.is_empty() {
            "the file is empty".to_string()
        } else {
            format!(
                "no GGA, RMC, VTG or HDT sentence gives a value in {} lines",
                text.lines().count()
            )
        };
        out.error(FindingKind::Missing, path).message(format!(
            "{what}: no GPS channel (lat, lon, sog, cog, yaw, alt, gps_fix) comes from this source"
        ));
    }
    Ok(RawSource {
        file: path.to_path_buf(),
        format: Format::Nmea,
        t_s,
        rows: Records::Listed(fixes.iter().map(|f| f.line).collect()),
        channels,
        time_source,
        row_label: RowLabel::Line,
        declared_rate_hz: None,
    })
}

/// The fixes of a log as its lines are taken, one by one.
#[derive(Default)]
struct Sentences {
    fixes: Vec<Fix>,
    /// The fix the sentences now read belong to.
    current: Option<Fix>,
    /// Lines of sentences that say there is no fix.
    no_fix_lines: Vec<u64>,
    /// Findings timed by the fix they fall in (its index in `fixes`), once the fixes' time
    /// base is known.
    dated: Vec<(Finding, Option<usize>)>,
}

impl Sentences {
    /// Takes line `n` (0-based): a sentence with a bad checksum or that does not parse is
    /// a finding and dropped; the others join the fix of their time.
    fn line(&mut self, n: u64, line: &str, path: &Path, out: &mut Findings) {
        if line.trim().is_empty() {
            return;
        }
        let (sentence, body, stated) = match split_sentence(line) {
            Ok(s) => s,
            Err(e) => return dropped(out, path, n, &crate::text::quote(&e, 120), line.trim()),
        };
        let computed = checksum(body);
        if computed != stated {
            self.bad_checksum(n, sentence, stated, computed, path);
            return;
        }
        match nmea::parse_str(sentence) {
            Ok(parsed) => self.sentence(parsed, body, n),
            Err(e) => dropped(out, path, n, &describe(&e), sentence),
        }
    }

    /// A checksum finding, timed once the fixes' time base is known (the fix in progress
    /// is the next one pushed): a time of day here would be off by the date's epoch.
    fn bad_checksum(&mut self, n: u64, sentence: &str, stated: u8, computed: u8, path: &Path) {
        let finding = Finding {
            severity: Severity::Error,
            kind: FindingKind::BadChecksum,
            file: path.to_path_buf(),
            channel: None,
            row: Some(n),
            rows: 1,
            t_start_s: None,
            duration_s: None,
            message: format!(
                "line {}: checksum *{stated:02X} but the sentence gives \
                 *{computed:02X}: `{}`; dropped",
                n + 1,
                crate::text::quote(sentence, 120)
            ),
        };
        let fix = self.current.as_ref().map(|_| self.fixes.len());
        self.dated.push((finding, fix));
    }

    /// A parsed sentence of line `n`: a GGA or RMC with a new time starts a fix; the
    /// sentence's fields fill the current fix.
    fn sentence(&mut self, parsed: ParseResult, body: &str, n: u64) {
        let time = match &parsed {
            ParseResult::GGA(g) => g.fix_time,
            ParseResult::RMC(r) => r.fix_time,
            _ => None,
        };
        if let Some(t) = time {
            let t = tod(t);
            if self.current.as_ref().is_none_or(|f| f.tod_s != t) {
                self.fixes.extend(self.current.take());
                self.current = Some(Fix::new(t, n));
            }
        }
        let fix = self.current.get_or_insert_with(|| Fix::new(f64::NAN, n));
        match parsed {
            ParseResult::GGA(g) => {
                let q = g.fix_type.map_or(0.0, gga_code);
                fix.quality = q;
                if q > 0.0 {
                    fix.lat = g.latitude.unwrap_or(f64::NAN);
                    fix.lon = g.longitude.unwrap_or(f64::NAN);
                    (fix.alt_msl_m, fix.geoid_sep_m) = gga_heights(body);
                } else {
                    self.no_fix_lines.push(n);
                }
            }
            ParseResult::RMC(r) => {
                let no_fix = !apply_rmc(fix, &r);
                self.no_fix_lines.extend(no_fix.then_some(n));
            }
            ParseResult::VTG(v) => {
                if let Some(s) = v.speed_over_ground {
                    fix.sog_kn = f64::from(s);
                }
                if let Some(c) = v.true_course {
                    fix.cog_deg = f64::from(c);
                }
            }
            ParseResult::HDT(h) => {
                fix.heading_deg = h.heading.map_or(f64::NAN, f64::from);
            }
            _ => {}
        }
    }
}

/// Fills `fix` from an RMC: its date, and unless the RMC says there is no fix, position
/// (where no GGA gave it), speed, course and a quality. Returns whether it has a fix.
fn apply_rmc(fix: &mut Fix, r: &nmea::sentences::RmcData) -> bool {
    use nmea::sentences::rmc::RmcStatusOfFix;
    fix.date = fix.date.or(r.fix_date);
    if r.status_of_fix == RmcStatusOfFix::Invalid {
        return false;
    }
    if fix.lat.is_nan() {
        fix.lat = r.lat.unwrap_or(f64::NAN);
        fix.lon = r.lon.unwrap_or(f64::NAN);
    }
    fix.sog_kn = r.speed_over_ground.map_or(fix.sog_kn, f64::from);
    fix.cog_deg = r.true_course.map_or(fix.cog_deg, f64::from);
    if fix.quality.is_nan() {
        fix.quality = if r.status_of_fix == RmcStatusOfFix::Differential {
            2.0
        } else {
            1.0
        };
    }
    true
}

/// One warning per run of sentences without a fix.
fn report_no_fix(no_fix_lines: &[u64], path: &Path, out: &mut Findings) {
    for (s, last, count) in line_runs(no_fix_lines) {
        out.warning(FindingKind::NoFix, path)
            .channel("lat")
            .row(s)
            .rows(count)
            .message(format!(
                "{count} sentences without a valid fix on lines {}..={}; their position is NaN",
                s + 1,
                last + 1
            ));
    }
}

/// The fixes' times: epoch seconds from the date of the day (the first date in the log,
/// or `first_date`), seconds of the day without one; a time of day that goes back by more
/// than half a day without a new date has passed midnight.
fn fix_times(fixes: &[Fix], first_date: Option<NaiveDate>) -> Vec<f64> {
    let mut t_s = Vec::with_capacity(fixes.len());
    let mut date = first_date;
    let mut day_offset = 0.0;
    let mut prev_tod = f64::NEG_INFINITY;
    for f in fixes {
        if let Some(d) = f.date
            && Some(d) != date
        {
            date = Some(d);
            day_offset = 0.0;
        } else if f.tod_s < prev_tod - 43_200.0 {
            // Time of day went back by more than half a day without a new date: midnight.
            day_offset += 86_400.0;
        }
        if f.tod_s.is_finite() {
            prev_tod = f.tod_s;
        }
        let midnight = date
            .and_then(|d| d.and_hms_opt(0, 0, 0))
            .map_or(0.0, |d| d.and_utc().timestamp() as f64);
        t_s.push(midnight + day_offset + f.tod_s);
    }
    t_s
}

/// The channels the fixes give (those with a finite value), `alt` on one datum for the
/// whole file (a `datum` warning when some GGA lack the geoid separation).
fn fix_channels(fixes: &[Fix], path: &Path, out: &mut Findings) -> Vec<RawChannel> {
    let col = |get: fn(&Fix) -> f64| -> Vec<f64> { fixes.iter().map(get).collect() };
    let mut channels = Vec::new();
    let mut push = |name: &str, source: &str, unit: Unit, flu: bool, values: Vec<f64>| {
        if values.iter().any(|v| v.is_finite()) {
            channels.push(RawChannel {
                name: name.into(),
                source: source.into(),
                unit,
                flu,
                values,
                parse_failed: Vec::new(),
            });
        }
    };
    push("lat", "GGA/RMC latitude", Unit::Deg, false, col(|f| f.lat));
    push("lon", "GGA/RMC longitude", Unit::Deg, false, col(|f| f.lon));
    let sog = col(|f| f.sog_kn);
    push("sog", "RMC/VTG speed over ground", Unit::Knot, false, sog);
    let cog = col(|f| f.cog_deg);
    push("cog", "RMC/VTG true course", Unit::Deg, false, cog);
    // HDT heading is clockwise from north (a NED yaw); FLU yaw is its negative.
    let yaw = col(|f| {
        if f.heading_deg.is_finite() {
            -(f.heading_deg + 180.0).rem_euclid(360.0) + 180.0
        } else {
            f64::NAN
        }
    });
    push("yaw", "HDT heading (negated)", Unit::Deg, true, yaw);
    let (source, alt) = alt_channel(fixes, path, out);
    push("alt", source, Unit::Metre, false, alt);
    let quality = col(|f| f.quality);
    push("gps_fix", "GGA fix quality", Unit::One, false, quality);
    channels
}

/// The `alt` channel's source and values: the ellipsoidal height when every GGA with an
/// altitude gives the geoid separation, else the altitude above mean sea level for all.
fn alt_channel(fixes: &[Fix], path: &Path, out: &mut Findings) -> (&'static str, Vec<f64>) {
    let with_alt = fixes.iter().filter(|f| f.alt_msl_m.is_finite());
    let (n_alt, n_sep) = with_alt.fold((0u64, 0u64), |(a, s), f| {
        (a + 1, s + u64::from(f.geoid_sep_m.is_finite()))
    });
    if n_sep > 0 && n_sep < n_alt {
        let missing = n_alt - n_sep;
        out.warning(FindingKind::Datum, path)
            .channel("alt")
            .rows(missing)
            .message(format!(
                "{missing} of {n_alt} GGA sentences give no geoid separation: `alt` is the \
                 altitude above mean sea level for all, not the ellipsoidal height"
            ));
    }
    if n_alt > 0 && n_sep == n_alt {
        (
            "GGA altitude + geoid separation (ellipsoidal height, WGS 84)",
            fixes.iter().map(|f| f.alt_msl_m + f.geoid_sep_m).collect(),
        )
    } else {
        (
            "GGA altitude (above mean sea level: no geoid separation)",
            fixes.iter().map(|f| f.alt_msl_m).collect(),
        )
    }
}

/// Runs of nearby lines as (first, last, count).
fn line_runs(lines: &[u64]) -> Vec<(u64, u64, u64)> {
    let mut runs: Vec<(u64, u64, u64)> = Vec::new();
    for &l in lines {
        match runs.last_mut() {
            // Sentences of one fix are a few lines apart; a run continues within 8 lines.
            Some((_, last, count)) if l <= *last + 8 => {
                *last = l;
                *count += 1;
            }
            _ => runs.push((l, l, 1)),
        }
    }
    runs
}

/// Whether a file looks like NMEA (its first non-empty line holds a `$` sentence).
pub fn sniff(path: &Path) -> bool {
    std::fs::read(path)
        .ok()
        .map(|b| {
            let head = String::from_utf8_lossy(&b[..b.len().min(4096)]).into_owned();
            head.lines()
                .find(|l| !l.trim().is_empty())
                .is_some_and(|l| l.contains("$G") || l.contains("$H") || l.contains("$I"))
        })
        .unwrap_or(false)
}
