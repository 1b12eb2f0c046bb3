//! The summary of `hfm rig run`: a JSON document (`--json`) or a table.

use crate::common::{self, ModelJson};
use crate::control_json::{FeedForwardJson, LoopJson, PidJson};
use hfm_rig::{RigSummary, JITTER_BIN_US};
use serde::Serialize;

#[derive(Debug, Serialize)]
pub(super) struct Parameters {
    #[serde(flatten)]
    pub(super) model: ModelJson,
    pub(super) feed_forward: FeedForwardJson,
    pub(super) target: Option<[f64; 2]>,
    /// null: open loop.
    pub(super) pid: Option<PidJson>,
    pub(super) desired_torque: Option<f64>,
    #[serde(rename = "loop")]
    pub(super) loop_: LoopJson,
    pub(super) serial: String,
    pub(super) mocap: String,
    pub(super) mocap_timeout_ms: f64,
    pub(super) watchdog_ms: f64,
    pub(super) radius_limits: [f64; 2],
    /// null: the first sender heard.
    pub(super) mocap_source: Option<String>,
    pub(super) max_foreign: u64,
    /// null: --no-monitor.
    pub(super) monitor: Option<hfm_core::control::monitor::MonitorSpec>,
}

#[derive(Debug, Serialize)]
pub(super) struct Timing {
    pub(super) mean_late_us: f64,
    p50_late_us: u64,
    p99_late_us: u64,
    pub(super) max_late_us: u64,
    pub(super) missed: u64,
    pub(super) missed_fraction: f64,
    pub(super) histogram_bin_us: u64,
    /// Ticks per lateness bin; the last bin holds everything beyond.
    pub(super) histogram: Vec<u64>,
}

#[derive(Debug, Serialize)]
pub(super) struct Report {
    pub(super) version: &'static str,
    pub(super) command: &'static str,
    pub(super) parameters: Parameters,
    pub(super) ticks: u64,
    pub(super) acked: u64,
    pub(super) corrupt_frames: u32,
    pub(super) completed: bool,
    pub(super) swept_deg: f64,
    /// s.
    pub(super) duration: f64,
    /// m.
    pub(super) miss_distance: Option<f64>,
    pub(super) final_torque: f64,
    pub(super) timing: Timing,
    /// The mocap sender the run was locked to ("ADDR:PORT (stream ID)").
    pub(super) mocap_sender: Option<String>,
    /// Datagrams dropped because another sender sent them.
    pub(super) foreign_datagrams: u64,
    /// Largest distance of the measured TCP from the model's prediction
    /// over the monitor's bound (1 = at the bound); null: no monitor.
    pub(super) monitor_peak: Option<f64>,
    pub(super) log: String,
    /// The rig record (`--record`).
    pub(super) record: Option<String>,
}

pub(super) fn timing(s: &RigSummary) -> Timing {
    Timing {
        mean_late_us: s.mean_late_us,
        p50_late_us: s.late_quantile_us(0.5),
        p99_late_us: s.late_quantile_us(0.99),
        max_late_us: s.max_late_us,
        missed: s.missed,
        missed_fraction: s.missed_fraction(),
        histogram_bin_us: JITTER_BIN_US,
        histogram: s.jitter_hist.clone(),
    }
}

pub(super) fn human(r: &Report) -> String {
    let t = &r.timing;
    let mut out = format!(
        "ticks {} (missed {}, {:.2} %), acked {}, corrupt frames {}\n\
         lateness: mean {:.0} us, p50 <= {} us, p99 <= {} us, max {} us\n\
         swept {:.1} deg in {:.3} s{}, final torque {} N m\n",
        r.ticks,
        t.missed,
        100.0 * t.missed_fraction,
        r.acked,
        r.corrupt_frames,
        t.mean_late_us,
        t.p50_late_us,
        t.p99_late_us,
        t.max_late_us,
        r.swept_deg,
        r.duration,
        if r.completed {
            " (first cycle complete)"
        } else {
            ""
        },
        common::short(r.final_torque)
    );
    out.push_str(&format!(
        "mocap sender {}{}\n",
        r.mocap_sender.as_deref().unwrap_or("none heard"),
        match r.foreign_datagrams {
            0 => String::new(),
            n => format!(", {n} datagrams from another sender dropped"),
        }
    ));
    if let Some(p) = r.monitor_peak {
        out.push_str(&format!(
            "monitor: measured vs model at most {:.0} % of the bound\n",
            100.0 * p
        ));
    }
    if let Some(m) = r.miss_distance {
        out.push_str(&format!("miss distance {:.3} mm\n", m * 1e3));
    }
    out.push_str(&format!("log: {}\n", r.log));
    if let Some(rec) = &r.record {
        out.push_str(&format!("record: {rec}\n"));
    }
    out
}
