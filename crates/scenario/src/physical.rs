//! The `[physical]` section is the mechanism's own description ([`dnmm_mechanism::PhysicalSpec`],
//! embedded as it is); here it meets the rest of the file: the arm's link lengths and mount,
//! and the control period that must be a whole number of physics steps.

use crate::error::ScenarioError;
use crate::types::Scenario;
use dnmm_mechanism::design::input_radii_for_ratios;
use dnmm_mechanism::range::bound;
use dnmm_mechanism::{MechanismError, Robot};

/// How closely explicitly given input wheels must realize listed gear ratios (relative): the
/// rounding of their radii as a file writes them, not a tolerance on the mechanism.
const GIVEN_RADII_TOLERANCE: f64 = 1e-9;

/// Most physics steps one control period may take: a finer `physical.solver.dt_s` is refused,
/// since a run at this bound already runs thousands of times slower than real time (and one
/// at 1e-300 s would never end).
pub const MAX_PHYSICS_STEPS_PER_PERIOD: u32 = 10_000;

impl Scenario {
    /// Checks the `[physical]` section against the arm's links and mount and builds the robot's
    /// validated description.
    ///
    /// # Errors
    /// A value out of its range, or parts that do not fit the links; each names the file and
    /// the field.
    pub fn robot(&self, file: &str) -> Result<Robot, ScenarioError> {
        let robot = Robot::new(
            self.physical.clone(),
            self.arm.link_lengths_m.clone(),
            self.arm.mount(),
        )
        .map_err(|e| from_mechanism(file, e))?;
        Ok(robot)
    }

    /// The robot whose gears realize the listed `ratios` (a_2..a_n): its input wheels designed
    /// for them ([`dnmm_mechanism::design`]) when `physical.arm.input_radii_m` is left out,
    /// else those wheels, which must realize them.
    ///
    /// # Errors
    /// As [`Scenario::robot`]; a ratio the mechanism cannot realize (naming `arm.gear_ratios[i]`
    /// and the range it can), or given input wheels that realize other ratios (naming both
    /// fields and the ratios the wheels give).
    pub fn designed_robot(&self, file: &str, ratios: &[f64]) -> Result<Robot, ScenarioError> {
        // Every field checked first, so that the design reads a valid description.
        let as_written = self.robot(file)?;
        if !self.physical.arm.input_radii_m.is_empty() {
            let given = as_written.gear_ratios();
            let agree = given.len() == ratios.len()
                && given
                    .iter()
                    .zip(ratios)
                    .all(|(g, r)| (g / r - 1.0).abs() <= GIVEN_RADII_TOLERANCE);
            if agree {
                return Ok(as_written);
            }
            return Err(ScenarioError::Invalid {
                file: file.to_owned(),
                field: "physical.arm.input_radii_m".to_owned(),
                value: format!("{:?}", self.physical.arm.input_radii_m),
                reason: format!(
                    "these input wheels give gear ratios {given:?}, not arm.gear_ratios = {ratios:?}: \
                     leave physical.arm.input_radii_m out to have the wheels designed for the \
                     listed ratios, or write arm.gear_ratios = \"geometry\""
                ),
            });
        }
        let mut physical = self.physical.clone();
        physical.arm.input_radii_m =
            input_radii_for_ratios(&physical.arm, &self.arm.link_lengths_m, ratios)
                .map_err(|e| from_mechanism(file, e))?;
        Robot::new(physical, self.arm.link_lengths_m.clone(), self.arm.mount())
            .map_err(|e| from_mechanism(file, e))
    }

    /// Checks that the control period is a whole number of physics steps, as a physical run
    /// needs, and at most [`MAX_PHYSICS_STEPS_PER_PERIOD`] of them.
    ///
    /// # Errors
    /// A period that is not.
    pub fn check_physics_steps(&self, file: &str) -> Result<(), ScenarioError> {
        let dt_s = self.physical.solver.dt_s;
        let period_s = self.simulation.control_period_s;
        let ratio = period_s / dt_s;
        if ratio.round() > f64::from(MAX_PHYSICS_STEPS_PER_PERIOD) {
            return Err(ScenarioError::Invalid {
                file: file.to_owned(),
                field: "physical.solver.dt_s".to_owned(),
                value: format!("{dt_s:?}"),
                reason: format!(
                    "the control period {period_s} s would take {ratio:.3e} physics steps; at \
                     most {MAX_PHYSICS_STEPS_PER_PERIOD} per period are allowed (dt_s >= {} s)",
                    bound(period_s / f64::from(MAX_PHYSICS_STEPS_PER_PERIOD))
                ),
            });
        }
        if (ratio - ratio.round()).abs() > 1e-6 * ratio.max(1.0) || ratio.round() < 1.0 {
            return Err(ScenarioError::Invalid {
                file: file.to_owned(),
                field: "physical.solver.dt_s".to_owned(),
                value: dt_s.to_string(),
                reason: format!(
                    "the control period {period_s} s must be a whole number of physics steps"
                ),
            });
        }
        Ok(())
    }
}

/// The mechanism's error with the file added and the field named as the scenario writes it.
fn from_mechanism(file: &str, e: MechanismError) -> ScenarioError {
    match e {
        MechanismError::Invalid {
            field,
            value,
            reason,
        } => {
            let field = if let Some(rest) = field.strip_prefix("links") {
                format!("arm.link_lengths_m{rest}")
            } else if field.starts_with("gear_ratios") {
                format!("arm.{field}")
            } else if field == "mount.forward_m" {
                "arm.mount_m[0]".to_owned()
            } else if field == "mount.height_m" {
                "arm.mount_m[1]".to_owned()
            } else {
                format!("physical.{field}")
            };
            ScenarioError::Invalid {
                file: file.to_owned(),
                field,
                value,
                reason,
            }
        }
        _ => ScenarioError::Invalid {
            file: file.to_owned(),
            field: "physical".to_owned(),
            value: String::new(),
            reason: e.to_string(),
        },
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    /// The smallest step prints as every range's bound does: 0.001, not 1e-3.
    #[test]
    fn the_smallest_step_prints_as_a_range_bound() {
        let (file, text) = crate::builtin("paper-orientation").unwrap();
        let mut s = crate::load_str(&file, text, &[]).unwrap();
        s.simulation.control_period_s = 10.0;
        s.physical.solver.dt_s = 1e-9;
        let e = s.check_physics_steps(&file).unwrap_err().to_string();
        assert!(e.contains("(dt_s >= 0.001 s)"), "{e}");
        assert!(e.contains("1e-9"), "{e}");
    }
}
