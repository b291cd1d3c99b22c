//! Where a scenario came from and what is wrong with it: [`ScenarioError`]
//! (file, line, dotted key, message) and [`Origin`] (the file and the line
//! of every key, kept with a parsed scenario for the errors found later).

use std::fmt;

use super::KeyLines;
use crate::limits::shown;

/// A scenario that could not be loaded: where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// The file, when loaded from one.
    pub file: Option<String>,
    /// 1-based line of the offending key, when known.
    pub line: Option<usize>,
    /// Dotted key, e.g. `ofastsmc.rho` or `fault[0].factor`, when known.
    pub key: Option<String>,
    /// What is wrong, with the allowed range.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(file), Some(line)) => write!(f, "{file}:{line}: ")?,
            (Some(file), None) => write!(f, "{file}: ")?,
            (None, Some(line)) => write!(f, "line {line}: ")?,
            (None, None) => {}
        }
        match &self.key {
            // "key `a.b` = 2 is not allowed: ..." reads as one sentence.
            Some(key) if self.message.starts_with('=') => write!(f, "key `{key}` {}", self.message),
            Some(key) => write!(f, "key `{key}`: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// Where a scenario came from: its file and the line of each of its keys,
/// so that an error found after parsing (building a controller, a limit
/// of a command) still names the line. It is not part of the scenario's
/// value: two scenarios that differ only in their origin are equal.
#[derive(Debug, Clone, Default)]
pub struct Origin {
    /// The file, when loaded from one.
    pub file: Option<String>,
    /// The line of every key present in the file.
    pub lines: KeyLines,
}

impl PartialEq for Origin {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl Origin {
    /// The line of the dotted `key`, or of the nearest enclosing key the
    /// file has (a section header when the key itself is a default).
    pub fn line(&self, key: &str) -> Option<usize> {
        let mut k = key;
        loop {
            if let Some(&line) = self.lines.get(k) {
                return Some(line);
            }
            k = &k[..k.rfind(['.', '['])?];
        }
    }

    /// An error at the dotted `key`, with its file and line.
    pub fn error(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            file: self.file.clone(),
            line: self.line(key),
            key: Some(key.to_string()),
            message: message.into(),
        }
    }

    /// `` `key` = value (line N)``, to cite a second key in a message.
    pub fn cite(&self, key: &str, value: f64) -> String {
        match self.lines.get(key) {
            Some(line) => format!("`{key}` = {} (line {line})", shown(value)),
            None => format!("`{key}` = {} (the default)", shown(value)),
        }
    }
}
