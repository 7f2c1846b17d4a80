//! A dnmm session: a scenario turned into the engines it asks for (the paper's ideal model, the
//! physical robot in Rapier, or both) and one controller that drives them in lockstep. The CLI,
//! the report, the sweeps, the tests and the benches all run through [`Session`].
//!
//! Your own controller: implement [`PlatformPolicy`] and/or [`ArmPolicy`] (the built-in laws
//! [`dnmm_control::SamsonLaw`] and [`dnmm_control::ArmLaw`] implement them too) and hand it to
//! [`Session::with_platform_policy`] / [`Session::with_arm_policy`]: the session still measures
//! the Frenet errors, applies the scenario's actuator limits and logs every tick, on both
//! engines alike (`examples/custom_controller.rs`).
//!
//! Not here: file formats of outputs (CSV, Rerun) beyond the sinks passed in, command-line
//! handling.

use dnmm_control::EntryTable;
use dnmm_engine::{
    ArmTask, Criteria, Engine, RunError, RunOptions, RunReport, SummarySink, TickSink,
};
use dnmm_ideal::{IdealEngine, IdealError, IdealMode, VisualGeometry};
use dnmm_physics::PhysicsError;
use dnmm_physics::engine::PhysicalEngine;
use dnmm_scenario::{Built, Engines, IdealModeKind, Scenario, ScenarioError};
use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::sync::Arc;

pub use dnmm_control::{ArmPolicy, Observation, PlatformPolicy};

