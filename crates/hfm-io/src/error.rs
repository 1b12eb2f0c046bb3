//! The one error type of the io crate: every variant names the file and the
//! offending key or value.

use crate::recording::{C3dProblem, CsvProblem};
use std::io;
use std::path::PathBuf;
use thiserror::Error;

/// Errors from reading scenario files and recordings and writing outputs.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// A scenario file could not be read.
    #[error("cannot read scenario file {}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: io::Error,
    },
    /// A scenario file is not valid TOML, has an unknown key or a value of
    /// the wrong type. `message` names the key or the value.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Line of the offending text, 1-based (0: unknown).
        line: usize,
        /// Column of the offending text, 1-based (0: unknown).
        column: usize,
        /// The parser's message, on one line.
        message: String,
    },
    /// Two keys of a scenario file that cannot be given together, or one
    /// that needs another.
    #[error("{}: [run] {key}: {problem}", path.display())]
    Conflict {
        /// The file.
        path: PathBuf,
        /// The offending key.
        key: &'static str,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// Creating, writing or renaming an output failed.
    #[error("cannot {action} {target}")]
    Write {
        /// The output (`-` for stdout).
        target: String,
        /// What was being done: "create", "write", "rename into place", ...
        action: &'static str,
        /// Why.
        #[source]
        source: io::Error,
    },
    /// An output cannot be written where it is named (a missing folder, a
    /// folder given as a file, a read-only place); found before any work.
    #[error("cannot write {target}: {problem}")]
    OutputPath {
        /// The output as named.
        target: String,
        /// Why not.
        problem: String,
    },
    /// A recording file (CSV or C3D) could not be read from disk.
    #[error("cannot read recording {}", path.display())]
    ReadRecording {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: io::Error,
    },
    /// A CSV recording has a bad header, cell or time column.
    #[error("{}:{line}: {problem}", path.display())]
    RecordingCsv {
        /// The file.
        path: PathBuf,
        /// 1-based line of the file (0: the file as a whole).
        line: usize,
        /// What is wrong, with the offending column and value.
        problem: CsvProblem,
    },
    /// A calibration file cannot be read, or its keys or values are wrong.
    #[error("calibration {}: {problem}", path.display())]
    Calibration {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// A recording does not give what the fit needs (the marker, the
    /// torque, the base markers).
    #[error("{}: {problem}", path.display())]
    Observe {
        /// The file.
        path: PathBuf,
        /// What is missing or wrong.
        problem: crate::recording::ObserveProblem,
    },
    /// A C3D file is truncated, corrupt or of an unsupported kind.
    #[error("{}: {problem}", path.display())]
    C3d {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: C3dProblem,
    },
    /// A table (`hfm plot --input`) could not be read from disk.
    #[error("cannot read {}", path.display())]
    ReadTable {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: io::Error,
    },
    /// A table has a missing column, a bad cell or no data.
    #[error("{}: {problem}", path.display())]
    Table {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the offending column, row or value.
        problem: String,
    },
    /// A part file (`hfm merge`) cannot be read, is not a part, or does not
    /// belong with the others.
    #[error("{}: {problem}", path.display())]
    Part {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// A JSON document could not be serialized.
    #[error("cannot serialize the JSON summary")]
    Json(#[from] serde_json::Error),
}

impl Error {
    /// Whether the error is the user's input (a bad or unreadable scenario
    /// file or recording) rather than a failure while running or writing.
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            Error::Read { .. }
                | Error::OutputPath { .. }
                | Error::Parse { .. }
                | Error::Conflict { .. }
                | Error::ReadRecording { .. }
                | Error::RecordingCsv { .. }
                | Error::Observe { .. }
                | Error::Calibration { .. }
                | Error::C3d { .. }
                | Error::ReadTable { .. }
                | Error::Table { .. }
                | Error::Part { .. }
        )
    }

    /// Whether the error is a write to a closed pipe (`hfm ... | head`),
    /// which a command-line tool treats as success.
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, Error::Write { source, .. } if source.kind() == io::ErrorKind::BrokenPipe)
    }
}

/// Result alias of the io crate.
pub type Result<T> = std::result::Result<T, Error>;
