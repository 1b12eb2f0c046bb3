//! `--shard I/N` of the commands whose work splits into items, and what a
//! shard writes: a part file (hfm_io::part) for `hfm merge`.

use crate::common;
use crate::exit::UsageError;
use anyhow::Result;
use clap::Args;
use hfm_core::analysis::Shard;
use hfm_io::part::{write_part, Part};
use hfm_io::OutputTarget;
use serde::Serialize;
use std::time::Instant;

/// The shard flag, flattened into a command's arguments.
#[derive(Debug, Clone, Default, Args)]
pub struct ShardArgs {
    /// Compute only part I of N of the study (I from 0: the items i with
    /// i mod N = I, e.g. the runs of montecarlo) and write them to --output
    /// as a part file; `hfm merge PART...` combines the N parts into what
    /// the whole run reports, bit for bit
    #[arg(long, value_name = "I/N", value_parser = Shard::parse, help_heading = "Cluster")]
    pub shard: Option<Shard>,
}

/// What a command computes: everything, one shard's items, or nothing new
/// (the items come from the parts of a merge).
#[derive(Debug)]
pub enum Work<R> {
    /// The whole study in this process.
    Whole,
    /// One shard, written as a part file.
    Shard(Shard),
    /// The merged parts' items, and the fingerprint of their inputs.
    Merged {
        /// Every item of the study.
        results: Vec<R>,
        /// The parts' fingerprint of the inputs.
        study: String,
    },
}

impl<R> Work<R> {
    /// The work a command's arguments ask for.
    pub fn of(a: &ShardArgs) -> Self {
        match a.shard {
            Some(s) => Work::Shard(s),
            None => Work::Whole,
        }
    }
}

pub use hfm_io::part::fingerprint_of as study_of;

/// With `--shard`, `--output` names the part file: it must be given.
pub fn part_output(output: Option<&OutputTarget>) -> Result<&OutputTarget> {
    output.ok_or_else(|| {
        UsageError(
            "--shard writes its part to --output FILE (a part file for hfm merge): give one".into(),
        )
        .into()
    })
}

/// In a merge: refuse parts whose inputs are not the ones resolved now.
pub fn check_study(study: &str, now: &str) -> Result<()> {
    if study != now {
        return Err(UsageError(format!(
            "the parts were computed from other inputs ({study}) than the merge resolves \
             from their command line ({now}): a scenario file or a calibration changed since?"
        ))
        .into());
    }
    Ok(())
}

/// A shard's summary.
#[derive(Debug, Serialize)]
struct ShardReport<'a> {
    version: &'static str,
    command: &'a str,
    shard: String,
    items: usize,
    computed: usize,
    output: String,
    wall_time: f64,
}

/// Write one shard's `results` (of `items` in the whole study) to the part
/// file opened from `output`, and report it.
#[allow(clippy::too_many_arguments)]
pub fn write(
    command: &str,
    shard: Shard,
    items: usize,
    study: String,
    results: Vec<impl Serialize>,
    output: &OutputTarget,
    json: bool,
    clock: Instant,
) -> Result<()> {
    let computed = results.len();
    let args = std::env::args().skip(1).collect();
    let part = Part::new(command, args, study, shard, items, results);
    let out = common::open(Some(output))?;
    common::commit(out, |w| write_part(w, &part))?;
    let report = ShardReport {
        version: common::VERSION,
        command,
        shard: shard.to_string(),
        items,
        computed,
        output: output.to_string(),
        wall_time: clock.elapsed().as_secs_f64(),
    };
    if json {
        common::print_json(&report)
    } else {
        common::eprint(&format!(
            "hfm {command}, shard {}: {computed} of {items} items in {:.2} s, written to {} \
             (hfm merge combines the {} parts)\n",
            report.shard, report.wall_time, report.output, shard.count
        ));
        Ok(())
    }
}
