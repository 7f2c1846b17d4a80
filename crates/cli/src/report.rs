//! `dnmm report`: the paper's experiments on both engines, as files. Runs each scenario (by
//! default the two bounded section-4 scenarios) on the ideal and the physical engine in
//! lockstep, then writes the paper's figures 6–13 with both engines overlaid (SVG) and a
//! Markdown table: final errors, convergence times, mean ṡ, peak inputs, slip, the RMS
//! difference between the physical and the ideal error curves, and the real-time factor.

use crate::args::{ReportArgs, ScenarioArgs};
use crate::exit::{Failure, input, runtime};
use anyhow::Context as _;
use dnmm_engine::{EngineInfo, FOLLOW_SPEED_SHARE, FanOut, SinkError, Summary, Tick, TickSink};
use dnmm_report::{Figure, Series, markdown_table, render_svg, rms_difference};
use dnmm_scenario::Engines;
use std::fmt::Write as _;
use std::process::ExitCode;

/// One sample of the quantities the figures show.
#[derive(Clone, Copy, Debug, Default)]
struct Sample {
    t: f64,
    x: f64,
    y: f64,
    l: f64,
    theta_err: f64,
    ex: f64,
    ez: f64,
    theta_m_err: f64,
    l_m: f64,
    ee_x: f64,
    ee_z: f64,
}

/// Keeps one tick in `every` per engine.
struct Collect {
    every: u64,
    names: Vec<String>,
    samples: Vec<Vec<Sample>>,
}

