//! Python bindings of dnmm, the extension module `dnmm._dnmm` under the Python package `dnmm`.
//!
//! It holds no physics and no control of its own: a scenario is loaded, checked and run by the
//! same Rust crates as the command line (`dnmm-scenario`, `dnmm-sim`), and a run's records are
//! the CSV the command line writes, read back into columns. What crosses into Python is text
//! (TOML, JSON, messages) and each engine's records as one block of little-endian f64, which the
//! Python side views as numpy arrays without a copy per value. Errors of the input are
//! `dnmm.ScenarioError` (a `ValueError`) with the command line's message; nothing here panics
//! across the boundary (pyo3 turns a panic into a Python exception all the same).

use dnmm_control::{
    ArmErrors, ArmInput, ArmJacobians, ArmPolicy, Observation, PlatformErrors, PlatformPolicy,
    PlatformVelocity, Sensors,
};
use dnmm_engine::{CsvSink, FanOut, RunReport, Summary, TickSink};
use dnmm_scenario::{Engines, Scenario};
use dnmm_sim::{Session, SimError};
use dnmm_viz::{RerunSink, SceneInfo};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, mpsc};

create_exception!(
    _dnmm,
    ScenarioError,
    PyValueError,
    "A scenario, an override or an argument dnmm refuses; the message names the file, the field, \
     the value and the accepted range, as the command line's does."
);

fn scenario_error(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// The built-in scenarios' names, the default first.
#[pyfunction]
fn scenarios() -> Vec<String> {
    dnmm_scenario::BUILTIN
        .iter()
        .map(|(name, _)| (*name).to_owned())
        .collect()
}

/// A loaded and checked scenario: the file's text (or a built-in's) with its overrides.
#[pyclass(name = "Scenario", module = "dnmm", frozen)]
#[derive(Clone)]
struct PyScenario {
    /// The name messages use (a path or `<built-in …>`).
    name: String,
    /// The source text.
    text: String,
    /// `key=value` overrides, in order.
    overrides: Vec<String>,
    scenario: Scenario,
    warnings: Vec<String>,
}

impl PyScenario {
    fn load(arg: Option<&str>, overrides: Vec<String>) -> PyResult<Self> {
        let (name, text) = dnmm_sim::scenario_source(arg).map_err(scenario_error)?;
        let scenario = dnmm_scenario::load_str(&name, &text, &overrides).map_err(scenario_error)?;
        // Checked as `dnmm check` checks it: both engines built.
        let built = scenario
            .build(&name, Engines::Both)
            .map_err(scenario_error)?;
        Ok(Self {
            name,
            text,
            overrides,
            scenario,
            warnings: built.warnings,
        })
    }

    /// This scenario with `more` overrides after its own.
    fn with(&self, more: &[String]) -> PyResult<Self> {
        if more.is_empty() {
            return Ok(self.clone());
        }
        let mut overrides = self.overrides.clone();
        overrides.extend_from_slice(more);
        let scenario =
            dnmm_scenario::load_str(&self.name, &self.text, &overrides).map_err(scenario_error)?;
        Ok(Self {
            scenario,
            overrides,
            ..self.clone()
        })
    }
}

#[pymethods]
impl PyScenario {
    /// Loads a scenario file, or a built-in by name (`None`: the default), with overrides as
    /// `key=value` strings (the command line's `--set`), and checks it as `dnmm check` does.
    #[staticmethod]
    #[pyo3(name = "_load", signature = (name_or_path=None, overrides=Vec::new()))]
    fn py_load(name_or_path: Option<&str>, overrides: Vec<String>) -> PyResult<Self> {
        Self::load(name_or_path, overrides)
    }

    /// The name messages use: the path, or `<built-in NAME>`.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// The overrides applied, as `key=value`.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// What `dnmm check` would warn about.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The scenario as a TOML document, every value written out (defaults included), under the
    /// file's keys: loading it back gives the same scenario.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.scenario).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// The scenario as a JSON document under the same keys (the Python side's `to_dict`).
    fn _to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.scenario).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    fn __repr__(&self) -> String {
        if self.overrides.is_empty() {
            format!("dnmm.Scenario({:?})", self.name)
        } else {
            format!("dnmm.Scenario({:?}, set={:?})", self.name, self.overrides)
        }
    }
}

