//! The whole robot of the built-in scenarios on their mount, from the benchmark's start: at rest
//! for the tests that look at it assembled, driven for the benchmark (every actuator turning,
//! the guard's bounds out of the way: a cost measurement must not stop).

use crate::PhysicsError;
use crate::engine::PhysicalEngine;
use dnmm_control::{ArmInput, ArmMount, Command, PlatformPose, PlatformVelocity};
use dnmm_engine::Engine;
use dnmm_mechanism::{Guard, PhysicalSpec, Robot, SolverSettings};

/// The arm's link lengths in the built-in scenarios (m).
pub const LINK_LENGTHS_M: [f64; 3] = [0.65, 0.65, 0.2];

/// The built-in scenarios' mount: on the mast, clear of the chassis and the floor.
pub const MOUNT: ArmMount = ArmMount {
    forward_m: 0.0,
    height_m: 1.7,
};

/// The arm's joint angles at the start (rad).
pub const START_RAD: [f64; 3] = [0.3, 0.6732, -1.047];

/// The robot of `spec`, assembled at [`START_RAD`], the platform at the origin, at rest.
///
/// # Errors
/// A spec the mechanism refuses.
pub fn robot_at_rest(spec: PhysicalSpec) -> Result<PhysicalEngine, PhysicsError> {
    let robot = Robot::new(spec, LINK_LENGTHS_M.to_vec(), MOUNT)?;
    PhysicalEngine::new(robot, PlatformPose::default(), &START_RAD)
}

/// The robot at `solver`, commanded v = 1 m/s, ω = 0.3 rad/s, u1 = 0.3 and u2 = 1 rad/s.
///
/// # Errors
/// A robot the mechanism refuses: here, since only the solver varies, solver settings out of
/// their range.
pub fn driven_robot(solver: SolverSettings) -> Result<PhysicalEngine, PhysicsError> {
    let mut engine = robot_at_rest(PhysicalSpec {
        solver,
        guard: Guard {
            max_speed_m_s: 1e4,
            max_spin_rad_s: 1e6,
            max_penetration_m: 1.0,
        },
        ..PhysicalSpec::default()
    })?;
    engine.actuate(&Command {
        platform: PlatformVelocity {
            v_m_s: 1.0,
            omega_rad_s: 0.3,
        },
        arm: ArmInput {
            u1_rad_s: 0.3,
            u2_rad_s: 1.0,
        },
    });
    Ok(engine)
}
