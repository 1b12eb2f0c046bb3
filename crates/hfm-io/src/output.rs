//! Where outputs go: stdout, or a file that appears only when complete.
//!
//! A file is written to a temporary file beside it and renamed into place by
//! [`Output::commit`], so a run that fails half-way leaves an existing file
//! untouched and no partial file behind. A target that exists and is not a
//! regular file (`/dev/null`, a FIFO, a terminal) is written in place: a
//! rename would replace the device by a file.

use crate::error::{Error, Result};
use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, StdoutLock, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An output as the user names it: `-` is stdout, anything else a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OutputTarget {
    /// Standard output.
    Stdout,
    /// A file, replaced atomically.
    File(PathBuf),
}

impl OutputTarget {
    /// `-` is stdout, anything else a path.
    pub fn parse(s: &str) -> Self {
        if s == "-" {
            OutputTarget::Stdout
        } else {
            OutputTarget::File(PathBuf::from(s))
        }
    }

    /// Whether this is stdout.
    pub fn is_stdout(&self) -> bool {
        matches!(self, OutputTarget::Stdout)
    }

    /// Start writing: a locked, buffered stdout, or a new temporary file in
    /// the directory of the target.
    pub fn open(&self) -> Result<Output> {
        match self {
            OutputTarget::Stdout => Ok(Output {
                inner: Inner::Stdout(BufWriter::new(io::stdout().lock())),
            }),
            OutputTarget::File(dest) if is_special(dest) => {
                let file = OpenOptions::new()
                    .write(true)
                    .open(dest)
                    .map_err(|source| Error::Write {
                        target: dest.display().to_string(),
                        action: "open",
                        source,
                    })?;
                Ok(Output {
                    inner: Inner::Special {
                        file: BufWriter::new(file),
                        dest: dest.clone(),
                    },
                })
            }
            OutputTarget::File(dest) => {
                let unusable = |problem: String| Error::OutputPath {
                    target: dest.display().to_string(),
                    problem,
                };
                if dest.is_dir() {
                    return Err(unusable("it is a folder; name a file in it".into()));
                }
                let (file, tmp) = create_temp_beside(dest).map_err(|e| {
                    unusable(match e.kind() {
                        _ if !folder_of(dest).is_dir() => "its folder does not exist".into(),
                        io::ErrorKind::PermissionDenied => "its folder is not writable".into(),
                        _ => format!("no file can be created in its folder ({e})"),
                    })
                })?;
                Ok(Output {
                    inner: Inner::File {
                        file: Some(BufWriter::new(file)),
                        tmp,
                        dest: dest.clone(),
                    },
                })
            }
        }
    }
}

impl std::str::FromStr for OutputTarget {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Ok(Self::parse(s))
    }
}

impl fmt::Display for OutputTarget {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            OutputTarget::Stdout => f.write_str("-"),
            OutputTarget::File(p) => write!(f, "{}", p.display()),
        }
    }
}

/// An open output; see the module docs. Dropping it without
/// [`Output::commit`] discards a file output.
#[derive(Debug)]
pub struct Output {
    inner: Inner,
}

