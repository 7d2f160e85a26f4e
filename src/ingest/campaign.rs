//! Campaign manifests (`trials/FORMAT.md`): many trials with shared `[defaults]`, merged
//! under each run, and what a generated run is expected to show. The trial schema and its
//! validation are `trial`'s.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::IngestError;
use super::trial::{
    TrialSpec, base_dir, is_valid_id, read_table, resolve_source_paths, spec_error,
};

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
    /// Its place in the manifest, 0-based (shards split by it).
    pub index: usize,
    /// The trial.
    pub spec: TrialSpec,
    /// `[run.expect]`, when present.
    pub expect: Option<RunExpect>,
}

/// A run whose trial file cannot be read or is invalid: the campaign goes on without it,
/// and the batch reports it as failed (exit 3).
#[derive(Debug, Clone, PartialEq)]
pub struct UnreadableRun {
    /// Its place in the manifest, 0-based.
    pub index: usize,
    /// A name for it: the trial's own id when it has a valid one, else its folder's name,
    /// else `run-N` (1-based), unique in the campaign.
    pub id: String,
    /// Why it cannot be run, one line naming the file.
    pub error: String,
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
    /// The runs, in manifest order, without the unreadable ones.
    pub runs: Vec<Run>,
    /// The runs whose trial could not be read, in manifest order.
    pub unreadable: Vec<UnreadableRun>,
}

/// Either a readable run or one that is not, in manifest order.
#[derive(Debug, Clone, Copy)]
pub enum CampaignEntry<'a> {
    /// A run to process.
    Run(&'a Run),
    /// A run that cannot be.
    Unreadable(&'a UnreadableRun),
}

impl CampaignEntry<'_> {
    /// The run's id.
    pub fn id(&self) -> &str {
        match self {
            CampaignEntry::Run(r) => &r.spec.id,
            CampaignEntry::Unreadable(u) => &u.id,
        }
    }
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

impl ManifestFile {
    fn read(path: &Path) -> Result<ManifestFile, IngestError> {
        let table = read_table(path)?;
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| IngestError::Toml {
                path: path.to_path_buf(),
                message: crate::toml_error::one_line(&e, None),
            })
    }
}

/// A run's raw trial table, or why it cannot be read, and the file it comes from.
type TrialTable = (Result<toml::Table, IngestError>, PathBuf);

impl RunEntry {
    /// The run's raw trial table (an unreadable trial file is the run's error, not the
    /// campaign's) and the file that names its paths, which are resolved against it.
    ///
    /// # Errors
    /// [`IngestError::Spec`] for a run with neither or both of `trial` and `inline`.
    fn trial_table(
        &mut self,
        i: usize,
        manifest: &Path,
        dir: &Path,
    ) -> Result<TrialTable, IngestError> {
        match (self.trial.take(), self.inline.take()) {
            (Some(trial), None) => {
                let file = dir.join(trial);
                let t = read_table(&file).map(|mut t| {
                    resolve_source_paths(&mut t, &base_dir(&file));
                    t
                });
                Ok((t, file))
            }
            (None, Some(mut t)) => {
                resolve_source_paths(&mut t, dir);
                Ok((Ok(t), manifest.to_path_buf()))
            }
            _ => Err(spec_error(
                manifest,
                &format!("run[{i}]"),
                "(run)",
                "needs exactly one of `trial` and `inline`",
                "trial = \"run-01/trial.toml\" or [run.inline]",
            )),
        }
    }
}

impl Campaign {
    /// Reads a manifest and every trial it lists: `[defaults]` is merged under each run
    /// (the run's own value wins, tables merge key by key), paths are resolved against the
    /// file that wrote them (a trial file's against it; inline runs' and defaults' against
    /// the manifest), and every trial is validated.
    ///
    /// A run whose trial file cannot be read or is invalid is kept aside in
    /// [`Campaign::unreadable`] with its error; the others are run.
    ///
    /// # Errors
    /// The manifest itself cannot be read or parsed; a run with neither or both of
    /// `trial` and `inline`, a duplicated id, or a campaign without a single run is an
    /// [`IngestError::Spec`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<Campaign, IngestError> {
        let path = path.as_ref();
        let dir = base_dir(path);
        let manifest = ManifestFile::read(path)?;
        let mut defaults = manifest.defaults;
        resolve_source_paths(&mut defaults, &dir);
        let mut header = manifest.campaign;
        header.platform = header.platform.map(|p| dir.join(p));
        let mut runs = Vec::with_capacity(manifest.run.len());
        let mut unreadable = Vec::new();
        let mut seen = std::collections::BTreeSet::new();
        for (i, mut entry) in manifest.run.into_iter().enumerate() {
            let expect = entry.expect.take().map(|mut e| {
                e.truth = e.truth.map(|t| dir.join(t));
                e
            });
            let (table, file) = entry.trial_table(i, path, &dir)?;
            let own_id = table
                .as_ref()
                .ok()
                .and_then(|t| t.get("id"))
                .and_then(|v| v.as_str())
                .map(str::to_string);
            let spec = table.and_then(|mut table| {
                merge_under(&mut table, &defaults);
                TrialSpec::from_table(table, &file)
            });
            let spec = match spec {
                Ok(spec) => spec,
                Err(e) => {
                    let id = unreadable_id(own_id, &file, i, &seen);
                    seen.insert(id.clone());
                    unreadable.push(UnreadableRun {
                        index: i,
                        id,
                        error: e.to_string(),
                        expect,
                    });
                    continue;
                }
            };
            if !seen.insert(spec.id.clone()) {
                return Err(spec_error(
                    path,
                    &format!("run[{i}].id"),
                    &spec.id,
                    "duplicated id",
                    "ids are unique in a campaign",
                ));
            }
            runs.push(Run {
                index: i,
                spec,
                expect,
            });
        }
        if runs.is_empty() && unreadable.is_empty() {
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
            unreadable,
        })
    }

    /// Every run, readable or not, in manifest order.
    pub fn entries(&self) -> Vec<CampaignEntry<'_>> {
        let mut out = Vec::with_capacity(self.runs.len() + self.unreadable.len());
        out.extend(self.runs.iter().map(CampaignEntry::Run));
        out.extend(self.unreadable.iter().map(CampaignEntry::Unreadable));
        out.sort_by_key(|e| match e {
            CampaignEntry::Run(r) => r.index,
            CampaignEntry::Unreadable(u) => u.index,
        });
        out
    }
}

/// The name of an unreadable run: its own id, else its trial folder's name, else `run-N`,
/// the first of them valid and not yet taken.
fn unreadable_id(
    own: Option<String>,
    file: &Path,
    index: usize,
    seen: &std::collections::BTreeSet<String>,
) -> String {
    let folder = file
        .parent()
        .and_then(|d| d.file_name())
        .and_then(|n| n.to_str())
        .map(str::to_string);
    [own, folder]
        .into_iter()
        .flatten()
        .find(|id| is_valid_id(id) && !seen.contains(id))
        .unwrap_or_else(|| format!("run-{}", index + 1))
}
