//! The flags of `hfm identify`'s validation: held-out recordings,
//! leave-one-out cross-validation and the choice of the number of links.

use crate::args::{parse_list, List};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// How `--select-links` splits the chain, as `--split` spells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SplitArg {
    /// Equal links of the chain's length, mass, mass position, damping
    Equal,
    /// A rope of the chain's length and mass split into N
    Rope,
}

/// Held-out recordings, cross-validation and model selection.
#[derive(Debug, Clone, Args)]
pub struct ValidationArgs {
    /// Held-out recordings (repeat the flag): predicted by the fitted chain
    /// in the fitted frame, only their onsets fitted; their prediction
    /// error (RMS per axis, m) is reported
    #[arg(long, value_name = "FILE", help_heading = "Validation")]
    pub validate: Vec<PathBuf>,

    /// Known torque of each held-out recording, N m: one for all or one per
    /// --validate file (with --torque-column, the column is used)
    #[arg(long, value_name = "T[,T..]", value_parser = parse_list, allow_hyphen_values = true,
          help_heading = "Validation")]
    pub validate_torque: Option<List>,

    /// Leave-one-recording-out cross-validation: fit all recordings but
    /// one, predict that one, for each (needs two recordings or more)
    #[arg(long, help_heading = "Validation")]
    pub cross_validate: bool,

    /// Model selection: fit the recordings with chains of these numbers of
    /// equal links (the chain's total length and mass, its damping as the
    /// start value) and report each one's residual, AIC, BIC and (with two
    /// recordings or more) leave-one-out error; the smallest BIC is chosen
    #[arg(long, value_name = "N[,N..]", value_parser = parse_list, help_heading = "Validation")]
    pub select_links: Option<List>,

    /// How --select-links splits the chain: equal links (its mass position
    /// and mean damping) or a rope (masses at the links' middles, inner
    /// damping c N / L of the bending dissipation c read off the chain's
    /// inner joints, the base joint's own) [default: equal]
    #[arg(
        long,
        value_enum,
        value_name = "HOW",
        requires = "select_links",
        help_heading = "Validation"
    )]
    pub split: Option<SplitArg>,
}
