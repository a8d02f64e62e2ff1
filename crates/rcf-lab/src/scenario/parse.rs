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

impl Scenario {
    /// Reads and checks a scenario file (relative paths in it are taken from its directory).
    pub fn from_file(path: &Path) -> Result<Scenario, ScenarioError> {
        let text =
            std::fs::read_to_string(path).map_err(|error| ScenarioError::Io { path: path.to_path_buf(), error })?;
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
