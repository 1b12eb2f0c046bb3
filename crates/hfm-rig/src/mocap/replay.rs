//! Replay of a recorded session as a [`MocapSource`].

use super::{MocapError, MocapFrame, MocapSource, MARKER_SLOTS, TCP};
use hfm_io::{Marker, Recording};
use std::time::{Duration, Instant};

/// Replays an [`hfm_io::Recording`] (CSV or C3D) frame by frame, at the
/// recording's pace divided by `speed` (`f64::INFINITY` = as fast as
/// possible, no waiting).
///
/// Frame `i` is due `(t[i] - t[0]) / speed` after the first call to
/// [`next_frame`](MocapSource::next_frame); its number is `i`, its timestamp
/// `t[i]`. Missing samples (NaN) are `None`. Frames are never dropped: a
/// consumer slower than the replay gets the overdue frames back to back (use
/// [`MocapSource::latest`] to skip to the newest).
#[derive(Debug, Clone)]
pub struct ReplayMocap {
    t: Vec<f64>,
    slots: [Option<Marker>; MARKER_SLOTS],
    speed: f64,
    start: Option<Instant>,
    next: usize,
}

impl ReplayMocap {
    /// Replay `recording` with the TCP from the marker labelled `tcp` and
    /// the base slots from `base` (labels, or `None` = slot always empty).
    /// Labels are looked up with [`Recording::marker`] (exact, then
    /// ignoring case, then `Subject:Label`).
    pub fn new(
        recording: &Recording,
        tcp: &str,
        base: [Option<&str>; 3],
        speed: f64,
    ) -> Result<Self, MocapError> {
        if speed.is_nan() || speed <= 0.0 {
            return Err(MocapError::BadSpeed(speed));
        }
        let find = |label: &str| {
            recording
                .marker(label)
                .cloned()
                .ok_or_else(|| MocapError::UnknownMarker {
                    label: label.to_string(),
                    available: recording.labels().collect::<Vec<_>>().join(", "),
                })
        };
        let mut slots: [Option<Marker>; MARKER_SLOTS] = Default::default();
        slots[TCP] = Some(find(tcp)?);
        for (k, label) in base.iter().enumerate() {
            if let Some(label) = label {
                slots[TCP + 1 + k] = Some(find(label)?);
            }
        }
        Ok(ReplayMocap {
            t: recording.t.clone(),
            slots,
            speed,
            start: None,
            next: 0,
        })
    }

    /// Number of frames in the replay.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the replay has no frames.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Frames still to come.
    pub fn remaining(&self) -> usize {
        self.t.len() - self.next
    }

    /// Start again from the first frame (the clock restarts at the next call).
    pub fn rewind(&mut self) {
        self.next = 0;
        self.start = None;
    }

    fn frame(&self, i: usize) -> MocapFrame {
        MocapFrame {
            frame: i as u64,
            t: self.t[i],
            markers: std::array::from_fn(|k| self.slots[k].as_ref().and_then(|m| m.position(i))),
        }
    }
}

impl MocapSource for ReplayMocap {
    fn next_frame(&mut self, timeout: Duration) -> Result<Option<MocapFrame>, MocapError> {
        let i = self.next;
        if i >= self.t.len() {
            return Ok(None);
        }
        if self.speed.is_finite() {
            let start = *self.start.get_or_insert_with(Instant::now);
            let offset = ((self.t[i] - self.t[0]) / self.speed).max(0.0);
            let due = start + Duration::try_from_secs_f64(offset).unwrap_or(Duration::ZERO);
            let now = Instant::now();
            if due > now {
                let wait = due - now;
                if wait > timeout {
                    std::thread::sleep(timeout);
                    return Ok(None);
                }
                std::thread::sleep(wait);
            }
        }
        self.next += 1;
        Ok(Some(self.frame(i)))
    }

    fn is_finished(&self) -> bool {
        self.next >= self.t.len()
    }
}