/// One engine's records: the CSV's columns for its rows, column-major, as f64.
struct Records {
    engine: String,
    rows: usize,
    values: Vec<f64>,
}

/// What a run hands to Python.
#[pyclass(module = "dnmm", frozen)]
struct RawRun {
    columns: Vec<String>,
    records: Vec<Records>,
    summaries: Vec<Summary>,
    report: RunReport,
    arm_task: dnmm_engine::ArmTask,
    interrupted: bool,
    /// The exception a Python policy raised, which stopped the run.
    failure: Option<PyErr>,
    /// Why the viewer stream stopped taking data during the run, if it did.
    viewer_lost: Option<String>,
    /// The web viewer serving the run, when it went to one.
    web: Mutex<Option<Py<WebViewer>>>,
}

#[pymethods]
impl RawRun {
    /// The CSV's columns after `engine`, in order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.columns.clone()
    }

    /// Per engine: (name, rows, the values as little-endian f64 bytes, column-major).
    fn records<'py>(&self, py: Python<'py>) -> Vec<(String, usize, Bound<'py, PyBytes>)> {
        self.records
            .iter()
            .map(|r| {
                let bytes: Vec<u8> = r.values.iter().flat_map(|v| v.to_le_bytes()).collect();
                (r.engine.clone(), r.rows, PyBytes::new(py, &bytes))
            })
            .collect()
    }

    /// Per engine, the summary the command line prints, as a JSON document.
    fn summaries_json(&self) -> String {
        let docs: Vec<serde_json::Value> = self
            .report
            .engines
            .iter()
            .map(|e| {
                let summary = self.summaries.iter().find(|s| s.engine == e.name);
                let stopped = e.stop.is_some();
                serde_json::json!({
                    "engine": e.name,
                    "ticks": e.ticks,
                    "end_s": e.end_s,
                    "stopped": e.stop.as_ref().map(ToString::to_string),
                    "final_l_m": summary.map(|s| s.platform_final[0]),
                    "final_theta_err_rad": summary.map(|s| s.platform_final[1]),
                    "final_l_m_arm": summary.map(|s| s.arm_final[0]),
                    "final_theta_m_err_rad": summary.map(|s| s.arm_final[1]),
                    "platform_converged_s": summary.and_then(|s| s.platform_converged_s),
                    "arm_converged_s": summary.and_then(|s| s.arm_converged_s),
                    "arm_mean_s_rate_m_s": summary.and_then(|s| s.arm_mean_s_rate_m_s),
                    "arm_converged": summary.is_some_and(|s| s.arm_converged(stopped, self.arm_task)),
                    "converged": summary.is_some_and(|s| s.converged(stopped, self.arm_task)),
                    "max_slip_m_s": summary.map(|s| s.max_slip_m_s),
                    "peak_u1_rad_s": e.peak_u_rad_s[0],
                    "peak_u2_rad_s": e.peak_u_rad_s[1],
                    "peak_requested_u_rad_s": e.peak_requested_u_rad_s,
                    "peak_v_m_s": e.peak_platform[0],
                    "peak_omega_rad_s": e.peak_platform[1],
                    "min_abs_det_k": e.min_abs_det_k,
                    "min_sigma_k": e.min_sigma_k,
                    "limited_ticks": e.limited_ticks,
                    "singular_passages": e.singular_passages.iter().map(|p| serde_json::json!({
                        "start_s": p.start_s,
                        "end_s": p.end_s,
                        "min_sigma": p.min_sigma,
                        "peak_requested_u_rad_s": p.peak_requested_u_rad_s,
                    })).collect::<Vec<_>>(),
                })
            })
            .collect();
        serde_json::Value::Array(docs).to_string()
    }

    /// The exception a Python policy raised, which stopped the run (`None` if none did).
    fn failure(&self, py: Python<'_>) -> Option<PyErr> {
        self.failure.as_ref().map(|e| e.clone_ref(py))
    }

    /// The web viewer serving this run (`None` unless the run went to one).
    fn web_viewer(&self, py: Python<'_>) -> Option<Py<WebViewer>> {
        self.web
            .lock()
            .ok()
            .and_then(|w| w.as_ref().map(|w| w.clone_ref(py)))
    }

    /// Why the viewer stream stopped taking data during the run (`None` if it did not).
    #[getter]
    fn viewer_lost(&self) -> Option<String> {
        self.viewer_lost.clone()
    }

    /// Whether Ctrl-C (SIGINT) stopped the run before its end.
    #[getter]
    fn interrupted(&self) -> bool {
        self.interrupted
    }
}

