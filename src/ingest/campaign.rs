//! Campaign manifests (`trials/FORMAT.md`): many trials with shared `[defaults]`, merged
//! under each run, and what a generated run is expected to show. The trial schema and its
//! validation are `trial`'s.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::IngestError;
use super::trial::{TrialSpec, base_dir, read_table, resolve_source_paths, spec_error};

/// Deep-merges `defaults` under `table`: `table`'s values win, tables merge key by key,
/// arrays and scalars are replaced whole.
fn merge_under(table: &mut toml::Table, defaults: &toml::Table) {
    for (key, default) in defaults {
        match (table.get_mut(key), default) {
            (Some(toml::Value::Table(own)), toml::Value::Table(def)) => merge_under(own, def),
            (Some(_), _) => {}
            (None, _) => {
                table.insert(key.clone(), default.clone());
            }
        }
    }
}

/// What a generated run is expected to show (written by `seakeep synth`, read by tests).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunExpect {
    /// Requirement channels the truth exceeds: heave | roll | pitch.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub exceeds: Vec<String>,
    /// Injected faults: dropout | saturation | spike | stuck_gps | ...
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<String>,
    /// Truth file, resolved against the manifest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<PathBuf>,
}

/// One run of a campaign: its trial (defaults merged, paths resolved) and expectations.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The trial.
    pub spec: TrialSpec,
    /// `[run.expect]`, when present.
    pub expect: Option<RunExpect>,
}

/// A campaign manifest: many trials with shared defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct Campaign {
    /// The manifest file.
    pub file: PathBuf,
    /// `[campaign]` header.
    pub header: CampaignHeader,
    /// The runs, in manifest order.
    pub runs: Vec<Run>,
}

/// The `[campaign]` table.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignHeader {
    /// Name of the campaign.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Seed of a generated campaign.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Platform file for the dynamics stage (resolved against the manifest).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platform: Option<PathBuf>,
    /// Requirement set name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub requirements: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestFile {
    #[serde(default)]
    campaign: CampaignHeader,
    #[serde(default)]
    defaults: toml::Table,
    #[serde(default)]
    run: Vec<RunEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RunEntry {
    trial: Option<PathBuf>,
    inline: Option<toml::Table>,
    expect: Option<RunExpect>,
}

impl Campaign {
    /// Reads a manifest and every trial it lists: `[defaults]` is merged under each run
    /// (the run's own value wins, tables merge key by key), paths are resolved against the
    /// file that wrote them (a trial file's against it; inline runs' and defaults' against
    /// the manifest), and every trial is validated.
    ///
    /// # Errors
    /// As [`TrialSpec::from_path`], naming the manifest or trial file; a run with neither
    /// or both of `trial` and `inline`, or a duplicated id, is an [`IngestError::Spec`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<Campaign, IngestError> {
        let path = path.as_ref();
        let dir = base_dir(path);
        let table = read_table(path)?;
        let manifest: ManifestFile =
            toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| IngestError::Toml {
                    path: path.to_path_buf(),
                    message: crate::error::toml_message(&e, None),
                })?;
        let mut defaults = manifest.defaults;
        resolve_source_paths(&mut defaults, &dir);
        let mut header = manifest.campaign;
        header.platform = header.platform.map(|p| dir.join(p));
        let mut runs = Vec::with_capacity(manifest.run.len());
        let mut seen = std::collections::BTreeSet::new();
        for (i, entry) in manifest.run.into_iter().enumerate() {
            let (mut table, file) = match (entry.trial, entry.inline) {
                (Some(trial), None) => {
                    let file = dir.join(trial);
                    let mut t = read_table(&file)?;
                    resolve_source_paths(&mut t, &base_dir(&file));
                    (t, file)
                }
                (None, Some(mut t)) => {
                    resolve_source_paths(&mut t, &dir);
                    (t, path.to_path_buf())
                }
                _ => {
                    return Err(spec_error(
                        path,
                        &format!("run[{i}]"),
                        "(run)",
                        "needs exactly one of `trial` and `inline`",
                        "trial = \"run-01/trial.toml\" or [run.inline]",
                    ));
                }
            };
            merge_under(&mut table, &defaults);
            let spec = TrialSpec::from_table(table, &file)?;
            if !seen.insert(spec.id.clone()) {
                return Err(spec_error(
                    path,
                    &format!("run[{i}].id"),
                    &spec.id,
                    "duplicated id",
                    "ids are unique in a campaign",
                ));
            }
            let expect = entry.expect.map(|mut e| {
                e.truth = e.truth.map(|t| dir.join(t));
                e
            });
            runs.push(Run { spec, expect });
        }
        if runs.is_empty() {
            return Err(spec_error(
                path,
                "run",
                "[]",
                "a campaign without runs",
                "add [[run]] tables (trial = \"run-01/trial.toml\" or [run.inline])",
            ));
        }
        Ok(Campaign {
            file: path.to_path_buf(),
            header,
            runs,
        })
    }
}
