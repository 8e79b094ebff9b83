//! The text of a ROS map's YAML, before and around its parsing: bounds
//! that refuse what cannot be a map file before a parser spends time on
//! it, and the values an error quotes.

/// Longest map YAML accepted, bytes: a map file is a handful of keys
/// (Nav2's maps are under 200 bytes), so anything longer is not a map.
pub const MAX_YAML_BYTES: usize = 16 * 1024;
/// Deepest nesting of `[…]` and `{…}` in a map YAML (`origin` is one level).
pub const MAX_YAML_DEPTH: usize = 4;

/// Refuses, before it is parsed, text that cannot be a map's YAML: too
/// long, nested deeper than [`MAX_YAML_DEPTH`], or with anchors and
/// aliases (`&a`, `*a`), which a map file has no use for and which let a
/// few bytes stand for many. A YAML parser's work grows faster than the
/// text with nesting; these bounds keep it to microseconds.
pub(super) fn check_yaml_shape(text: &str) -> Result<(), String> {
    let bad = |m: String| Err(m);
    if text.len() > MAX_YAML_BYTES {
        return bad(format!(
            "it is {} bytes long, more than the {MAX_YAML_BYTES} a map file needs",
            text.len()
        ));
    }
    let (mut depth, mut quote, mut comment) = (0usize, None::<char>, false);
    let (mut previous, mut line) = ('\n', 0);
    for c in text.chars() {
        line += usize::from(previous == '\n');
        match (quote, c) {
            _ if comment => comment = c != '\n',
            (Some(q), _) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '#') if previous.is_whitespace() => comment = true,
            (None, '\'' | '"') => quote = Some(c),
            (None, '[' | '{') => {
                depth += 1;
                if depth > MAX_YAML_DEPTH {
                    return bad(format!(
                        "line {line} nests deeper than the {MAX_YAML_DEPTH} levels a map file needs"
                    ));
                }
            }
            (None, ']' | '}') => depth = depth.saturating_sub(1),
            (None, '&' | '*')
                if previous.is_whitespace() || matches!(previous, '[' | '{' | ',' | ':') =>
            {
                return bad(format!(
                    "line {line} has an anchor or alias (`{c}`), which a map file does not use"
                ));
            }
            _ => {}
        }
        previous = c;
    }
    Ok(())
}

/// A number in the YAML: an integer or a float.
pub(super) fn number(v: &serde_norway::Value) -> Option<f64> {
    v.as_f64().or_else(|| v.as_i64().map(|i| i as f64))
}

/// A YAML value as an error quotes it: short, in YAML's words.
pub(super) fn describe(v: &serde_norway::Value) -> String {
    let text = serde_norway::to_string(v).unwrap_or_default();
    let short: String = text.trim().chars().take(40).collect();
    let more = if short.len() < text.trim().len() {
        "…"
    } else {
        ""
    };
    format!("`{short}{more}`")
}
