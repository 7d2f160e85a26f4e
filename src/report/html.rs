//! A static, offline HTML page of a [`Document`]: one file, no CDN, no external script;
//! tables marked sortable sort when a column name is clicked (a few lines of inline
//! JavaScript); figures are inline SVG or `<img>` links to the figure files. The content
//! is the same as the PDF's ([`super::pdf`]).
//!
//! The page also sorts on load from its URL fragment, `#sort=T.C.asc` or `#sort=T.C.desc`
//! (table `T`, column `C`, both from 0), by clicking that column's header, so a sorted
//! view can be bookmarked and a headless browser can check the sorting.
//!
//! ```
//! use seakeep::report::{Document, DocTable, html};
//! let mut doc = Document::new("Campaign");
//! let mut t = DocTable::new("Runs", &["run", "peak"]);
//! t.sortable = true;
//! t.row(["r01", "2.5"]).row(["r02", "1.5"]);
//! doc.table(t);
//! let page = html::render(&doc).unwrap();
//! assert!(page.contains(r#"<th data-type="num""#) && page.contains("<td>r02</td>") && page.contains(r#"<td class="num">1.5</td>"#));
//! ```

use std::fmt::Write as _;
use std::path::Path;

use super::ReportError;
use super::doc::{Block, Cell, DocTable, Document, FigureBlock, Tone};

/// The page as one HTML string.
///
/// # Errors
/// A table row whose width differs from its header ([`ReportError::RowWidth`]).
pub fn render(doc: &Document) -> Result<String, ReportError> {
    doc.validate()?;
    let mut out = String::with_capacity(64 * 1024);
    let title = escape(&doc.title);
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    let _ = writeln!(
        out,
        "<title>{title}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<main>"
    );
    let _ = writeln!(out, "<h1>{title}</h1>");
    let mut tables = 0;
    for b in &doc.blocks {
        match b {
            Block::Heading { text, level, id } => {
                let tag = if *level <= 1 { "h2" } else { "h3" };
                let id = id
                    .as_deref()
                    .map(|i| format!(" id=\"{}\"", escape(i)))
                    .unwrap_or_default();
                let _ = writeln!(out, "<{tag}{id}>{}</{tag}>", escape(text));
            }
            Block::Paragraph { text } => {
                let _ = writeln!(out, "<p>{}</p>", escape(text).replace('\n', "<br>"));
            }
            Block::Verdict { tone, text } => {
                let _ = writeln!(
                    out,
                    "<div class=\"verdict {}\">{}</div>",
                    class(*tone),
                    escape(text)
                );
            }
            Block::Table(t) => {
                table(&mut out, t, tables);
                tables += 1;
            }
            Block::Figure(f) => figure(&mut out, f),
            Block::PageBreak => out.push_str("<hr>\n"),
        }
    }
    out.push_str(
        "</main>\n<footer>Made by seakeep. Text set in DejaVu Sans where installed.</footer>\n",
    );
    let _ = writeln!(out, "<script>{JS}</script>\n</body>\n</html>");
    Ok(out)
}

/// Renders `doc` and writes it to `path`.
///
/// # Errors
/// As [`render`], or [`ReportError::Io`] naming the file.
pub fn write(doc: &Document, path: &Path) -> Result<(), ReportError> {
    let page = render(doc)?;
    std::fs::write(path, page).map_err(|e| ReportError::io(path, e))
}

