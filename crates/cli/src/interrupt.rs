//! SIGINT and SIGTERM during a run: the first one sets a flag that the run reads before every
//! control tick ([`flag`]), so the run stops at the next tick, flushes its outputs and
//! prints its summary; a second one gets the signal's default action and ends the process at
//! once (the way out of a flush that hangs).
//!
//! Only `dnmm run` installs the handler; the other commands keep the default action.

use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Set by the first signal.
static STOP: AtomicBool = AtomicBool::new(false);
/// The last signal received (0: none).
static SIGNAL: AtomicUsize = AtomicUsize::new(0);

/// Catches SIGINT and SIGTERM from now on.
///
/// # Errors
/// The handler could not be registered.
pub fn install() -> std::io::Result<()> {
    for signal in [SIGINT, SIGTERM] {
        // Registered first, so it runs before `STOP` is set: a no-op on the first signal, the
        // default action on the next.
        signal_hook::flag::register_conditional_default(signal, &STOP)?;
        signal_hook::flag::register_usize(signal, &SIGNAL, signal as usize)?;
        signal_hook::flag::register(signal, &STOP)?;
    }
    Ok(())
}

/// A signal the process received, if any.
pub fn received() -> Option<Signal> {
    if !STOP.load(Ordering::SeqCst) {
        return None;
    }
    match SIGNAL.load(Ordering::SeqCst) {
        s if s == SIGTERM as usize => Some(Signal::Term),
        _ => Some(Signal::Int),
    }
}

/// A signal that interrupts a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// SIGINT (Ctrl-C).
    Int,
    /// SIGTERM.
    Term,
}

impl Signal {
    /// Its name, `SIGINT` or `SIGTERM`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Int => "SIGINT",
            Self::Term => "SIGTERM",
        }
    }

    /// The exit code of a process it ended: 128 + the signal's number, as a shell reports it.
    pub fn exit_code(self) -> u8 {
        match self {
            Self::Int => 130,
            Self::Term => 143,
        }
    }
}

/// The flag the first signal sets, for the run's [`dnmm_engine::FanOut::stop_when`].
pub fn flag() -> &'static AtomicBool {
    &STOP
}
