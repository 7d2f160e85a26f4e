//! Input text shown in one-line messages: every layer quotes what it read through
//! [`quote`], so that no message spans lines or runs on.

/// Text taken from an input for a one-line message: control characters escaped (a quoted
/// CSV field or a stray carriage return can hold line ends), at most `max` characters
/// (then `…`).
pub fn quote(text: &str, max: usize) -> String {
    let mut out = String::new();
    for c in text.chars().take(max) {
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    if text.chars().nth(max).is_some() {
        out.push('…');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::quote;

    #[test]
    fn quoted_text_is_one_line_and_bounded() {
        assert_eq!(quote("a\nb\r\u{b}c", 40), "a\\nb\\r\\u{b}c");
        assert_eq!(quote("ééé", 2), "éé…");
        assert_eq!(quote("`x` 1.5", 40), "`x` 1.5");
    }
}
