//! What a [`RigLoop`](crate::RigLoop) run did: counts and the lateness histogram.

/// Lateness histogram bin width, µs.
pub const JITTER_BIN_US: u64 = 20;
/// Number of lateness bins (the last one collects everything beyond).
pub const JITTER_BINS: usize = 251;

/// What a run did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RigSummary {
    /// Ticks run.
    pub ticks: u64,
    /// Deadlines no tick served (a tick a period or more late serves the
    /// newest deadline passed and skips the ones before it).
    pub missed: u64,
    /// Ticks whose `SetTorque` ack arrived within the tick.
    pub acked: u64,
    /// Corrupt frames from the board (decoder errors).
    pub corrupt_frames: u32,
    /// Lateness of tick starts: bin `i` counts `[i, i+1) * JITTER_BIN_US` µs.
    pub jitter_hist: Vec<u64>,
    /// Largest lateness, µs.
    pub max_late_us: u64,
    /// Mean lateness, µs.
    pub mean_late_us: f64,
    /// The last torque commanded, N m.
    pub last_tau: f64,
    /// Whether the run reached [`RigConfig::end_after_swept`](crate::RigConfig::end_after_swept).
    pub completed: bool,
    /// Polar angle swept at the last tick, rad.
    pub swept: f64,
    /// Smallest distance of the measured path to [`RigConfig::target`](crate::RigConfig::target), m.
    pub miss_distance: Option<f64>,
    /// Length of the run, s (the last tick's deadline).
    pub duration: f64,
    /// The mocap sender the run was locked to (a live source).
    pub mocap_sender: Option<crate::mocap::MocapSender>,
    /// Mocap datagrams dropped because another sender sent them.
    pub foreign_datagrams: u64,
    /// The plausibility monitor: the largest ratio of the measured TCP's
    /// distance from the model's prediction to the bound (1 = at the bound;
    /// `None`: no monitor).
    pub monitor_peak: Option<f64>,
}

impl RigSummary {
    /// Lateness (µs) below which `q` (0..1) of the ticks started, from the histogram.
    pub fn late_quantile_us(&self, q: f64) -> u64 {
        let total: u64 = self.jitter_hist.iter().sum();
        let want = (q * total as f64).ceil() as u64;
        let mut acc = 0;
        for (i, c) in self.jitter_hist.iter().enumerate() {
            acc += c;
            if acc >= want {
                return (i as u64 + 1) * JITTER_BIN_US;
            }
        }
        JITTER_BINS as u64 * JITTER_BIN_US
    }

    /// Fraction of the deadlines missed.
    pub fn missed_fraction(&self) -> f64 {
        let all = self.ticks + self.missed;
        if all == 0 {
            0.0
        } else {
            self.missed as f64 / all as f64
        }
    }
}
