//! A progress bar for long runs, shown only when stderr is a terminal.

use dnmm_engine::{EngineInfo, SinkError, Tick, TickSink};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

/// Advances a bar in simulated seconds.
pub struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar for a run of `duration_s`, or nothing when stderr is not a terminal.
    pub fn new(duration_s: f64, quiet: bool) -> Self {
        if quiet || !std::io::stderr().is_terminal() {
            return Self { bar: None };
        }
        let bar = ProgressBar::new((duration_s * 1000.0).round() as u64);
        if let Ok(style) =
            ProgressStyle::with_template("{bar:40} {msg} simulated, {elapsed} wall, eta {eta}")
        {
            bar.set_style(style);
        }
        Self { bar: Some(bar) }
    }
}

impl TickSink for Progress {
    fn begin(&mut self, _engines: &[EngineInfo]) -> Result<(), SinkError> {
        Ok(())
    }
    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        if let Some(bar) = &self.bar
            && tick.engine_index == 0
            && tick.index.is_multiple_of(100)
        {
            bar.set_position((tick.t_s * 1000.0) as u64);
            bar.set_message(format!("{:.1} s", tick.t_s));
        }
        Ok(())
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        Ok(())
    }
}
