//! Interrupted runs leave no temporaries: its own test binary, because
//! `remove_all` closes the process-wide list for good.

use hfm_io::temporaries::{remove_all, StagingDir};
use hfm_io::OutputTarget;
use std::fs;
use std::io::Write;

#[test]
fn remove_all_removes_files_and_folders_and_refuses_new_ones() {
    let dir = tempfile::tempdir().unwrap();
    let staging = StagingDir::create(dir.path()).unwrap();
    fs::write(staging.path().join("fig.png"), "x").unwrap();
    let file = dir.path().join("out.csv");
    let mut out = OutputTarget::File(file.clone()).open().unwrap();
    out.write_all(b"partial").unwrap();
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 2);
    assert_eq!(remove_all(), 2);
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0, "left behind");
    // After the signal nothing new appears.
    assert!(OutputTarget::File(file).open().is_err());
    assert!(StagingDir::create(dir.path()).is_err());
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    drop(out);
    drop(staging);
}
