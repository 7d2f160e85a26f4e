//! Tables on pages: column widths from the text, wrapped cells, numeric columns
//! right-aligned, rows striped, tones coloured, and a long table continued on the next
//! page under its repeated header. Part of [`super::layout`].

use super::super::doc::{Cell, Table, Tone};
use super::super::fonts::Metrics;
use super::layout::{
    BOTTOM, CAPTION_PT, CONTENT_W, HEADER_FILL, INK, LEADING, Layouter, MARGIN, Op, PAD_X, PAD_Y,
    RULE, Rgb, STRIPE, TABLE_PT, fill_of, ink_of,
};

impl Layouter {
    pub(super) fn table(&mut self, t: &Table) {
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

/// Column widths: natural widths when they fit, else narrow columns keep theirs and
/// the wide ones share what is left in proportion (their text then wraps).
fn column_widths(m: &Metrics, t: &Table) -> Vec<f32> {
    let natural: Vec<f32> = (0..t.header.len())
        .map(|c| {
            let cells = t
                .rows
                .iter()
                .filter_map(|r| r.get(c))
                .map(|cell| m.width_pt(&cell.text, TABLE_PT, cell.tone != Tone::Neutral));
            let head = m.width_pt(&t.header[c], TABLE_PT, true);
            cells.fold(head, f32::max) + 2.0 * PAD_X + 0.5
        })
        .collect();
    let mut widths = natural.clone();
    let mut fixed = vec![false; widths.len()];
    // A few rounds settle it: each fixes the columns narrower than their fair share.
    for _ in 0..widths.len() {
        let free: f32 = CONTENT_W
            - widths
                .iter()
                .zip(&fixed)
                .filter(|(_, f)| **f)
                .map(|(w, _)| w)
                .sum::<f32>();
        let wide: f32 = natural
            .iter()
            .zip(&fixed)
            .filter(|(_, f)| !**f)
            .map(|(w, _)| w)
            .sum();
        if wide <= free {
            break;
        }
        let open = fixed.iter().filter(|f| !**f).count().max(1) as f32;
        let mut changed = false;
        for (c, w) in natural.iter().enumerate() {
            if !fixed[c] && *w <= free / open {
                fixed[c] = true;
                changed = true;
            }
        }
        if !changed {
            for (c, w) in natural.iter().enumerate() {
                if !fixed[c] {
                    widths[c] = w / wide * free;
                }
            }
            break;
        }
    }
    widths
}
