//! How well the paper's three-link model describes a rope: a fine split of
//! the rope (the "real" rope, paper Sec. VI) is recorded as a 1000 Hz
//! motion capture with marker noise, and the three-link split of the same
//! rope is fitted to it (common damping, optionally per joint), with the
//! cost landscape of the common damping scanned for local minima.

use super::converge::Rope;
use crate::error::Result;
use crate::frame::FrameTransform;
use crate::identify::report::FitReport;
use crate::identify::{identify, synthetic_recording, DampingFit, FitSpec, SyntheticRecording};
use crate::simulator::SolverOptions;
use crate::state::State;
use crate::text::short;

/// Frame rate of the rope's recording, Hz.
pub const RECORDING_RATE: f64 = 1000.0;
/// The smallest marker noise the fit assumes, m (a noise-free recording
/// still has the integration's error).
pub const MIN_EXPECTED_NOISE: f64 = 1e-6;

/// Links of the split the recording is made from, by default.
pub const DEFAULT_RECORDING_LINKS: usize = 30;
/// Marker noise of the recording by default, m (the paper's mocap: 0.5 mm).
pub const DEFAULT_NOISE: f64 = 5e-4;

/// The recording and the fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreeLinkSpec {
    /// Links of the recorded split.
    pub links: usize,
    /// Constant motor torque, N m.
    pub torque: f64,
    /// Length of the recording, s.
    pub duration: f64,
    /// Marker noise per axis, m.
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Also fit one damping per joint.
    pub per_joint: bool,
    /// Solver of the recording and the fits.
    pub solver: SolverOptions,
}

/// The recording of a three-link fit.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RopeRecording {
    /// Links of the recorded split.
    pub links: usize,
    /// Frames.
    pub samples: usize,
    /// Frame rate, Hz.
    pub rate: f64,
    /// Marker noise per axis, m.
    pub noise: f64,
    /// Seed.
    pub seed: u64,
}

/// One point of the scan of the common damping.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ScanPoint {
    /// Factor on the start values.
    pub scale: f64,
    /// Damping per joint, N m s/rad.
    pub damping: Vec<f64>,
    /// Residual RMS, m.
    pub rms: f64,
}

/// A three-link fit to a recorded rope.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ThreeLinkFit {
    /// The recording.
    pub recording: RopeRecording,
    /// The three-link split's damping (the start values), N m s/rad.
    pub start_damping: Vec<f64>,
    /// RMS of the split with the start values, m.
    pub start_rms: f64,
    /// RMS over a log grid of common damping scales 1e-3..1e2 (the cost landscape).
    pub scan: Vec<ScanPoint>,
    /// The fit of one common damping factor.
    pub common: FitReport,
    /// The fit of one damping per joint, if asked.
    pub per_joint: Option<FitReport>,
}

/// Record `spec.links` links of `rope` and fit its three-link split. A scan
/// point below the common fit's RMS adds a warning to the common fit (a
/// local minimum).
pub fn three_link_fit(rope: &Rope, spec: &ThreeLinkSpec) -> Result<ThreeLinkFit> {
    let fine = rope.chain(spec.links)?;
    let frames = (spec.duration * RECORDING_RATE + 1e-9).floor() as usize + 1;
    let recording = SyntheticRecording {
        rate: RECORDING_RATE,
        frames,
        rotation: 0.0,
        offset: [0.0, 0.0],
        onset: 0.0,
        noise: spec.noise,
        stream: Some(0),
    };
    let rec = [synthetic_recording(
        &fine,
        &State::straight(spec.links, 0.0),
        spec.torque,
        &recording,
        spec.seed,
        &spec.solver,
    )?];
    let expected = spec.noise.max(MIN_EXPECTED_NOISE);
    let fit = FitSpec {
        damping: DampingFit::Common,
        fit_frame: false,
        frame: Some(FrameTransform::IDENTITY),
        fit_onset: false,
        expected_noise: expected,
        ..FitSpec::default()
    };
    let no_steps = FitSpec {
        max_iterations: 0,
        ..fit.clone()
    };
    let three = rope.chain(3)?;
    let start3 = State::straight(3, 0.0);
    let at_start = identify(&three, &start3, &rec, &no_steps)?;
    let common_fit = identify(&three, &start3, &rec, &fit)?;
    let scan = (-12..=8)
        .map(|k| {
            let scale = 10f64.powf(f64::from(k) / 4.0);
            let b: Vec<f64> = three.damping().iter().map(|b| b * scale).collect();
            let f = identify(&three.with_damping(&b)?, &start3, &rec, &no_steps)?;
            Ok(ScanPoint {
                scale,
                damping: b,
                rms: f.rms,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let mut common = FitReport::of(&common_fit, expected);
    if let Some(best) = scan
        .iter()
        .filter(|p| p.rms.is_finite())
        .min_by(|a, b| a.rms.total_cmp(&b.rms))
    {
        if best.rms < common.rms * (1.0 - 1e-3) {
            let damping: Vec<String> = best.damping.iter().map(|&b| short(b)).collect();
            common.warnings.push(format!(
                "the fit stopped in a local minimum: a common damping of [{}] N m s/rad gives \
                 a residual RMS of {:.3} mm, below the fit's {:.3} mm (see the scan)",
                damping.join(", "),
                1e3 * best.rms,
                1e3 * common.rms
            ));
        }
    }
    let per_joint = if spec.per_joint {
        let per = FitSpec {
            damping: DampingFit::PerJoint,
            ..fit.clone()
        };
        Some(FitReport::of(
            &identify(&three, &start3, &rec, &per)?,
            expected,
        ))
    } else {
        None
    };
    Ok(ThreeLinkFit {
        recording: RopeRecording {
            links: spec.links,
            samples: rec[0].t.len(),
            rate: RECORDING_RATE,
            noise: spec.noise,
            seed: spec.seed,
        },
        start_damping: three.damping().to_vec(),
        start_rms: at_start.rms,
        scan,
        common,
        per_joint,
    })
}
