//! Files of the washout command: the optional surge/sway columns of a trajectory CSV and
//! the cue CSV (simulator motion, tilt, and boat versus simulator cues per sample).
//! Reading the trajectory itself is the platform layer's.

use std::path::Path;

use super::WashoutError;
use super::analysis::Outcome;
use crate::platform::Trajectory;
use crate::table::{NumericReader, NumericWriter, TableError};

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
    let err = |e: TableError| WashoutError::SpecParse {
        path: path.to_path_buf(),
        message: match e {
            TableError::Io { source, .. } => format!("cannot read trajectory: {source}"),
            TableError::Header { message, .. } | TableError::Record { message, .. } => message,
            TableError::NotFinite {
                line, column, text, ..
            }
            | TableError::NotANumber {
                line, column, text, ..
            } => format!(
                "line {line}, column `{column}`: `{}` is not a finite number",
                crate::text::quote(&text, 40)
            ),
            other => other.to_string(),
        },
    };
    let mut reader = NumericReader::open(path).map_err(err)?;
    let idx = SURGE_SWAY.map(|c| reader.column(c));
    let [Some(ix), Some(iy)] = idx else {
        if let Some(k) = idx.iter().position(Option::is_some) {
            return Err(WashoutError::SpecParse {
                path: path.to_path_buf(),
                message: format!(
                    "column `{}` without `{}`: give both surge_mps2 and sway_mps2, or neither",
                    SURGE_SWAY[k],
                    SURGE_SWAY[1 - k]
                ),
            });
        }
        return Ok(None);
    };
    let mut out = Vec::with_capacity(trajectory.rows.len());
    while let Some(row) = reader.next_row().map_err(err)? {
        out.push([row.finite(ix).map_err(err)?, row.finite(iy).map_err(err)?]);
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
    let io = |e: TableError| match e {
        TableError::Io { path, source } => WashoutError::Io { path, source },
        other => WashoutError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(other.to_string()),
        },
    };
    let mut w = NumericWriter::create(path).map_err(io)?;
    let mut header = vec!["t_s", "heave_m", "roll_rad", "pitch_rad"];
    header.extend(CUE_COLUMNS);
    header.push("valid");
    w.header(&header).map_err(io)?;
    let mut fields = Vec::with_capacity(header.len());
    for (i, r) in outcome.sim.rows.iter().enumerate() {
        fields.clear();
        fields.extend([r.t_s, r.heave_m, r.roll_rad, r.pitch_rad]);
        fields.extend(cue_row(outcome, i));
        w.numbers(fields.iter().copied()).map_err(io)?;
        let ok = valid.is_none_or(|v| v.get(i).copied().unwrap_or(true));
        w.text(if ok { "1" } else { "0" }).map_err(io)?;
        w.end_row().map_err(io)?;
    }
    w.finish().map_err(io)
}
