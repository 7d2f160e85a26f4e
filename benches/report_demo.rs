//! Demo of the report layer: renders one figure of each kind (PNG and SVG), a PDF and
//! an HTML page into `target/report-demo/` (or the directory in `SEAKEEP_DEMO_DIR`), and
//! prints the paths. Run with `cargo bench --bench report_demo`.

#[path = "../tests/report_common/mod.rs"]
mod common;

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::var_os("SEAKEEP_DEMO_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/report-demo"));
    for path in common::write_demo(&dir)? {
        println!("{}", path.display());
    }
    Ok(())
}