/// A Python callable as the arm's or the platform's law: called with what the Rust policy
/// traits receive (`dnmm_control::Observation`, as a dict), it returns the command, to which the
/// scenario's actuator limits then apply. The first exception it raises stops the run at the
/// next tick; the run hands it back to Python with the records up to there.
struct PyPolicy {
    callable: Py<PyAny>,
    failure: Arc<Mutex<Option<PyErr>>>,
    stop: Arc<AtomicBool>,
    what: &'static str,
}

impl std::fmt::Debug for PyPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "a Python {} policy", self.what)
    }
}

impl PyPolicy {
    /// Calls the callable with `obs` and reads two numbers from what it returns; `None` after a
    /// failure (stored for the caller), or once one happened.
    fn call(&self, obs: &Observation<'_>) -> Option<[f64; 2]> {
        if self.stop.load(Ordering::Relaxed) {
            return None;
        }
        let result = Python::attach(|py| -> PyResult<[f64; 2]> {
            let dict = ObservationData::of(obs).to_dict(py)?;
            let out = self.callable.call1(py, (dict,))?;
            let (a, b): (f64, f64) = out.extract(py).map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "the {} policy must return two numbers, got {}",
                    self.what,
                    out.bind(py)
                        .repr()
                        .map_or_else(|_| "?".to_owned(), |r| r.to_string())
                ))
            })?;
            Ok([a, b])
        });
        match result {
            Ok(v) => Some(v),
            Err(e) => {
                if let Ok(mut slot) = self.failure.lock() {
                    slot.get_or_insert(e);
                }
                self.stop.store(true, Ordering::Relaxed);
                None
            }
        }
    }
}

impl ArmPolicy for PyPolicy {
    fn arm_command(&self, obs: &Observation<'_>) -> ArmInput {
        self.call(obs)
            .map_or_else(ArmInput::default, |[u1, u2]| ArmInput {
                u1_rad_s: u1,
                u2_rad_s: u2,
            })
    }
}

impl PlatformPolicy for PyPolicy {
    fn platform_command(&self, obs: &Observation<'_>) -> PlatformVelocity {
        self.call(obs)
            .map_or_else(PlatformVelocity::default, |[v, omega]| PlatformVelocity {
                v_m_s: v,
                omega_rad_s: omega,
            })
    }
}

/// What a policy receives (`dnmm_control::Observation`), owned: the sensors, the platform's and
/// the arm's Frenet errors and the arm's Jacobians.
#[derive(Clone, Debug)]
struct ObservationData {
    sensors: Sensors,
    platform: PlatformErrors,
    arm: ArmErrors,
    jacobians: ArmJacobians,
}

impl ObservationData {
    fn of(obs: &Observation<'_>) -> Self {
        Self {
            sensors: obs.sensors.clone(),
            platform: *obs.platform,
            arm: *obs.arm,
            jacobians: *obs.arm_jacobians,
        }
    }

