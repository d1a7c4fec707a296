//! Errors that point at the place in the input where the mistake is.
//!
//! Every stage of the pipeline reports problems as [`Diagnostic`]s carrying a [`Span`]: a byte
//! range in the spec's source text. A front end without a text source (the inline form of the
//! macro) may use spans as keys into its own table of token positions.

use std::fmt;
use std::ops::Range;

/// A byte range in the source text of a spec.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub const fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }
}

impl From<Range<usize>> for Span {
    fn from(r: Range<usize>) -> Span {
        Span::new(r.start, r.end)
    }
}

/// One problem found in a spec: where, what, and how to fix it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub span: Option<Span>,
    pub message: String,
    pub hint: Option<String>,
    /// Another place that explains this one (e.g. where a duplicated name was first used).
    pub note: Option<(Span, String)>,
}

impl Diagnostic {
    pub fn new(span: impl Into<Option<Span>>, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            span: span.into(),
            message: message.into(),
            hint: None,
            note: None,
        }
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Diagnostic {
        self.hint = Some(hint.into());
        self
    }

    pub fn with_note(mut self, span: Span, note: impl Into<String>) -> Diagnostic {
        self.note = Some((span, note.into()));
        self
    }
}

/// A line and column, both counted from 1; the column counts characters, not bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LineCol {
    pub line: usize,
    pub column: usize,
}

/// A named source text that turns byte offsets into lines and columns.
#[derive(Clone, Debug)]
pub struct Source<'a> {
    pub name: &'a str,
    pub text: &'a str,
}

impl<'a> Source<'a> {
    pub fn new(name: &'a str, text: &'a str) -> Source<'a> {
        Source { name, text }
    }

    /// The line and column of a byte offset (clamped to the text, and to a character boundary).
    pub fn line_col(&self, offset: usize) -> LineCol {
        LineIndex::new(self.text).line_col(self.text, offset)
    }

    /// `name:line:col` of a span's start, or just `name` without a span.
    pub fn locate(&self, span: Option<Span>) -> String {
        self.locate_with(&LineIndex::new(self.text), span)
    }

    fn locate_with(&self, index: &LineIndex, span: Option<Span>) -> String {
        match span {
            Some(span) => {
                let lc = index.line_col(self.text, span.start);
                format!("{}:{}:{}", self.name, lc.line, lc.column)
            }
            None => self.name.to_string(),
        }
    }

    /// Renders a diagnostic as `error: FILE:LINE:COL: message`, followed by the source line with
    /// a caret under the span and the hint, if any.
    pub fn render(&self, d: &Diagnostic) -> String {
        self.render_with(&LineIndex::new(self.text), d)
    }

    /// [`Source::render`] with the line starts found once, for many diagnostics of one text.
    fn render_with(&self, index: &LineIndex, d: &Diagnostic) -> String {
        let mut out = format!(
            "error: {}: {}\n",
            self.locate_with(index, d.span),
            d.message
        );
        if let Some(span) = d.span {
            let lc = index.line_col(self.text, span.start);
            if let Some(line) = index.line(self.text, lc.line) {
                let width = self.text
                    [span.start.min(self.text.len())..span.end.min(self.text.len())]
                    .lines()
                    .next()
                    .map_or(1, |s| s.chars().count().max(1));
                let gutter = lc.line.to_string();
                let pad = " ".repeat(gutter.len());
                out.push_str(&format!("{pad} |\n{gutter} | {line}\n{pad} | "));
                out.push_str(&" ".repeat(lc.column - 1));
                out.push_str(&"^".repeat(width));
                out.push('\n');
            }
        }
        if let Some(hint) = &d.hint {
            out.push_str(&format!("  = hint: {hint}\n"));
        }
        if let Some((span, note)) = &d.note {
            out.push_str(&format!(
                "  = note: {}: {note}\n",
                self.locate_with(index, Some(*span))
            ));
        }
        out
    }
}

