//! `hfm export`: the chain as an MJCF (MuJoCo) or URDF model with the same
//! dynamics (see `hfm_io::export` for the conventions).

use crate::args::{ChainArgs, SolverArgs};
use crate::common;
use crate::exit::UsageError;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::extensible::ExtensibleChain;
use hfm_io::OutputTarget;
use std::io::Write;

/// The model format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// MuJoCo MJCF: no gravity, contacts off, RK4, a motor on joint 1 (gear 1,
    /// no clamp), keyframe `start` with the start state and the torque.
    Mjcf,
    /// URDF: continuous joints with `<dynamics damping>`; switch gravity off in the loader.
    Urdf,
}

/// Write the chain as a model for other simulators.
///
/// Bodies are the links in a serial tree rotating about z by the relative
/// joint angles; each link's point mass sits at c L along it; joint damping is
/// viscous on the relative rate, as in hfm. MuJoCo needs a positive rotational
/// inertia: each point mass gets 1e-15 kg m^2 (moves the TCP by ~5e-12 m over
/// 0.3 s). URDF has no gravity setting: turn gravity off in the loading program
/// (pybullet.setGravity(0, 0, 0), Drake: set_gravity_vector([0, 0, 0])).
#[derive(Debug, Clone, Args)]
pub struct ExportArgs {
    #[command(flatten)]
    pub chain: ChainArgs,

    /// The model format (default: from the --output extension, .urdf -> urdf, else mjcf)
    #[arg(long, value_enum)]
    pub format: Option<Format>,

    /// Motor torque of the MJCF keyframe's ctrl, N m (positive: counter-clockwise)
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub torque: Option<f64>,

    /// Output file (`-`: stdout, the default)
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<OutputTarget>,

    #[command(flatten)]
    pub solver: SolverArgs,

    #[command(flatten)]
    pub obstacles: crate::args::ObstacleArgs,
}

/// Run `hfm export`.
pub fn run(a: &ExportArgs) -> Result<()> {
    // Extensible links too (`--axial-stiffness`): slide joints in the MJCF.
    let setup = common::setup_traced(&a.chain, &a.solver, &a.obstacles)?;
    let extensible = ExtensibleChain::of(&setup.chain).context("invalid scenario")?;
    let tau = a.torque.unwrap_or(setup.scenario.torque);
    if !tau.is_finite() {
        return Err(UsageError(format!("--torque {tau}: must be finite (N m)")).into());
    }
    let target = a.output.clone().unwrap_or(OutputTarget::Stdout);
    let format = a.format.unwrap_or_else(|| match &target {
        OutputTarget::File(p)
            if p.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("urdf")) =>
        {
            Format::Urdf
        }
        _ => Format::Mjcf,
    });
    if format == Format::Urdf && extensible.is_some() {
        return Err(UsageError(
            "--axial-stiffness: URDF has no springs in its prismatic joints; export \
             extensible links with --format mjcf"
                .into(),
        )
        .into());
    }
    if format == Format::Urdf && setup.chain.springs().is_some() {
        return Err(UsageError(
            "--stiffness: URDF has no joint springs; export a springy chain with --format mjcf"
                .into(),
        )
        .into());
    }
    if format == Format::Urdf && setup.chain.obstacles().is_some() {
        return Err(UsageError(
            "--obstacle: URDF describes the robot only, not its surroundings; \
             export the pegs with --format mjcf"
                .into(),
        )
        .into());
    }
    let opened = common::open(Some(&target))?;
    let text = match (format, &extensible) {
        (Format::Mjcf, Some(ext)) => hfm_io::export::to_mjcf_extensible(ext, &setup.start, tau),
        (Format::Mjcf, None) => hfm_io::export::to_mjcf(&setup.chain, &setup.start, tau),
        (Format::Urdf, _) => hfm_io::export::to_urdf(&setup.chain),
    };
    common::commit(opened, |out| out.write_all(text.as_bytes()))?;
    if let OutputTarget::File(p) = &target {
        common::eprint(&format!(
            "wrote {} ({} {}links, {})",
            p.display(),
            setup.chain.links(),
            if extensible.is_some() {
                "extensible "
            } else {
                ""
            },
            match format {
                Format::Mjcf => "MJCF",
                Format::Urdf => "URDF",
            }
        ));
    }
    Ok(())
}