    /// As Python sees it: a dict under the names docs/python.md lists.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let s = &self.sensors;
        d.set_item("x_m", s.platform.x_m)?;
        d.set_item("y_m", s.platform.y_m)?;
        d.set_item("theta_rad", s.platform.theta_rad)?;
        d.set_item("joints_rad", s.joints_rad.clone())?;
        let p = &self.platform;
        d.set_item("l_m", p.l_m)?;
        d.set_item("theta_err_rad", p.theta_err_rad)?;
        d.set_item("s_m", p.s_m)?;
        d.set_item("curvature_per_m", p.curvature_per_m)?;
        d.set_item("platform_in_region", p.in_region)?;
        let a = &self.arm;
        d.set_item("l_m_arm", a.l_m)?;
        d.set_item("theta_m_err_rad", a.theta_err_rad)?;
        d.set_item("s_m_arm", a.s_m)?;
        d.set_item("arm_in_region", a.in_region)?;
        let j = &self.jacobians;
        let m = |x: &nalgebra::Matrix2<f64>| [[x[(0, 0)], x[(0, 1)]], [x[(1, 0)], x[(1, 1)]]];
        d.set_item("k_l", m(&j.k_l))?;
        d.set_item("k_s", m(&j.k_s))?;
        d.set_item("ee_from_u", m(&j.ee_from_u))?;
        d.set_item("ee_m", [j.ee_m.x, j.ee_m.y])?;
        d.set_item("theta_m_rad", j.theta_m_rad)?;
        Ok(d)
    }
}

/// Runs `session` to its end (or until `stop` is set) into the records `dnmm.run` returns: the
/// command line's CSV in memory and each engine's summary, with `viewer` beside them.
fn record(
    session: &mut Session,
    viewer: Option<&mut dyn TickSink>,
    stop: &AtomicBool,
) -> Result<Recorded, SimError> {
    let strategy = session.built().controller.strategy().is_some();
    let mut buffer: Vec<u8> = Vec::new();
    let mut summary = session.summary_sink();
    let arm_task = session.arm_task();
    let report = {
        let mut csv = CsvSink::new(&mut buffer, "the run's records").with_arm_phase(strategy);
        let mut sinks = FanOut::new();
        sinks.push(&mut csv);
        sinks.push(&mut summary);
        if let Some(v) = viewer {
            sinks.push(v);
        }
        sinks.stop_when(stop);
        session.run(&mut sinks as &mut dyn TickSink)?
    };
    Ok((buffer, summary.summaries(), report, arm_task))
}

