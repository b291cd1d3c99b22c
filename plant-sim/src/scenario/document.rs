//! A TOML file with the place of every key: parsing, the strict checks
//! serde does not make (duplicate keys named, array lengths and element
//! types), deserialisation with every error at the offending key's own
//! line, and the line of any dotted key (`fault[0].factor`) for the checks
//! that come after. Shared by scenario files and the sweep's ranges file.

use std::collections::BTreeMap;
use std::ops::Range;

use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::ScenarioError;

/// A parsed TOML text and its spans.
pub struct Document<'a> {
    text: &'a str,
    root: Spanned<DeTable<'a>>,
}

/// The line (1-based) of a dotted key, for every key of a document.
pub type KeyLines = BTreeMap<String, usize>;

fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

fn error(line: Option<usize>, key: Option<String>, message: String) -> ScenarioError {
    ScenarioError {
        file: None,
        line,
        key,
        message,
    }
}

/// What a TOML value is, as an error message says it.
fn kind(v: &DeValue<'_>) -> &'static str {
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

impl<'a> Document<'a> {
    /// Parses `text`; a syntax error or a duplicate key is reported at its
    /// line, a duplicate key by name.
    pub fn parse(text: &'a str) -> Result<Self, ScenarioError> {
        let root = DeTable::parse(text).map_err(|e| {
            let offset = e.span().map(|s| s.start);
            let line = offset.map(|o| line_of(text, o));
            let message = e.message().trim().replace('\n', "; ");
            match (e.span(), message.starts_with("duplicate key")) {
                (Some(span), true) => {
                    let key = duplicate_key(text, span);
                    error(
                        line,
                        Some(key),
                        "is defined twice: each key may appear once".into(),
                    )
                }
                _ => error(line, None, message),
            }
        })?;
        Ok(Self { text, root })
    }

    /// The line of every key (a table's: its header; an array element's:
    /// its own).
    pub fn lines(&self) -> KeyLines {
        fn walk(doc: &Document<'_>, table: &DeTable<'_>, prefix: &str, out: &mut KeyLines) {
            for (k, v) in table {
                let path = if prefix.is_empty() {
                    k.get_ref().to_string()
                } else {
                    format!("{prefix}.{}", k.get_ref())
                };
                out.insert(path.clone(), line_of(doc.text, k.span().start));
                doc.walk_value(v, &path, out);
            }
        }
        let mut out = KeyLines::new();
        walk(self, self.root.get_ref(), "", &mut out);
        out
    }

    fn walk_value(&self, v: &Spanned<DeValue<'_>>, path: &str, out: &mut KeyLines) {
        match v.get_ref() {
            DeValue::Table(t) => {
                for (k, child) in t {
                    let p = format!("{path}.{}", k.get_ref());
                    out.insert(p.clone(), line_of(self.text, k.span().start));
                    self.walk_value(child, &p, out);
                }
            }
            DeValue::Array(a) => {
                for (i, child) in a.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    out.insert(p.clone(), line_of(self.text, child.span().start));
                    self.walk_value(child, &p, out);
                }
            }
            _ => {}
        }
    }

    /// `true` if the document has the dotted key `section.key`.
    pub fn has(&self, section: &str, key: &str) -> bool {
        match self.root.get_ref().get(section).map(|v| v.get_ref()) {
            Some(DeValue::Table(t)) => t.get(key).is_some(),
            _ => false,
        }
    }

    /// The string value of the dotted key `section.key`, if it is a string.
    pub fn string(&self, section: &str, key: &str) -> Option<String> {
        match self.root.get_ref().get(section).map(|v| v.get_ref()) {
            Some(DeValue::Table(t)) => match t.get(key).map(|v| v.get_ref()) {
                Some(DeValue::String(s)) => Some(s.to_string()),
                _ => None,
            },
            _ => None,
        }
    }

    /// Checks every array of values (arrays of tables aside): exactly `len`
    /// elements (`what` says why, e.g. "one per joint"), each a number.
    /// serde alone would drop extra elements unread.
    pub fn check_arrays(&self, len: usize, what: &str) -> Result<(), ScenarioError> {
        let lines = self.lines();
        let at =
            |key: &str, message: String| error(lines.get(key).copied(), Some(key.into()), message);
        fn walk(
            v: &Spanned<DeValue<'_>>,
            path: &str,
            len: usize,
            what: &str,
            at: &dyn Fn(&str, String) -> ScenarioError,
        ) -> Result<(), ScenarioError> {
            match v.get_ref() {
                DeValue::Table(t) => {
                    for (k, child) in t {
                        walk(child, &format!("{path}.{}", k.get_ref()), len, what, at)?;
                    }
                }
                DeValue::Array(a)
                    if !a.is_empty()
                        && a.iter().all(|e| matches!(e.get_ref(), DeValue::Table(_))) =>
                {
                    for (i, child) in a.iter().enumerate() {
                        walk(child, &format!("{path}[{i}]"), len, what, at)?;
                    }
                }
                // An empty array: no terms, or serde's own length error.
                DeValue::Array(a) if a.is_empty() => {}
                DeValue::Array(a) => {
                    if a.len() != len {
                        return Err(at(
                            path,
                            format!("has {} elements: must have {len} ({what})", a.len()),
                        ));
                    }
                    for (i, e) in a.iter().enumerate() {
                        if !matches!(e.get_ref(), DeValue::Integer(_) | DeValue::Float(_)) {
                            return Err(at(
                                &format!("{path}[{i}]"),
                                format!("is {}: must be a number", kind(e.get_ref())),
                            ));
                        }
                    }
                }
                _ => {}
            }
            Ok(())
        }
        for (k, v) in self.root.get_ref() {
            walk(v, k.get_ref(), len, what, &at)?;
        }
        Ok(())
    }

    /// Deserialises the document; an error names the key and its own line
    /// (for an error inside a table, the table's key that the message
    /// names or whose value it describes).
    pub fn deserialize<T: DeserializeOwned>(&self) -> Result<T, ScenarioError> {
        toml::from_str(self.text).map_err(|e| {
            let message = e.message().trim().replace('\n', "; ");
            let Some(offset) = e.span().map(|s| s.start) else {
                return error(None, None, message);
            };
            let found = self.value_at(offset);
            let (key, line) = match found {
                Some((path, v)) => match self.child_named_by(v.get_ref(), &message) {
                    Some((k, child_line)) => (Some(format!("{path}.{k}")), child_line),
                    None => {
                        let line = self.lines().get(&path).copied();
                        (
                            Some(path),
                            line.unwrap_or_else(|| line_of(self.text, offset)),
                        )
                    }
                },
                None => (None, line_of(self.text, offset)),
            };
            error(Some(line), key, message)
        })
    }

    /// The dotted key and value of the innermost value whose span contains
    /// `offset`. Every child is searched, since a table opened by a
    /// `[header]` has a span that covers the header only, not its keys.
    fn value_at(&self, offset: usize) -> Option<(String, &Spanned<DeValue<'a>>)> {
        fn search<'v, 'a>(
            value: &'v Spanned<DeValue<'a>>,
            offset: usize,
            path: String,
        ) -> Option<(String, &'v Spanned<DeValue<'a>>)> {
            let inner = match value.get_ref() {
                DeValue::Table(t) => t.iter().find_map(|(k, v)| {
                    let p = format!("{path}.{}", k.get_ref());
                    if k.span().contains(&offset) {
                        // At the key itself (an unknown field).
                        return Some((p, v));
                    }
                    search(v, offset, p)
                }),
                DeValue::Array(a) => a
                    .iter()
                    .enumerate()
                    .find_map(|(i, v)| search(v, offset, format!("{path}[{i}]"))),
                _ => None,
            };
            inner.or_else(|| value.span().contains(&offset).then_some((path, value)))
        }
        self.root.get_ref().iter().find_map(|(k, v)| {
            if k.span().contains(&offset) {
                return Some((k.get_ref().to_string(), v));
            }
            search(v, offset, k.get_ref().to_string())
        })
    }

    /// For an error reported at a whole table (serde reports a tagged
    /// table's errors so): the child key the message names (`unknown field
    /// `x``) or whose value it describes (`invalid type: string "x"`), and
    /// its line.
    fn child_named_by(&self, v: &DeValue<'_>, message: &str) -> Option<(String, usize)> {
        let DeValue::Table(t) = v else { return None };
        let line = |k: &Spanned<std::borrow::Cow<'_, str>>| line_of(self.text, k.span().start);
        if let Some(rest) = message.strip_prefix("unknown field `") {
            let name = rest.split('`').next()?;
            return t
                .iter()
                .find(|(k, _)| k.get_ref() == name)
                .map(|(k, _)| (name.to_string(), line(k)));
        }
        let rest = message
            .strip_prefix("invalid type: ")
            .or_else(|| message.strip_prefix("invalid value: "))?;
        let shown = rest.split(", expected").next()?;
        let (kind_word, raw) = [
            ("string ", "string"),
            ("integer ", "integer"),
            ("floating point ", "float"),
            ("boolean ", "boolean"),
            ("sequence", "array"),
            ("map", "table"),
        ]
        .into_iter()
        .find_map(|(prefix, k)| shown.strip_prefix(prefix).map(|r| (k, r.trim_matches('`'))))?;
        let matches_kind = |v: &DeValue<'_>| {
            matches!(
                (kind_word, v),
                ("string", DeValue::String(_))
                    | ("integer", DeValue::Integer(_))
                    | ("float", DeValue::Float(_))
                    | ("boolean", DeValue::Boolean(_))
                    | ("array", DeValue::Array(_))
                    | ("table", DeValue::Table(_))
            )
        };
        let candidates: Vec<_> = t
            .iter()
            .filter(|(_, v)| matches_kind(v.get_ref()))
            .collect();
        let exact = candidates.iter().find(|(_, v)| {
            let span: Range<usize> = v.span();
            self.text.get(span).is_some_and(|s| s.trim() == raw)
        });
        exact
            .or_else(|| candidates.first())
            .map(|(k, _)| (k.get_ref().to_string(), line(k)))
    }
}

/// The dotted name of the key a "duplicate key" error points at: the key's
/// text at `span`, after the header of the table it is in.
fn duplicate_key(text: &str, span: Range<usize>) -> String {
    let raw = text.get(span.clone()).unwrap_or("").trim();
    let name = raw.trim_matches(|c| c == '[' || c == ']').trim();
    let name = name.split('=').next().unwrap_or(name).trim();
    if raw.starts_with('[') {
        return name.to_string();
    }
    let header = text[..span.start.min(text.len())]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| {
            let l = l.split('#').next().unwrap_or(l).trim();
            l.trim_matches(|c| c == '[' || c == ']').trim().to_string()
        });
    match header {
        Some(h) if !h.is_empty() => format!("{h}.{name}"),
        _ => name.to_string(),
    }
}
