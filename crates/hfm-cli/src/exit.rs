//! Exit codes and how errors map onto them.

use std::fmt;
use std::process::ExitCode;

/// Success.
pub const OK: u8 = 0;
/// A failure while running: step budget, step underflow, non-finite
/// solution, Newton failure, an output that cannot be written.
pub const RUNTIME: u8 = 1;
/// Bad input: usage errors, invalid parameter values, bad scenario files.
pub const INPUT: u8 = 2;
/// The request is well-formed but cannot be met (e.g. no torque reaches a
/// target).
pub const INFEASIBLE: u8 = 3;
/// Stopped by Ctrl-C or SIGTERM (`hfm rig run`), as shells report SIGINT.
pub const INTERRUPTED: u8 = 130;

/// A usage error found after parsing (flags that cannot go together).
#[derive(Debug)]
pub struct UsageError(pub String);

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for UsageError {}

/// A [`UsageError`] with `msg`, as an error.
pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    UsageError(msg.into()).into()
}

/// The request cannot be met; exit code [`INFEASIBLE`].
#[derive(Debug)]
pub struct Infeasible(pub String);

impl fmt::Display for Infeasible {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for Infeasible {}

/// The exit code of an error: the first cause in the chain that is known
/// decides.
pub fn code_of(err: &anyhow::Error) -> u8 {
    use hfm_core::Error as E;
    for cause in err.chain() {
        if let Some(e) = cause.downcast_ref::<E>() {
            return if e.is_input() { INPUT } else { RUNTIME };
        }
        if let Some(e) = cause.downcast_ref::<hfm_io::Error>() {
            return if e.is_input() { INPUT } else { RUNTIME };
        }
        if let Some(e) = cause.downcast_ref::<hfm_rig::RigError>() {
            return match e {
                hfm_rig::RigError::Interrupted => INTERRUPTED,
                hfm_rig::RigError::Config(_) => INPUT,
                _ => RUNTIME,
            };
        }
        if cause.is::<UsageError>() {
            return INPUT;
        }
        if cause.is::<Infeasible>() {
            return INFEASIBLE;
        }
    }
    RUNTIME
}

/// On SIGINT, SIGTERM or SIGHUP: remove the temporary files and folders of
/// the outputs being written ([`hfm_io::temporaries`]) and exit with 128 +
/// the signal's number, as a shell reports a process the signal ended. An
/// existing output file stays as it was.
pub fn remove_temporaries_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return; // No handler: the default action still ends the process.
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            hfm_io::temporaries::remove_all();
            std::process::exit(128 + sig);
        }
    });
}

/// Print `error: <chain>` as one line on stderr and give its exit code.
pub fn report(err: &anyhow::Error) -> ExitCode {
    let msg = format!("{err:#}");
    print_error_line(&msg);
    ExitCode::from(code_of(err))
}

/// Print `error: msg` on one line; a closed stderr is ignored.
pub fn print_error_line(msg: &str) {
    use std::io::Write;
    let line = msg.split_whitespace().collect::<Vec<_>>().join(" ");
    let _ = writeln!(std::io::stderr(), "error: {line}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn codes_follow_the_cause() {
        let input: anyhow::Error = hfm_core::Error::NoLinks.into();
        assert_eq!(code_of(&input), INPUT);
        let run = Err::<(), _>(hfm_core::Error::StepUnderflow { t: 1.0, h: 1e-20 })
            .context("simulating")
            .unwrap_err();
        assert_eq!(code_of(&run), RUNTIME);
        let opt = Err::<(), _>(hfm_core::Error::InvalidOption {
            field: "rtol",
            value: -1.0,
            requirement: "must lie in (0, 1)",
        })
        .context("building the scenario")
        .unwrap_err();
        assert_eq!(code_of(&opt), INPUT);
        assert_eq!(code_of(&UsageError("x".into()).into()), INPUT);
        assert_eq!(code_of(&Infeasible("x".into()).into()), INFEASIBLE);
        assert_eq!(code_of(&anyhow::anyhow!("other")), RUNTIME);
        let stopped = anyhow::Error::new(hfm_rig::RigError::Interrupted).context("the rig run");
        assert_eq!(code_of(&stopped), INTERRUPTED);
        let trip = anyhow::Error::new(hfm_rig::RigError::AckTimeout { ticks: 3 });
        assert_eq!(code_of(&trip), RUNTIME);
    }
}
