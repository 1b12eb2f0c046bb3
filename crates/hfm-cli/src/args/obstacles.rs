//! The pegs' flags (`--obstacle`, the contact law), shared by the commands
//! that simulate among pegs.

use super::{dflt, num, parse_list};
use clap::Args;
use hfm_core::Scenario;

/// Pegs around the chain and the contact law ([`hfm_core::contact`]): for
/// the commands that simulate among pegs.
#[derive(Debug, Clone, Default, Args)]
#[command(next_help_heading = "Obstacles (round pegs the links touch and wrap around)")]
pub struct ObstacleArgs {
    #[arg(long = "obstacle", value_name = "X,Y,R", value_parser = parse_peg,
          allow_hyphen_values = true,
          help = "A round peg: centre x, y and radius, m; repeat the flag for more pegs \
                  (they replace the scenario file's [[obstacle]] tables)")]
    pub obstacles: Vec<hfm_core::contact::Peg>,

    #[arg(long, value_name = "RHO", allow_negative_numbers = true,
          help = format!("Half-thickness of the links, m [default: {}]",
                         num(dflt().contact.link_radius)))]
    pub link_radius: Option<f64>,

    #[arg(long, value_name = "K", allow_negative_numbers = true,
          help = format!("Normal stiffness of the contact, N/m (the rigid limit as it grows) \
                          [default: {}]", num(dflt().contact.stiffness)))]
    pub contact_stiffness: Option<f64>,

    #[arg(long, value_name = "E", allow_negative_numbers = true,
          help = format!("Coefficient of restitution of an impact, in [0.1353, 1) \
                          [default: {}, critical damping]", num(dflt().contact.restitution)))]
    pub restitution: Option<f64>,

    #[arg(long, value_name = "MU", allow_negative_numbers = true,
          help = format!("Coefficient of Coulomb friction between the links and the pegs \
                          (regularised: docs/obstacles.md) [default: {}, frictionless]",
                         num(dflt().contact.friction)))]
    pub friction: Option<f64>,

    #[arg(long, value_name = "V", allow_negative_numbers = true,
          help = format!("Stiction speed of the friction law, m/s: a contact held inside \
                          the friction cone creeps below it [default: {}]",
                         num(dflt().contact.stiction_speed)))]
    pub stiction_speed: Option<f64>,
}

/// Parse `x,y,r` (m), naming the bad item.
pub(crate) fn parse_peg(s: &str) -> std::result::Result<hfm_core::contact::Peg, String> {
    match parse_list(s)?.0.as_slice() {
        &[x, y, r] => Ok(hfm_core::contact::Peg::new(x, y, r)),
        v => Err(format!(
            "'{s}': a peg is X,Y,R (m): 3 numbers, got {}",
            v.len()
        )),
    }
}

impl ObstacleArgs {
    /// Overwrite what the flags give.
    pub fn apply(&self, s: &mut Scenario) {
        if !self.obstacles.is_empty() {
            s.obstacles.clone_from(&self.obstacles);
        }
        let c = &mut s.contact;
        for (dst, src) in [
            (&mut c.link_radius, self.link_radius),
            (&mut c.stiffness, self.contact_stiffness),
            (&mut c.restitution, self.restitution),
            (&mut c.friction, self.friction),
            (&mut c.stiction_speed, self.stiction_speed),
        ] {
            if let Some(v) = src {
                *dst = v;
            }
        }
    }
}
