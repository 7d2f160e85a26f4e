//! Files of the washout command: the optional surge/sway columns of a trajectory CSV and
//! the cue CSV (simulator motion, tilt, and boat versus simulator cues per sample).
//! Reading the trajectory itself is the platform layer's.

use std::path::Path;

use super::WashoutError;
use super::analysis::Outcome;
use crate::platform::Trajectory;

const SURGE_SWAY: [&str; 2] = ["surge_mps2", "sway_mps2"];

/// The optional `surge_mps2, sway_mps2` columns of a trajectory CSV (body-axis
/// acceleration at the reference point), one per row of `trajectory`; `None` when the file
/// has neither column.
///
/// # Errors
/// [`WashoutError::SpecParse`] naming the file, line and column for an unreadable file,
/// only one of the two columns, or a value that is not a finite number.
pub fn read_surge_sway_csv(
    path: &Path,
    trajectory: &Trajectory,
) -> Result<Option<Vec<[f64; 2]>>, WashoutError> {
    let err = |message: String| WashoutError::SpecParse {
        path: path.to_path_buf(),
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| err(format!("cannot read trajectory: {e}")))?;
    let headers = reader.headers().map_err(|e| err(e.to_string()))?.clone();
    let idx = SURGE_SWAY.map(|c| headers.iter().position(|h| h == c));
    let [Some(ix), Some(iy)] = idx else {
        if let Some(k) = idx.iter().position(Option::is_some) {
            return Err(err(format!(
                "column `{}` without `{}`: give both surge_mps2 and sway_mps2, or neither",
                SURGE_SWAY[k],
                SURGE_SWAY[1 - k]
            )));
        }
        return Ok(None);
    };
    let mut out = Vec::with_capacity(trajectory.rows.len());
    for record in reader.records() {
        let record = record.map_err(|e| err(e.to_string()))?;
        let line = record.position().map_or(0, |p| p.line());
        let value = |i: usize, column: &str| {
            let text = record.get(i).unwrap_or("");
            match text.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(err(format!(
                    "line {line}, column `{column}`: `{}` is not a finite number",
                    crate::text::quote(text, 40)
                ))),
            }
        };
        out.push([value(ix, SURGE_SWAY[0])?, value(iy, SURGE_SWAY[1])?]);
    }
    Ok(Some(out))
}

/// The cue columns after the simulator's pose: boat and simulator specific force and
/// angular rate at the head, in the order of [`cue_row`].
pub const CUE_COLUMNS: [&str; 12] = [
    "boat_fx_mps2",
    "boat_fy_mps2",
    "boat_fz_mps2",
    "sim_fx_mps2",
    "sim_fy_mps2",
    "sim_fz_mps2",
    "boat_wx_radps",
    "boat_wy_radps",
    "boat_wz_radps",
    "sim_wx_radps",
    "sim_wy_radps",
    "sim_wz_radps",
];

/// Sample `i` of `outcome`'s cues, in [`CUE_COLUMNS`] order.
pub fn cue_row(outcome: &Outcome, i: usize) -> impl Iterator<Item = f64> {
    let (b, s) = (&outcome.boat_cues, &outcome.sim_cues);
    b.specific_force_mps2[i]
        .into_iter()
        .chain(s.specific_force_mps2[i])
        .chain(b.angular_rate_radps[i])
        .chain(s.angular_rate_radps[i])
}

/// Writes the cue CSV: `t_s`, the simulator's `heave_m, roll_rad, pitch_rad`, then boat
/// and simulator specific force (`boat_fx_mps2 … sim_fz_mps2`) and angular rate
/// (`boat_wx_radps … sim_wz_radps`) at the head.
///
/// # Errors
/// [`WashoutError::Io`] naming the file.
pub fn write_cues_csv(
    path: &Path,
    outcome: &Outcome,
    valid: Option<&[bool]>,
) -> Result<(), WashoutError> {
    let io = |e: std::io::Error| WashoutError::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let mut w = csv::Writer::from_path(path).map_err(|e| io(e.into()))?;
    let mut header = vec!["t_s", "heave_m", "roll_rad", "pitch_rad"];
    header.extend(CUE_COLUMNS);
    header.push("valid");
    w.write_record(&header).map_err(|e| io(e.into()))?;
    let mut fields = Vec::with_capacity(header.len());
    for (i, r) in outcome.sim.rows.iter().enumerate() {
        fields.clear();
        fields.extend([r.t_s, r.heave_m, r.roll_rad, r.pitch_rad]);
        fields.extend(cue_row(outcome, i));
        crate::table::write_f64_fields(&mut w, fields.iter().copied(), false)
            .map_err(|e| io(e.into()))?;
        let ok = valid.is_none_or(|v| v.get(i).copied().unwrap_or(true));
        w.write_field(if ok { "1" } else { "0" })
            .map_err(|e| io(e.into()))?;
        w.write_record(None::<&[u8]>).map_err(|e| io(e.into()))?;
    }
    w.flush().map_err(io)
}
