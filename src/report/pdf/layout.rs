//! Page layout of a [`Document`] on A4: blocks become positioned text, boxes, rules and
//! figures on pages, with tables split across pages (header repeated). Pure geometry in
//! points (1/72 in), y downwards from the page's top; drawing it is `pdf::mod`'s job.

use std::collections::HashMap;

use super::super::doc::{Block, Document, Tone};
use super::super::fonts::Metrics;

/// A4 portrait, pt.
pub(crate) const PAGE_W: f32 = 595.28;
pub(crate) const PAGE_H: f32 = 841.89;
/// 20 mm margins; the footer sits in the bottom one.
pub(crate) const MARGIN: f32 = 56.7;
pub(crate) const CONTENT_W: f32 = PAGE_W - 2.0 * MARGIN;
pub(super) const BOTTOM: f32 = PAGE_H - MARGIN;

/// Type sizes, pt: legible in print at A4.
const TITLE_PT: f32 = 20.0;
const H1_PT: f32 = 15.0;
const H2_PT: f32 = 12.0;
const BODY_PT: f32 = 10.0;
pub(super) const TABLE_PT: f32 = 8.5;
pub(super) const CAPTION_PT: f32 = 9.0;
pub(crate) const FOOTER_PT: f32 = 8.0;
/// Line height as a multiple of the type size.
pub(super) const LEADING: f32 = 1.35;
/// Cell padding, pt.
pub(super) const PAD_X: f32 = 4.0;
pub(super) const PAD_Y: f32 = 2.5;
/// A figure may be drawn down to this share of its full width to fit a page's rest.
const MIN_FIGURE_SHRINK: f32 = 0.8;
/// Space a heading needs below it before the page end, so it is not left orphaned.
const KEEP_WITH_NEXT: f32 = 120.0;

pub(crate) type Rgb = (u8, u8, u8);
pub(crate) const INK: Rgb = (20, 20, 20);
pub(crate) const GREY: Rgb = (90, 90, 90);
pub(super) const RULE: Rgb = (170, 170, 170);
pub(super) const HEADER_FILL: Rgb = (222, 228, 238);
pub(super) const STRIPE: Rgb = (244, 245, 247);

/// One drawing operation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Op {
    /// Text with its baseline at `y`.
    Text {
        x: f32,
        y: f32,
        size: f32,
        bold: bool,
        color: Rgb,
        text: String,
    },
    /// A filled rectangle.
    Rect {
        x: f32,
        y: f32,
        w: f32,
        h: f32,
        fill: Rgb,
    },
    /// A horizontal rule.
    Rule { x: f32, y: f32, w: f32, color: Rgb },
    /// Figure number `index` of the document, scaled into the box.
    Svg {
        x: f32,
        y: f32,
        w: f32,
        h: f32,
        index: usize,
    },
    /// A link area to `target` (`#id`).
    Link {
        x: f32,
        y: f32,
        w: f32,
        h: f32,
        target: String,
    },
}

/// A laid-out document.
#[derive(Debug, Default)]
pub(crate) struct Layout {
    pub pages: Vec<Vec<Op>>,
    /// Heading id → (page index, y).
    pub anchors: HashMap<String, (usize, f32)>,
    /// (level, text, page index, y) of every heading, for the PDF outline.
    pub outline: Vec<(u8, String, usize, f32)>,
}

/// Lays `doc` out; `figure_sizes` gives each figure block's (width, height) in order.
pub(crate) fn layout(doc: &Document, figure_sizes: &[(f32, f32)]) -> Layout {
    let mut l = Layouter::new();
    l.title(&doc.title);
    let mut figures = figure_sizes.iter().enumerate();
    for b in &doc.blocks {
        match b {
            Block::Heading { text, level, id } => l.heading(text, *level, id.as_deref()),
            Block::Paragraph { text } => l.paragraph(text, BODY_PT, INK),
            Block::Verdict { tone, text } => l.verdict(*tone, text),
            Block::Table(t) => l.table(t),
            Block::Figure(f) => {
                if let Some((i, &size)) = figures.next() {
                    l.figure(i, size, &f.caption);
                }
            }
            Block::PageBreak => l.new_page(),
        }
    }
    l.out
}

pub(super) struct Layouter {
    pub(super) out: Layout,
    pub(super) y: f32,
    pub(super) m: &'static Metrics,
}

impl Layouter {
    fn new() -> Self {
        Layouter {
            out: Layout {
                pages: vec![Vec::new()],
                ..Layout::default()
            },
            y: MARGIN,
            m: Metrics::get(),
        }
    }

    pub(super) fn page(&mut self) -> &mut Vec<Op> {
        let n = self.out.pages.len();
        &mut self.out.pages[n - 1]
    }

    pub(super) fn new_page(&mut self) {
        if !self.page().is_empty() {
            self.out.pages.push(Vec::new());
        }
        self.y = MARGIN;
    }

    /// Starts a new page unless `h` points still fit on this one.
    pub(super) fn ensure(&mut self, h: f32) {
        if self.y + h > BOTTOM && self.y > MARGIN {
            self.new_page();
        }
    }

    pub(super) fn text(
        &mut self,
        x: f32,
        baseline: f32,
        size: f32,
        bold: bool,
        color: Rgb,
        text: &str,
    ) {
        self.page().push(Op::Text {
            x,
            y: baseline,
            size,
            bold,
            color,
            text: text.to_owned(),
        });
    }

