//! Export of a chain to MuJoCo (MJCF) and URDF, so that other simulators load
//! the same dynamics.
//!
//! Both write one body per link in a serial tree: body `k` sits at joint `k`
//! (the end of link `k-1`), rotates about `z` by the *relative* joint angle
//! `q_k = theta_k - theta_{k-1}` (so hfm's absolute start angles become
//! relative `qpos`), and carries link `k`'s point mass at `(0, -c L_k, 0)`.
//! Joint damping is viscous on the relative rate, as in hfm (Eq. 6). The
//! chain hangs along `-y` at zero angles, `+z` rotation is counter-clockwise,
//! as in hfm.
//!
//! **MJCF**: no gravity, contacts off, RK4, a `motor` actuator on joint 1 with
//! gear 1 and no control limit, a keyframe `start` with the start state and the
//! torque as `ctrl`, a site `tcp` at the tip. MuJoCo rejects zero rotational
//! inertia, so each point mass gets `MIN_INERTIA` = 1e-15 kg m^2 on every axis
//! (plus the rod inertia when hfm has it); an independent check found this moves
//! the TCP by about 5e-12 m over 0.3 s.
//!
//! **Pegs** (a chain with [`Chain::with_obstacles`]): contacts on, and only
//! between the links and the pegs (links `contype=1 conaffinity=0`, pegs
//! `contype=0 conaffinity=1`), frictionless (`condim=1`) or, with hfm's
//! friction `mu`, with MuJoCo's sliding friction (`condim=3 friction="mu 0
//! 0"`, its elliptic cone; MuJoCo's soft friction creeps too, with its own
//! law, so a comparison there holds only up to both regularisations). Each peg is a
//! capsule along `z` (its section in the plane of the chain is the peg's
//! disk; MuJoCo's capsule-capsule contact is exact, where its cylinder
//! contact found the first touch about a millisecond early); each link a capsule of hfm's link radius (at least
//! [`MIN_LINK_RADIUS`], since MuJoCo needs a positive one). MuJoCo's contact
//! is its own soft constraint, `solref = "CONTACT_TIMECONST 1"` (critically
//! damped, as hfm's default): it follows the same impacts with another
//! compliance, so paths agree up to the contact's softness
//! (`scripts/check_export.py` states the tolerance).
//!
//! **Joint springs** ([`Chain::with_springs`]): the hinge's `stiffness` and
//! `springref` (MuJoCo's joint spring acts on the relative angle, as hfm's).
//! URDF has no joint springs: the CLI refuses to write a springy chain as URDF.
//!
//! **URDF**: `continuous` joints with `<dynamics damping>`, inertials with the
//! same point masses. URDF has no gravity setting: the loading program must
//! switch gravity off (e.g. `pybullet.setGravity(0, 0, 0)`, MuJoCo's
//! `<option gravity="0 0 0">`, Drake's `plant.mutable_gravity_field().set_gravity_vector([0, 0, 0])`);
//! the chain moves in the horizontal x-y plane regardless, but a loader with
//! gravity along -z would load the joints' bearings.

use hfm_core::extensible::{Axial, ExtensibleChain};
use hfm_core::{Chain, State};
use std::fmt::Write;

/// Rotational inertia given to every point mass in MJCF, kg m^2.
pub const MIN_INERTIA: f64 = 1e-15;

/// The smallest capsule radius of a link in an MJCF with pegs, m.
pub const MIN_LINK_RADIUS: f64 = 1e-4;

/// MuJoCo's contact time constant in an MJCF with pegs, s (twice the
/// exported time step, the stiffest MuJoCo allows).
pub const CONTACT_TIMECONST: f64 = 2e-5;

fn num(v: f64) -> String {
    crate::format_f64(v)
}

/// Relative joint angles `q_1 = theta_1`, `q_k = theta_k - theta_{k-1}` (and rates).
fn relative(v: &[f64]) -> Vec<f64> {
    (0..v.len())
        .map(|k| if k == 0 { v[0] } else { v[k] - v[k - 1] })
        .collect()
}

/// Deepest indentation of the MJCF's nested bodies, levels.
pub const MAX_INDENT_DEPTH: usize = 16;

/// The chain as an MJCF model with start state `start` and motor torque `tau` (N m).
pub fn to_mjcf(chain: &Chain, start: &State, tau: f64) -> String {
    mjcf(chain, None, start, tau)
}