impl TickSink for Collect {
    fn begin(&mut self, engines: &[EngineInfo]) -> Result<(), SinkError> {
        self.names = engines.iter().map(|e| e.name.clone()).collect();
        self.samples = vec![Vec::new(); engines.len()];
        Ok(())
    }
    fn record(&mut self, tick: &Tick<'_>) -> Result<(), SinkError> {
        if !tick.index.is_multiple_of(self.every) {
            return Ok(());
        }
        let (o, s) = (tick.output, tick.sensors);
        let ee_err = o.ee_error_m();
        if let Some(v) = self.samples.get_mut(tick.engine_index) {
            v.push(Sample {
                t: tick.t_s,
                x: s.platform.x_m,
                y: s.platform.y_m,
                l: o.platform.l_m,
                theta_err: o.platform.theta_err_rad,
                ex: ee_err.x,
                ez: ee_err.y,
                theta_m_err: o.arm.theta_err_rad,
                l_m: o.arm.l_m,
                ee_x: o.ee_m.x,
                ee_z: o.ee_m.y,
            });
        }
        Ok(())
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}

type Pick = fn(&Sample) -> (f64, f64);

/// The paper's figures: file stem, title, axes, what to plot, equal axes.
const FIGURES: [(&str, &str, &str, &str, Pick, bool); 8] = [
    (
        "fig06-platform-xy",
        "Fig. 6: platform track",
        "x (m)",
        "y (m)",
        |s| (s.x, s.y),
        true,
    ),
    (
        "fig07-platform-l",
        "Fig. 7: platform distance l",
        "t (s)",
        "l (m)",
        |s| (s.t, s.l),
        false,
    ),
    (
        "fig08-platform-theta",
        "Fig. 8: platform heading error θ̃",
        "t (s)",
        "θ̃ (rad)",
        |s| (s.t, s.theta_err),
        false,
    ),
    (
        "fig09-arm-x-error",
        "Fig. 9: end effector x − x(s)",
        "t (s)",
        "x error (m)",
        |s| (s.t, s.ex),
        false,
    ),
    (
        "fig10-arm-z-error",
        "Fig. 10: end effector z − z(s)",
        "t (s)",
        "z error (m)",
        |s| (s.t, s.ez),
        false,
    ),
    (
        "fig11-arm-theta",
        "Fig. 11: end effector orientation error θ̃_m",
        "t (s)",
        "θ̃_m (rad)",
        |s| (s.t, s.theta_m_err),
        false,
    ),
    (
        "fig12-arm-xz",
        "Fig. 12: end effector in the arm base plane",
        "x (m)",
        "z (m)",
        |s| (s.ee_x, s.ee_z),
        true,
    ),
    (
        "fig13-arm-l",
        "Fig. 13: arm distance l_m",
        "t (s)",
        "l_m (m)",
        |s| (s.t, s.l_m),
        false,
    ),
];

fn fmt_opt(v: Option<f64>, unit: &str) -> String {
    v.map_or_else(|| "—".to_owned(), |x| format!("{x:.2} {unit}"))
}

/// Runs the report.
pub fn report(args: &ReportArgs) -> Result<ExitCode, Failure> {
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("--out {}: cannot create the directory", args.out.display()))
        .map_err(input)?;
    let mut table_rows = Vec::new();
    let mut diff_rows = Vec::new();
    let mut figures_md = String::new();
    let mut stopped_any = false;
    for scenario_arg in &args.scenarios {
        let scenario_args = ScenarioArgs {
            scenario: Some(scenario_arg.clone()),
            overrides: args.overrides.clone(),
            duration: args.duration,
        };
        let mut session = scenario_args.session(Engines::Both)?;
        let name = session.name().to_owned();
        for w in &session.built().warnings {
            eprintln!("warning: {name}: {w}");
        }
        let task = session.arm_task();
        let options = session.options();
        let every = ((0.05 / options.control_period_s).round() as u64).max(1);
        let mut collect = Collect {
            every,
            names: Vec::new(),
            samples: Vec::new(),
        };
        let mut summary = session.summary_sink();
        if !args.quiet {
            println!(
                "report: running {name} on both engines for {} s",
                options.duration_s
            );
        }
        let started = std::time::Instant::now();
        let run = {
            let mut sinks = FanOut::new();
            sinks.push(&mut collect);
            sinks.push(&mut summary);
            session.run(&mut sinks as &mut dyn TickSink)
        }
        .context("the run could not write its output")
        .map_err(runtime)?;
        let wall_s = started.elapsed().as_secs_f64();
        let summaries: Vec<Summary> = summary.summaries();
        let built = session.built();
        let short = session.scenario().name.clone();
        let _ = writeln!(figures_md, "\n### {short}\n");
        // The desired paths, drawn under the tracks of figures 6 and 12.
        let sample = |path: &dyn dnmm_control::Path, from: f64, to: f64| -> Vec<(f64, f64)> {
            (0..=400)
                .map(|i| path.point_m(from + (to - from) * f64::from(i) / 400.0))
                .map(|p| (p.x, p.y))
                .collect()
        };
        let pp = built.controller.platform_path();
        let ends: Vec<f64> = collect
            .samples
            .iter()
            .flat_map(|v| [v.first(), v.last()])
            .flatten()
            .map(|s| pp.project_global(nalgebra::Vector2::new(s.x, s.y)).s_m)
            .collect();
        let (lo, hi) = ends
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                (a.min(*s), b.max(*s))
            });
        let platform_path = if pp.is_closed() {
            sample(pp, 0.0, pp.length_m())
        } else {
            sample(pp, lo - 1.0, hi + 1.0)
        };
        let ap = built.controller.arm_path();
        let arm_path = if ap.length_m().is_finite() {
            sample(ap, 0.0, ap.length_m())
        } else {
            let c = ap.project_global(nalgebra::Vector2::zeros()).s_m;
            let reach = built.controller.arm().reach_m();
            sample(ap, c - reach, c + reach)
        };
        for (stem, title, xl, yl, pick, equal) in FIGURES {
            let mut series: Vec<Series> = collect
                .names
                .iter()
                .zip(&collect.samples)
                .map(|(n, v)| Series {
                    label: n.clone(),
                    points: v.iter().map(pick).collect(),
                })
                .collect();
            match stem {
                "fig06-platform-xy" => series.insert(
                    0,
                    Series {
                        label: "path P(s)".into(),
                        points: platform_path.clone(),
                    },
                ),
                "fig12-arm-xz" => series.insert(
                    0,
                    Series {
                        label: "path Π(s)".into(),
                        points: arm_path.clone(),
                    },
                ),
                _ => {}
            }
            let fig = Figure {
                title: format!("{title} ({short})"),
                x_label: xl.to_owned(),
                y_label: yl.to_owned(),
                series,
                equal_axes: equal,
            };
            let svg = render_svg(&fig, 720, 420).map_err(runtime)?;
            let file = args.out.join(format!("{short}-{stem}.svg"));
            std::fs::write(&file, svg)
                .with_context(|| format!("writing {}", file.display()))
                .map_err(runtime)?;
            let _ = writeln!(figures_md, "![{title}]({short}-{stem}.svg)");
        }
        for (e, s) in run.engines.iter().zip(&summaries) {
            let stop = e.stop.as_ref().map(ToString::to_string);
            stopped_any |= stop.is_some();
            let converged = s.converged(stop.is_some(), task);
            table_rows.push(vec![
                short.clone(),
                e.name.clone(),
                format!("{:.2}", e.end_s),
                format!("{:+.2e}", s.platform_final[0]),
                format!("{:+.2e}", s.platform_final[1]),
                format!("{:+.2e}", s.arm_final[0]),
                format!("{:+.2e}", s.arm_final[1]),
                fmt_opt(s.platform_converged_s, "s"),
                fmt_opt(s.arm_converged_s, "s"),
                s.arm_mean_s_rate_m_s
                    .map_or_else(|| "—".to_owned(), |v| format!("{v:.4}")),
                if converged { "yes" } else { "no" }.to_owned(),
                format!("{:.2} / {:.2}", e.peak_u_rad_s[0], e.peak_u_rad_s[1]),
                format!("{:.2} / {:.2}", e.peak_platform[0], e.peak_platform[1]),
                format!("{:.1e}", s.max_slip_m_s),
                stop.unwrap_or_else(|| "—".to_owned()),
            ]);
        }
        if let [ideal, physical] = collect.samples.as_slice() {
            let curve = |v: &[Sample], f: fn(&Sample) -> f64| -> Vec<(f64, f64)> {
                v.iter().map(|s| (s.t, f(s))).collect()
            };
            let errors: [fn(&Sample) -> f64; 4] =
                [|s| s.l, |s| s.theta_err, |s| s.l_m, |s| s.theta_m_err];
            let mut row = vec![short.clone()];
            row.extend(errors.iter().map(|f| {
                format!(
                    "{:.3e}",
                    rms_difference(&curve(ideal, *f), &curve(physical, *f))
                )
            }));
            row.extend([
                format!("{:.2}", physical.last().map_or(0.0, |s| s.t)),
                format!("{wall_s:.2} s"),
                format!(
                    "{:.1}×",
                    run.engines.last().map_or(0.0, |e| e.end_s) / wall_s
                ),
            ]);
            diff_rows.push(row);
        }
    }
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# dnmm report\n\nRegenerate with `cargo run --release -- report --out {}` (the figures \
         and this table come from that run).\n",
        args.out.display()
    );
    let _ = writeln!(md, "## Final state, convergence and peaks\n");
    let _ = writeln!(
        md,
        "Platform and arm conv.: from that time to the end, ideal engine |l| < 1 cm, \
         |θ̃| < 0.01 rad, |l_m| < 1 mm (and |θ̃_m| < 0.01 rad with orientation); physical engine \
         the same with |l_m| < 2 mm and |θ̃_m| < 0.02 rad. Mean ṡ is the arm's speed along Π \
         after it converged. Converged (the sweep's verdict): the run did not stop, both are \
         converged at the end and, without orientation, the mean ṡ has v2's sign and at least \
         {FOLLOW_SPEED_SHARE}·|v2|.\n"
    );
    md.push_str(&markdown_table(
        &[
            "scenario",
            "engine",
            "end (s)",
            "l (m)",
            "θ̃ (rad)",
            "l_m (m)",
            "θ̃_m (rad)",
            "platform conv.",
            "arm conv.",
            "mean ṡ (m/s)",
            "converged",
            "peak u1 / u2 (rad/s)",
            "peak v (m/s) / ω (rad/s)",
            "max slip (m/s)",
            "stopped",
        ],
        &table_rows,
    ));
    let _ = writeln!(md, "\n## Physical against ideal\n");
    let _ = writeln!(
        md,
        "RMS over time of the difference between the two engines' error curves (sampled every \
         50 ms, up to where the physical run ended); wall time and real-time factor of the run \
         of both engines in lockstep (the ideal engine costs under 1 % of it).\n"
    );
    md.push_str(&markdown_table(
        &[
            "scenario",
            "RMS Δl (m)",
            "RMS Δθ̃ (rad)",
            "RMS Δl_m (m)",
            "RMS Δθ̃_m (rad)",
            "physical end (s)",
            "wall",
            "real-time factor",
        ],
        &diff_rows,
    ));
    let _ = writeln!(md, "\n## Figures\n{figures_md}");
    let file = args.out.join("report.md");
    std::fs::write(&file, &md)
        .with_context(|| format!("writing {}", file.display()))
        .map_err(runtime)?;
    if !args.quiet {
        println!("wrote {} and the figures beside it", file.display());
    }
    Ok(if stopped_any {
        eprintln!(
            "a run stopped early: see the `stopped` column of {}",
            file.display()
        );
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
