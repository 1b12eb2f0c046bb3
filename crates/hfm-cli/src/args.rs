//! Flags shared by every subcommand: the chain, its start, the scenario file
//! and the solver. Flags override the scenario file, which overrides the
//! defaults (the paper's rig).

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use hfm_core::{Method, Scenario};
use std::path::PathBuf;

mod obstacles;
pub use obstacles::ObstacleArgs;

/// A comma-separated list of numbers: one value for every link, or one per
/// link. It may start with a minus sign (`-0.5,0.2`).
#[derive(Debug, Clone, PartialEq)]
pub struct List(pub Vec<f64>);

/// Parse `a[,b..]`, naming the bad item.
pub fn parse_list(s: &str) -> std::result::Result<List, String> {
    s.split(',')
        .map(|item| {
            let item = item.trim();
            if item.is_empty() {
                return Err(format!("empty item in the list '{s}'"));
            }
            item.parse::<f64>()
                .map_err(|_| format!("'{item}' is not a number"))
        })
        .collect::<std::result::Result<Vec<_>, _>>()
        .map(List)
}

/// The defaults that the help states (the core's, so that they cannot drift).
pub fn dflt() -> Scenario {
    Scenario::default()
}

/// A number as the help shows it.
pub fn num(v: f64) -> String {
    hfm_io::format_f64(v)
}

/// A list as the help shows it.
pub fn list(v: &[f64]) -> String {
    v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(",")
}

/// The chain and its start state.
#[derive(Debug, Clone, Default, Args)]
#[command(next_help_heading = "Chain (defaults: the paper's rig, Sec. VI)")]
pub struct ChainArgs {
    /// Scenario file (TOML, see hfm-io); flags override it, it overrides the
    /// defaults
    #[arg(long, value_name = "FILE.toml")]
    pub scenario: Option<PathBuf>,

    #[arg(long, value_name = "N", help = format!("Number of links N [default: {}]", dflt().chain.links))]
    pub links: Option<usize>,

    #[arg(long, value_name = "L[,L..]", value_parser = parse_list, allow_hyphen_values = true,
          help = format!("Link lengths, m: one value for all links or one per link, \
                          comma-separated [default: {}]", list(&dflt().chain.length)))]
    pub length: Option<List>,

    #[arg(long, value_name = "M[,M..]", value_parser = parse_list, allow_hyphen_values = true,
          help = format!("Link masses, kg: one value or one per link [default: {}]",
                         list(&dflt().chain.mass)))]
    pub mass: Option<List>,

    #[arg(long, value_name = "B[,B..]", value_parser = parse_list, allow_hyphen_values = true,
          help = format!("Joint damping, N m s/rad: one value or one per joint (joint 1 is the \
                          motor shaft) [default: {}; the paper's \"11-18 kg m/s\" is read as \
                          1.1e-4..1.8e-4 N m s/rad]", list(&dflt().chain.damping)))]
    pub damping: Option<List>,

    #[arg(long, value_name = "C", allow_negative_numbers = true,
          help = format!("Position of each link's point mass, fraction of its length in (0, 1] \
                          [default: {}]", num(dflt().chain.mass_at)))]
    pub mass_at: Option<f64>,

    /// Give each link the rotational inertia of a uniform rod, m L^2 / 12
    /// (off in the paper)
    #[arg(long)]
    pub rod_inertia: bool,

    #[arg(long, value_name = "K[,K..]", value_parser = parse_list, allow_hyphen_values = true,
          help = "Torsional joint springs, N m/rad, on the relative joint angles: one value for \
                  every passive joint (2..N) or one per joint, the motor shaft first \
                  [default: none]")]
    pub stiffness: Option<List>,

    #[arg(long, value_name = "Q[,Q..]", value_parser = parse_list, allow_hyphen_values = true,
          help = "The springs' rest angles, rad, relative (the layout of --stiffness) \
                  [default: 0]")]
    pub rest_angle: Option<List>,

    #[arg(long, value_name = "KA[,KA..]", value_parser = parse_list, allow_hyphen_values = true,
          help = "Extensible links: the stiffness of an axial spring before each link's rod, \
                  N/m, one value or one per link (simulate, sweep, workspace, reach, export, plot \
                  extensible; the other commands refuse it) [default: none, \
                  rigid links]")]
    pub axial_stiffness: Option<List>,

    #[arg(long, value_name = "CA[,CA..]", value_parser = parse_list, allow_hyphen_values = true,
          help = "Damping of the axial springs, N s/m, one value or one per link [default: 0]")]
    pub axial_damping: Option<List>,

    #[arg(long, value_name = "A[,A..]", value_parser = parse_list, allow_hyphen_values = true,
          help = format!("Start angles, rad (0: along -y, counter-clockwise positive): one value \
                          or one per link [default: {}]", list(&dflt().theta0)))]
    pub theta0: Option<List>,

    #[arg(long, value_name = "W[,W..]", value_parser = parse_list, allow_hyphen_values = true,
          help = format!("Start rates, rad/s: one value or one per link [default: {}]",
                         list(&dflt().omega0)))]
    pub omega0: Option<List>,
}

