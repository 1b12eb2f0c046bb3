//! One virtual rig per mocap target: a lock file per target address.
//!
//! Two `hfm rig virtual` sending to one host port would feed the host two
//! bodies' frames (the host then stops on the second sender, see
//! `docs/mocap.md`). A rig claims its target with an advisory lock
//! (`flock`) on `hfm-rig-virtual-<host>-<port>.lock` in the temporary
//! folder, held while the claim lives and released by the kernel when the
//! process ends, however it ends; the file names the holder's pid.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::net::SocketAddr;
use std::path::PathBuf;

/// A held claim on a mocap target; dropping it releases the target.
#[derive(Debug)]
pub struct TargetClaim {
    _file: File,
    path: PathBuf,
}

/// Why a target could not be claimed.
#[derive(Debug, thiserror::Error)]
pub enum ClaimError {
    /// Another process holds the claim.
    #[error("udp://{target} is already the mocap target of another virtual rig{}",
        pid.map(|p| format!(" (pid {p})")).unwrap_or_default())]
    Taken {
        /// The target.
        target: SocketAddr,
        /// The holder's pid, if its lock file names one.
        pid: Option<u32>,
    },
    /// The lock file could not be opened.
    #[error("lock file {}: {source}", path.display())]
    Io {
        /// The lock file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

impl TargetClaim {
    /// The lock file of `target`.
    pub fn path_of(target: SocketAddr) -> PathBuf {
        let host = target.ip().to_string().replace([':', '%'], "_");
        std::env::temp_dir().join(format!("hfm-rig-virtual-{host}-{}.lock", target.port()))
    }

    /// Claims `target` for this process, or says who holds it.
    pub fn acquire(target: SocketAddr) -> Result<Self, ClaimError> {
        let path = Self::path_of(target);
        let io = |source| ClaimError::Io {
            path: path.clone(),
            source,
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                return Err(ClaimError::Taken {
                    target,
                    pid: text.trim().parse().ok(),
                });
            }
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        file.set_len(0).map_err(io)?;
        file.rewind().map_err(io)?;
        writeln!(file, "{}", std::process::id()).map_err(io)?;
        Ok(Self { _file: file, path })
    }

    /// The lock file.
    pub fn path(&self) -> &std::path::Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_claim_on_one_target_is_refused_until_the_first_is_dropped() {
        // A port no other test claims.
        let target: SocketAddr = "127.0.0.1:1".parse().unwrap();
        let first = TargetClaim::acquire(target).unwrap();
        match TargetClaim::acquire(target) {
            Err(ClaimError::Taken { target: t, pid }) => {
                assert_eq!(t, target);
                assert_eq!(pid, Some(std::process::id()));
            }
            other => panic!("{other:?}"),
        }
        let e = TargetClaim::acquire(target).unwrap_err().to_string();
        assert!(e.contains("udp://127.0.0.1:1") && e.contains("pid"), "{e}");
        drop(first);
        let again = TargetClaim::acquire(target).unwrap();
        assert!(again.path().exists());
    }
}
