//! The workspace against the joints' stiffness (the paper's future work:
//! "hyperflexible elastic manipulators"; `hfm plot elastic`): Fig. 4's
//! coverage for the study's chain with torsional springs in its passive
//! joints, and with extensible links against their axial stiffness (`hfm
//! plot extensible`).

use crate::context::Study;
use crate::error::{During, Result};
use crate::figures::{coverage4, two_start_coverage, two_start_raster};

/// One chain of [`elastic`]: its springs and the coverage of Fig. 4's three
/// start sets.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ElasticRow {
    /// Spring stiffness in every passive joint, N m/rad (0: the limp chain).
    pub stiffness: f64,
    /// Their rest angle (relative), rad.
    pub rest_angle: f64,
    /// Coverage from {0}, {0, 180} and {0, 90, 180, 270} deg.
    pub coverage: [f64; 3],
}

/// The coverage of Fig. 4's start sets (torques `lo..hi` N m, `grid` cells)
/// of the study's chain with springs of each `stiffness` (N m/rad) at
/// `rest_angle` (rad) in every passive joint, replacing any it has (0: the
/// limp chain).
pub fn elastic(
    study: &Study,
    stiffness: &[f64],
    rest_angle: f64,
    lo: f64,
    hi: f64,
    grid: usize,
) -> Result<Vec<ElasticRow>> {
    let limp = study.chain.with_springs(&[], &[]).during("the springs")?;
    stiffness
        .iter()
        .map(|&k| {
            let chain = limp
                .with_springs(&[k], &[rest_angle])
                .during("the springs")?;
            let cov = coverage4(&Study::new(chain, study.solver), lo, hi, grid)?;
            Ok(ElasticRow {
                stiffness: k,
                rest_angle,
                coverage: [
                    cov.start_rasters[0].coverage(),
                    two_start_coverage(&cov),
                    cov.coverage,
                ],
            })
        })
        .collect()
}

/// One chain of [`extensible`]: its links' axial springs and the coverage of
/// Fig. 4's three start sets, of its ideal disk and of the rigid disk.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ExtensibleRow {
    /// Axial stiffness of every link, N/m.
    pub axial_stiffness: f64,
    /// Their damping, N s/m.
    pub axial_damping: f64,
    /// Radius of the ideal disk (the farthest traced TCP), m.
    pub disk_radius: f64,
    /// Coverage of the ideal disk from {0}, {0, 180} and {0, 90, 180, 270} deg.
    pub coverage: [f64; 3],
    /// The same sets' coverage of the disk of the rigid reach.
    pub rigid_disk_coverage: [f64; 3],
}

/// The coverage of Fig. 4's start sets (torques `lo..hi` N m, `grid` cells)
/// of the study's chain with extensible links of each `stiffness` (N/m) and
/// the axial `damping` (N s/m) ([`hfm_core::extensible`]).
pub fn extensible(
    study: &Study,
    stiffness: &[f64],
    damping: f64,
    lo: f64,
    hi: f64,
    grid: usize,
) -> Result<Vec<ExtensibleRow>> {
    let reach = study.chain.reach();
    stiffness
        .iter()
        .map(|&k| {
            let chain = study
                .chain
                .with_axial(&[k], &[damping])
                .during("the axial springs")?;
            let cov = coverage4(&Study::new(chain, study.solver), lo, hi, grid)?;
            let two = two_start_raster(&cov);
            Ok(ExtensibleRow {
                axial_stiffness: k,
                axial_damping: damping,
                disk_radius: cov.disk_radius,
                coverage: [
                    cov.start_rasters[0].coverage(),
                    two.coverage(),
                    cov.coverage,
                ],
                rigid_disk_coverage: [
                    cov.start_rasters[0].coverage_within(reach),
                    two.coverage_within(reach),
                    cov.rigid_disk_coverage,
                ],
            })
        })
        .collect()
}
