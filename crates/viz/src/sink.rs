//! The sink: hands each logged tick to a logging thread in batches, so that the simulation
//! pays for one copy per logged tick, not for Rerun's work.

use crate::logger::Logger;
use crate::{SceneInfo, io};
use dnmm_engine::{EngineInfo, EngineKind, Pose3, SinkError, Tick, TickSink};
use rerun::RecordingStream;

/// Streams ticks to a Rerun recording. The logging runs on a thread of its own, so that the
/// simulation hands over one copy per logged tick instead of waking Rerun's batcher for every
/// entity it logs.
pub struct RerunSink {
    rec: RecordingStream,
    log_every: u64,
    /// Until [`TickSink::begin`] moves it to the logging thread.
    logger: Option<Logger>,
    worker: Option<Worker>,
    live: bool,
    lost: Option<String>,
}

/// The logging thread and its queue. The ticks cross in batches, since waking a thread costs
/// about as much as logging a tick; the queue is bounded, so a simulation faster than the
/// logger waits for it instead of filling the memory.
struct Worker {
    queue: std::sync::mpsc::SyncSender<Vec<OwnedTick>>,
    batch: Vec<OwnedTick>,
    thread: std::thread::JoinHandle<Result<(), SinkError>>,
}

/// Logged ticks per batch: a quarter of a second of a run at the default `log_every` and
/// control period, a fraction of that in the viewer's wall time.
const BATCH_TICKS: usize = 25;
/// Batches in flight between the simulation and the logging thread.
const QUEUE_BATCHES: usize = 16;

/// A [`Tick`] with its data owned, to cross to the logging thread.
struct OwnedTick {
    engine: String,
    kind: EngineKind,
    engine_index: usize,
    index: u64,
    t_s: f64,
    sensors: dnmm_control::Sensors,
    output: dnmm_control::ControlOutput,
    diagnostics: Vec<f64>,
    poses: Vec<Pose3>,
    contacts: Vec<dnmm_engine::ContactForce>,
}

impl OwnedTick {
    fn new(tick: &Tick<'_>) -> Self {
        Self {
            engine: tick.engine.to_owned(),
            kind: tick.kind,
            engine_index: tick.engine_index,
            index: tick.index,
            t_s: tick.t_s,
            sensors: tick.sensors.clone(),
            output: *tick.output,
            diagnostics: tick.diagnostics.to_vec(),
            poses: tick.poses.to_vec(),
            contacts: tick.contacts.to_vec(),
        }
    }

    fn tick(&self) -> Tick<'_> {
        Tick {
            engine: &self.engine,
            kind: self.kind,
            engine_index: self.engine_index,
            index: self.index,
            t_s: self.t_s,
            sensors: &self.sensors,
            output: &self.output,
            diagnostics: &self.diagnostics,
            poses: &self.poses,
            contacts: &self.contacts,
        }
    }
}

impl RerunSink {
    /// A sink logging to `rec`.
    #[must_use]
    pub fn new(rec: RecordingStream, scene: SceneInfo) -> Self {
        Self {
            log_every: scene.log_every.max(1),
            logger: Some(Logger::new(rec.clone(), scene)),
            rec,
            worker: None,
            live: false,
            lost: None,
        }
    }

    /// Marks the stream as going to a live viewer: if the viewer goes away, the run goes on
    /// (its CSV is still written) and [`Self::lost`] says what was lost, instead of failing.
    #[must_use]
    pub fn live(mut self) -> Self {
        self.live = true;
        self
    }

    /// Why the live viewer did not receive everything, when it went away during the run.
    #[must_use]
    pub fn lost(&self) -> Option<&str> {
        self.lost.as_deref()
    }

    /// The recording (for tests that read a memory sink back).
    #[must_use]
    pub fn recording(&self) -> &RecordingStream {
        &self.rec
    }

    /// Waits for the logging thread to log every tick handed to it; its error, if it stopped.
    fn join(&mut self) -> Result<(), SinkError> {
        let Some(worker) = self.worker.take() else {
            return Ok(());
        };
        if !worker.batch.is_empty() {
            // A logging thread that stopped has its error below.
            let _ = worker.queue.send(worker.batch);
        }
        drop(worker.queue);
        worker
            .thread
            .join()
            .unwrap_or_else(|_| Err(io("logging a tick", "the logging thread panicked")))
    }
}

impl TickSink for RerunSink {
    fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError> {
        self.join()?;
        let Some(mut logger) = self.logger.take() else {
            return Err(io("starting the recording", "the sink has already run"));
        };
        logger.begin(engines)?;
        let (queue, batches) = std::sync::mpsc::sync_channel::<Vec<OwnedTick>>(QUEUE_BATCHES);
        let thread = std::thread::Builder::new()
            .name("dnmm-viewer-log".into())
            .spawn(move || {
                for batch in batches {
                    for tick in &batch {
                        logger.record(&tick.tick())?;
                    }
                }
                Ok(())
            })
            .map_err(|e| io("starting the logging thread", e))?;
        self.worker = Some(Worker {
            queue,
            batch: Vec::with_capacity(BATCH_TICKS),
            thread,
        });
        Ok(())
    }

    fn wants_poses(&self) -> bool {
        true
    }

    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        if !tick.index.is_multiple_of(self.log_every) {
            return Ok(());
        }
        let Some(worker) = &mut self.worker else {
            return Err(io("logging a tick", "the recording has not begun"));
        };
        worker.batch.push(OwnedTick::new(tick));
        if worker.batch.len() < BATCH_TICKS {
            return Ok(());
        }
        let batch = std::mem::replace(&mut worker.batch, Vec::with_capacity(BATCH_TICKS));
        if worker.queue.send(batch).is_err() {
            // The logging thread stopped: its error says why.
            self.join()?;
            return Err(io("logging a tick", "the logging thread stopped"));
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        // The logging thread's errors are the sink's own, live or not; only a viewer that went
        // away (seen at the flush) is not.
        let logged = self.join();
        let flushed = self.rec.flush_blocking();
        logged?;
        match flushed {
            Ok(()) => Ok(()),
            // A viewer that was closed is the user's choice, not a failed run.
            Err(e) if self.live => {
                self.lost = Some(e.to_string());
                Ok(())
            }
            Err(e) => Err(io("flushing the recording", e)),
        }
    }
}
