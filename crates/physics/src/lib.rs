//! The physical robot in Rapier: a differential-drive platform on wheels and an arm whose
//! passive joints are driven through Nakamura–Chung–Sørdalen ball gears. The nonholonomy is
//! written nowhere here: it emerges from spheres rolling on spheres and on the ground, held
//! together by spring-preloaded mounts, with friction.
//!
//! Only four bodies are driven (the two platform wheels, joint 1 and the first gear's input
//! wheel); every spring has a constant target. Not here: control laws (they come through
//! [`dnmm_engine::Engine`]), logging.

pub mod arm;
pub mod contact;
pub mod convert;
pub mod engine;
pub mod inventory;
pub mod joint;
pub mod platform;
#[cfg(feature = "rigs")]
pub mod rigs;
pub mod servo;
pub mod spring;
pub mod support;
pub mod world;

pub use rapier3d;

/// A physical scene that cannot be built as asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PhysicsError {
    /// The start state does not fit the robot.
    #[error("the physical robot cannot start from {what}")]
    Start {
        /// What is wrong with it.
        what: String,
    },
    /// The robot's description is out of its domain.
    #[error(transparent)]
    Mechanism(#[from] dnmm_mechanism::MechanismError),
    /// The ideal model beside a test stand rejects the geometry.
    #[error(transparent)]
    Control(#[from] dnmm_control::ControlError),
}
