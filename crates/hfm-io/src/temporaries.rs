//! The temporary files and folders that exist right now, so that an
//! interrupted run leaves none behind.
//!
//! [`crate::Output`] registers its temporary file here while it is written;
//! [`StagingDir`] registers a folder whose contents are moved into place at
//! the end (`hfm paper`). On SIGINT, SIGTERM or SIGHUP a front-end calls
//! [`remove_all`] before it exits: after that nothing new can be registered,
//! so a file created in the meantime removes itself.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

struct Live {
    /// `(path, is a folder)`.
    paths: Vec<(PathBuf, bool)>,
    /// Set by [`remove_all`]: the process is ending.
    closed: bool,
}

static LIVE: Mutex<Live> = Mutex::new(Live {
    paths: Vec::new(),
    closed: false,
});

fn live() -> std::sync::MutexGuard<'static, Live> {
    // A panic while holding the lock leaves the list usable.
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Record a temporary; `false` once [`remove_all`] has run (the caller then
/// removes what it made and gives up).
pub(crate) fn register(path: &Path, is_dir: bool) -> bool {
    let mut l = live();
    if l.closed {
        return false;
    }
    l.paths.push((path.to_path_buf(), is_dir));
    true
}

/// Forget a temporary that was renamed into place or removed.
pub(crate) fn unregister(path: &Path) {
    let mut l = live();
    if let Some(i) = l.paths.iter().position(|(p, _)| p == path) {
        l.paths.swap_remove(i);
    }
}

/// Remove every registered temporary and refuse new ones; returns how many
/// were removed. For a signal handler's thread, just before the process exits.
pub fn remove_all() -> usize {
    let mut l = live();
    l.closed = true;
    let mut removed = 0;
    for (p, is_dir) in l.paths.drain(..) {
        let r = if is_dir {
            fs::remove_dir_all(&p)
        } else {
            fs::remove_file(&p)
        };
        removed += usize::from(r.is_ok());
    }
    removed
}

/// The error of a temporary made after [`remove_all`].
pub(crate) fn ending() -> io::Error {
    io::Error::new(io::ErrorKind::Interrupted, "the process is ending")
}

/// A folder `<parent>/.tmp-<pid>` whose files are moved into `parent` when
/// complete; removed with whatever is left in it when dropped or on a signal.
#[derive(Debug)]
pub struct StagingDir {
    path: PathBuf,
}

impl StagingDir {
    /// Create the folder inside `parent` (which must exist).
    pub fn create(parent: &Path) -> io::Result<Self> {
        let path = parent.join(format!(".tmp-{}", std::process::id()));
        fs::create_dir_all(&path)?;
        if !register(&path, true) {
            let _ = fs::remove_dir_all(&path);
            return Err(ending());
        }
        Ok(Self { path })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for StagingDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.path);
        unregister(&self.path);
    }
}
