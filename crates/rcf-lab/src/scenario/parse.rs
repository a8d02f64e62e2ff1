//! Reading a scenario: TOML text → a checked [`Scenario`] that remembers where it came from (for
//! error lines and relative paths).

use super::spans::{line_col, split_message, SourceMap};
use super::{Scenario, ScenarioError};
use std::path::{Path, PathBuf};

/// Where a scenario came from: for error messages and relative paths.
#[derive(Debug, Clone)]
pub(super) struct Origin {
    /// File name for messages.
    pub(super) file: String,
    /// Stem of the file (default name).
    pub(super) stem: Option<String>,
    /// Directory relative paths are resolved against.
    pub(super) dir: PathBuf,
    /// Spans of the document's keys.
    pub(super) map: SourceMap,
}

impl Default for Origin {
    fn default() -> Self {
        Self { file: "scenario".into(), stem: None, dir: PathBuf::new(), map: SourceMap::default() }
    }
}

/// The largest scenario file [`Scenario::from_file`] reads \[bytes\] (1 MiB).
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// The text of `path`, an error if it has more than `limit` bytes (a scenario or robot file has
/// at most [`MAX_SCENARIO_BYTES`]).
pub(crate) fn read_bounded(path: &Path, limit: u64) -> std::io::Result<String> {
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(path)?.take(limit + 1).read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        let msg = format!("expected a file of at most {limit} bytes, found a larger one");
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidData, msg));
    }
    Ok(text)
}

impl Scenario {
    /// Reads and checks a scenario file of at most [`MAX_SCENARIO_BYTES`] (relative paths in it
    /// are taken from its directory).
    pub fn from_file(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = read_bounded(path, MAX_SCENARIO_BYTES)
            .map_err(|error| ScenarioError::Io { path: path.to_path_buf(), error })?;
        let mut s = Self::parse(&text, &path.display().to_string())?;
        s.origin.stem = path.file_stem().map(|x| x.to_string_lossy().into_owned());
        s.origin.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Ok(s)
    }

    /// Parses and checks scenario text; `file` names it in error messages. Relative paths are
    /// taken from the working directory.
    pub fn parse(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let map = SourceMap::new(text).map_err(|e| {
            let (line, column) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
            ScenarioError::Syntax {
                file: file.to_string(),
                line,
                column,
                message: e.message().trim().replace('\n', "; "),
            }
        })?;
        check_shape(text, file, &map)?;
        let mut s: Scenario = toml::from_str(text).map_err(|e| {
            let (key, line) = match e.span() {
                Some(sp) => (map.path_at(sp.start), Some(map.line_col(sp.start).0)),
                None => (String::new(), None),
            };
            let (expected, found) = split_message(e.message());
            ScenarioError::Invalid { file: file.to_string(), key, line, expected, found }
        })?;
        s.origin = Origin { file: file.to_string(), stem: None, dir: PathBuf::new(), map };
        s.validate()?;
        s.check_starts_within_duration()?;
        Ok(s)
    }

    /// The run's name: `name`, else the file's stem, else `scenario`.
    pub fn name(&self) -> &str {
        self.name.as_deref().or(self.origin.stem.as_deref()).unwrap_or("scenario")
    }

    /// The file name used in messages.
    pub fn file(&self) -> &str {
        &self.origin.file
    }
}

/// Checks what serde's messages would misname: a section written as an array of tables
/// (`[[gait]]`, which serde reads as a list of the section's fields in order) or a table
/// written as a table (`[disturbance]`), and a TOML datetime (which serde shows as an internal
/// map) anywhere.
fn check_shape(text: &str, file: &str, map: &SourceMap) -> Result<(), ScenarioError> {
    let Ok(doc) = toml::from_str::<toml::Table>(text) else { return Ok(()) };
    let invalid = |key: &str, expected: &str, found: &str| ScenarioError::Invalid {
        file: file.to_string(),
        key: key.to_string(),
        line: map.line_of(key),
        expected: expected.to_string(),
        found: found.to_string(),
    };
    for (k, v) in &doc {
        let found = kind(v);
        match k.as_str() {
            "robot" | "terrain" | "gait" | "controller" | "sensors" | "log" | "expect" if !v.is_table() => {
                return Err(invalid(k, &format!("a table `[{k}]`"), found));
            }
            "disturbance" if !v.is_array() => {
                return Err(invalid(k, "an array of tables `[[disturbance]]`", found));
            }
            _ => {}
        }
    }
    let mut stack: Vec<(String, &toml::Value)> = doc.iter().map(|(k, v)| (k.clone(), v)).collect();
    while let Some((path, v)) = stack.pop() {
        match v {
            toml::Value::Datetime(_) => {
                return Err(invalid(&path, "a value of the key's type (no key takes a date)", "a TOML datetime"));
            }
            toml::Value::Table(t) => stack.extend(t.iter().map(|(k, v)| (format!("{path}.{k}"), v))),
            toml::Value::Array(a) => stack.extend(a.iter().enumerate().map(|(i, v)| (format!("{path}[{i}]"), v))),
            _ => {}
        }
    }
    Ok(())
}

/// How a TOML value's kind reads in an error message.
fn kind(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::Table(_) => "a table",
        toml::Value::Array(a) if a.iter().all(toml::Value::is_table) && !a.is_empty() => "an array of tables",
        toml::Value::Array(_) => "an array",
        toml::Value::Datetime(_) => "a TOML datetime",
        toml::Value::String(_) => "a string",
        _ => "a number or boolean",
    }
}
