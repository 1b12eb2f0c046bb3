//! Write the sample recordings of `examples/recordings/` (synthetic
//! motion-capture CSV files of the paper's rig for `hfm identify`):
//!
//! ```text
//! cargo run -p hfm-cli --example make_recordings [-- OUT_DIR]
//! ```
//!
//! The truth: the default rig (N = 3, L = 0.06 m, m = 0.013 kg, b = 1.5e-4
//! N m s/rad on every joint), straight along -y and at rest until the onset,
//! then a constant torque; sampled at 1000 Hz for 0.6 s, the TCP rotated by
//! 20 deg and offset by (0.31, -0.12) m into the mocap frame, Gaussian noise
//! of 0.5 mm per axis, rounded to 0.01 mm. The samples are taken with
//! `advance_to` landing on each frame (not the dense output the fit uses).
//! Columns: t (s), x, y (m; empty where occluded), tau (N m: 0 before the
//! onset, the torque from the onset's frame on).

use hfm_core::control::noise::{gauss, rng_for};
use hfm_core::dynamics::kinematics::tcp;
use hfm_core::{Chain, Simulator, SolverOptions, State};
use std::fmt::Write as _;
use std::path::PathBuf;

const RATE: f64 = 1000.0;
const FRAMES: usize = 600;
const PSI_DEG: f64 = 20.0;
const OFFSET: [f64; 2] = [0.31, -0.12];
const NOISE: f64 = 5e-4;
const SEED: u64 = 2024;

struct Spec {
    file: &'static str,
    torque: f64,
    onset: f64,
    /// Occluded frames.
    gap: std::ops::Range<usize>,
}

const SPECS: &[Spec] = &[
    Spec {
        file: "rig_tau0.05.csv",
        torque: 0.05,
        onset: 0.030,
        gap: 300..315,
    },
    Spec {
        file: "rig_tau0.08.csv",
        torque: 0.08,
        onset: 0.045,
        gap: 0..0,
    },
];

fn main() {
    let dir = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/recordings"),
        PathBuf::from,
    );
    std::fs::create_dir_all(&dir).expect("create the output folder");
    let chain = Chain::paper_rig();
    let start = State::straight(3, 0.0);
    let (s, c) = PSI_DEG.to_radians().sin_cos();
    for (k, spec) in SPECS.iter().enumerate() {
        let mut rng = rng_for(SEED, k as u64);
        let mut sim = Simulator::new(
            chain.clone(),
            &start,
            spec.torque,
            &SolverOptions::default(),
        )
        .expect("the rig simulates");
        let mut text = format!(
            "# Synthetic recording of the paper's rig for `hfm identify` (written by \
             `cargo run -p hfm-cli --example make_recordings`).\n\
             # Truth: N = 3, L = 0.06 m, m = 0.013 kg, b = 1.5e-4 N m s/rad on every joint, \
             start straight along -y at rest; torque {} N m from t = {} s.\n\
             # Mocap frame: rotation {PSI_DEG} deg, origin ({}, {}) m; noise {} m per axis \
             (seed {SEED}, stream {k}), rounded to 0.01 mm; {}.\n\
             t,x,y,tau\n",
            spec.torque,
            spec.onset,
            OFFSET[0],
            OFFSET[1],
            NOISE,
            if spec.gap.is_empty() {
                "no gaps".to_string()
            } else {
                format!(
                    "occluded from t = {} to {} s",
                    spec.gap.start as f64 / RATE,
                    (spec.gap.end - 1) as f64 / RATE
                )
            }
        );
        for i in 0..FRAMES {
            let t = i as f64 / RATE;
            let p = if t <= spec.onset {
                tcp(&chain, &start.theta)
            } else {
                sim.advance_to(t - spec.onset).expect("the rig simulates");
                tcp(&chain, &sim.y()[..3])
            };
            let q = [
                c * p[0] - s * p[1] + OFFSET[0] + NOISE * gauss(&mut rng),
                s * p[0] + c * p[1] + OFFSET[1] + NOISE * gauss(&mut rng),
            ];
            // The torque acts from the onset's frame on (held sample to sample).
            let tau = if t + 0.5 / RATE >= spec.onset {
                spec.torque
            } else {
                0.0
            };
            if spec.gap.contains(&i) {
                writeln!(text, "{t:.3},,,{tau}").unwrap();
            } else {
                writeln!(text, "{t:.3},{:.5},{:.5},{tau}", q[0], q[1]).unwrap();
            }
        }
        let path = dir.join(spec.file);
        std::fs::write(&path, text).expect("write the recording");
        eprintln!("wrote {}", path.display());
    }
}