/// Why a session cannot be built or run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The scenario file, an override or a value in it.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The ideal engine refuses the start.
    #[error(transparent)]
    Ideal(#[from] IdealError),
    /// The physical robot cannot be built.
    #[error(transparent)]
    Physics(#[from] PhysicsError),
    /// The run could not write its output, or its engines disagree.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// The scenario named `arg` (a file, or a built-in name when no such file exists; the
/// built-in `paper-orientation` when `None`), with `overrides` (`key=value`) applied. Returns
/// the name messages use and the scenario.
///
/// # Errors
/// An unreadable or invalid file, an unknown field, a bad override.
pub fn load_scenario(
    arg: Option<&str>,
    overrides: &[String],
) -> Result<(String, Scenario), ScenarioError> {
    let (name, text) = scenario_source(arg)?;
    let s = dnmm_scenario::load_str(&name, &text, overrides)?;
    Ok((name, s))
}

/// The name and TOML text of the scenario `arg` names, resolved as [`load_scenario`] does: an
/// existing file, else a built-in name; none is the built-in paper-orientation.
///
/// # Errors
/// [`ScenarioError::Read`] if the file cannot be read or no built-in has that name.
pub fn scenario_source(arg: Option<&str>) -> Result<(String, String), ScenarioError> {
    let builtin = match arg {
        None => dnmm_scenario::builtin("paper-orientation"),
        Some(a) if !Path::new(a).exists() => dnmm_scenario::builtin(a),
        Some(_) => None,
    };
    match (builtin, arg) {
        (Some((name, text)), _) => Ok((name, text.to_owned())),
        (None, Some(a)) => {
            let path = Path::new(a);
            Ok((path.display().to_string(), dnmm_scenario::read_file(path)?))
        }
        (None, None) => Err(ScenarioError::Read {
            file: "<built-in paper-orientation>".to_owned(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "missing from this build"),
        }),
    }
}

/// The ideal engine's integration mode as the scenario asks.
fn ideal_mode(s: &Scenario) -> IdealMode {
    match s.ideal.mode {
        IdealModeKind::Sampled => IdealMode::Sampled {
            substeps: s.ideal.substeps,
        },
        IdealModeKind::Continuous => IdealMode::Continuous {
            rtol: s.ideal.rtol,
            atol: s.ideal.atol,
        },
    }
}

/// The ideal twin drawn with the physical robot's dimensions, so the two overlay.
fn ghost(s: &Scenario, robot: &dnmm_scenario::Robot) -> VisualGeometry {
    let p = &s.physical.platform;
    let mast_m = robot.platform_bodies().mast_m.map(|[bottom, top]| {
        (
            [bottom.into(), top.into()],
            dnmm_scenario::mechanism::MAST_RADIUS_M,
        )
    });
    VisualGeometry {
        chassis_half_m: p.chassis_size_m.map(|v| 0.5 * v),
        wheel_radius_m: p.wheel_radius_m,
        wheel_separation_m: p.wheel_separation_m,
        mount: s.arm.mount(),
        ball_radius_m: s.physical.arm.ball_radius_m,
        link_radius_m: s.physical.arm.link_radius_m,
        mast_m,
    }
}

/// The engines of one run, their controller and the scenario they came from.
pub struct Session {
    name: String,
    scenario: Scenario,
    built: Built,
    ideal: Option<IdealEngine>,
    physical: Option<PhysicalEngine>,
}

impl Session {
    /// Builds `engines` for `scenario` (`name` is used in messages).
    ///
    /// # Errors
    /// A value of the scenario out of its domain, or a start an engine refuses.
    pub fn new(name: &str, scenario: Scenario, engines: Engines) -> Result<Self, SimError> {
        Self::new_sharing(name, scenario, engines, &[])
    }

    /// [`Session::new`], reusing a fitting strategy entry table of `shared` (see
    /// [`Scenario::build_sharing`]); [`Session::entry_table`] gives this session's own.
    ///
    /// # Errors
    /// As [`Session::new`].
    pub fn new_sharing(
        name: &str,
        scenario: Scenario,
        engines: Engines,
        shared: &[Arc<EntryTable>],
    ) -> Result<Self, SimError> {
        let built = scenario.build_sharing(name, engines, shared)?;
        let ideal = if engines.ideal() {
            Some(
                IdealEngine::new(
                    built.controller.arm().clone(),
                    built.initial_pose,
                    &built.initial_joints_rad,
                    ideal_mode(&scenario),
                )?
                .with_visuals(ghost(&scenario, &built.robot)),
            )
        } else {
            None
        };
        let physical = if engines.physical() {
            Some(PhysicalEngine::new(
                built.robot.clone(),
                built.initial_pose,
                &built.initial_joints_rad,
            )?)
        } else {
            None
        };
        Ok(Self {
            name: name.to_owned(),
            scenario,
            built,
            ideal,
            physical,
        })
    }

    /// Loads the scenario `arg` with `overrides` (see [`load_scenario`]) and builds `engines`.
    ///
    /// # Errors
    /// As [`load_scenario`] and [`Session::new`].
    pub fn load(
        arg: Option<&str>,
        overrides: &[String],
        engines: Engines,
    ) -> Result<Self, SimError> {
        let (name, scenario) = load_scenario(arg, overrides)?;
        Self::new(&name, scenario, engines)
    }

    /// The session with `policy` in place of the scenario's platform law.
    #[must_use]
    pub fn with_platform_policy(mut self, policy: Box<dyn PlatformPolicy>) -> Self {
        self.built.controller = self.built.controller.with_platform_policy(policy);
        self
    }

    /// The session with `policy` in place of the scenario's arm law and strategy.
    #[must_use]
    pub fn with_arm_policy(mut self, policy: Box<dyn ArmPolicy>) -> Self {
        self.built.controller = self.built.controller.with_arm_policy(policy);
        self
    }

    /// The name messages use (a file path or `<built-in …>`).
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The scenario.
    #[must_use]
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The controller, initial state and warnings the scenario built.
    #[must_use]
    pub fn built(&self) -> &Built {
        &self.built
    }

    /// The engines this session drives.
    #[must_use]
    pub fn engines(&self) -> Engines {
        self.built.engines
    }

    /// The ideal engine, when it runs.
    #[must_use]
    pub fn ideal(&self) -> Option<&IdealEngine> {
        self.ideal.as_ref()
    }

    /// The physical engine, when it runs.
    #[must_use]
    pub fn physical(&self) -> Option<&PhysicalEngine> {
        self.physical.as_ref()
    }

    /// The strategy entry table of this session's controller, to share with the next.
    #[must_use]
    pub fn entry_table(&self) -> Option<Arc<EntryTable>> {
        self.built
            .controller
            .strategy()
            .map(|s| Arc::clone(s.entries()))
    }

    /// What the arm law asks of the arm (with or without orientation, v2), for the verdict.
    #[must_use]
    pub fn arm_task(&self) -> ArmTask {
        ArmTask::of(self.built.controller.arm_law())
    }

    /// A summary sink that judges each engine of this session by its own criteria
    /// ([`Criteria::ideal`], [`Criteria::physical`]), in the order [`Session::run`] runs them.
    #[must_use]
    pub fn summary_sink(&self) -> SummarySink {
        let with_orientation = self.arm_task().with_orientation();
        let engines = self.engines();
        let criteria = [
            engines.ideal().then(|| Criteria::ideal(with_orientation)),
            engines
                .physical()
                .then(|| Criteria::physical(with_orientation)),
        ];
        SummarySink::new(criteria.into_iter().flatten().collect())
    }

    /// Duration and control period of the run.
    #[must_use]
    pub fn options(&self) -> RunOptions {
        RunOptions {
            duration_s: self.scenario.simulation.duration_s,
            control_period_s: self.scenario.simulation.control_period_s,
        }
    }

    /// Runs the closed loop over the scenario's duration, every tick to `sink`; the engines
    /// run in the order ideal, physical.
    ///
    /// # Errors
    /// A sink failure (what was recorded before is flushed).
    pub fn run(&mut self, sink: &mut dyn TickSink) -> Result<RunReport, SimError> {
        let options = self.options();
        let mut engines: Vec<&mut dyn Engine> = Vec::new();
        if let Some(e) = self.ideal.as_mut() {
            engines.push(e);
        }
        if let Some(e) = self.physical.as_mut() {
            engines.push(e);
        }
        Ok(dnmm_engine::run(
            &mut engines,
            &self.built.controller,
            &options,
            sink,
        )?)
    }
}

/// Seeded random draws for sweep parameters and random starts: ChaCha8 (`rand_chacha`, the
/// workspace's one generator family), so that a seed gives the same draws on every machine.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Draws(ChaCha8Rng);

impl Draws {
    /// Draws seeded with `seed`.
    #[must_use]
    pub fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Stream `stream` of the generator seeded with `seed`: independent of its other streams,
    /// so that run k of a sweep draws the same values whatever the other runs draw.
    #[must_use]
    pub fn stream(seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self(rng)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0.random()
    }

    /// Uniform in [`lo`, `hi`) (`lo` when they are equal): `lo + (hi − lo)·u`, computed here and
    /// not by `rand`'s ranges, which refuse an empty range. The span `hi − lo` must be finite
    /// (the sweep refuses a range whose span overflows).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform index below `len` (0 when `len` is 0).
    pub fn index(&mut self, len: usize) -> usize {
        self.0.random_range(0..len.max(1))
    }
}

#[cfg(test)]
mod tests {
    use super::Draws;

    #[test]
    fn draws_follow_their_seed_and_stream() {
        let take = |mut d: Draws| (0..8).map(|_| d.unit()).collect::<Vec<_>>();
        assert_eq!(take(Draws::new(3)), take(Draws::new(3)));
        assert_ne!(take(Draws::new(3)), take(Draws::new(4)));
        assert_ne!(take(Draws::stream(3, 0)), take(Draws::stream(3, 1)));
        let mut d = Draws::new(5);
        for _ in 0..1000 {
            let u = d.uniform(-2.0, 3.0);
            assert!((-2.0..3.0).contains(&u), "{u}");
            assert!(d.index(3) < 3);
        }
        assert_eq!(d.uniform(1.5, 1.5).to_bits(), 1.5_f64.to_bits());
        assert_eq!(d.index(0), 0);
    }
}