/// A chain with extensible links ([`hfm_core::extensible`]) as an MJCF model
/// with start state `start` (the springs unstretched, at rest) and motor
/// torque `tau` (N m): after each hinge a `slide` joint along the link
/// (`-y` in its body) with the axial spring's `stiffness`, `springref` 0
/// and `damping`; the slide moves the whole body, rod and mass, as hfm's
/// spring before the rod does.
pub fn to_mjcf_extensible(ext: &ExtensibleChain, start: &State, tau: f64) -> String {
    mjcf(ext.chain(), Some(ext.axial()), start, tau)
}

fn mjcf(chain: &Chain, axial: Option<&Axial>, start: &State, tau: f64) -> String {
    let n = chain.links();
    let (l, m, j, b) = (
        chain.lengths(),
        chain.masses(),
        chain.inertias(),
        chain.damping(),
    );
    let c = chain.mass_at();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<!-- hfm chain: {n} links, exported by hfm {} -->",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(s, "<mujoco model=\"hfm_chain\">");
    let _ = writeln!(s, "  <compiler angle=\"radian\" autolimits=\"true\"/>");
    let _ = writeln!(
        s,
        "  <option timestep=\"1e-5\" integrator=\"RK4\" gravity=\"0 0 0\">"
    );
    let pegs = chain.obstacles();
    if pegs.is_none() {
        let _ = writeln!(s, "    <flag contact=\"disable\"/>");
    }
    let _ = writeln!(s, "  </option>");
    let _ = writeln!(s, "  <worldbody>");
    // Contacts between links and pegs only, critically damped; frictionless
    // unless hfm's law has friction.
    let mu = pegs.map_or(0.0, |o| o.contact.friction);
    let contact_attrs = if mu > 0.0 {
        format!(
            "condim=\"3\" friction=\"{} 0 0\" solref=\"{} 1\"",
            num(mu),
            num(CONTACT_TIMECONST)
        )
    } else {
        format!("condim=\"1\" solref=\"{} 1\"", num(CONTACT_TIMECONST))
    };
    if let Some(o) = pegs {
        for (i, p) in o.pegs.iter().enumerate() {
            let _ = writeln!(
                s,
                "    <geom name=\"peg{}\" type=\"capsule\" fromto=\"{x} {y} -0.01 {x} {y} 0.01\" size=\"{}\" contype=\"0\" conaffinity=\"1\" {contact_attrs}/>",
                i + 1,
                num(p.radius),
                x = num(p.x),
                y = num(p.y),
            );
        }
    }
    let link_geom = match pegs {
        None => "size=\"0.002\" mass=\"0\" contype=\"0\" conaffinity=\"0\"".to_string(),
        Some(o) => format!(
            "size=\"{}\" mass=\"0\" contype=\"1\" conaffinity=\"0\" {contact_attrs}",
            num(o.contact.link_radius.max(MIN_LINK_RADIUS))
        ),
    };
    // Nested bodies are indented up to MAX_INDENT_DEPTH levels, then flat,
    // so the file grows linearly with N (16000 links: 1.3 GB indented fully).
    let indent_of = |k: usize| " ".repeat(4 + 2 * k.min(MAX_INDENT_DEPTH));
    for k in 0..n {
        let indent = indent_of(k);
        let pos_y = if k == 0 { 0.0 } else { -l[k - 1] };
        let _ = writeln!(
            s,
            "{indent}<body name=\"link{}\" pos=\"0 {} 0\">",
            k + 1,
            num(pos_y)
        );
        // A joint spring: MuJoCo's hinge `stiffness` pulls `qpos` (the
        // relative angle, as hfm's q_k) towards `springref`.
        let spring =
            chain
                .springs()
                .filter(|sp| sp.stiffness()[k] > 0.0)
                .map_or(String::new(), |sp| {
                    format!(
                        " stiffness=\"{}\" springref=\"{}\"",
                        num(sp.stiffness()[k]),
                        num(sp.rest_angle()[k])
                    )
                });
        let _ = writeln!(
            s,
            "{indent}  <joint name=\"joint{}\" type=\"hinge\" axis=\"0 0 1\" damping=\"{}\"{spring}/>",
            k + 1,
            num(b[k])
        );
        if let Some(a) = axial {
            let _ = writeln!(
                s,
                "{indent}  <joint name=\"slide{}\" type=\"slide\" axis=\"0 -1 0\" stiffness=\"{}\" springref=\"0\" damping=\"{}\"/>",
                k + 1,
                num(a.stiffness()[k]),
                num(a.damping()[k])
            );
        }
        let inertia = num(j[k] + MIN_INERTIA);
        let _ = writeln!(
            s,
            "{indent}  <inertial pos=\"0 {} 0\" mass=\"{}\" diaginertia=\"{inertia} {inertia} {inertia}\"/>",
            num(-c * l[k]),
            num(m[k])
        );
        let _ = writeln!(
            s,
            "{indent}  <geom type=\"capsule\" fromto=\"0 0 0 0 {} 0\" {link_geom}/>",
            num(-l[k])
        );
        if k + 1 == n {
            let _ = writeln!(
                s,
                "{indent}  <site name=\"tcp\" pos=\"0 {} 0\" size=\"0.003\"/>",
                num(-l[k])
            );
        }
    }
    for k in (0..n).rev() {
        let _ = writeln!(s, "{}</body>", indent_of(k));
    }
    let _ = writeln!(s, "  </worldbody>");
    let _ = writeln!(s, "  <actuator>");
    let _ = writeln!(
        s,
        "    <motor name=\"motor\" joint=\"joint1\" gear=\"1\" ctrllimited=\"false\"/>"
    );
    let _ = writeln!(s, "  </actuator>");
    // With slides, qpos interleaves each hinge with its slide (at 0).
    let interleave = |v: Vec<f64>| -> Vec<f64> {
        if axial.is_some() {
            v.into_iter().flat_map(|q| [q, 0.0]).collect()
        } else {
            v
        }
    };
    let join = |v: Vec<f64>| {
        interleave(v)
            .into_iter()
            .map(num)
            .collect::<Vec<_>>()
            .join(" ")
    };
    let _ = writeln!(s, "  <keyframe>");
    let _ = writeln!(
        s,
        "    <key name=\"start\" qpos=\"{}\" qvel=\"{}\" ctrl=\"{}\"/>",
        join(relative(&start.theta)),
        join(relative(&start.omega)),
        num(tau)
    );
    let _ = writeln!(s, "  </keyframe>");
    let _ = writeln!(s, "</mujoco>");
    s
}

