//! The CSV contract: one row per control tick and engine, SI units and radians, streamed.

use crate::{EngineInfo, SinkError, Tick, TickSink};
use std::io::Write;

/// Columns before `q1..qn`.
pub const CSV_BASE_COLUMNS_BEFORE_JOINTS: [&str; 8] =
    ["engine", "t", "x", "y", "theta", "l", "theta_err", "s"];
/// Columns after `q1..qn`.
pub const CSV_BASE_COLUMNS_AFTER_JOINTS: [&str; 12] = [
    "ee_x",
    "ee_z",
    "ee_x_err",
    "ee_z_err",
    "l_m",
    "theta_m_err",
    "s_m",
    "u1",
    "u2",
    "v",
    "omega",
    "det_k",
];

/// The header for `n_joints` joints and the given extra diagnostic columns.
#[must_use]
pub fn csv_header(n_joints: usize, extra: &[String]) -> Vec<String> {
    let mut cols: Vec<String> = CSV_BASE_COLUMNS_BEFORE_JOINTS
        .iter()
        .map(|s| (*s).to_owned())
        .collect();
    cols.extend((1..=n_joints).map(|i| format!("q{i}")));
    cols.extend(
        CSV_BASE_COLUMNS_AFTER_JOINTS
            .iter()
            .map(|s| (*s).to_owned()),
    );
    cols.extend(extra.iter().cloned());
    cols
}

/// Streams ticks to a CSV writer. The extra columns are the union of all engines' diagnostics;
/// an engine that lacks one leaves its cell empty.
pub struct CsvSink<W: Write> {
    out: W,
    destination: String,
    extra: Vec<String>,
    /// Per engine: for each extra column, the index into that engine's diagnostics.
    columns_of: Vec<Vec<Option<usize>>>,
    line: String,
    arm_phase: bool,
}

impl<W: Write> CsvSink<W> {
    /// A sink writing to `out`; `destination` names it in error messages.
    pub fn new(out: W, destination: impl Into<String>) -> Self {
        Self {
            out,
            destination: destination.into(),
            extra: Vec::new(),
            columns_of: Vec::new(),
            line: String::new(),
            arm_phase: false,
        }
    }

    /// Adds an `arm_phase` column after the base columns (0 paper law, 1 steering, 2 local law,
    /// 3 following): for runs whose controller has an arm strategy.
    #[must_use]
    pub fn with_arm_phase(mut self, on: bool) -> Self {
        self.arm_phase = on;
        self
    }

    fn io(&self, what: &str, source: std::io::Error) -> SinkError {
        SinkError {
            what: format!("{what} {}", self.destination),
            source,
        }
    }
}

fn push_num(line: &mut String, v: f64) {
    use std::fmt::Write as _;
    line.push(',');
    // Display of f64 is the shortest representation that reads back bit-identical.
    let _ = write!(line, "{v}");
}

impl<W: Write> TickSink for CsvSink<W> {
    fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError> {
        let n = engines.first().map_or(0, |e| e.n_joints);
        self.extra.clear();
        for e in engines {
            for d in &e.diagnostics {
                if !self.extra.contains(&d.name) {
                    self.extra.push(d.name.clone());
                }
            }
        }
        self.columns_of = engines
            .iter()
            .map(|e| {
                self.extra
                    .iter()
                    .map(|c| e.diagnostics.iter().position(|d| d.name == *c))
                    .collect()
            })
            .collect();
        let mut extra = self.extra.clone();
        if self.arm_phase {
            extra.insert(0, "arm_phase".to_owned());
        }
        let header = csv_header(n, &extra).join(",");
        writeln!(self.out, "{header}").map_err(|e| self.io("writing the header of", e))
    }

    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        let o = tick.output;
        let s = tick.sensors;
        let line = &mut self.line;
        line.clear();
        line.push_str(tick.engine);
        for v in [
            tick.t_s,
            s.platform.x_m,
            s.platform.y_m,
            s.platform.theta_rad,
            o.platform.l_m,
            o.platform.theta_err_rad,
            o.platform.s_m,
        ] {
            push_num(line, v);
        }
        for q in &s.joints_rad {
            push_num(line, *q);
        }
        let c = &o.command;
        let ee_err = o.ee_error_m();
        for v in [
            o.ee_m.x,
            o.ee_m.y,
            ee_err.x,
            ee_err.y,
            o.arm.l_m,
            o.arm.theta_err_rad,
            o.arm.s_m,
            c.arm.u1_rad_s,
            c.arm.u2_rad_s,
            c.platform.v_m_s,
            c.platform.omega_rad_s,
            o.det_k,
        ] {
            push_num(line, v);
        }
        if self.arm_phase {
            push_num(line, f64::from(o.arm_phase.code()));
        }
        if let Some(cols) = self.columns_of.get(tick.engine_index) {
            for idx in cols {
                match idx.and_then(|i| tick.diagnostics.get(i)) {
                    Some(v) => push_num(line, *v),
                    None => line.push(','),
                }
            }
        }
        line.push('\n');
        let bytes = std::mem::take(&mut self.line);
        let r = self.out.write_all(bytes.as_bytes());
        self.line = bytes;
        r.map_err(|e| self.io("writing a row to", e))
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        self.out.flush().map_err(|e| self.io("flushing", e))
    }
}