/// Why a run failed, for Python.
fn run_error(e: SimError) -> PyErr {
    match e {
        SimError::Scenario(e) => scenario_error(e),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// Parses the CSV the run wrote into columns per engine (an empty cell is NaN).
fn parse_csv(text: &str) -> (Vec<String>, Vec<Records>) {
    let mut lines = text.lines();
    let columns: Vec<String> = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .skip(1)
        .map(str::to_owned)
        .collect();
    let mut by_engine: Vec<(String, Vec<Vec<f64>>)> = Vec::new();
    for line in lines {
        let mut fields = line.split(',');
        let engine = fields.next().unwrap_or_default();
        let row: Vec<f64> = fields
            .map(|f| f.parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        match by_engine.iter_mut().find(|(e, _)| e == engine) {
            Some((_, rows)) => rows.push(row),
            None => by_engine.push((engine.to_owned(), vec![row])),
        }
    }
    let records = by_engine
        .into_iter()
        .map(|(engine, rows)| {
            let mut values = Vec::with_capacity(rows.len() * columns.len());
            for c in 0..columns.len() {
                values.extend(rows.iter().map(|r| r.get(c).copied().unwrap_or(f64::NAN)));
            }
            Records {
                engine,
                rows: rows.len(),
                values,
            }
        })
        .collect();
    (columns, records)
}

/// Runs `scenario` on `engine` ("ideal", "physical" or "both"), `duration_s` overriding its
/// duration; the Python side's `dnmm.run`. The GIL is released while the engines step, and
/// Ctrl-C stops the run at the next tick with everything recorded so far.
#[pyfunction]
#[pyo3(signature = (scenario, engine="both", duration_s=None, csv=None, arm=None, platform=None, save=None, connect=None, log_every=10))]
#[allow(clippy::too_many_arguments)]
fn _run(
    py: Python<'_>,
    scenario: &PyScenario,
    engine: &str,
    duration_s: Option<f64>,
    csv: Option<PathBuf>,
    arm: Option<Py<PyAny>>,
    platform: Option<Py<PyAny>>,
    save: Option<PathBuf>,
    connect: Option<String>,
    log_every: u64,
) -> PyResult<RawRun> {
    if log_every == 0 {
        return Err(PyValueError::new_err(
            "log_every = 0: log one tick in N to the viewer, N at least 1",
        ));
    }
    let engines = match engine {
        "ideal" => Engines::Ideal,
        "physical" => Engines::Physical,
        "both" => Engines::Both,
        other => {
            return Err(PyValueError::new_err(format!(
                "engine = {other:?}: must be \"ideal\", \"physical\" or \"both\""
            )));
        }
    };
    let mut more = Vec::new();
    if let Some(d) = duration_s {
        if !(d.is_finite() && d > 0.0) {
            return Err(ScenarioError::new_err(format!(
                "duration = {d}: must be a finite number of seconds > 0"
            )));
        }
        more.push(format!("simulation.duration_s={d:?}"));
    }
    let scenario = scenario.with(&more)?;
    let viewer = viewer_stream(&scenario, engines, (save.as_deref(), connect.as_deref()))?;
    let (name, parsed) = (scenario.name.clone(), scenario.scenario.clone());
    let stop = Arc::new(AtomicBool::new(false));
    let signal = signal_hook::flag::register(signal_hook::consts::SIGINT, Arc::clone(&stop))
        .map_err(|e| PyOSError::new_err(format!("cannot catch SIGINT: {e}")))?;
    let flag = Arc::clone(&stop);
    let failure: Arc<Mutex<Option<PyErr>>> = Arc::new(Mutex::new(None));
    let policy = |callable: Py<PyAny>, what| PyPolicy {
        callable,
        failure: Arc::clone(&failure),
        stop: Arc::clone(&stop),
        what,
    };
    let arm = arm.map(|c| Box::new(policy(c, "arm")) as Box<dyn ArmPolicy>);
    let platform = platform.map(|c| Box::new(policy(c, "platform")) as Box<dyn PlatformPolicy>);
    let outcome = py.detach(move || -> Result<_, SimError> {
        let mut session = Session::new(&name, parsed, engines)?;
        if let Some(p) = arm {
            session = session.with_arm_policy(p);
        }
        if let Some(p) = platform {
            session = session.with_platform_policy(p);
        }
        // The scene drawn around the ticks, from the session's own build of the scenario.
        let (mut viewer, web) = match viewer {
            Some(Stream { rec, live, web }) => {
                let scene = SceneInfo::of(session.scenario(), session.built(), log_every);
                let sink = RerunSink::new(rec, scene);
                (Some(if live { sink.live() } else { sink }), web)
            }
            None => (None, None),
        };
        let (buffer, summaries, report, arm_task) = record(
            &mut session,
            viewer.as_mut().map(|v| v as &mut dyn TickSink),
            &flag,
        )?;
        let lost = viewer.as_ref().and_then(|v| v.lost().map(str::to_owned));
        // A web viewer keeps its stream (and so the data it serves); any other stream is
        // flushed by dropping it: a recording is complete once the run returns.
        let web = match (web, viewer) {
            (Some((url, server)), Some(sink)) => Some(WebViewer {
                url,
                held: Mutex::new(Some((sink, server))),
            }),
            _ => None,
        };
        Ok((buffer, summaries, report, arm_task, lost, web))
    });
    signal_hook::low_level::unregister(signal);
    let (buffer, summaries, report, arm_task, viewer_lost, web) = outcome.map_err(run_error)?;
    // Written before returning: an interrupted run raises KeyboardInterrupt on the way back.
    if let Some(path) = &csv {
        std::fs::write(path, &buffer).map_err(|e| {
            PyOSError::new_err(format!("csv = {:?}: cannot write the file: {e}", path))
        })?;
    }
    let text = String::from_utf8_lossy(&buffer);
    let (columns, records) = parse_csv(&text);
    let failure = failure.lock().ok().and_then(|mut f| f.take());
    Ok(RawRun {
        columns,
        records,
        summaries,
        interrupted: failure.is_none()
            && stop.load(Ordering::Relaxed)
            && report.interrupted_at_s.is_some(),
        failure,
        report,
        arm_task,
        viewer_lost,
        web: Mutex::new(web.map(|w| Py::new(py, w)).transpose()?),
    })
}

/// The Rerun stream `save` (a recording file) or `connect` (a viewer's URL, checked to
/// answer) asks for, as the command line's `--save` and `--connect` open it; `None` for neither.
fn viewer_stream(
    scenario: &PyScenario,
    engines: Engines,
    (save, connect): (Option<&std::path::Path>, Option<&str>),
) -> PyResult<Option<Stream>> {
    let mut web = None;
    let builder = || rerun::RecordingStreamBuilder::new("dnmm").recording_name(&scenario.name);
    let (rec, live) = match (save, connect) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "save and connect: give one destination for the viewer stream",
            ));
        }
        (Some(path), None) => {
            let rec = builder()
                .save(path)
                .map_err(|e| PyOSError::new_err(format!("save = {path:?}: {e}")))?;
            (rec, false)
        }
        (None, Some("default")) => {
            // As the command line's default: the viewer on Rerun's port, else a new window.
            let local = std::net::SocketAddr::from(([127, 0, 0, 1], dnmm_viz::DEFAULT_PORT));
            if dnmm_viz::answers(&local) {
                let rec = builder().connect_grpc().map_err(|e| {
                    PyOSError::new_err(format!("connect = True: the viewer on port 9876: {e}"))
                })?;
                (rec, true)
            } else if dnmm_viz::can_spawn_viewer() {
                let rec = builder().spawn().map_err(|e| {
                    PyOSError::new_err(format!("connect = True: spawning the Rerun viewer: {e}"))
                })?;
                (rec, true)
            } else {
                // As the command line does without a viewer: the bundled web viewer on
                // localhost, serving the recording for as long as the run's viewer lives.
                let served =
                    dnmm_viz::serve_web(builder(), WEB_GRPC_PORT, WEB_PORT).map_err(|e| {
                        PyOSError::new_err(format!(
                            "connect = True: {e} (a previous run's viewer still serving? \
                         run.viewer.close())"
                        ))
                    })?;
                web = Some((served.url, served.server));
                (served.rec, true)
            }
        }
        (None, Some(url)) => {
            let Some(addr) = dnmm_viz::socket_of(url) else {
                return Err(PyValueError::new_err(format!(
                    "connect = {url:?}: not a host:port URL"
                )));
            };
            if !dnmm_viz::answers(&addr) {
                return Err(PyOSError::new_err(format!(
                    "connect = {url:?}: no Rerun viewer answers at {addr}"
                )));
            }
            let rec = builder()
                .connect_grpc_opts(url.to_owned())
                .map_err(|e| PyOSError::new_err(format!("connect = {url:?}: {e}")))?;
            (rec, true)
        }
        (None, None) => return Ok(None),
    };
    let followed = if engines.physical() {
        "physical"
    } else {
        "ideal"
    };
    dnmm_viz::send_layout(&rec, followed)
        .map_err(|e| PyOSError::new_err(format!("sending the viewer layout: {e}")))?;
    Ok(Some(Stream { rec, live, web }))
}

