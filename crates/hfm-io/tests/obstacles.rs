//! Pegs in scenario files and in the simulate CSV: `[[obstacle]]` tables
//! and `[contact]` read, layered and written back; the contact columns.

use hfm_core::contact::{ContactModel, Peg};
use hfm_core::{run, Scenario, Stop};
use hfm_io::{parse_scenario, scenario_to_toml, CsvWriter, RunReport};

const FILE: &str = "\
[[obstacle]]
x = 0.06
y = -0.06
radius = 0.01

[[obstacle]]
x = -0.05
y = 0.1
radius = 0.004

[contact]
stiffness = 1e6
restitution = 0.5
friction = 0.4
";

#[test]
fn obstacle_tables_read_and_write_back() {
    let s = parse_scenario(FILE, "pegs.toml")
        .unwrap()
        .to_scenario("pegs.toml")
        .unwrap();
    assert_eq!(
        s.obstacles,
        vec![Peg::new(0.06, -0.06, 0.01), Peg::new(-0.05, 0.1, 0.004)]
    );
    assert_eq!(
        s.contact,
        ContactModel {
            stiffness: 1e6,
            restitution: 0.5,
            link_radius: 0.0,
            friction: 0.4,
            stiction_speed: 1e-4,
        }
    );
    let text = scenario_to_toml(&s);
    assert!(
        text.contains("[[obstacle]]\nx = 0.06  # m, centre"),
        "{text}"
    );
    let back = parse_scenario(&text, "back.toml")
        .unwrap()
        .to_scenario("back.toml")
        .unwrap();
    assert_eq!(back, s);
}

#[test]
fn a_bad_obstacle_is_refused_naming_the_key() {
    let e = parse_scenario(
        "[[obstacle]]\nx = 0.1\ny = 0.0\nradius = 0.01\nz = 1\n",
        "p.toml",
    )
    .unwrap_err();
    assert!(e.to_string().contains("unknown field `z`"), "{e}");
    let e = parse_scenario("[[obstacle]]\nx = 0.1\nradius = 0.01\n", "p.toml").unwrap_err();
    assert!(e.to_string().contains("missing field `y`"), "{e}");
    let s = parse_scenario("[[obstacle]]\nx = 0.1\ny = 0\nradius = -1\n", "p.toml")
        .unwrap()
        .to_scenario("p.toml")
        .unwrap();
    let e = s.build().unwrap_err();
    assert_eq!(
        e.to_string(),
        "obstacle.radius = -1: must be positive and finite (m)"
    );
}

/// Without pegs the file, the report and the CSV are as before: no
/// obstacle or contact keys, no contact columns.
#[test]
fn no_pegs_writes_nothing_new() {
    let s = Scenario::default();
    let text = scenario_to_toml(&s);
    assert!(
        !text.contains("obstacle") && !text.contains("contact"),
        "{text}"
    );
    let summary = run(&s, |_, _| {}).unwrap();
    let json = RunReport::new(&s, &summary).to_json().unwrap();
    assert!(
        !json.contains("obstacle") && !json.contains("contact"),
        "{json}"
    );
}

/// Among pegs the CSV gains `contacts,max_normal_force`, and the summary
/// counts the contact onsets: the rig's first link, turned by the motor
/// into a peg 4 cm out at 0.5 rad, stays pressed on it.
#[test]
fn the_csv_and_the_summary_report_the_contacts() {
    let (a, r) = (0.5_f64, 0.005);
    let peg = Peg::new(
        0.04 * a.sin() + r * a.cos(),
        -0.04 * a.cos() + r * a.sin(),
        r,
    );
    let s = Scenario {
        obstacles: vec![peg],
        torque: 0.05,
        stop: Stop::Duration { duration: 0.3 },
        sample_interval: 1e-3,
        ..Scenario::default()
    };
    let mut out = Vec::new();
    let mut csv = CsvWriter::with_contacts(&mut out, 3);
    let summary = run(&s, |c, sample| csv.push(c, sample)).unwrap();
    csv.finish().unwrap();
    let text = String::from_utf8(out).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.ends_with(",tau,energy,contacts,max_normal_force"),
        "{header}"
    );
    let touching = text
        .lines()
        .skip(1)
        .filter(|l| {
            let cols: Vec<&str> = l.split(',').collect();
            cols[cols.len() - 2] != "0"
        })
        .count();
    assert!(touching > 200, "{touching} rows in contact");
    let c = summary
        .contacts
        .expect("a run among pegs reports its contacts");
    assert!(c.events >= 1, "{c:?}");
    assert!(c.max_force > 0.0 && c.max_penetration > 0.0, "{c:?}");
    let json = RunReport::new(&s, &summary).to_json().unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["summary"]["contacts"]["events"], c.events);
    assert_eq!(v["scenario"]["obstacle"][0]["radius"], r);
}

/// The MJCF of a chain among pegs turns contacts on between links and pegs
/// only (capsules along z for the pegs); without pegs contacts stay off.
#[test]
fn the_mjcf_carries_the_pegs() {
    use hfm_core::{Chain, State};
    let start = State::straight(3, 0.0);
    let free = hfm_io::export::to_mjcf(&Chain::paper_rig(), &start, 0.05);
    assert!(free.contains("<flag contact=\"disable\"/>"), "{free}");
    assert!(!free.contains("peg"), "{free}");
    let model = ContactModel {
        link_radius: 0.002,
        ..ContactModel::default()
    };
    let chain = Chain::paper_rig()
        .with_obstacles(
            &[Peg::new(-0.012, 0.09, 0.005), Peg::new(0.06, -0.06, 0.01)],
            model,
        )
        .unwrap();
    let xml = hfm_io::export::to_mjcf(&chain, &start, 0.05);
    assert!(!xml.contains("contact=\"disable\""), "{xml}");
    assert!(
        xml.contains(
            "<geom name=\"peg1\" type=\"capsule\" fromto=\"-0.012 0.09 -0.01 -0.012 0.09 0.01\" \
             size=\"0.005\" contype=\"0\" conaffinity=\"1\" condim=\"1\" solref=\"2e-5 1\"/>"
        ),
        "{xml}"
    );
    assert!(xml.contains("name=\"peg2\""), "{xml}");
    let rough = Chain::paper_rig()
        .with_obstacles(
            &[Peg::new(0.06, -0.06, 0.01)],
            ContactModel {
                friction: 0.3,
                ..ContactModel::default()
            },
        )
        .unwrap();
    let xml_rough = hfm_io::export::to_mjcf(&rough, &start, 0.05);
    assert_eq!(
        xml_rough
            .matches("condim=\"3\" friction=\"0.3 0 0\" solref=\"2e-5 1\"")
            .count(),
        4,
        "{xml_rough}"
    );
    assert_eq!(
        xml.matches("size=\"0.002\" mass=\"0\" contype=\"1\" conaffinity=\"0\"")
            .count(),
        3,
        "{xml}"
    );
}
