//! Scene errors and how they are shown: the file, the line, the dotted field and the message,
//! with toml's offending line echoed under carets (`caret_snippet`) and long echoed values cut
//! at 80 characters ([`echo`]).

use std::fmt;

/// A scene error: where (file, line), which field, what was expected.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    pub file: String,
    pub line: Option<usize>,
    pub field: String,
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}: ", self.file, l)?,
            None => write!(f, "{}: ", self.file)?,
        }
        if !self.field.is_empty() {
            write!(f, "{}: ", self.field)?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for SceneError {}

/// Converts a TOML/serde error into a [`SceneError`] with its line.
pub(super) fn parse_error(e: &toml::de::Error, text: &str, name: &str) -> SceneError {
    let line = e
        .span()
        .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    let mut message = shorten_quoted(
        &e.message()
            .trim()
            .lines()
            .map(str::trim)
            .collect::<Vec<_>>()
            .join("; "),
    );
    // serde names the unknown or missing field in the message; the span points at its line. A
    // value of the wrong type is named by its section and key.
    let field = e
        .span()
        .and_then(|s| {
            let section = enclosing_section(text, s.start);
            match (key_of_value_at(text, s.start), &section) {
                (Some(key), Some(sec)) => Some(format!(
                    "{}.{key}",
                    sec.trim_start_matches('[').trim_end_matches(']')
                )),
                (Some(key), None) => Some(key),
                (None, _) => section,
            }
        })
        .unwrap_or_default();
    if let Some(hint) = did_you_mean(&message) {
        message.push_str(&hint);
    }
    // A missing section: toml points at the whole document (line 1, often a comment); the
    // section belongs anywhere, so the message points at the end of the file.
    if let Some(section) = missing_top_level(e, text, &message) {
        let last = text.lines().count().max(1);
        return SceneError {
            file: name.to_string(),
            line: Some(last),
            field: format!("[{section}]"),
            message: format!(
                "the scene has no [{section}] section (it is required; add it, for example after \
                 line {last}: `rubberfric scene --default` prints a complete scene)"
            ),
        };
    }
    if let (Some(span), Some(l)) = (e.span(), line) {
        message.push_str(&caret_snippet(text, span, l));
    }
    SceneError {
        file: name.to_string(),
        line,
        field,
        message,
    }
}

/// The top-level key that `message` says is missing when the error's span is the whole document
/// (a section, or `version`, absent from the file).
fn missing_top_level(e: &toml::de::Error, text: &str, message: &str) -> Option<String> {
    let name = message
        .strip_prefix("missing field `")?
        .split('`')
        .next()?
        .to_string();
    let span = e.span()?;
    (enclosing_section(text, span.start).is_none() && name != "version").then_some(name)
}

/// "; did you mean `x`?" for a serde message naming an unknown field or variant among the
/// expected ones, when one of them is close (edit distance at most a third of its length, and
/// at least 1 allowed; or one contains the other).
pub(crate) fn did_you_mean(message: &str) -> Option<String> {
    let rest = ["unknown field `", "unknown variant `"]
        .iter()
        .find_map(|p| message.find(p).map(|i| &message[i + p.len()..]))?;
    let (unknown, expected) = rest.split_once('`')?;
    let expected = expected.split(';').next().unwrap_or(expected);
    let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    let best = closest(unknown, &candidates)?;
    Some(format!("; did you mean `{best}`?"))
}

/// The candidate closest to `word` by edit distance, if it is close enough to be a misspelling.
pub(crate) fn closest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let w = word.to_ascii_lowercase();
    candidates
        .iter()
        .map(|c| (edit_distance(&w, &c.to_ascii_lowercase()), *c))
        .filter(|(d, c)| {
            let allowed = (c.chars().count().max(w.chars().count()) / 3).max(1);
            *d <= allowed || (w.len() >= 3 && (c.contains(w.as_str()) || w.contains(*c)))
        })
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
        .filter(|c| *c != word)
}

/// Levenshtein distance with adjacent transpositions counted as one edit.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for j in 0..=b.len() {
        d[0][j] = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

/// The key of a `key = value` line whose value holds byte `at` (`None` when `at` is not in a
/// value, e.g. on a section header or a key).
fn key_of_value_at(text: &str, at: usize) -> Option<String> {
    let at = at.min(text.len());
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line = &text[start..];
    let line = &line[..line.find('\n').unwrap_or(line.len())];
    let eq = line.find('=')?;
    if start + eq >= at {
        return None;
    }
    let key = line[..eq].trim();
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    bare.then(|| key.to_string())
}

