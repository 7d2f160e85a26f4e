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

/// [`seakeep`], which must succeed (its stderr is the message otherwise).
pub fn seakeep_ok(args: &[&str]) -> Output {
    let out = seakeep(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A failing run: exit code 2, one line on stderr naming `needle`, no panic.
pub fn assert_fails(args: &[&str], needle: &str) {
    let out = seakeep(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: '{err}' lacks '{needle}'");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: one line expected: {err}"
    );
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

/// `tests/fixtures/ingest/NAME`: a fixture file the ingest tests name in trial files.
pub fn ingest_fixture(name: &str) -> String {
    format!(
        "{}/tests/fixtures/ingest/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The scratch folder `seakeep-GROUP-PID-NAME` under the temp dir, created.
pub fn scratch(group: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("seakeep-{group}-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `id = "NAME"` then `body`, written as `trial.toml` in `dir` and read back.
pub fn trial_at(dir: &std::path::Path, name: &str, body: &str) -> seakeep::ingest::TrialSpec {
    let p = dir.join("trial.toml");
    std::fs::write(&p, format!("id = \"{name}\"\n{body}")).unwrap();
    seakeep::ingest::TrialSpec::from_path(&p).unwrap()
}

/// [`trial_at`] in the scratch folder of `group` and `name`.
pub fn trial_in(group: &str, name: &str, body: &str) -> seakeep::ingest::TrialSpec {
    trial_at(&scratch(group, name), name, body)
}

/// The `[[source]]` of `tests/fixtures/ingest/imu_frd.csv` (`;`, FRD, ms times) with
/// `keys` among its keys and every channel mapped, yaw included.
pub fn frd_imu_source(keys: &str) -> String {
    format!(
        "[[source]]\npath = \"{}\"\nformat = \"csv\"\ndelimiter = \";\"\nframe = \"FRD\"\ntime = {{ column = \"time_ms\", unit = \"ms\" }}\n{keys}{}yaw = {{ column = \"yaw_deg\", unit = \"deg\" }}\n",
        ingest_fixture("imu_frd.csv"),
        crate::fuzz_harness::FRD_IMU_CHANNELS,
    )
}
