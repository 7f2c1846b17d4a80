//! The whole robot as the benchmark drives it: on the built-in scenarios' mount, every actuator
//! turning, the guard's bounds out of the way (a cost measurement must not stop).

use crate::PhysicsError;
use crate::engine::PhysicalEngine;
use dnmm_control::{ArmInput, Command, PlatformPose, PlatformVelocity};
use dnmm_engine::Engine;
use dnmm_mechanism::{Guard, Mount, PhysicalSpec, Robot, SolverSettings};

/// The arm's link lengths in the built-in scenarios (m).
pub const LINK_LENGTHS_M: [f64; 3] = [0.65, 0.65, 0.2];

/// The robot at `solver`, from (0.3, 0.6732, −1.047) rad, commanded v = 1 m/s, ω = 0.3 rad/s,
/// u1 = 0.3 and u2 = 1 rad/s.
///
/// # Errors
/// A robot the mechanism refuses: here, since only the solver varies, solver settings out of
/// their range.
pub fn driven_robot(solver: SolverSettings) -> Result<PhysicalEngine, PhysicsError> {
    let spec = PhysicalSpec {
        solver,
        guard: Guard {
            max_speed_m_s: 1e4,
            max_spin_rad_s: 1e6,
            max_penetration_m: 1.0,
        },
        ..PhysicalSpec::default()
    };
    // The built-in scenarios' mount: on the mast, clear of the chassis and the floor.
    let mount = Mount {
        forward_m: 0.0,
        height_m: 1.7,
    };
    let robot = Robot::new(spec, LINK_LENGTHS_M.to_vec(), mount)?;
    let mut engine = PhysicalEngine::new(robot, PlatformPose::default(), &[0.3, 0.6732, -1.047])?;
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