/// Where the lines of a text start: lines and columns of many offsets in one pass over the text
/// (a spec with thousands of errors renders in linear time).
struct LineIndex {
    /// The byte offset of each line's first character.
    starts: Vec<usize>,
}

impl LineIndex {
    fn new(text: &str) -> LineIndex {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    fn line_col(&self, text: &str, offset: usize) -> LineCol {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset);
        let column = text[self.starts[line - 1]..offset].chars().count() + 1;
        LineCol { line, column }
    }

    /// Line `line` (from 1) without its line ending, as `str::lines` gives it.
    fn line<'t>(&self, text: &'t str, line: usize) -> Option<&'t str> {
        let start = *self.starts.get(line.checked_sub(1)?)?;
        let end = self.starts.get(line).map_or(text.len(), |&next| next);
        let l = &text[start..end];
        if l.is_empty() && start == text.len() {
            return None; // after a final line ending: no line
        }
        Some(match l.strip_suffix('\n') {
            Some(l) => l.strip_suffix('\r').unwrap_or(l),
            None => l,
        })
    }
}

/// Every problem found in one spec, with the source they refer to.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpecErrors {
    /// The name under which the spec was loaded (usually its path).
    pub origin: String,
    pub text: String,
    pub diagnostics: Vec<Diagnostic>,
}

impl SpecErrors {
    pub fn source(&self) -> Source<'_> {
        Source::new(&self.origin, &self.text)
    }

    /// One `FILE:LINE:COL: message` line per diagnostic, without carets or hints.
    pub fn summary_lines(&self) -> Vec<String> {
        let src = self.source();
        let index = LineIndex::new(&self.text);
        self.diagnostics
            .iter()
            .map(|d| format!("{}: {}", src.locate_with(&index, d.span), d.message))
            .collect()
    }
}

impl fmt::Display for SpecErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let src = self.source();
        let index = LineIndex::new(&self.text);
        for d in &self.diagnostics {
            f.write_str(&src.render_with(&index, d))?;
        }
        let n = self.diagnostics.len();
        write!(
            f,
            "{n} error{} in {}",
            if n == 1 { "" } else { "s" },
            self.origin
        )
    }
}

impl std::error::Error for SpecErrors {}

/// Levenshtein distance, for "did you mean" hints on unknown keys.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The closest of `candidates` to `word`, if it is close enough to be a likely typo.
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (edit_distance(word, c), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3) && *d < c.len() && *d < word.len())
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_suggests_only_likely_typos() {
        assert_eq!(
            closest("parnet", ["name", "parent", "mass"]),
            Some("parent")
        );
        assert_eq!(closest("colour", ["name", "parent", "mass"]), None);
    }

    #[test]
    fn line_and_column_count_from_one_and_count_characters() {
        let src = Source::new("s.toml", "ab\nc\u{e9}d\n");
        assert_eq!(src.line_col(0), LineCol { line: 1, column: 1 });
        assert_eq!(src.line_col(3), LineCol { line: 2, column: 1 });
        // 'd' follows a two-byte character: byte 6, column 3.
        assert_eq!(src.line_col(6), LineCol { line: 2, column: 3 });
        // Inside a multi-byte character and past the end: clamped, no panic.
        assert_eq!(src.line_col(5), LineCol { line: 2, column: 2 });
        assert_eq!(src.line_col(1000).line, 3);
    }

    #[test]
    fn render_puts_the_caret_under_the_span() {
        let text = "axes = \"XQ\"\n";
        let src = Source::new("m.toml", text);
        let d =
            Diagnostic::new(Span::new(9, 10), "unknown axis letter 'Q'").with_hint("use X, Y or Z");
        let r = src.render(&d);
        assert!(
            r.starts_with("error: m.toml:1:10: unknown axis letter 'Q'\n"),
            "{r}"
        );
        assert!(r.contains("1 | axes = \"XQ\"\n  |          ^\n"), "{r}");
        assert!(r.ends_with("  = hint: use X, Y or Z\n"), "{r}");
    }
}
