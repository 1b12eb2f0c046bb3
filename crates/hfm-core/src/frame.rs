//! The mocap-to-model frame: one type and one base-marker convention for
//! everything that reads motion capture (the fit of [`crate::identify`], the
//! rig's loop in `hfm-rig`; docs/mocap.md).
//!
//! The model is planar: origin on the motor axis, gravity along -y, a straight
//! chain at `theta = 0` hanging along -y ([`crate::dynamics::kinematics`]).
//! A model point `p` is seen by the mocap at `R(rotation) p + offset` in the
//! mocap x-y plane; the mocap z is ignored.
//!
//! The base plate carries three markers: BASE1 on the motor axis (the
//! origin), BASE2 along the model's +x axis from it, BASE3 anywhere off that
//! line on its +y side (it only checks the set).

/// Smallest distance (m) between base markers, and of BASE3 from the
/// BASE1-BASE2 line, for [`FrameTransform::from_base_markers`].
pub const MIN_BASE_SEPARATION: f64 = 1e-3;

/// Why the base markers do not define a frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// A base marker is not seen (1..=3: BASE1..BASE3).
    #[error("base marker BASE{0} is occluded")]
    Occluded(usize),
    /// A base coordinate is NaN or infinite.
    #[error("non-finite base marker coordinate")]
    NonFinite,
    /// Two base markers closer than [`MIN_BASE_SEPARATION`] in the x-y plane.
    #[error("base markers BASE{a} and BASE{b} coincide ({distance:.3e} m apart in x-y)")]
    Coincident {
        /// First marker (1..=3).
        a: usize,
        /// Second marker (1..=3).
        b: usize,
        /// Their distance in the x-y plane (m).
        distance: f64,
    },
    /// BASE3 within [`MIN_BASE_SEPARATION`] of the BASE1-BASE2 line.
    #[error("BASE3 is {distance:.3e} m from the BASE1-BASE2 line (collinear base markers)")]
    Collinear {
        /// Distance of BASE3 from the line (m).
        distance: f64,
    },
    /// BASE3 on the -y side of the BASE1-BASE2 line: markers swapped or the
    /// plate seen mirrored.
    #[error("BASE3 is on the -y side of BASE1->BASE2 (swapped labels or mirrored plate?)")]
    Mirrored,
}

/// Pose of the model frame in the mocap x-y plane: a model point `p` is at
/// `R(rotation) p + offset` in mocap coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FrameTransform {
    /// Rotation of the model axes relative to the mocap axes (rad, counter-clockwise).
    pub rotation: f64,
    /// The model origin (motor axis) in mocap x-y (m).
    pub offset: [f64; 2],
}

impl FrameTransform {
    /// The identity (mocap frame = model frame).
    pub const IDENTITY: FrameTransform = FrameTransform {
        rotation: 0.0,
        offset: [0.0, 0.0],
    };

    /// From a calibration, e.g. the frame fitted by [`crate::identify`].
    pub fn new(rotation: f64, offset: [f64; 2]) -> Self {
        FrameTransform { rotation, offset }
    }

    /// From the three base-plate markers (mocap coordinates, m; z ignored):
    /// origin = BASE1 (the marker on the motor axis), model +x from BASE1
    /// towards BASE2, model +y 90 degrees counter-clockwise from it in the
    /// mocap x-y plane. BASE3 only checks the set: it must be off the
    /// BASE1-BASE2 line, on its +y side.
    pub fn from_base_markers(b1: [f64; 3], b2: [f64; 3], b3: [f64; 3]) -> Result<Self, FrameError> {
        if ![b1, b2, b3].iter().flatten().all(|v| v.is_finite()) {
            return Err(FrameError::NonFinite);
        }
        let dist = |a: [f64; 3], b: [f64; 3]| (b[0] - a[0]).hypot(b[1] - a[1]);
        for (a, b, pa, pb) in [(1, 2, b1, b2), (1, 3, b1, b3), (2, 3, b2, b3)] {
            let distance = dist(pa, pb);
            if distance < MIN_BASE_SEPARATION {
                return Err(FrameError::Coincident { a, b, distance });
            }
        }
        let tf = FrameTransform {
            rotation: (b2[1] - b1[1]).atan2(b2[0] - b1[0]),
            offset: [b1[0], b1[1]],
        };
        let y3 = tf.to_model(b3)[1];
        if y3.abs() < MIN_BASE_SEPARATION {
            return Err(FrameError::Collinear { distance: y3.abs() });
        }
        if y3 < 0.0 {
            return Err(FrameError::Mirrored);
        }
        Ok(tf)
    }

    /// A mocap point (m; z ignored) in model coordinates: `R^T (p - offset)`.
    pub fn to_model(&self, p: [f64; 3]) -> [f64; 2] {
        let (s, c) = self.rotation.sin_cos();
        let (dx, dy) = (p[0] - self.offset[0], p[1] - self.offset[1]);
        [c * dx + s * dy, -s * dx + c * dy]
    }

    /// A model point in mocap x-y: `R p + offset`.
    pub fn to_mocap(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.rotation.sin_cos();
        [
            c * p[0] - s * p[1] + self.offset[0],
            s * p[0] + c * p[1] + self.offset[1],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::kinematics::wrap_angle;

    fn place(tf: &FrameTransform, p: [f64; 2], z: f64) -> [f64; 3] {
        let [x, y] = tf.to_mocap(p);
        [x, y, z]
    }

    #[test]
    fn recovers_rotation_and_offset() {
        for &rot in &[0.0, 0.35, -1.2, 2.9, -3.1, std::f64::consts::PI] {
            let truth = FrameTransform::new(rot, [0.31, -0.12]);
            let b1 = place(&truth, [0.0, 0.0], 0.01);
            let b2 = place(&truth, [0.15, 0.0], 0.02);
            let b3 = place(&truth, [0.04, 0.08], -0.01);
            let tf = FrameTransform::from_base_markers(b1, b2, b3).unwrap();
            assert!(wrap_angle(tf.rotation - rot).abs() < 1e-12, "{rot}: {tf:?}");
            assert!((tf.offset[0] - 0.31).abs() < 1e-12);
            assert!((tf.offset[1] + 0.12).abs() < 1e-12);
            // A model point goes round trip; the TCP straight down.
            let tcp = place(&truth, [0.0, -0.18], 0.5);
            let m = tf.to_model(tcp);
            assert!(m[0].abs() < 1e-12 && (m[1] + 0.18).abs() < 1e-12, "{m:?}");
        }
    }

    #[test]
    fn degenerate_sets_rejected() {
        let (b1, b2, b3) = ([0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]);
        assert!(FrameTransform::from_base_markers(b1, b2, b3).is_ok());
        assert!(matches!(
            FrameTransform::from_base_markers(b1, [0.0, 0.0, 0.3], b3),
            Err(FrameError::Coincident { a: 1, b: 2, .. })
        ));
        assert!(matches!(
            FrameTransform::from_base_markers(b1, b2, [0.1, 0.0005, 0.0]),
            Err(FrameError::Coincident { a: 2, b: 3, .. })
        ));
        assert!(matches!(
            FrameTransform::from_base_markers(b1, b2, [0.05, 0.0002, 0.0]),
            Err(FrameError::Collinear { .. })
        ));
        assert_eq!(
            FrameTransform::from_base_markers(b1, b3, b2),
            Err(FrameError::Mirrored)
        );
        assert_eq!(
            FrameTransform::from_base_markers(b1, b2, [f64::NAN, 0.1, 0.0]),
            Err(FrameError::NonFinite)
        );
    }
}
