//! The measured TCP during a run ([`Track`]): every mocap frame taken into
//! the model frame, when the newest came, the path's distance to the target;
//! and the check on a second mocap sender.

use super::config::RigConfig;
use super::record::Recorder;
use crate::error::RigError;
use crate::mocap::{FrameTransform, MocapSource};
use hfm_core::analysis::geometry::segment_distance;
use std::time::{Duration, Instant};

/// The measured TCP: the newest frame, when it came, and the distance of
/// the path of all frames (not only the ticks') to the target.
pub(super) struct Track {
    tf: FrameTransform,
    pub(super) xy: [f64; 2],
    pub(super) last_frame_at: Instant,
    /// Frames with the TCP taken so far.
    pub(super) frames: u64,
    /// Datagrams from another sender tolerated ([`RigConfig::max_foreign`]).
    max_foreign: u64,
    target: Option<[f64; 2]>,
    pub(super) miss: Option<f64>,
    /// The rig record, if asked for: every frame taken.
    pub(super) record: Option<Recorder>,
}

impl Track {
    pub(super) fn new(tf: FrameTransform, xy: [f64; 2], c: &RigConfig) -> Self {
        let target = c.target;
        Self {
            tf,
            xy,
            last_frame_at: Instant::now(),
            frames: 0,
            max_foreign: c.max_foreign,
            target,
            miss: target.map(|t| (t[0] - xy[0]).hypot(t[1] - xy[1])),
            record: None,
        }
    }

    /// Takes every frame ready now; whether one had the TCP. A second
    /// sender beyond the tolerance is an error ([`check_sender`]).
    pub(super) fn drain(&mut self, mocap: &mut dyn MocapSource) -> Result<bool, RigError> {
        let mut got = false;
        while let Some(f) = mocap.next_frame(Duration::ZERO)? {
            if let Some(r) = self.record.as_mut() {
                r.frame(&f, Instant::now())?;
            }
            let Some(p) = f.tcp() else { continue };
            let xy = self.tf.to_model(p);
            if let (Some(t), Some(m)) = (self.target, self.miss.as_mut()) {
                *m = m.min(segment_distance(t, self.xy, xy));
            }
            self.xy = xy;
            self.frames += 1;
            got = true;
        }
        check_sender(mocap, self.max_foreign)?;
        if got {
            self.last_frame_at = Instant::now();
        }
        Ok(got)
    }
}

/// Stops the run if another mocap sender has sent more than `max_foreign`
/// datagrams ([`RigError::ForeignMocap`]).
pub(super) fn check_sender(mocap: &dyn MocapSource, max_foreign: u64) -> Result<(), RigError> {
    match mocap.foreign() {
        Some(f) if f.count > max_foreign => Err(RigError::ForeignMocap {
            count: f.count,
            locked: f.locked,
            other: f.first,
        }),
        _ => Ok(()),
    }
}