/// Whether `path` exists and is neither a regular file nor a directory.
fn is_special(path: &Path) -> bool {
    fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

#[derive(Debug)]
enum Inner {
    Stdout(BufWriter<StdoutLock<'static>>),
    /// A device or FIFO, written in place.
    Special {
        file: BufWriter<File>,
        dest: PathBuf,
    },
    File {
        /// `None` once closed.
        file: Option<BufWriter<File>>,
        tmp: PathBuf,
        dest: PathBuf,
    },
}

impl Output {
    /// Finish: flush stdout, or flush, sync and rename the temporary file
    /// over the target.
    pub fn commit(mut self) -> Result<()> {
        match &mut self.inner {
            Inner::Stdout(w) => w.flush().map_err(|source| Error::Write {
                target: "-".into(),
                action: "write to",
                source,
            }),
            Inner::Special { file, dest } => file.flush().map_err(|source| Error::Write {
                target: dest.display().to_string(),
                action: "write to",
                source,
            }),
            Inner::File { file, tmp, dest } => {
                let target = || dest.display().to_string();
                let w = file.take().expect("an output is committed once");
                let f = w.into_inner().map_err(|e| Error::Write {
                    target: target(),
                    action: "write",
                    source: e.into_error(),
                })?;
                f.sync_all().map_err(|source| Error::Write {
                    target: target(),
                    action: "write",
                    source,
                })?;
                drop(f);
                fs::rename(&*tmp, &*dest).map_err(|source| Error::Write {
                    target: target(),
                    action: "rename the finished output into place as",
                    source,
                })?;
                // Renamed: nothing left to remove on drop.
                crate::temporaries::unregister(tmp);
                tmp.clear();
                Ok(())
            }
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.inner {
            Inner::Stdout(w) => w.write(buf),
            Inner::Special { file, .. } => file.write(buf),
            Inner::File { file: Some(w), .. } => w.write(buf),
            Inner::File { file: None, .. } => Err(closed()),
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match &mut self.inner {
            Inner::Stdout(w) => w.write_all(buf),
            Inner::Special { file, .. } => file.write_all(buf),
            Inner::File { file: Some(w), .. } => w.write_all(buf),
            Inner::File { file: None, .. } => Err(closed()),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match &mut self.inner {
            Inner::Stdout(w) => w.flush(),
            Inner::Special { file, .. } => file.flush(),
            Inner::File { file: Some(w), .. } => w.flush(),
            Inner::File { file: None, .. } => Err(closed()),
        }
    }
}

fn closed() -> io::Error {
    io::Error::other("output already committed")
}

impl Drop for Output {
    fn drop(&mut self) {
        if let Inner::File { file, tmp, .. } = &mut self.inner {
            // Close before removing (Windows cannot remove an open file).
            drop(file.take());
            if !tmp.as_os_str().is_empty() {
                let _ = fs::remove_file(&*tmp);
                crate::temporaries::unregister(tmp);
            }
        }
    }
}

/// The folder a path names its file in (`.` for a bare name).
fn folder_of(dest: &Path) -> &Path {
    match dest.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Create `.<name>.<pid>-<n>.tmp` in the directory of `dest`.
fn create_temp_beside(dest: &Path) -> io::Result<(File, PathBuf)> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = dest.file_name().ok_or_else(|| {
        io::Error::new(io::ErrorKind::InvalidInput, "the output path names no file")
    })?;
    let dir = folder_of(dest);
    let mut last = None;
    for _ in 0..100 {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".{}-{n}.tmp", std::process::id()));
        let tmp = dir.join(tmp_name);
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) if crate::temporaries::register(&tmp, false) => return Ok((f, tmp)),
            Ok(f) => {
                drop(f);
                let _ = fs::remove_file(&tmp);
                return Err(crate::temporaries::ending());
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| io::Error::other("no free temporary file name")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn parse_dash_is_stdout() {
        assert_eq!(OutputTarget::parse("-"), OutputTarget::Stdout);
        assert_eq!(
            OutputTarget::parse("out.csv"),
            OutputTarget::File("out.csv".into())
        );
        assert_eq!(OutputTarget::parse("./-").to_string(), "./-");
    }

    #[test]
    fn commit_replaces_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("out.csv");
        fs::write(&dest, "old").unwrap();
        let mut out = OutputTarget::File(dest.clone()).open().unwrap();
        out.write_all(b"new").unwrap();
        // Not yet in place while writing.
        assert_eq!(fs::read_to_string(&dest).unwrap(), "old");
        assert_eq!(entries(dir.path()).len(), 2);
        out.commit().unwrap();
        assert_eq!(fs::read_to_string(&dest).unwrap(), "new");
        assert_eq!(entries(dir.path()), vec!["out.csv"]);
    }

    #[test]
    fn failed_write_leaves_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("out.csv");
        fs::write(&dest, "old").unwrap();
        {
            let mut out = OutputTarget::File(dest.clone()).open().unwrap();
            out.write_all(b"partial").unwrap();
            // The run fails here: the output is dropped, not committed.
        }
        assert_eq!(fs::read_to_string(&dest).unwrap(), "old");
        assert_eq!(
            entries(dir.path()),
            vec!["out.csv"],
            "temporary file left behind"
        );
    }

    #[test]
    fn missing_directory_is_an_error_naming_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("no/such/dir/out.csv");
        let e = OutputTarget::File(dest).open().unwrap_err();
        assert!(e.is_input(), "an unusable output path is bad input");
        assert!(e.to_string().contains("no/such/dir/out.csv"), "{e}");
        assert!(e.to_string().contains("folder does not exist"), "{e}");
    }

    #[test]
    fn a_folder_named_as_the_output_is_bad_input_before_any_work() {
        let dir = tempfile::tempdir().unwrap();
        let e = OutputTarget::File(dir.path().to_path_buf())
            .open()
            .unwrap_err();
        assert!(e.is_input());
        assert!(e.to_string().contains("is a folder"), "{e}");
        assert!(entries(dir.path()).is_empty(), "nothing created");
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_written_in_place_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.is_ok_and(|s| s.success()) {
            eprintln!("no mkfifo: skipped");
            return;
        }
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || fs::read(&fifo).unwrap())
        };
        let mut out = OutputTarget::File(fifo.clone()).open().unwrap();
        out.write_all(b"t,x\n0,1\n").unwrap();
        out.commit().unwrap();
        assert_eq!(reader.join().unwrap(), b"t,x\n0,1\n");
        assert!(fs::metadata(&fifo).unwrap().file_type().is_fifo());
        assert_eq!(entries(dir.path()), ["pipe"]);
    }
}
