//! One run of a sweep: the scenario with the run's overrides, on the chosen engines, measured
//! by the session's summary sink, with the arm's task the verdict needs ([`ArmTask`]).

use crate::args::{EngineChoice, ScenarioArgs};
use crate::exit::Failure;
use dnmm_control::EntryTable;
use dnmm_engine::{ArmTask, EngineReport, Summary, TickSink};
use std::sync::{Arc, Mutex};

/// The sweep's scenario, read once: every run starts from the same text. Messages name it by
/// its file name, not its path, so that a row does not depend on where a machine keeps the file.
pub(super) struct Source {
    pub(super) label: String,
    pub(super) text: String,
}

/// What one engine of one run gave.
pub(super) struct Outcome {
    pub(super) summary: Summary,
    pub(super) report: EngineReport,
    /// What the arm law asks once the arm is on its path.
    pub(super) task: ArmTask,
}

/// The strategy entry tables the sweep's runs have built, shared by later runs of the same arm
/// and path (each takes a fraction of a second to compute).
pub(super) type Tables = Mutex<Vec<Arc<EntryTable>>>;

/// The distinct warnings of the sweep's runs, printed once at the end.
pub(super) type Warnings = Mutex<std::collections::BTreeSet<String>>;

/// Runs `base` (the run's overrides applied) from `source` on `choice`; an error is the row's
/// reason.
pub(super) fn simulate(
    (base, source): (&ScenarioArgs, &Source),
    choice: EngineChoice,
    (tables, warnings): (&Tables, &Warnings),
) -> Result<Vec<Outcome>, String> {
    let failure = |f: Failure| format!("{:#}", f.error);
    let name = &source.label;
    let scenario = base.load_text(name, &source.text).map_err(failure)?;
    let known: Vec<Arc<EntryTable>> = tables.lock().map(|t| t.clone()).unwrap_or_default();
    let mut session = base
        .session_of(name, scenario, choice.engines(), &known)
        .map_err(failure)?;
    if let Ok(mut seen) = warnings.lock() {
        seen.extend(session.built().warnings.iter().cloned());
    }
    if let (Some(table), Ok(mut shared)) = (session.entry_table(), tables.lock())
        && !shared.iter().any(|t| Arc::ptr_eq(t, &table))
    {
        shared.push(table);
    }
    let task = session.arm_task();
    let mut summary = session.summary_sink();
    let report = session
        .run(&mut summary as &mut dyn TickSink)
        .map_err(|e| e.to_string())?;
    Ok(summary
        .summaries()
        .into_iter()
        .zip(report.engines)
        .map(|(summary, report)| Outcome {
            summary,
            report,
            task,
        })
        .collect())
}
