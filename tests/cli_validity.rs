//! Short records and the shipped examples: the automatic band falls back to the paper's
//! 0.5-5 Hz with a warning on stderr and in the summary, and both examples give a heave.

use super::common::seakeep;

#[test]
fn both_shipped_examples_process_with_the_paper_band_and_a_nonzero_heave() {
    for trial in ["trials/example-csv-nmea.toml", "trials/example-mcap.toml"] {
        let out = std::env::temp_dir().join(format!(
            "seakeep-example-{}-{}",
            std::process::id(),
            trial.len()
        ));
        let o = seakeep(&[
            "process",
            trial,
            "--out",
            out.to_str().unwrap(),
            "--series",
            "csv",
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{trial}: {stderr}");
        assert!(
            stderr.contains("too short for the automatic band")
                && stderr.contains("the paper's 0.5-5 Hz band is used"),
            "{trial}: {stderr}"
        );
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["schema"], "seakeep.run-summary/3");
        assert_eq!(
            s["methods"]["motion"]["band_hz"],
            serde_json::json!([0.5, 5.0])
        );
        assert!(
            s["methods"]["motion"]["band_fallback"]
                .as_str()
                .unwrap()
                .contains("10.0 s")
        );
        let heave = s["checks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["channel"] == "heave")
            .unwrap();
        // The 10-s examples' heave with --band 0.5,5 was 18.7 mm; the automatic band gave 0.
        let peak = heave["peak"].as_f64().unwrap();
        assert!(peak > 10.0 && peak < 30.0, "{trial}: heave peak {peak} mm");
        assert!(heave["status"].is_string());
        let motion = std::fs::read_to_string(out.join("motion.csv")).unwrap();
        assert!(motion.lines().next().unwrap().ends_with(",valid"));
        let _ = std::fs::remove_dir_all(&out);
    }
}
