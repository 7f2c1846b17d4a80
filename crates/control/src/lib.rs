//! Pure kinematic control math of a doubly nonholonomic mobile manipulator, after Mazur & Szakiel
//! ("Selection of different paths for doubly nonholonomic mobile manipulators").
//!
//! What is here: arc-length paths (line, circle, composite line/arc routes) with a warm-started
//! Frenet projection; the (2,0) unicycle platform and the Samson & Ait-Abderrahim law; the
//! nonholonomic n-pendulum driven through Nakamura–Chung–Sørdalen gears, its Frenet matrices
//! K_l, K_s for any n and the paper's two arm laws; exact bounded-input steering of the 3-link
//! arm and the "steer, then follow" strategy that makes the laws converge under actuator limits;
//! actuator limits; the arm's mount on the platform, the arm base frame K_0 it gives and the link
//! frames K_1..K_n.
//!
//! What is not: no integration, no I/O, no physics. f64 and nalgebra only; every function is a
//! function of its arguments, so the ideal and physical engines share it unchanged.

pub mod angle;
pub mod arm;
pub mod controller;
pub mod error;
pub mod limits;
pub mod mount;
pub mod path;
pub mod platform;
pub mod steer;
pub mod strategy;

pub use arm::{ArmErrors, ArmGeometry, ArmInput, ArmJacobians, ArmLaw, LinkSums};
pub use controller::{
    ArmPolicy, Command, ControlOutput, Controller, ControllerState, Observation, PlatformPolicy,
    Sensors,
};
pub use error::ControlError;
pub use limits::{ActuatorLimits, PlatformAccel};
pub use mount::{ArmMount, world_from_links};
pub use path::{Circle, Composite, Line, Path, PathFrame, Projection, SegmentSpec, Turn};
pub use platform::{PlatformErrors, PlatformPose, PlatformVelocity, SamsonLaw};
pub use strategy::{
    ArmPhase, ArmPhaseKind, EntryKey, EntryTable, Strategy, StrategyConfig, StrategyTuning,
};
