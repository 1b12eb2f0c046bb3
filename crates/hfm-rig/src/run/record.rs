//! The rig record ([`hfm_io::recording::rig_record`]): every mocap frame
//! the loop takes, with its source timestamp and the host time it was taken,
//! and every torque command with the host time it was sent, on the clock of
//! the tick log (s from the first tick).

use crate::mocap::MocapFrame;
use hfm_io::recording::rig_record::{command_row, frame_row, RECORD_HEADER};
use std::io::{self, BufWriter, Write};
use std::time::Instant;

/// Writes the record's rows (buffered; flushed at the end of the run).
pub(super) struct Recorder {
    out: BufWriter<Box<dyn Write + Send>>,
    origin: Instant,
}

impl Recorder {
    /// A record into `out` whose host times count from `origin`.
    pub(super) fn new(out: Box<dyn Write + Send>, origin: Instant) -> io::Result<Self> {
        let mut out = BufWriter::new(out);
        writeln!(out, "{RECORD_HEADER}")?;
        Ok(Self { out, origin })
    }

    fn since(&self, at: Instant) -> f64 {
        match at.checked_duration_since(self.origin) {
            Some(d) => d.as_secs_f64(),
            None => -self.origin.duration_since(at).as_secs_f64(),
        }
    }

    /// A frame taken at `at`.
    pub(super) fn frame(&mut self, f: &MocapFrame, at: Instant) -> io::Result<()> {
        let tcp = f.tcp().map(|p| [p[0], p[1]]);
        writeln!(self.out, "{}", frame_row(self.since(at), f.t, f.frame, tcp))
    }

    /// A command of `tau` N m sent at `at`.
    pub(super) fn command(&mut self, at: Instant, tau: f64) -> io::Result<()> {
        writeln!(self.out, "{}", command_row(self.since(at), tau))
    }

    /// Everything written out.
    pub(super) fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}
