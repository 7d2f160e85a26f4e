//! The content of a report as plain data — headings, paragraphs, verdicts, tables and
//! figures — shared by the PDF ([`super::pdf`]) and the HTML page ([`super::html`]), so
//! both say the same thing. How each is laid out is theirs.

use serde::{Deserialize, Serialize};

use super::{Figure, ReportError};

/// A report: a title and blocks in reading order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Document {
    /// The title (on the cover, in every PDF footer, in the HTML `<title>`).
    pub title: String,
    /// The content.
    pub blocks: Vec<Block>,
}

/// One block of content.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Block {
    /// A section heading; level 1 or 2. `id` makes it a link target (HTML anchor, PDF
    /// named destination) that table cells can point at with `#id`.
    Heading {
        /// The heading text.
        text: String,
        /// 1 (section) or 2 (subsection).
        level: u8,
        /// An anchor name, if the heading is a link target.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        id: Option<String>,
    },
    /// A paragraph; `\n` forces a line break.
    Paragraph {
        /// The text.
        text: String,
    },
    /// A verdict banner, coloured by its tone.
    Verdict {
        /// Pass, fail, warn or neutral.
        tone: Tone,
        /// e.g. `PASS: all 40 runs within the platform's envelope`.
        text: String,
    },
    /// A table.
    Table(DocTable),
    /// A vector figure.
    Figure(FigureBlock),
    /// Start a new PDF page (a horizontal rule in HTML).
    PageBreak,
}

/// A table: a header and rows of cells, as many cells per row as header entries.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DocTable {
    /// A caption above the table; empty for none.
    #[serde(default)]
    pub caption: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<Cell>>,
    /// Whether the HTML page lets the reader sort it by clicking a column name.
    #[serde(default)]
    pub sortable: bool,
}

/// One table cell: its text, a tone and an optional link.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Cell {
    /// The text shown.
    pub text: String,
    /// Colouring (a verdict cell).
    #[serde(default)]
    pub tone: Tone,
    /// A link target: `#id` for a heading of the same document, or a relative path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link: Option<String>,
}

/// The colour of a verdict or a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tone {
    /// No colour.
    #[default]
    Neutral,
    /// Green.
    Pass,
    /// Amber.
    Warn,
    /// Red.
    Fail,
}

/// A figure in a document: its SVG and a caption.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FigureBlock {
    /// A caption under the figure.
    pub caption: String,
    /// The figure's SVG document ([`Figure::to_svg`]); the PDF draws it as vectors.
    pub svg: String,
    /// Where the HTML page finds the figure (a relative path to its `.svg` or `.png`).
    /// The page shows that file and links to it; without it the SVG is inlined.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub href: Option<String>,
}

impl FigureBlock {
    /// The figure rendered at its default size, with a caption.
    ///
    /// # Errors
    /// As [`Figure::to_svg`].
    pub fn from_figure(figure: &Figure, caption: impl Into<String>) -> Result<Self, ReportError> {
        Ok(FigureBlock {
            caption: caption.into(),
            svg: figure.to_svg(figure.default_size())?,
            href: None,
        })
    }
}

impl Cell {
    /// A plain cell.
    pub fn new(text: impl Into<String>) -> Self {
        Cell {
            text: text.into(),
            ..Cell::default()
        }
    }

    /// The same cell with a tone.
    pub fn tone(mut self, tone: Tone) -> Self {
        self.tone = tone;
        self
    }

    /// The same cell, linking to `target` (`#id` or a relative path).
    pub fn link(mut self, target: impl Into<String>) -> Self {
        self.link = Some(target.into());
        self
    }
}

impl From<&str> for Cell {
    fn from(s: &str) -> Self {
        Cell::new(s)
    }
}

impl From<String> for Cell {
    fn from(s: String) -> Self {
        Cell::new(s)
    }
}

impl DocTable {
    /// A table with a caption and a header, no rows yet.
    pub fn new(caption: impl Into<String>, header: &[&str]) -> Self {
        DocTable {
            caption: caption.into(),
            header: header.iter().map(|h| (*h).to_owned()).collect(),
            rows: Vec::new(),
            sortable: false,
        }
    }

    /// Appends a row.
    pub fn row<C: Into<Cell>>(&mut self, cells: impl IntoIterator<Item = C>) -> &mut Self {
        self.rows.push(cells.into_iter().map(Into::into).collect());
        self
    }

    /// Whether every non-empty cell of column `c` reads as a number (right-aligned).
    pub(crate) fn numeric_column(&self, c: usize) -> bool {
        let mut any = false;
        for r in &self.rows {
            let t = r.get(c).map_or("", |cell| cell.text.trim());
            if t.is_empty() {
                continue;
            }
            if t.trim_end_matches('%').parse::<f64>().is_err() {
                return false;
            }
            any = true;
        }
        any
    }

    pub(crate) fn check(&self) -> Result<(), ReportError> {
        for (i, r) in self.rows.iter().enumerate() {
            if r.len() != self.header.len() {
                return Err(ReportError::RowWidth {
                    table: self.caption.clone(),
                    row: i + 1,
                    cells: r.len(),
                    header: self.header.len(),
                });
            }
        }
        Ok(())
    }
}

impl Document {
    /// An empty document.
    pub fn new(title: impl Into<String>) -> Self {
        Document {
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    /// Appends a heading (`level` 1 or 2) with an optional anchor id.
    pub fn heading(&mut self, level: u8, text: impl Into<String>, id: Option<&str>) -> &mut Self {
        self.push(Block::Heading {
            text: text.into(),
            level: level.clamp(1, 2),
            id: id.map(str::to_owned),
        })
    }

    /// Appends a paragraph.
    pub fn paragraph(&mut self, text: impl Into<String>) -> &mut Self {
        self.push(Block::Paragraph { text: text.into() })
    }

    /// Appends a verdict banner.
    pub fn verdict(&mut self, tone: Tone, text: impl Into<String>) -> &mut Self {
        self.push(Block::Verdict {
            tone,
            text: text.into(),
        })
    }

    /// Appends a table.
    pub fn table(&mut self, table: DocTable) -> &mut Self {
        self.push(Block::Table(table))
    }

    /// Appends a figure.
    pub fn figure(&mut self, figure: FigureBlock) -> &mut Self {
        self.push(Block::Figure(figure))
    }

    /// Starts a new page.
    pub fn page_break(&mut self) -> &mut Self {
        self.push(Block::PageBreak)
    }

    /// Appends any block.
    pub fn push(&mut self, block: Block) -> &mut Self {
        self.blocks.push(block);
        self
    }

    /// Checks every table's rows against its header.
    ///
    /// # Errors
    /// [`ReportError::RowWidth`] naming the table and the row.
    pub fn validate(&self) -> Result<(), ReportError> {
        self.blocks.iter().try_for_each(|b| match b {
            Block::Table(t) => t.check(),
            _ => Ok(()),
        })
    }
}
