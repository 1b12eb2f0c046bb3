//! Where a command's outputs go: checked before any work (stdout at most
//! once, never with `--json`, no two flags naming one file), opened early so
//! a bad path fails first, committed atomically; stdout and stderr writers
//! for which a closed pipe is success.

use crate::exit::UsageError;
use anyhow::{Context, Result};
use hfm_io::{Output, OutputTarget};
use serde::Serialize;
use std::io::{self, Write};

/// Check where outputs go: with `--json` none may be stdout, at most one
/// may be, and no two may name the same file (the last would win).
pub fn check_outputs(json: bool, outputs: &[(&str, Option<&OutputTarget>)]) -> Result<()> {
    let files: Vec<(&str, std::path::PathBuf)> = outputs
        .iter()
        .filter_map(|(flag, t)| match t {
            Some(OutputTarget::File(p)) => Some((*flag, same_file_key(p))),
            _ => None,
        })
        .collect();
    for (i, (flag, key)) in files.iter().enumerate() {
        if let Some((other, _)) = files[..i].iter().find(|(_, k)| k == key) {
            return Err(UsageError(format!(
                "{other} and {flag} name the same file {}: give each its own",
                key.display()
            ))
            .into());
        }
    }
    let on_stdout: Vec<&str> = outputs
        .iter()
        .filter(|(_, t)| t.is_some_and(OutputTarget::is_stdout))
        .map(|(flag, _)| *flag)
        .collect();
    if json && !on_stdout.is_empty() {
        return Err(UsageError(format!(
            "--json prints the summary on stdout, so {} needs a file, not -",
            on_stdout.join(" and ")
        ))
        .into());
    }
    if on_stdout.len() > 1 {
        return Err(UsageError(format!(
            "only one output can go to stdout (-): {}",
            on_stdout.join(" and ")
        ))
        .into());
    }
    Ok(())
}

/// A path in a form that two names of one file share: the folder resolved
/// (links and `..` included) and the file name.
fn same_file_key(p: &std::path::Path) -> std::path::PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    match (abs.parent().map(std::fs::canonicalize), abs.file_name()) {
        (Some(Ok(dir)), Some(name)) => dir.join(name),
        _ => abs,
    }
}

/// Open an output (a temporary file beside the target) before the work, so
/// a bad path fails early.
pub fn open(target: Option<&OutputTarget>) -> Result<Option<(OutputTarget, Output)>> {
    target.map(|t| Ok((t.clone(), t.open()?))).transpose()
}

/// Write an opened output and move it into place; a closed stdout is not a failure.
pub fn commit(
    opened: Option<(OutputTarget, Output)>,
    write: impl FnOnce(&mut Output) -> io::Result<()>,
) -> Result<()> {
    let Some((target, mut out)) = opened else {
        return Ok(());
    };
    let written = write(&mut out)
        .map_err(|source| hfm_io::Error::Write {
            target: target.to_string(),
            action: "write",
            source,
        })
        .and_then(|()| out.commit());
    match written {
        Ok(()) => Ok(()),
        Err(e) if e.is_broken_pipe() => Ok(()),
        Err(e) => Err(e.into()),
    }
}

/// Write a table of flat records (`columns`, one JSON object per row) to
/// the output opened from `opened`: Parquet if its file name ends in
/// `.parquet`, else CSV.
pub fn commit_table(
    opened: Option<(OutputTarget, Output)>,
    columns: &[&str],
    records: &[serde_json::Value],
) -> Result<()> {
    let parquet = matches!(&opened, Some((OutputTarget::File(p), _))
        if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet")));
    commit(opened, |w| {
        if parquet {
            hfm_io::tables::parquet::write_records_parquet(w, columns, records)
        } else {
            hfm_io::tables::records::write_records(w, columns, records)
        }
    })
}

/// Print one pretty JSON document on stdout; a closed stdout is not a failure.
pub fn print_json(value: &impl Serialize) -> Result<()> {
    let mut text = serde_json::to_string_pretty(value).map_err(hfm_io::Error::Json)?;
    text.push('\n');
    write_stdout(&text, "the JSON summary")
}

/// Text for programs on stdout (flushed); a closed stdout (`hfm ... | head
/// -1`) is success, as for the JSON.
pub fn print_stdout(text: &str) -> Result<()> {
    write_stdout(text, "")
}

/// `text` on stdout, flushed; a closed stdout is success. `what` names the
/// text in the error.
fn write_stdout(text: &str, what: &str) -> Result<()> {
    let mut stdout = io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => {
            let what = if what.is_empty() {
                String::new()
            } else {
                format!(" {what}")
            };
            Err(e).with_context(|| format!("cannot write{what} to stdout"))
        }
        _ => Ok(()),
    }
}

/// Text for people on stderr; a closed stderr is ignored.
pub fn eprint(text: &str) {
    let _ = io::stderr().write_all(text.as_bytes());
}