/// The chain as a URDF robot (gravity is the loader's business, see the module docs).
pub fn to_urdf(chain: &Chain) -> String {
    let n = chain.links();
    let (l, m, j, b) = (
        chain.lengths(),
        chain.masses(),
        chain.inertias(),
        chain.damping(),
    );
    let c = chain.mass_at();
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<!-- hfm chain: {n} links, exported by hfm {}; switch gravity off in the loader -->",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(s, "<robot name=\"hfm_chain\">");
    let _ = writeln!(s, "  <link name=\"base\"/>");
    for k in 0..n {
        let jz = num(j[k]);
        let _ = writeln!(s, "  <link name=\"link{}\">", k + 1);
        let _ = writeln!(s, "    <inertial>");
        let _ = writeln!(
            s,
            "      <origin xyz=\"0 {} 0\" rpy=\"0 0 0\"/>",
            num(-c * l[k])
        );
        let _ = writeln!(s, "      <mass value=\"{}\"/>", num(m[k]));
        let _ = writeln!(
            s,
            "      <inertia ixx=\"{jz}\" ixy=\"0\" ixz=\"0\" iyy=\"{jz}\" iyz=\"0\" izz=\"{jz}\"/>"
        );
        let _ = writeln!(s, "    </inertial>");
        let _ = writeln!(s, "    <visual>");
        let _ = writeln!(
            s,
            "      <origin xyz=\"0 {} 0\" rpy=\"1.5707963267948966 0 0\"/>",
            num(-0.5 * l[k])
        );
        let _ = writeln!(
            s,
            "      <geometry><cylinder radius=\"0.002\" length=\"{}\"/></geometry>",
            num(l[k])
        );
        let _ = writeln!(s, "    </visual>");
        let _ = writeln!(s, "  </link>");
        let parent = if k == 0 {
            "base".to_string()
        } else {
            format!("link{k}")
        };
        let oy = if k == 0 { 0.0 } else { -l[k - 1] };
        let _ = writeln!(s, "  <joint name=\"joint{}\" type=\"continuous\">", k + 1);
        let _ = writeln!(s, "    <parent link=\"{parent}\"/>");
        let _ = writeln!(s, "    <child link=\"link{}\"/>", k + 1);
        let _ = writeln!(s, "    <origin xyz=\"0 {} 0\" rpy=\"0 0 0\"/>", num(oy));
        let _ = writeln!(s, "    <axis xyz=\"0 0 1\"/>");
        let _ = writeln!(
            s,
            "    <dynamics damping=\"{}\" friction=\"0\"/>",
            num(b[k])
        );
        let _ = writeln!(s, "  </joint>");
    }
    let _ = writeln!(s, "  <link name=\"tcp\"/>");
    let _ = writeln!(s, "  <joint name=\"tcp\" type=\"fixed\">");
    let _ = writeln!(s, "    <parent link=\"link{n}\"/>");
    let _ = writeln!(s, "    <child link=\"tcp\"/>");
    let _ = writeln!(
        s,
        "    <origin xyz=\"0 {} 0\" rpy=\"0 0 0\"/>",
        num(-l[n - 1])
    );
    let _ = writeln!(s, "  </joint>");
    let _ = writeln!(s, "</robot>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use hfm_core::ChainParams;

    fn seven() -> Chain {
        Chain::new(&ChainParams {
            links: 7,
            length: vec![0.03, 0.02, 0.04, 0.025, 0.035, 0.02, 0.03],
            mass: vec![0.01, 0.008, 0.012, 0.006, 0.009, 0.005, 0.007],
            damping: vec![1.5e-4, 1e-4, 1.2e-4, 0.8e-4, 1e-4, 0.9e-4, 1.1e-4],
            ..Default::default()
        })
        .unwrap()
    }

    #[test]
    fn mjcf_grows_linearly_with_the_links() {
        // Fully indented, 16000 links made 1.29 GB: the size per link grew with N.
        let size = |n: usize| {
            let chain = Chain::new(&ChainParams {
                links: n,
                ..ChainParams::default()
            })
            .unwrap();
            to_mjcf(&chain, &State::straight(n, 0.0), 0.05).len() as f64
        };
        let (a, b) = (size(1000), size(4000));
        let per_link = (b - a) / 3000.0;
        assert!(per_link < 700.0, "{per_link} bytes per link");
        // Doubling N again adds the same per link (linear, not quadratic).
        let c = size(8000);
        assert!(((c - b) / 4000.0 - per_link).abs() < 0.05 * per_link);
    }

    #[test]
    fn mjcf_has_one_nested_body_per_link_with_the_right_numbers() {
        let c = seven();
        let start = State::from_lists(7, &[0.1, 0.3, 0.2, 0.0, -0.1, 0.0, 0.5], &[0.0]).unwrap();
        let x = to_mjcf(&c, &start, 0.05);
        assert_eq!(x.matches("<body ").count(), 7);
        assert_eq!(x.matches("</body>").count(), 7);
        assert!(x.contains("<body name=\"link3\" pos=\"0 -0.02 0\">"));
        assert!(x.contains("damping=\"0.00012\""));
        assert!(x.contains("<inertial pos=\"0 -0.02 0\" mass=\"0.012\""));
        assert!(x.contains("gravity=\"0 0 0\"") && x.contains("contact=\"disable\""));
        // Relative start angles: 0.1, 0.2, -0.1, -0.2, -0.1, 0.1, 0.5.
        let key = x.lines().find(|l| l.contains("<key ")).unwrap();
        let qpos: Vec<f64> = key
            .split("qpos=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        let want = [0.1, 0.2, -0.1, -0.2, -0.1, 0.1, 0.5];
        for (a, b) in qpos.iter().zip(want) {
            assert!((a - b).abs() < 1e-15, "{qpos:?}");
        }
        assert!(key.contains("ctrl=\"0.05\""));
    }

    #[test]
    fn urdf_has_continuous_joints_with_damping_and_origins() {
        let c = seven();
        let x = to_urdf(&c);
        assert_eq!(x.matches("type=\"continuous\"").count(), 7);
        assert!(
            x.contains("<dynamics damping=\"0.00008\" friction=\"0\"/>")
                || x.contains("<dynamics damping=\"8e-5\"")
        );
        assert!(x.contains("<joint name=\"joint4\" type=\"continuous\">\n    <parent link=\"link3\"/>\n    <child link=\"link4\"/>\n    <origin xyz=\"0 -0.04 0\""));
        assert!(x.contains("<mass value=\"0.006\"/>"));
    }
}
