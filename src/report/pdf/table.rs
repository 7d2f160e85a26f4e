//! Tables on pages: column widths from the text, wrapped cells, numeric columns
//! right-aligned, rows striped, tones coloured, and a long table continued on the next
//! page under its repeated header. Part of [`super::layout`].

use super::super::doc::{Cell, DocTable, Tone};
use super::super::fonts::Metrics;
use super::layout::{
    BOTTOM, CAPTION_PT, CONTENT_W, HEADER_FILL, INK, LEADING, Layouter, MARGIN, Op, PAD_X, PAD_Y,
    RULE, Rgb, STRIPE, TABLE_PT, fill_of, ink_of,
};

impl Layouter {
    pub(super) fn table(&mut self, t: &DocTable) {
        if !t.caption.is_empty() {
            let lines = self.wrap(&t.caption, CAPTION_PT + 0.5, true, CONTENT_W);
            self.ensure(lines.len() as f32 * 14.0 + 40.0);
            self.lines(&lines, MARGIN, CAPTION_PT + 0.5, true, INK);
            self.y += 2.0;
        }
        let widths = column_widths(self.m, t);
        let numeric: Vec<bool> = (0..t.header.len()).map(|c| t.numeric_column(c)).collect();
        let header: Vec<Cell> = t.header.iter().map(|h| Cell::new(h.clone())).collect();
        self.row(&header, &widths, &numeric, true, HEADER_FILL);
        for (i, r) in t.rows.iter().enumerate() {
            let h = self.row_height(r, &widths, false);
            if self.y + h > BOTTOM {
                self.new_page();
                self.row(&header, &widths, &numeric, true, HEADER_FILL);
            }
            let fill = if i % 2 == 1 { STRIPE } else { (255, 255, 255) };
            self.row(r, &widths, &numeric, false, fill);
        }
        let y = self.y;
        let w = widths.iter().sum();
        self.page().push(Op::Rule {
            x: MARGIN,
            y,
            w,
            color: RULE,
        });
        self.y += 12.0;
    }

    fn row_height(&self, cells: &[Cell], widths: &[f32], bold: bool) -> f32 {
        let n = cells
            .iter()
            .zip(widths)
            .map(|(c, w)| self.wrap(&c.text, TABLE_PT, bold, w - 2.0 * PAD_X).len())
            .max()
            .unwrap_or(1)
            .max(1);
        n as f32 * TABLE_PT * LEADING + 2.0 * PAD_Y
    }

    fn row(&mut self, cells: &[Cell], widths: &[f32], numeric: &[bool], bold: bool, fill: Rgb) {
        let h = self.row_height(cells, widths, bold);
        self.ensure(h);
        let (y, total) = (self.y, widths.iter().sum());
        self.page().push(Op::Rect {
            x: MARGIN,
            y,
            w: total,
            h,
            fill,
        });
        let mut x = MARGIN;
        for ((c, &w), &num) in cells.iter().zip(widths).zip(numeric) {
            if let Some(f) = fill_of(c.tone) {
                self.page().push(Op::Rect {
                    x,
                    y,
                    w,
                    h,
                    fill: f,
                });
            }
            let color = if c.tone == Tone::Neutral {
                INK
            } else {
                ink_of(c.tone)
            };
            let lines = self.wrap(&c.text, TABLE_PT, bold, w - 2.0 * PAD_X);
            for (k, line) in lines.iter().enumerate() {
                let lw = self.m.width_pt(line, TABLE_PT, bold);
                let lx = if num { x + w - PAD_X - lw } else { x + PAD_X };
                let base = y + PAD_Y + TABLE_PT * 0.95 + k as f32 * TABLE_PT * LEADING;
                self.text(
                    lx,
                    base,
                    TABLE_PT,
                    bold || c.tone != Tone::Neutral,
                    color,
                    line,
                );
            }
            if let Some(target) = c.link.as_ref().filter(|l| l.starts_with('#')) {
                let target = target[1..].to_owned();
                self.page().push(Op::Link { x, y, w, h, target });
            }
            x += w;
        }
        self.y += h;
    }
}

/// Column widths as a browser's automatic table layout sets them: natural widths (the
/// longest line) when they fit; else every column gets at least its longest word (a
/// hyphen may end a line), so no word is broken between letters, and the room left is shared in proportion to what each column would
/// still take. Only when the longest words alone do not fit are they scaled down.
fn column_widths(m: &Metrics, t: &DocTable) -> Vec<f32> {
    let pad = 2.0 * PAD_X + 0.5;
    let texts = |c: usize| {
        let head = std::iter::once((t.header[c].as_str(), true));
        head.chain(
            t.rows
                .iter()
                .filter_map(move |r| r.get(c))
                .map(|cell| (cell.text.as_str(), cell.tone != Tone::Neutral)),
        )
    };
    let (natural, least): (Vec<f32>, Vec<f32>) = (0..t.header.len())
        .map(|c| {
            let (mut nat, mut word) = (0.0f32, 0.0f32);
            for (text, bold) in texts(c) {
                nat = nat.max(m.width_pt(text, TABLE_PT, bold));
                for w in text.split_whitespace().flat_map(|w| w.split_inclusive('-')) {
                    word = word.max(m.width_pt(w, TABLE_PT, bold));
                }
            }
            (nat + pad, word + pad)
        })
        .unzip();
    let (sum_nat, sum_least): (f32, f32) = (natural.iter().sum(), least.iter().sum());
    if sum_nat <= CONTENT_W {
        return natural;
    }
    if sum_least >= CONTENT_W {
        return least.iter().map(|w| w * CONTENT_W / sum_least).collect();
    }
    let share = (CONTENT_W - sum_least) / (sum_nat - sum_least);
    natural
        .iter()
        .zip(&least)
        .map(|(n, l)| l + (n - l) * share)
        .collect()
}
