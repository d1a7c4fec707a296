//! Located readers of TOML values, shared by the readers that walk toml's spanned document by
//! hand (the spec's, [`crate::spec`]; a device file's, in the `gaitgen` crate): each reports a
//! mistyped, non-finite or misshapen value at its place and gives `None` for it, so that one
//! pass reports every problem.
//!
//! A reader implements [`LocatedValues`] by handing out its list of diagnostics; the rest is
//! provided.

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::diagnostics::{Diagnostic, Span, closest};

/// A table of the spanned document.
pub type Table<'i> = DeTable<'i>;
/// A value of the spanned document, with its place.
pub type Value<'i> = Spanned<DeValue<'i>>;

/// The place of a spanned item.
pub fn span_of<T>(s: &Spanned<T>) -> Span {
    s.span().into()
}

/// What a value is, for messages ("a string", "an array", ...).
pub fn type_name(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

/// An integer literal of any radix as a number (separators are already gone from toml's text).
fn parse_integer(text: &str, radix: u32) -> Option<f64> {
    i128::from_str_radix(text, radix).ok().map(|n| n as f64)
}

/// The value readers, for a reader that collects diagnostics.
pub trait LocatedValues {
    /// Where the problems go.
    fn diagnostics(&mut self) -> &mut Vec<Diagnostic>;

    fn error(&mut self, span: Span, message: impl Into<String>) {
        self.diagnostics().push(Diagnostic::new(span, message));
    }

    fn error_hint(&mut self, span: Span, message: impl Into<String>, hint: impl Into<String>) {
        self.diagnostics()
            .push(Diagnostic::new(span, message).with_hint(hint));
    }

    /// "`key` must be EXPECTED, found WHAT".
    fn wrong_type(&mut self, v: &Value<'_>, key: &str, expected: &str) {
        let found = type_name(v.get_ref());
        self.error(
            span_of(v),
            format!("`{key}` must be {expected}, found {found}"),
        );
    }

    /// Every key of `table` not among `known`, with the closest known one as a hint; `what`
    /// names the table in the message ("the device file", "segment `thigh`").
    fn unknown_keys_of(&mut self, table: &Table<'_>, known: &[&str], what: &str) {
        for (key, _) in table.iter() {
            let k = key.get_ref().as_ref();
            if !known.contains(&k) {
                let message = format!("unknown key `{k}` in {what}");
                let hint = match closest(k, known.iter().copied()) {
                    Some(c) => format!("did you mean `{c}`?"),
                    None => format!("the keys of {what} are: {}", known.join(", ")),
                };
                self.error_hint(span_of(key), message, hint);
            }
        }
    }

    fn string_value(&mut self, v: &Value<'_>, key: &str) -> Option<String> {
        match v.get_ref() {
            DeValue::String(s) => Some(s.to_string()),
            _ => {
                self.wrong_type(v, key, "a string");
                None
            }
        }
    }

    /// A finite number (an integer of any radix, or a float).
    fn number_value(&mut self, v: &Value<'_>, key: &str) -> Option<f64> {
        let x = match v.get_ref() {
            DeValue::Float(f) => f.as_str().parse::<f64>().ok(),
            DeValue::Integer(i) => parse_integer(i.as_str(), i.radix()),
            _ => {
                self.wrong_type(v, key, "a number");
                return None;
            }
        };
        match x {
            Some(x) if x.is_finite() => Some(x),
            _ => {
                self.error(span_of(v), format!("`{key}` must be a finite number"));
                None
            }
        }
    }

    /// A list of numbers of any length.
    fn numbers_value(&mut self, v: &Value<'_>, key: &str) -> Option<Vec<f64>> {
        let DeValue::Array(items) = v.get_ref() else {
            self.wrong_type(v, key, "an array of numbers");
            return None;
        };
        let mut out = Vec::with_capacity(items.len());
        let mut ok = true;
        for item in items.iter() {
            match self.number_value(item, key) {
                Some(x) => out.push(x),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    /// Three numbers, `[x, y, z]`.
    fn vec3_value(&mut self, v: &Value<'_>, key: &str) -> Option<[f64; 3]> {
        let xs = self.numbers_value(v, key)?;
        match <[f64; 3]>::try_from(xs.as_slice()) {
            Ok(a) => Some(a),
            Err(_) => {
                self.error_hint(
                    span_of(v),
                    format!("`{key}` must have 3 components, found {}", xs.len()),
                    "write it as [x, y, z]",
                );
                None
            }
        }
    }

    /// The tables of an array of tables (`[[key]]`, or an inline array of tables), each with
    /// its place.
    fn tables<'t, 'i>(&mut self, v: &'t Value<'i>, key: &str) -> Vec<(&'t Table<'i>, Span)> {
        let DeValue::Array(items) = v.get_ref() else {
            self.wrong_type(v, key, &format!("an array of tables (write `[[{key}]]`)"));
            return Vec::new();
        };
        let mut out = Vec::new();
        for item in items.iter() {
            match item.get_ref() {
                DeValue::Table(t) => out.push((t, span_of(item))),
                _ => self.wrong_type(item, key, "a table"),
            }
        }
        out
    }
}
