//! A multi-page A4 PDF of a [`Document`]: title, headings (also as PDF bookmarks),
//! paragraphs, verdict banners, tables split across pages with their header repeated,
//! vector figures (the figures' SVG drawn through krilla-svg, text kept as text), page
//! numbers, and in-document links from table cells to headings. Layout is
//! [`layout`]'s job; this file draws it with krilla.
//!
//! ```
//! use seakeep::report::{DocTable, Document, Tone, pdf};
//! let mut doc = Document::new("Campaign");
//! doc.verdict(Tone::Pass, "PASS").paragraph("All runs within limits.");
//! let mut t = DocTable::new("Runs", &["run", "peak roll [°]"]);
//! t.row(["r01", "7.5"]);
//! doc.table(t);
//! let out = pdf::render(&doc).unwrap();
//! assert_eq!(out.pages, 1);
//! assert!(out.bytes.starts_with(b"%PDF-"));
//! ```

mod layout;
mod table;

use std::path::Path;

use krilla::color::rgb;
use krilla::destination::XyzDestination;
use krilla::geom::{PathBuilder, Point, Rect, Size};
use krilla::metadata::Metadata;
use krilla::num::NormalizedF32;
use krilla::outline::{Outline, OutlineNode};
use krilla::page::PageSettings;
use krilla::paint::{Fill, FillRule};
use krilla::surface::Surface;
use krilla::text::{Font, TextDirection};
use krilla::{Document as PdfDoc, annotation};
use krilla_svg::{SurfaceExt, SvgSettings};

use self::layout::{FOOTER_PT, GREY, Layout, MARGIN, Op, PAGE_H, PAGE_W, Rgb};
use super::doc::{Block, Document};
use super::{ReportError, fonts};

/// A rendered PDF.
#[derive(Debug, Clone)]
pub struct Pdf {
    /// The file's bytes.
    pub bytes: Vec<u8>,
    /// Its number of pages.
    pub pages: usize,
}

/// Renders `doc` as an A4 PDF.
///
/// # Errors
/// A table row whose width differs from its header ([`ReportError::RowWidth`]), a figure
/// whose SVG does not parse ([`ReportError::Svg`]), or a PDF writer failure.
pub fn render(doc: &Document) -> Result<Pdf, ReportError> {
    doc.validate()?;
    let trees = parse_figures(doc)?;
    let sizes: Vec<(f32, f32)> = trees
        .iter()
        .map(|t| (t.size().width(), t.size().height()))
        .collect();
    let lay = layout::layout(doc, &sizes);
    let bytes = draw(doc, &lay, &trees)?;
    Ok(Pdf {
        bytes,
        pages: lay.pages.len(),
    })
}

/// Renders `doc` and writes it to `path`; returns the page count.
///
/// # Errors
/// As [`render`], or [`ReportError::Io`] naming the file.
pub fn write(doc: &Document, path: &Path) -> Result<usize, ReportError> {
    let pdf = render(doc)?;
    std::fs::write(path, &pdf.bytes).map_err(|e| ReportError::io(path, e))?;
    Ok(pdf.pages)
}

fn parse_figures(doc: &Document) -> Result<Vec<usvg::Tree>, ReportError> {
    let opts = usvg::Options {
        fontdb: fonts::usvg_fontdb(),
        font_family: "DejaVu Sans".to_owned(),
        ..usvg::Options::default()
    };
    doc.blocks
        .iter()
        .filter_map(|b| match b {
            Block::Figure(f) => Some(f),
            _ => None,
        })
        .map(|f| {
            usvg::Tree::from_str(&f.svg, &opts).map_err(|e| ReportError::Svg {
                figure: f.caption.clone(),
                message: e.to_string(),
            })
        })
        .collect()
}

struct Fonts {
    regular: Font,
    bold: Font,
}

fn draw(doc: &Document, lay: &Layout, trees: &[usvg::Tree]) -> Result<Vec<u8>, ReportError> {
    let pdf_error = |message: String| ReportError::Pdf {
        title: doc.title.clone(),
        message,
    };
    let load = |bytes: &'static [u8]| {
        Font::new(bytes.into(), 0).ok_or_else(|| pdf_error("embedded font rejected".into()))
    };
    let f = Fonts {
        regular: load(fonts::regular())?,
        bold: load(fonts::bold())?,
    };
    let settings =
        PageSettings::from_wh(PAGE_W, PAGE_H).ok_or_else(|| pdf_error("bad page size".into()))?;
    let mut pdf = PdfDoc::new();
    let total = lay.pages.len();
    for (i, ops) in lay.pages.iter().enumerate() {
        let mut page = pdf.start_page_with(settings.clone());
        let mut links = Vec::new();
        {
            let mut s = page.surface();
            for op in ops {
                draw_op(&mut s, op, &f, trees, &mut links, lay);
            }
            footer(&mut s, &f, &doc.title, i + 1, total);
            s.finish();
        }
        for l in links {
            page.add_annotation(l);
        }
        page.finish();
    }
    pdf.set_outline(outline(lay));
    pdf.set_metadata(
        Metadata::new()
            .title(doc.title.clone())
            .creator("seakeep".to_owned()),
    );
    pdf.finish().map_err(|e| pdf_error(format!("{e:?}")))
}