/// toml's snippet of the offending line with carets under the span: the line echoed at most
/// 80 characters, the carets within it.
fn caret_snippet(text: &str, span: std::ops::Range<usize>, line: usize) -> String {
    let start = span.start.min(text.len());
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let rest = &text[line_start..];
    let full = &rest[..rest.find('\n').unwrap_or(rest.len())];
    let shown = echo(full.trim_end_matches('\r'));
    let col = text[line_start..start].chars().count();
    let len = text[start..span.end.clamp(start, line_start + full.len())]
        .chars()
        .count()
        .max(1);
    let width = shown.chars().count();
    let col = col.min(width.saturating_sub(1));
    let len = len.min(width.saturating_sub(col)).max(1);
    let gutter = " ".repeat(line.to_string().len());
    format!(
        "\n{gutter} |\n{line} | {shown}\n{gutter} | {}{}",
        " ".repeat(col),
        "^".repeat(len)
    )
}

/// The longest echo of a value in a message, in characters.
const ECHO_CHARS: usize = 80;

/// `value` as a message echoes it: at most 80 characters, then `…`.
pub fn echo(value: &str) -> String {
    match value.char_indices().nth(ECHO_CHARS) {
        Some((cut, _)) => format!("{}…", &value[..cut]),
        None => value.to_string(),
    }
}

/// `message` with every quoted echo (between `"…"` or `` `…` ``) longer than 80 characters
/// shortened by [`echo`], and the whole message cut at 1000 characters.
fn shorten_quoted(message: &str) -> String {
    let mut out = String::new();
    let mut rest = message;
    while let Some(open) = rest.find(['"', '`']) {
        let quote = rest[open..].chars().next().unwrap();
        out.push_str(&rest[..=open]);
        let after = &rest[open + 1..];
        match after.find(quote) {
            Some(close) => {
                out.push_str(&echo(&after[..close]));
                out.push(quote);
                rest = &after[close + 1..];
            }
            None => {
                out.push_str(&echo(after));
                rest = "";
            }
        }
    }
    out.push_str(rest);
    match out.char_indices().nth(1000) {
        Some((cut, _)) => format!("{}…", &out[..cut]),
        None => out,
    }
}

/// The `[section]` header in force at byte offset `at`.
fn enclosing_section(text: &str, at: usize) -> Option<String> {
    let mut section = None;
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        if offset > at {
            break;
        }
        let t = line.trim();
        if t.starts_with('[') && !t.starts_with("[[") {
            if let Some(end) = t.find(']') {
                section = Some(format!("[{}]", &t[1..end]));
            }
        }
        offset += line.len();
    }
    section
}

/// Finds the line of a dotted field (`section.key` or `section.key.subkey`) in scene text.
pub(super) fn locate(text: &str, field: &str) -> Option<usize> {
    // `material.branches[3].relaxation_time`: the line of `branches` (an inline list of tables).
    let field = field.split('[').next().unwrap_or(field);
    let mut parts = field.split('.');
    let first = parts.next()?;
    let (section, key) = match parts.next() {
        Some(k) => (Some(first), k),
        None => (None, first),
    };
    let mut current: Option<String> = None;
    let mut section_line = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            current = t
                .trim_start_matches('[')
                .split(']')
                .next()
                .map(|s| s.trim().to_string());
            if current.as_deref() == section {
                section_line = Some(i + 1);
            }
            continue;
        }
        if current.as_deref() == section {
            let k = t.split('=').next().unwrap_or("").trim();
            if k == key {
                return Some(i + 1);
            }
            if t.contains(&format!("{key} =")) || t.contains(&format!("{key}=")) {
                return Some(i + 1);
            }
        }
    }
    section_line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_misspelt_key_gets_a_suggestion() {
        let m = "unknown field `wavelenght`, expected one of `dim`, `wavelength`, `periods`";
        assert_eq!(
            did_you_mean(m).as_deref(),
            Some("; did you mean `wavelength`?")
        );
        let m = "unknown variant `viscoelstic`, expected `elastic` or `viscoelastic`";
        assert_eq!(
            did_you_mean(m).as_deref(),
            Some("; did you mean `viscoelastic`?")
        );
        // Nothing close: no guess.
        let m = "unknown field `colour`, expected one of `dim`, `wavelength`, `periods`";
        assert_eq!(did_you_mean(m), None);
        assert_eq!(
            closest("velocty", &["velocity", "pressure"]),
            Some("velocity")
        );
        assert_eq!(edit_distance("ab", "ba"), 1);
    }
}
