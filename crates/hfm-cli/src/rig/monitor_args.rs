//! The flags of `hfm rig run`'s mocap source lock and plausibility monitor.

use crate::args::num;
use crate::common::{spec_error, FlagName};
use anyhow::Result;
use clap::Args;
use hfm_core::control::monitor::MonitorSpec;
use std::net::SocketAddr;

/// The mocap sender and the plausibility monitor.
#[derive(Debug, Args)]
pub(super) struct MonitorArgs {
    /// Take mocap datagrams only from this sender (the bridge's address and
    /// source port) [default: the first sender heard]
    #[arg(long, value_name = "HOST:PORT", help_heading = "Safety")]
    pub(super) mocap_source: Option<String>,

    /// Stop when more than this many datagrams came from another mocap
    /// sender than the one the run is locked to
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "N",
        default_value_t = hfm_rig::DEFAULT_MAX_FOREIGN,
        help_heading = "Safety"
    )]
    pub(super) max_foreign: u64,

    /// Relative error of the model's masses, dampings and torque gain that
    /// the plausibility monitor allows (docs/rig.md)
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "E",
        default_value_t = MonitorSpec::default().param_error,
        help_heading = "Monitor"
    )]
    model_error: f64,

    /// Smallest distance from the model's prediction the monitor allows, m
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "M",
        default_value_t = MonitorSpec::default().floor,
        help_heading = "Monitor"
    )]
    monitor_floor: f64,

    /// Timing allowance between the plant and the model, ms (times the
    /// model TCP's speed) [default: one period of --rate]
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "MS",
        help_heading = "Monitor"
    )]
    monitor_timing_ms: Option<f64>,

    /// Consecutive ticks beyond the bound that stop the run
    #[arg(
        long,
        allow_negative_numbers = true,
        value_name = "N",
        default_value_t = MonitorSpec::default().trip_ticks,
        help_heading = "Monitor"
    )]
    monitor_ticks: u32,

    /// Run without the plausibility monitor
    #[arg(long, help_heading = "Monitor")]
    no_monitor: bool,
}

impl MonitorArgs {
    /// The sender of `--mocap-source`.
    pub(super) fn source(&self) -> Result<Option<SocketAddr>> {
        self.mocap_source
            .as_deref()
            .map(|s| super::udp_addr(s, "--mocap-source"))
            .transpose()
    }

    /// The monitor's spec at `rate` Hz (`None` with `--no-monitor`), each
    /// bad value refused by its flag.
    pub(super) fn spec(&self, rate: f64) -> Result<Option<MonitorSpec>> {
        if self.no_monitor {
            return Ok(None);
        }
        let spec = MonitorSpec {
            param_error: self.model_error,
            floor: self.monitor_floor,
            timing: self.monitor_timing_ms.map_or(1.0 / rate, |ms| ms * 1e-3),
            trip_ticks: self.monitor_ticks,
            ..MonitorSpec::default()
        };
        let names = [
            FlagName::new("param_error", "--model-error", ""),
            FlagName::new("floor", "--monitor-floor", "m"),
            FlagName::new("timing", "--monitor-timing-ms", "ms").shown(num(spec.timing * 1e3)),
            FlagName::new("trip_ticks", "--monitor-ticks", ""),
        ];
        spec.validate().map_err(|e| spec_error(e, &names))?;
        Ok(Some(spec))
    }
}