/// The command line's ports for the web viewer and the recording it reads.
const WEB_PORT: u16 = 9090;
const WEB_GRPC_PORT: u16 = 9876;

/// A run's viewer stream, opened before the run (so a bad destination raises at once): the
/// recording, whether it goes to a live viewer, and the web viewer serving it when there is one.
struct Stream {
    rec: rerun::RecordingStream,
    live: bool,
    /// The web viewer's URL and its server (dropping it stops the server).
    web: Option<(String, Box<dyn std::any::Any + Send>)>,
}

/// The web viewer a run served (`connect=True` with no viewer to reach): it keeps serving the
/// recording until closed or dropped.
#[pyclass(module = "dnmm")]
struct WebViewer {
    url: String,
    held: Mutex<Option<(RerunSink, Box<dyn std::any::Any + Send>)>>,
}

#[pymethods]
impl WebViewer {
    /// Where to open it in a browser.
    #[getter]
    fn url(&self) -> String {
        self.url.clone()
    }

    /// Stops serving.
    fn close(&self) {
        if let Ok(mut held) = self.held.lock() {
            held.take();
        }
    }

    fn __repr__(&self) -> String {
        format!("dnmm.WebViewer({:?})", self.url)
    }
}

/// A message from a stepped run's thread.
enum Step {
    /// The observation of the coming tick; the thread waits for its arm command.
    Observe(Box<ObservationData>),
    /// The run ended: `Some(reason)` when the engine stopped early, `None` at its duration.
    Ended(Option<String>),
}

