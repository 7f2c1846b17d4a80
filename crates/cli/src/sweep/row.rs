//! The sweep summary's row format: the columns (docs/csv.md, "The sweep summary"), and one
//! run's rows, one per engine or one with the failure, each with the run's verdict.

use super::plan::Identity;
use super::simulate::Outcome;

/// The leading columns of every summary row, before the swept keys: the run's index, the
/// sweep's fingerprint and its number of runs (what `merge` checks parts against).
pub(crate) const LEAD: [&str; 3] = ["run", "sweep", "sweep_runs"];

/// The columns after the swept keys.
pub(super) const COLUMNS: &[&str] = &[
    "engine",
    "status",
    "converged",
    "arm_converged",
    "arm_converged_s",
    "arm_mean_s_rate_m_s",
    "platform_converged_s",
    "final_l_m",
    "final_theta_err_rad",
    "final_l_m_arm",
    "final_theta_m_err_rad",
    "peak_u1_rad_s",
    "peak_u2_rad_s",
    "peak_v_m_s",
    "peak_omega_rad_s",
    "min_abs_det_k",
    "max_slip_m_s",
    "singular_passages",
    "end_s",
    "wall_s",
    "reason",
];

/// A CSV field, quoted when it holds a comma, a quote or a line end.
pub(super) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| format!("{x:?}"))
}

/// One summary line and what it says.
pub(super) struct Row {
    pub(super) line: String,
    pub(super) failed: bool,
    pub(super) converged: bool,
}

/// The rows of one run: one per engine, or one with the failure.
pub(super) fn rows(
    (index, sweep): (usize, &Identity),
    overrides: &[(String, String)],
    result: &Result<Vec<Outcome>, String>,
    wall_s: f64,
) -> Vec<Row> {
    let lead: Vec<String> = [
        index.to_string(),
        sweep.fingerprint.clone(),
        sweep.runs.to_string(),
    ]
    .into_iter()
    .chain(overrides.iter().map(|(_, v)| csv_field(v)))
    .collect();
    match result {
        Err(reason) => {
            let mut r = lead;
            r.push(String::new());
            r.push("failed".into());
            r.extend(["false".into(), "false".into()]);
            r.extend(std::iter::repeat_n(String::new(), COLUMNS.len() - 6));
            r.push(format!("{wall_s:.3}"));
            r.push(csv_field(reason));
            vec![Row {
                line: r.join(","),
                failed: true,
                converged: false,
            }]
        }
        Ok(outcomes) => outcomes
            .iter()
            .map(|o| {
                let (s, rep) = (&o.summary, &o.report);
                let stopped = rep.stop.is_some();
                let arm_converged = s.arm_converged(stopped, o.task);
                let converged = s.converged(stopped, o.task);
                let (status, reason) = match &rep.stop {
                    Some(stop) => ("stopped", stop.to_string()),
                    None => ("ok", String::new()),
                };
                let mut r = lead.clone();
                r.extend([
                    rep.name.clone(),
                    status.to_owned(),
                    converged.to_string(),
                    arm_converged.to_string(),
                    opt(s.arm_converged_s),
                    opt(s.arm_mean_s_rate_m_s),
                    opt(s.platform_converged_s),
                    format!("{:?}", s.platform_final[0]),
                    format!("{:?}", s.platform_final[1]),
                    format!("{:?}", s.arm_final[0]),
                    format!("{:?}", s.arm_final[1]),
                    format!("{:?}", rep.peak_u_rad_s[0]),
                    format!("{:?}", rep.peak_u_rad_s[1]),
                    format!("{:?}", rep.peak_platform[0]),
                    format!("{:?}", rep.peak_platform[1]),
                    format!("{:?}", rep.min_abs_det_k),
                    format!("{:?}", s.max_slip_m_s),
                    rep.singular_passages.len().to_string(),
                    format!("{:?}", s.end_s),
                    format!("{wall_s:.3}"),
                    csv_field(&reason),
                ]);
                Row {
                    line: r.join(","),
                    failed: false,
                    converged,
                }
            })
            .collect(),
    }
}
