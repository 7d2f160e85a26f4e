//! The fonts every report uses, embedded in the binary so that a machine without any
//! installed font still renders text: DejaVu Sans regular and bold (the `dejavu` crate;
//! licence in `src/report/DEJAVU-LICENSE.txt`). The same bytes go to plotters (PNG),
//! usvg (SVG to PDF) and krilla (PDF text), so every output has the same letters.

use std::sync::{Arc, Once, OnceLock};

/// The family name figures ask for; plotters, usvg and the SVG files all use it.
pub const FAMILY: &str = "sans-serif";

/// The DejaVu font licence (Bitstream Vera terms), to ship beside any redistribution.
pub const DEJAVU_LICENSE: &str = include_str!("DEJAVU-LICENSE.txt");

/// DejaVu Sans regular, TrueType bytes.
pub fn regular() -> &'static [u8] {
    dejavu::sans::regular()
}

/// DejaVu Sans bold, TrueType bytes.
pub fn bold() -> &'static [u8] {
    dejavu::sans::bold()
}

/// Registers the embedded fonts with plotters under [`FAMILY`]; idempotent and cheap.
pub(crate) fn register_plotters() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        use plotters::style::FontStyle;
        // Both fonts are valid TrueType shipped with the crate: failure is a build defect.
        plotters::style::register_font(FAMILY, FontStyle::Normal, regular())
            .unwrap_or_else(|_| unreachable!("embedded DejaVu Sans is valid"));
        plotters::style::register_font(FAMILY, FontStyle::Bold, bold())
            .unwrap_or_else(|_| unreachable!("embedded DejaVu Sans Bold is valid"));
    });
}

/// A font database holding only the embedded fonts, with every generic family mapped
/// to DejaVu Sans, for usvg to lay out SVG text without system fonts.
pub(crate) fn usvg_fontdb() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(regular().to_vec());
        db.load_font_data(bold().to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        db.set_serif_family("DejaVu Sans");
        db.set_monospace_family("DejaVu Sans");
        Arc::new(db)
    })
    .clone()
}

/// Advance-width metrics of the embedded fonts, for line breaking and table layout.
pub(crate) struct Metrics {
    regular: ttf_parser::Face<'static>,
    bold: ttf_parser::Face<'static>,
}

impl Metrics {
    /// The shared metrics of both embedded fonts.
    pub(crate) fn get() -> &'static Metrics {
        static M: OnceLock<Metrics> = OnceLock::new();
        M.get_or_init(|| Metrics {
            regular: ttf_parser::Face::parse(regular(), 0)
                .unwrap_or_else(|_| unreachable!("embedded DejaVu Sans parses")),
            bold: ttf_parser::Face::parse(bold(), 0)
                .unwrap_or_else(|_| unreachable!("embedded DejaVu Sans Bold parses")),
        })
    }

    /// The regular face's ascent-to-descent height in em (1.164 for DejaVu Sans): what
    /// ab_glyph, and so plotters' raster text, takes as the font size.
    pub(crate) fn height_em(&self) -> f64 {
        let f = &self.regular;
        f64::from(f.ascender() - f.descender()) / f64::from(f.units_per_em())
    }

    /// Width of `text` in points at `size_pt` (kerning ignored: under 1 % for DejaVu).
    pub(crate) fn width_pt(&self, text: &str, size_pt: f32, bold: bool) -> f32 {
        let face = if bold { &self.bold } else { &self.regular };
        let upem = f32::from(face.units_per_em());
        let units: u32 = text
            .chars()
            .map(|c| {
                face.glyph_index(c)
                    .and_then(|g| face.glyph_hor_advance(g))
                    .map_or(upem as u32 / 2, u32::from)
            })
            .sum();
        units as f32 / upem * size_pt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn width_scales_with_size_and_matches_the_font_table() {
        let m = Metrics::get();
        // DejaVu Sans: 'M' advance 1767 units, upem 2048 (from the font's hmtx table).
        let w = m.width_pt("M", 10.0, false);
        assert!((w - 10.0 * 1767.0 / 2048.0).abs() < 1e-4, "{w}");
        assert!((m.width_pt("MM", 20.0, false) - 4.0 * w).abs() < 1e-3);
        assert!(m.width_pt("M", 10.0, true) > w);
        // hhea ascender 1901, descender -483 (read from the font file independently).
        assert!((m.height_em() - 2384.0 / 2048.0).abs() < 1e-12);
    }
}