    /// Lines of `text` broken to fit `width` at `size`.
    pub(super) fn wrap(&self, text: &str, size: f32, bold: bool, width: f32) -> Vec<String> {
        wrap(self.m, text, size, bold, width)
    }

    pub(super) fn lines(&mut self, lines: &[String], x: f32, size: f32, bold: bool, color: Rgb) {
        let step = size * LEADING;
        for line in lines {
            self.ensure(step);
            let baseline = self.y + size * 0.95;
            self.text(x, baseline, size, bold, color, line);
            self.y += step;
        }
    }

    fn title(&mut self, title: &str) {
        let lines = self.wrap(title, TITLE_PT, true, CONTENT_W);
        self.lines(&lines, MARGIN, TITLE_PT, true, INK);
        self.y += 4.0;
        let y = self.y;
        self.page().push(Op::Rule {
            x: MARGIN,
            y,
            w: CONTENT_W,
            color: RULE,
        });
        self.y += 14.0;
    }

    fn heading(&mut self, text: &str, level: u8, id: Option<&str>) {
        let size = if level <= 1 { H1_PT } else { H2_PT };
        self.y += size * 0.6;
        self.ensure(KEEP_WITH_NEXT);
        let page = self.out.pages.len() - 1;
        if let Some(id) = id {
            self.out.anchors.insert(id.to_owned(), (page, self.y));
        }
        self.out
            .outline
            .push((level, text.to_owned(), page, self.y));
        let lines = self.wrap(text, size, true, CONTENT_W);
        self.lines(&lines, MARGIN, size, true, INK);
        self.y += size * 0.3;
    }

    fn paragraph(&mut self, text: &str, size: f32, color: Rgb) {
        let lines = self.wrap(text, size, false, CONTENT_W);
        self.lines(&lines, MARGIN, size, false, color);
        self.y += size * 0.6;
    }

    fn verdict(&mut self, tone: Tone, text: &str) {
        let size = 13.0;
        let lines = self.wrap(text, size, true, CONTENT_W - 20.0);
        let h = lines.len() as f32 * size * LEADING + 16.0;
        self.ensure(h);
        let y = self.y;
        self.page().push(Op::Rect {
            x: MARGIN,
            y,
            w: CONTENT_W,
            h,
            fill: fill_of(tone).unwrap_or(STRIPE),
        });
        self.page().push(Op::Rect {
            x: MARGIN,
            y,
            w: 5.0,
            h,
            fill: ink_of(tone),
        });
        self.y += 8.0;
        self.lines(&lines, MARGIN + 14.0, size, true, ink_of(tone));
        self.y = y + h + 10.0;
    }

    fn figure(&mut self, index: usize, (w, h): (f32, f32), caption: &str) {
        let max_h = BOTTOM - MARGIN - 40.0;
        let mut scale = (CONTENT_W / w.max(1.0)).min(max_h / h.max(1.0));
        let caption_lines = self.wrap(caption, CAPTION_PT, false, CONTENT_W);
        let caption_h = caption_lines.len() as f32 * CAPTION_PT * LEADING + 6.0;
        // Shrink a little rather than leave most of a page empty.
        let room = (BOTTOM - self.y - caption_h) / h.max(1.0);
        if room < scale && room >= MIN_FIGURE_SHRINK * scale {
            scale = room;
        }
        let (fw, fh) = (w * scale, h * scale);
        self.ensure(fh + caption_h);
        let (x, y) = (MARGIN + (CONTENT_W - fw) / 2.0, self.y);
        self.page().push(Op::Svg {
            x,
            y,
            w: fw,
            h: fh,
            index,
        });
        self.y += fh + 4.0;
        self.lines(&caption_lines, MARGIN, CAPTION_PT, false, GREY);
        self.y += 10.0;
    }
}

pub(super) fn fill_of(tone: Tone) -> Option<Rgb> {
    match tone {
        Tone::Neutral => None,
        Tone::Pass => Some((220, 242, 226)),
        Tone::Warn => Some((252, 238, 205)),
        Tone::Fail => Some((250, 222, 222)),
    }
}

pub(super) fn ink_of(tone: Tone) -> Rgb {
    match tone {
        Tone::Neutral => INK,
        Tone::Pass => (0, 110, 50),
        Tone::Warn => (150, 90, 0),
        Tone::Fail => (170, 20, 20),
    }
}

/// Greedy word wrap; a word longer than the line is broken after its hyphens (run ids,
/// ranges), and a piece still too long between characters.
pub(crate) fn wrap(m: &Metrics, text: &str, size: f32, bold: bool, width: f32) -> Vec<String> {
    let fits = |s: &str| m.width_pt(s, size, bold) <= width;
    let mut out = Vec::new();
    for para in text.split('\n') {
        let mut line = String::new();
        for word in para.split_whitespace() {
            let candidate = if line.is_empty() {
                word.to_owned()
            } else {
                format!("{line} {word}")
            };
            if fits(&candidate) {
                line = candidate;
                continue;
            }
            if !line.is_empty() {
                out.push(std::mem::take(&mut line));
            }
            for piece in word.split_inclusive('-') {
                let joined = format!("{line}{piece}");
                if fits(&joined) {
                    line = joined;
                    continue;
                }
                if !line.is_empty() {
                    out.push(std::mem::take(&mut line));
                }
                for ch in piece.chars() {
                    line.push(ch);
                    if !fits(&line) && line.chars().count() > 1 {
                        let last = line.pop().unwrap_or(ch);
                        out.push(std::mem::replace(&mut line, last.to_string()));
                    }
                }
            }
        }
        out.push(line);
    }
    out
}
