//! The tick log of `hfm rig run`, opened before anything is computed or
//! touches the hardware: an unusable path is bad input (exit 2), named.

use crate::exit::UsageError;
use anyhow::Result;
use std::fs::{File, OpenOptions};
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

/// The open log. A file this run created is removed again if the run never
/// starts ([`Self::start`] not called): no empty log is left behind.
#[derive(Debug)]
pub struct LogFile {
    file: Option<File>,
    path: PathBuf,
    created: bool,
    flag: &'static str,
}

impl LogFile {
    /// Opens `path` for writing (a new file; an existing one only with
    /// `overwrite`, and left as it is until [`Self::start`]).
    pub fn open(path: &Path, overwrite: bool) -> Result<Self> {
        Self::open_for("--log", path, overwrite)
    }

    /// As [`Self::open`] for the file of flag `flag` (named in the messages).
    pub fn open_for(flag: &'static str, path: &Path, overwrite: bool) -> Result<Self> {
        let existed = path.exists();
        if existed && !overwrite {
            return Err(UsageError(format!(
                "{flag} {}: the file exists (a previous run's?); --overwrite replaces it",
                path.display()
            ))
            .into());
        }
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            // Emptied only when the run starts (Self::start).
            .truncate(false)
            .create_new(!overwrite)
            .open(path)
            .map_err(|e| {
                let why = match e.kind() {
                    ErrorKind::IsADirectory => "a directory".to_string(),
                    _ => e.to_string(),
                };
                UsageError(format!(
                    "{flag} {}: cannot be written ({why})",
                    path.display()
                ))
            })?;
        Ok(Self {
            file: Some(file),
            path: path.to_path_buf(),
            created: !existed,
            flag,
        })
    }

    /// The run starts: the file is emptied (with --overwrite) and kept.
    pub fn start(mut self) -> Result<File> {
        let file = self.file.take().expect("opened");
        file.set_len(0).map_err(|e| {
            UsageError(format!(
                "{} {}: cannot be emptied ({e})",
                self.flag,
                self.path.display()
            ))
        })?;
        self.created = false;
        Ok(file)
    }
}

impl Drop for LogFile {
    fn drop(&mut self) {
        if self.created {
            drop(self.file.take());
            let _ = std::fs::remove_file(&self.path);
        }
    }
}
