//! Test stands, not parts of the robot: one ball gear on its own, the whole arm on a fixed
//! base beside its ideal twin, and the whole robot driven as the benchmark drives it. The
//! fidelity tests and the examples measure the mechanism on them; they are built only with the
//! `rigs` feature (the crate's own tests and examples turn it on).

pub mod arm;
pub mod gear;
pub mod robot;