fn fill(s: &mut Surface<'_>, (r, g, b): Rgb) {
    s.set_fill(Some(Fill {
        paint: rgb::Color::new(r, g, b).into(),
        opacity: NormalizedF32::ONE,
        rule: FillRule::NonZero,
    }));
}

fn rect(s: &mut Surface<'_>, x: f32, y: f32, w: f32, h: f32, color: Rgb) {
    let mut pb = PathBuilder::new();
    if let Some(r) = Rect::from_xywh(x, y, w.max(0.01), h.max(0.01)) {
        pb.push_rect(r);
    }
    if let Some(path) = pb.finish() {
        fill(s, color);
        s.set_stroke(None);
        s.draw_path(&path);
    }
}

fn draw_op(
    s: &mut Surface<'_>,
    op: &Op,
    f: &Fonts,
    trees: &[usvg::Tree],
    links: &mut Vec<annotation::Annotation>,
    lay: &Layout,
) {
    match op {
        Op::Text {
            x,
            y,
            size,
            bold,
            color,
            text,
        } => {
            fill(s, *color);
            let font = if *bold { &f.bold } else { &f.regular };
            let at = Point::from_xy(*x, *y);
            s.draw_text(at, font.clone(), *size, text, false, TextDirection::Auto);
        }
        Op::Rect { x, y, w, h, fill } => rect(s, *x, *y, *w, *h, *fill),
        Op::Rule { x, y, w, color } => rect(s, *x, *y - 0.4, *w, 0.8, *color),
        Op::Svg { x, y, w, h, index } => {
            if let (Some(tree), Some(size)) = (trees.get(*index), Size::from_wh(*w, *h)) {
                s.push_transform(&krilla::geom::Transform::from_translate(*x, *y));
                s.draw_svg(tree, size, SvgSettings::default());
                s.pop();
            }
        }
        Op::Link { x, y, w, h, target } => {
            let dest = lay.anchors.get(target);
            if let (Some(&(page, ty)), Some(r)) = (dest, Rect::from_xywh(*x, *y, *w, *h)) {
                let xyz = XyzDestination::new(page, Point::from_xy(0.0, ty));
                let target = annotation::Target::Destination(xyz.into());
                links.push(annotation::LinkAnnotation::new(r, target).into());
            }
        }
    }
}

fn footer(s: &mut Surface<'_>, f: &Fonts, title: &str, page: usize, total: usize) {
    let m = fonts::Metrics::get();
    let y = PAGE_H - MARGIN / 2.0;
    fill(s, GREY);
    let label = format!("page {page} of {total}");
    let w = m.width_pt(&label, FOOTER_PT, false);
    let right = Point::from_xy(PAGE_W - MARGIN - w, y);
    s.draw_text(
        right,
        f.regular.clone(),
        FOOTER_PT,
        &label,
        false,
        TextDirection::Auto,
    );
    let left = Point::from_xy(MARGIN, y);
    s.draw_text(
        left,
        f.regular.clone(),
        FOOTER_PT,
        title,
        false,
        TextDirection::Auto,
    );
}

/// Level-1 headings as top bookmarks, level-2 under the last level 1.
fn outline(lay: &Layout) -> Outline {
    let mut out = Outline::new();
    let mut current: Option<OutlineNode> = None;
    for (level, text, page, y) in &lay.outline {
        let node = OutlineNode::new(
            text.clone(),
            XyzDestination::new(*page, Point::from_xy(0.0, *y)),
        );
        match (level, current.as_mut()) {
            (2, Some(parent)) => parent.push_child(node),
            _ => {
                if let Some(done) = current.replace(node) {
                    out.push_child(done);
                }
            }
        }
    }
    if let Some(done) = current {
        out.push_child(done);
    }
    out
}

/// The page count of a PDF written by this module: its `/Type /Page` dictionaries
/// (whitespace between the two names optional, `/Pages` excluded). Enough to check our
/// own output, which keeps no objects in compressed streams; use a real reader for
/// foreign files.
pub fn count_pages(bytes: &[u8]) -> usize {
    let key = b"/Type";
    let mut n = 0;
    let mut i = 0;
    while let Some(k) = find(&bytes[i..], key) {
        let mut j = i + k + key.len();
        while j < bytes.len() && bytes[j].is_ascii_whitespace() {
            j += 1;
        }
        let rest = &bytes[j..];
        if rest.starts_with(b"/Page") && !rest.get(5).is_some_and(|c| c.is_ascii_alphanumeric()) {
            n += 1;
        }
        i = j;
    }
    n
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::count_pages;

    #[test]
    fn counts_page_objects_not_the_page_tree() {
        let pdf = b"<< /Type/Pages /Kids [] >> << /Type /Page >> <</Type/Page/Parent 1 0 R>> /Type /PageLabel";
        assert_eq!(count_pages(pdf), 2);
    }
}
