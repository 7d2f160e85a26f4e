//! TOML parse errors as one line: `toml`'s `Display` draws the offending line and a caret
//! over three to six lines, which a batch log, a `summary.json` error or a terminal of
//! many runs cannot hold. This gives `line L, column C: message` from the error's span
//! instead (where the error has no span, as after `try_into`, its own text on one line:
//! it names the key, `in `conditions.hs_m``).
//!
//! ```
//! let text = "id = \"x\"\nthis is not toml\n";
//! let err = text.parse::<toml::Table>().unwrap_err();
//! assert_eq!(
//!     seakeep::toml_error::one_line(&err, Some(text)),
//!     "line 2, column 6: key with no value, expected `=`"
//! );
//! ```

/// `line L, column C: message` (1-based, columns in characters), one line.
pub fn one_line(err: &toml::de::Error, text: Option<&str>) -> String {
    let Some((text, span)) = text.zip(err.span()) else {
        return flat(&err.to_string());
    };
    let message = flat(err.message());
    let before = &text[..span.start.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
    format!("line {line}, column {column}: {message}")
}

/// `text` on one line: every run of whitespace, line ends included, as one space.
pub(crate) fn flat(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}