/// The arm policy of a stepped run: sends each tick's observation to Python and waits for the
/// command. A closed channel (Python let the run go) stops the run at the next tick.
struct StepPolicy {
    observations: mpsc::SyncSender<Step>,
    commands: Mutex<mpsc::Receiver<[f64; 2]>>,
    stop: Arc<AtomicBool>,
}

impl std::fmt::Debug for StepPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("an arm commanded step by step from Python")
    }
}

impl ArmPolicy for StepPolicy {
    fn arm_command(&self, obs: &Observation<'_>) -> ArmInput {
        if self.stop.load(Ordering::Relaxed) {
            return ArmInput::default();
        }
        let command = self
            .observations
            .send(Step::Observe(Box::new(ObservationData::of(obs))))
            .ok()
            .and_then(|()| self.commands.lock().ok()?.recv().ok());
        match command {
            Some([u1, u2]) => ArmInput {
                u1_rad_s: u1,
                u2_rad_s: u2,
            },
            None => {
                self.stop.store(true, Ordering::Relaxed);
                ArmInput::default()
            }
        }
    }
}

/// What a stepped run's thread leaves: its records (the CSV), summaries and report.
type Recorded = (Vec<u8>, Vec<Summary>, RunReport, dnmm_engine::ArmTask);

/// A run of one engine whose arm Python commands tick by tick (the platform under the
/// scenario's law): `dnmm.Session`'s and the Gymnasium environment's engine. The closed loop
/// runs in a thread of its own, exactly as `dnmm.run` runs it (its records kept as the CSV),
/// and waits at each tick for the next command.
#[pyclass(module = "dnmm")]
struct Stepper {
    commands: Option<mpsc::SyncSender<[f64; 2]>>,
    observations: Mutex<mpsc::Receiver<Step>>,
    thread: Option<std::thread::JoinHandle<Result<Recorded, SimError>>>,
    recorded: Option<Result<Recorded, SimError>>,
}

