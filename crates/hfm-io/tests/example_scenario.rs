//! The scenario file the README's examples use is the paper's rig.

use hfm_core::Scenario;

#[test]
fn examples_rig_toml_is_the_papers_rig_and_the_defaults() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/rig.toml");
    let file = hfm_io::load_scenario(path).unwrap();
    // Applied to a scenario unlike the rig, every value must come from the file.
    let mut s = Scenario::default();
    s.chain.links = 7;
    s.chain.length = vec![1.0];
    s.chain.mass = vec![1.0];
    s.chain.damping = vec![1.0];
    s.torque = -1.0;
    file.apply_to(&mut s, path).unwrap();
    // shared/MODEL.md: N = 3, L = 0.06 m, m = 0.013 kg, b = 1.5e-4 N m s/rad.
    assert_eq!(s.chain.links, 3);
    assert_eq!(s.chain.length, vec![0.06]);
    assert_eq!(s.chain.mass, vec![0.013]);
    assert_eq!(s.chain.damping, vec![1.5e-4]);
    assert_eq!(s.torque, 0.05);
    assert_eq!(
        s,
        Scenario::default(),
        "examples/rig.toml drifted from the defaults"
    );
}