impl ChainArgs {
    /// The defaults with the scenario file applied (if one is given).
    pub fn base_scenario(&self) -> Result<Scenario> {
        let mut s = Scenario::default();
        if let Some(path) = &self.scenario {
            let file = hfm_io::load_scenario(path)?;
            file.apply_to(&mut s, path)?;
        }
        Ok(s)
    }

    /// Overwrite what the flags give.
    pub fn apply(&self, s: &mut Scenario) {
        let c = &mut s.chain;
        if let Some(n) = self.links {
            c.links = n;
        }
        set_list(&mut c.length, &self.length);
        set_list(&mut c.mass, &self.mass);
        set_list(&mut c.damping, &self.damping);
        if let Some(v) = self.mass_at {
            c.mass_at = v;
        }
        if self.rod_inertia {
            c.rod_inertia = true;
        }
        set_list(&mut c.stiffness, &self.stiffness);
        set_list(&mut c.rest_angle, &self.rest_angle);
        set_list(&mut c.axial_stiffness, &self.axial_stiffness);
        set_list(&mut c.axial_damping, &self.axial_damping);
        set_list(&mut s.theta0, &self.theta0);
        set_list(&mut s.omega0, &self.omega0);
    }
}

fn set_list(dst: &mut Vec<f64>, src: &Option<List>) {
    if let Some(List(v)) = src {
        dst.clone_from(v);
    }
}

/// The integration method, as the flags spell it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// DOP853 while the problem is not stiff, ESDIRK5 while it is
    Auto,
    /// Explicit Dormand-Prince 8(5,3) only
    Dop853,
    /// Implicit, L-stable SDIRK4 (order 4) only
    Sdirk4,
    /// Implicit, L-stable ESDIRK of order 5 (Kennedy-Carpenter 5(4)) only
    Esdirk5,
    /// Fixed-step classical RK4 (step --step)
    Rk4,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Auto => Method::Auto,
            MethodArg::Dop853 => Method::Dop853,
            MethodArg::Sdirk4 => Method::Sdirk4,
            MethodArg::Esdirk5 => Method::Esdirk5,
            MethodArg::Rk4 => Method::Rk4,
        }
    }
}

/// The integrator.
#[derive(Debug, Clone, Default, Args)]
#[command(next_help_heading = "Solver")]
pub struct SolverArgs {
    #[arg(long, value_enum, value_name = "METHOD",
          help = format!("Integration method [default: {}]", dflt().solver.method.name()))]
    pub method: Option<MethodArg>,

    #[arg(long, value_name = "RTOL", allow_negative_numbers = true,
          help = format!("Relative tolerance of the adaptive methods [default: {}]",
                         num(dflt().solver.tol.rtol)))]
    pub rtol: Option<f64>,

    #[arg(long, value_name = "ATOL", allow_negative_numbers = true,
          help = format!("Absolute tolerance of the adaptive methods, rad and rad/s [default: {}]",
                         num(dflt().solver.tol.atol)))]
    pub atol: Option<f64>,

    #[arg(long, value_name = "H", allow_negative_numbers = true,
          help = format!("Step of the rk4 method, s [default: {}]", num(dflt().solver.step)))]
    pub step: Option<f64>,

    #[arg(long, value_name = "N",
          help = format!("Largest number of accepted steps before the run fails [default: {}]",
                         dflt().solver.max_steps))]
    pub max_steps: Option<u64>,
}

impl SolverArgs {
    /// Overwrite what the flags give.
    pub fn apply(&self, s: &mut Scenario) {
        let o = &mut s.solver;
        if let Some(m) = self.method {
            o.method = m.into();
        }
        if let Some(v) = self.rtol {
            o.tol.rtol = v;
        }
        if let Some(v) = self.atol {
            o.tol.atol = v;
        }
        if let Some(v) = self.step {
            o.step = v;
        }
        if let Some(v) = self.max_steps {
            o.max_steps = v;
        }
    }
}

/// Defaults, then the scenario file, then the flags; validated by the core.
pub fn scenario_from(chain: &ChainArgs, solver: &SolverArgs) -> Result<Scenario> {
    let mut s = chain.base_scenario()?;
    chain.apply(&mut s);
    solver.apply(&mut s);
    Ok(s)
}

/// Check a scenario before any output is opened.
pub fn validate(s: &Scenario) -> Result<()> {
    s.build().map(drop).context("invalid scenario")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse_and_name_the_bad_item() {
        assert_eq!(parse_list("0.06").unwrap(), List(vec![0.06]));
        assert_eq!(
            parse_list("-0.5, 0.2,1e-3").unwrap(),
            List(vec![-0.5, 0.2, 1e-3])
        );
        assert_eq!(parse_list("0.1,abc").unwrap_err(), "'abc' is not a number");
        assert!(parse_list("0.1,").unwrap_err().contains("empty item"));
    }
}
