//! Helpers shared by the integration-test modules.

use std::process::{Command, Output};

/// Runs the `seakeep` binary with `args` from the package root (where `filters/` and
/// `trials/` are) and returns what it did.
pub fn seakeep(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_seakeep"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

/// The built-in campaign (40 runs of `duration_s`, seed 7) generated into a fresh
/// scratch directory named after `name`, and its manifest read back.
pub fn synth_campaign(
    name: &str,
    duration_s: f64,
) -> (std::path::PathBuf, seakeep::ingest::Campaign) {
    let dir = std::env::temp_dir().join(format!("seakeep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    seakeep::synth::generate_campaign(&seakeep::synth::CampaignOptions {
        out_dir: dir.clone(),
        duration_s,
        ..Default::default()
    })
    .expect("the campaign is generated");
    let campaign = seakeep::ingest::Campaign::from_path(dir.join("campaign.toml"))
        .expect("its manifest reads back");
    (dir, campaign)
}

/// Every file under `dir`, by its path relative to `dir`, with its bytes.
pub fn all_files(dir: &std::path::Path) -> std::collections::BTreeMap<std::path::PathBuf, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

/// A fresh scratch folder named after `name` with `runs` synthetic runs of `duration`
/// seconds written by `seakeep synth` into its `camp/`; returns (scratch, manifest).
pub fn small_campaign(
    name: &str,
    runs: &str,
    duration: &str,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("seakeep-batch-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let camp = dir.join("camp");
    let o = seakeep(&[
        "synth",
        "--out",
        camp.to_str().unwrap(),
        "--runs",
        runs,
        "--duration",
        duration,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (dir, camp.join("campaign.toml"))
}
