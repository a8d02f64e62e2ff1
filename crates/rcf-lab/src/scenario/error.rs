//! [`ScenarioError`]: why a scenario could not be read, checked, built or run, and the helpers
//! that make one name a dotted key and its line.

use super::Scenario;
use std::path::PathBuf;
use thiserror::Error;

/// Why a scenario could not be read, checked, built or run.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (in the message, so not also a `source()`).
        error: std::io::Error,
    },
    /// The text is not valid TOML.
    #[error("{file}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        /// File name (or the name given to [`Scenario::parse`]).
        file: String,
        /// Line, from 1.
        line: usize,
        /// Column (characters), from 1.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// A key with a wrong name, type or value (also a valid file that cannot be built, e.g. a
    /// URDF robot the controller cannot drive).
    #[error("{}: `{}`: expected {expected}, found {found}", location(file, *line), super::spans::display_key(key))]
    Invalid {
        /// File name.
        file: String,
        /// Dotted path of the key (`gait.duty_factor`, `disturbance[0].at`; empty: top level).
        key: String,
        /// Line of the key in the file, from 1 (`None` when the value did not come from the file,
        /// e.g. a field changed in code after parsing).
        line: Option<usize>,
        /// What a valid value is.
        expected: String,
        /// What was found.
        found: String,
    },
    /// The scenario cannot run on the engine asked for.
    #[error(transparent)]
    Engine(#[from] crate::engines::EngineError),
    /// The simulation failed during the run.
    #[error("{file}: the simulation failed at t = {time} s: {error}")]
    Step {
        /// File name.
        file: String,
        /// Simulated time of the failure \[s\].
        time: f64,
        /// The controller's or the simulator's error (in the message, so not also a `source()`).
        error: crate::closed_loop::LoopError,
    },
}

fn location(file: &str, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("{file}:{l}"),
        None => file.to_string(),
    }
}

impl ScenarioError {
    /// The line the error points at, if any.
    pub fn line(&self) -> Option<usize> {
        match self {
            ScenarioError::Syntax { line, .. } => Some(*line),
            ScenarioError::Invalid { line, .. } => *line,
            _ => None,
        }
    }

    /// The dotted key the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

impl Scenario {
    /// An [`ScenarioError::Invalid`] for `key` (a dotted path), at the key's line in the file.
    pub(super) fn err(&self, key: &str, expected: impl Into<String>, found: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.origin.file.clone(),
            key: key.to_string(),
            line: self.origin.map.line_of(key),
            expected: expected.into(),
            found: found.into(),
        }
    }

    /// `Ok` if `v` is finite and `ok`, else an error for `key` expecting `expected`.
    pub(super) fn check(&self, key: &str, v: f64, ok: bool, expected: &str) -> Result<(), ScenarioError> {
        if v.is_finite() && ok {
            Ok(())
        } else {
            Err(self.err(key, expected, fmt_num(v)))
        }
    }
}

/// A number as an error message shows it.
pub(super) fn fmt_num(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else {
        format!("{v}")
    }
}