#[pymethods]
impl Stepper {
    /// Starts `scenario` on `engine` ("ideal" or "physical") and returns the stepper; its
    /// first observation is the first tick's.
    #[new]
    fn new(py: Python<'_>, scenario: &PyScenario, engine: &str) -> PyResult<Self> {
        let engines = match engine {
            "ideal" => Engines::Ideal,
            "physical" => Engines::Physical,
            other => {
                return Err(PyValueError::new_err(format!(
                    "engine = {other:?}: must be \"ideal\" or \"physical\""
                )));
            }
        };
        let (name, parsed) = (scenario.name.clone(), scenario.scenario.clone());
        // Built here, so that a scenario the engine refuses raises at once.
        let session = py
            .detach(move || Session::new(&name, parsed, engines))
            .map_err(run_error)?;
        let (obs_tx, obs_rx) = mpsc::sync_channel(1);
        let (cmd_tx, cmd_rx) = mpsc::sync_channel(1);
        let stop = Arc::new(AtomicBool::new(false));
        let policy = StepPolicy {
            observations: obs_tx.clone(),
            commands: Mutex::new(cmd_rx),
            stop: Arc::clone(&stop),
        };
        let mut session = session.with_arm_policy(Box::new(policy));
        let thread = std::thread::spawn(move || {
            let result = record(&mut session, None, &stop);
            let reason = match &result {
                Ok((_, _, report, _)) => report
                    .engines
                    .iter()
                    .find_map(|e| e.stop.as_ref().map(ToString::to_string)),
                Err(e) => Some(e.to_string()),
            };
            // Never blocks: a closed stepper no longer reads it.
            let _ = obs_tx.try_send(Step::Ended(reason));
            result
        });
        Ok(Self {
            commands: Some(cmd_tx),
            observations: Mutex::new(obs_rx),
            thread: Some(thread),
            recorded: None,
        })
    }

    /// The next tick's observation as a dict (see docs/python.md), or, when the run has ended,
    /// `None` and why (`None` at its duration, else the reason the engine stopped).
    fn observe<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Option<Bound<'py, PyDict>>, Option<String>)> {
        let rx = &self.observations;
        Ok(
            match py.detach(|| rx.lock().ok().and_then(|rx| rx.recv().ok())) {
                Some(Step::Observe(o)) => (Some(o.to_dict(py)?), None),
                Some(Step::Ended(reason)) => (None, reason),
                None => (None, Some("the run's thread is gone".to_owned())),
            },
        )
    }

    /// Ends the run (at the next tick, if it is still going) and returns its records up to there.
    fn finish(&mut self, py: Python<'_>) -> PyResult<RawRun> {
        py.detach(|| self.shut_down());
        let Some(recorded) = self.recorded.take() else {
            return Err(PyRuntimeError::new_err(
                "no records: finish() was called before, or the run's thread panicked",
            ));
        };
        let (buffer, summaries, report, arm_task) = recorded.map_err(run_error)?;
        let (columns, records) = parse_csv(&String::from_utf8_lossy(&buffer));
        Ok(RawRun {
            columns,
            records,
            summaries,
            report,
            arm_task,
            interrupted: false,
            failure: None,
            viewer_lost: None,
            web: Mutex::new(None),
        })
    }

    /// Commands the arm for the tick just observed (rad/s; the scenario's limits apply).
    fn act(&self, py: Python<'_>, u1_rad_s: f64, u2_rad_s: f64) -> PyResult<()> {
        let Some(tx) = &self.commands else {
            return Err(PyRuntimeError::new_err("the stepped run was closed"));
        };
        py.detach(|| tx.send([u1_rad_s, u2_rad_s]))
            .map_err(|_| PyRuntimeError::new_err("the stepped run has ended"))
    }

    /// Ends the run (at the next tick) and waits for its thread.
    fn close(&mut self, py: Python<'_>) {
        py.detach(|| self.shut_down());
    }
}

impl Stepper {
    /// Drops the command channel, so the thread's next wait for a command stops the run, and
    /// reads whatever it still hands over until it has ended.
    fn shut_down(&mut self) {
        self.commands = None;
        if let Some(t) = self.thread.take() {
            while !t.is_finished() {
                if let Ok(rx) = self.observations.lock() {
                    while rx.try_recv().is_ok() {}
                }
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            self.recorded = t.join().ok();
        }
    }
}

impl Drop for Stepper {
    fn drop(&mut self) {
        self.shut_down();
    }
}

/// The extension module.
#[pymodule]
fn _dnmm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add_class::<PyScenario>()?;
    m.add_class::<RawRun>()?;
    m.add_class::<Stepper>()?;
    m.add_class::<WebViewer>()?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(_run, m)?)?;
    Ok(())
}
