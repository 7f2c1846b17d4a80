//! The physical robot in Rapier: a differential-drive platform on wheels and an arm whose
//! passive joints are driven through Nakamura–Chung–Sørdalen ball gears. The nonholonomy is
//! written nowhere here: it emerges from spheres rolling on spheres and on the ground, held
//! together by spring-preloaded mounts, with friction.
//!
//! Only four bodies are driven (the two platform wheels, joint 1 and the first gear's input
//! wheel); every spring has a constant target. Not here: control laws (they come through
//! [`dnmm_engine::Engine`]), logging.

pub mod arm;
pub mod arm_rig;
pub mod convert;
pub mod engine;
pub mod parts;
pub mod platform;
pub mod rig;

pub use rapier3d;