fn table(out: &mut String, t: &DocTable, index: usize) {
    out.push_str("<figure class=\"table\">\n");
    if !t.caption.is_empty() {
        let _ = writeln!(out, "<figcaption>{}</figcaption>", escape(&t.caption));
    }
    let sortable = if t.sortable {
        " class=\"sortable\""
    } else {
        ""
    };
    let _ = write!(out, "<table{sortable} data-table=\"{index}\">\n<thead><tr>");
    let numeric: Vec<bool> = (0..t.header.len()).map(|c| t.numeric_column(c)).collect();
    for (h, &num) in t.header.iter().zip(&numeric) {
        let kind = if num { "num" } else { "text" };
        let title = if t.sortable {
            " title=\"click to sort\""
        } else {
            ""
        };
        let _ = write!(out, "<th data-type=\"{kind}\"{title}>{}</th>", escape(h));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for r in &t.rows {
        out.push_str("<tr>");
        for (cell, &num) in r.iter().zip(&numeric) {
            td(out, cell, num);
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n</figure>\n");
}

fn td(out: &mut String, cell: &Cell, numeric: bool) {
    let class = match (cell.tone, numeric) {
        (Tone::Neutral, false) => String::new(),
        (Tone::Neutral, true) => " class=\"num\"".to_owned(),
        (t, _) => format!(" class=\"{}\"", class(t)),
    };
    let text = escape(&cell.text);
    match cell.link.as_deref().filter(|l| safe_link(l)) {
        Some(l) => {
            let _ = write!(out, "<td{class}><a href=\"{}\">{text}</a></td>", escape(l));
        }
        None => {
            let _ = write!(out, "<td{class}>{text}</td>");
        }
    }
}

fn figure(out: &mut String, f: &FigureBlock) {
    out.push_str("<figure class=\"plot\">\n");
    match f.href.as_deref().filter(|l| safe_link(l)) {
        Some(href) => {
            let (href, alt) = (escape(href), escape(&f.caption));
            let _ = writeln!(
                out,
                "<a href=\"{href}\"><img src=\"{href}\" alt=\"{alt}\" loading=\"lazy\"></a>"
            );
        }
        None => {
            // plotters writes no XML prolog and no ids, so SVGs can be inlined side by side.
            let svg = f.svg.trim_start();
            let svg = svg
                .strip_prefix("<?xml")
                .map_or(svg, |rest| rest.split_once("?>").map_or(svg, |(_, s)| s));
            out.push_str(svg.trim());
            out.push('\n');
        }
    }
    if !f.caption.is_empty() {
        let _ = writeln!(out, "<figcaption>{}</figcaption>", escape(&f.caption));
    }
    out.push_str("</figure>\n");
}

/// Relative paths and fragments only: the page opens offline and runs no foreign code.
fn safe_link(l: &str) -> bool {
    !l.contains(':') || l.starts_with('#')
}

fn class(t: Tone) -> &'static str {
    match t {
        Tone::Neutral => "neutral",
        Tone::Pass => "pass",
        Tone::Warn => "warn",
        Tone::Fail => "fail",
    }
}

/// Escapes text for HTML content and double-quoted attributes.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const CSS: &str = r#"
body{font-family:"DejaVu Sans",Verdana,Arial,sans-serif;color:#141414;margin:0;background:#fafafa}
main{max-width:1060px;margin:0 auto;padding:24px;background:#fff}
h1{font-size:1.7em;border-bottom:1px solid #aaa;padding-bottom:.3em}
h2{font-size:1.3em;margin-top:1.6em}h3{font-size:1.1em}
.verdict{font-weight:bold;font-size:1.15em;padding:.6em 1em;border-left:6px solid;margin:1em 0}
.verdict.pass{background:#dcf2e2;color:#006e32}.verdict.fail{background:#fadede;color:#aa1414}
.verdict.warn{background:#fceecd;color:#965a00}.verdict.neutral{background:#f4f5f7}
figure{margin:1em 0}figcaption{color:#5a5a5a;font-size:.9em;margin:.3em 0}
figure.table figcaption{font-weight:bold;color:#141414}
figure.plot svg,figure.plot img{max-width:100%;height:auto;display:block;margin:0 auto}
figure.plot svg text{font-family:"DejaVu Sans",Verdana,Arial,sans-serif}
table{border-collapse:collapse;font-size:.85em}
th,td{padding:3px 8px;border-bottom:1px solid #e2e2e2;text-align:left}
th{background:#dee4ee;position:sticky;top:0}
th[data-type=num],td.num{text-align:right}
table.sortable th{cursor:pointer;user-select:none}
table.sortable th[aria-sort=ascending]::after{content:" \25B2"}
table.sortable th[aria-sort=descending]::after{content:" \25BC"}
tbody tr:nth-child(even){background:#f4f5f7}
td.pass{background:#dcf2e2;color:#006e32;font-weight:bold}
td.fail{background:#fadede;color:#aa1414;font-weight:bold}
td.warn{background:#fceecd;color:#965a00;font-weight:bold}
footer{max-width:1060px;margin:0 auto;padding:8px 24px;color:#777;font-size:.8em}
"#;

const JS: &str = r#"
(function () {
  "use strict";
  function key(td, numeric) {
    var t = td.textContent.trim();
    if (!numeric) return t.toLowerCase();
    var v = parseFloat(t);
    return isNaN(v) ? -Infinity : v;
  }
  function sortBy(table, col, dir) {
    var head = table.tHead.rows[0].cells, th = head[col];
    var numeric = th.getAttribute("data-type") === "num";
    var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (a, b) {
      var x = key(a.cells[col], numeric), y = key(b.cells[col], numeric);
      var c = x < y ? -1 : x > y ? 1 : 0;
      return dir === "desc" ? -c : c;
    });
    rows.forEach(function (r) { body.appendChild(r); });
    Array.prototype.forEach.call(head, function (h) { h.removeAttribute("aria-sort"); });
    th.setAttribute("aria-sort", dir === "desc" ? "descending" : "ascending");
    table.setAttribute("data-sorted", col + ":" + dir);
  }
  var tables = document.querySelectorAll("table.sortable");
  Array.prototype.forEach.call(tables, function (table) {
    Array.prototype.forEach.call(table.tHead.rows[0].cells, function (th, col) {
      th.addEventListener("click", function () {
        var asc = th.getAttribute("aria-sort") === "ascending";
        sortBy(table, col, asc ? "desc" : "asc");
      });
    });
  });
  var m = /sort=(\d+)\.(\d+)\.(asc|desc)/.exec(location.hash);
  if (m) {
    var t = document.querySelector('table[data-table="' + m[1] + '"].sortable');
    var th = t && t.tHead.rows[0].cells[+m[2]];
    if (th) { th.click(); if (m[3] === "desc") th.click(); }
  }
})();
"#;
