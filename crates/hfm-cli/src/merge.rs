//! `hfm merge`: combine the part files of a sharded study into what the
//! whole run reports.

use crate::exit::UsageError;
use crate::shard::Work;
use anyhow::Result;
use clap::Args;
use hfm_io::part::{check_whole, read_part, results_of, Part};
use hfm_io::OutputTarget;
use std::path::PathBuf;

/// Combine the parts of a study run in shards (`hfm montecarlo ... --shard
/// I/N -o part-I.json`, N of them, on any machines) into what the whole run
/// reports: the same summary and the same output file, every number bit
/// for bit.
///
/// The merge runs the parts' command line again without its --shard, with
/// this command's --output and --json, taking the items from the parts
/// instead of computing them. It checks that the parts are those of one
/// study (the same command line and the same resolved inputs: a scenario
/// file that changed since the shards ran is refused) and that every shard
/// is there once. Run it where the shards' input files are found by the
/// same names.
#[derive(Debug, Clone, Args)]
#[command(after_help = "Example (4 shards, then the merge):\n  \
    for i in 0 1 2 3; do hfm montecarlo --runs 200 --shard $i/4 -o part-$i.json; done\n  \
    hfm merge part-*.json -o bands.csv --json\n\
    Sharded commands: montecarlo (its runs), sweep (its paths), workspace (its families: a start and a torque sign each), reach (its targets), design (its designs).\n\
    Exit codes: 0 ok, 1 run-time failure, 2 bad input (a part missing, repeated, \
    unreadable or of another study), 3 infeasible.")]
pub struct MergeArgs {
    /// The part files, in any order
    #[arg(required = true, value_name = "PART")]
    pub parts: Vec<PathBuf>,

    /// The merged study's output file: what --output of the command writes
    /// (e.g. the bands CSV of montecarlo); `-` is stdout
    #[arg(long, short, value_name = "FILE", help_heading = "Output")]
    pub output: Option<OutputTarget>,

    /// Print the merged summary as one JSON document on stdout
    #[arg(long, help_heading = "Output")]
    pub json: bool,
}

/// Run `hfm merge`.
pub fn run(a: &MergeArgs) -> Result<()> {
    let parts: Vec<(PathBuf, Part<serde_json::Value>)> = (a.parts.iter())
        .map(|p| Ok((p.clone(), read_part(p)?)))
        .collect::<Result<_>>()?;
    let named: Vec<(String, &Part<serde_json::Value>)> = (parts.iter())
        .map(|(path, p)| (path.display().to_string(), p))
        .collect();
    check_whole(&named).map_err(UsageError)?;
    let (first_path, first) = &parts[0];
    if let Some((path, _)) =
        (parts.iter()).find(|(_, p)| p.args_without_shard() != first.args_without_shard())
    {
        return Err(UsageError(format!(
            "{} and {} are parts of different studies: their command lines differ",
            first_path.display(),
            path.display()
        ))
        .into());
    }
    let mut command = crate::parse_command(&first.args).map_err(|e| {
        UsageError(format!(
            "{}: its command line no longer parses: {e}",
            first_path.display()
        ))
    })?;
    let (first_name, first_command) = (first_path.display().to_string(), first.command.clone());
    let study = first.study.clone();
    let again = Again {
        merge: a,
        parts,
        study,
    };
    match &mut command {
        crate::Command::Montecarlo(m) => again.run(
            m,
            |m| (&mut m.shard, &mut m.output, &mut m.json),
            crate::montecarlo::run_with,
        ),
        crate::Command::Sweep(s) => again.run(
            s,
            |s| (&mut s.shard, &mut s.output, &mut s.json),
            crate::sweep::run_with,
        ),
        crate::Command::Reach(r) => again.run(
            r,
            |r| (&mut r.shard, &mut r.output, &mut r.json),
            crate::reach::run_with,
        ),
        crate::Command::Workspace(w) => again.run(
            w,
            |w| (&mut w.shard, &mut w.raster, &mut w.json),
            crate::workspace::run_with,
        ),
        crate::Command::Design(d) => again.run(
            d,
            |d| (&mut d.shard, &mut d.output, &mut d.json),
            crate::design::run_with,
        ),
        _ => Err(UsageError(format!(
            "{first_name}: hfm merge does not merge parts of {first_command}"
        ))
        .into()),
    }
}

/// The parts' command, run again on their items.
struct Again<'a> {
    merge: &'a MergeArgs,
    parts: Vec<(PathBuf, Part<serde_json::Value>)>,
    study: String,
}

/// A command's shard flag, output and `--json`, which the merge sets.
type Slots<'a> = (
    &'a mut crate::shard::ShardArgs,
    &'a mut Option<OutputTarget>,
    &'a mut bool,
);

impl Again<'_> {
    /// Run `command` (its arguments `args`) without its shard, with the
    /// merge's output and `--json`, on the parts' items.
    fn run<A, R: for<'de> serde::Deserialize<'de>>(
        self,
        args: &mut A,
        slots: fn(&mut A) -> Slots<'_>,
        command: fn(&A, Work<R>) -> Result<()>,
    ) -> Result<()> {
        let (shard, output, json) = slots(args);
        shard.shard = None;
        *output = self.merge.output.clone();
        *json = self.merge.json;
        let results = items(self.parts)?;
        command(
            args,
            Work::Merged {
                results,
                study: self.study,
            },
        )
    }
}

/// Every part's results, as the command's items.
fn items<R: for<'de> serde::Deserialize<'de>>(
    parts: Vec<(PathBuf, Part<serde_json::Value>)>,
) -> Result<Vec<R>> {
    let mut all = Vec::new();
    for (path, p) in parts {
        let r: Vec<R> = results_of(&path, p.results)?;
        all.extend(r);
    }
    Ok(all)
}

/// The parts of one study differ in their `--shard` alone.
trait ArgsWithoutShard {
    fn args_without_shard(&self) -> Vec<&str>;
}

impl<R> ArgsWithoutShard for Part<R> {
    fn args_without_shard(&self) -> Vec<&str> {
        let mut out = Vec::new();
        let mut skip = false;
        for a in &self.args {
            if skip {
                skip = false;
            } else if a == "--shard" || a == "-o" || a == "--output" || a == "--raster" {
                skip = true;
            } else if !(a.starts_with("--shard=")
                || a.starts_with("--output=")
                || a.starts_with("--raster=")
                || (a.starts_with("-o") && !a.starts_with("--"))
                || a == "--json")
            {
                out.push(a.as_str());
            }
        }
        out
    }
}
