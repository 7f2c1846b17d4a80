//! The physical robot's description: platform, arm mechanism, gears, solver settings and
//! divergence guard, as a scenario's `[physical]` section writes them; the domain of every
//! field; the named materials and the parts built of them (masses, inertias, counterweights);
//! the layout computed from a valid description (frames, part centres, rolling
//! radii, contact points, preloads and the gear ratios a_i); and the inverse design of the
//! input wheels that realize requested gear ratios ([`design`]).
//!
//! Pure f64 math, no physics engine and no I/O: the scenario embeds these types (with the
//! `serde` feature), the physical engine assembles its bodies from a [`Robot`], and the
//! controllers take the gear ratios from [`Robot::gear_ratios`]. Not here: Rapier, control laws,
//! file names (the scenario adds them to errors).

pub mod design;
mod error;
mod layout;
pub mod mass;
pub mod material;
mod parts;
pub mod range;
mod spec;
mod validate;

pub use error::MechanismError;
pub use layout::{ArmLayout, CosineShaft, GearLayout, rolling_ratio};
pub use parts::{ArmBodies, GearBodies, MAST_RADIUS_M, MAST_SIDE_OFFSET_M, PlatformBodies};
pub use range::{Count, Range};
pub use spec::{ArmSpec, Guard, PhysicalSpec, PlatformSpec, SolverSettings};
pub use validate::{domain, validate};

use dnmm_control::ArmMount;

/// A validated robot: its description, the arm's links and mount, and the layout they give.
/// The only way to get one is [`Robot::new`], so every field is in its domain.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    spec: PhysicalSpec,
    link_lengths_m: Vec<f64>,
    mount: ArmMount,
    input_radii_m: Vec<f64>,
    layout: ArmLayout,
    arm_bodies: ArmBodies,
    platform_bodies: PlatformBodies,
}

impl Robot {
    /// Checks `spec` for an arm of `link_lengths_m` (m, at least two links, each > 0) on
    /// `mount`, and computes its layout.
    ///
    /// # Errors
    /// A field out of its range (named relative to the `[physical]` section, or `links` and
    /// `mount` for the arm's kinematic description), or parts that do not fit the links.
    pub fn new(
        spec: PhysicalSpec,
        link_lengths_m: Vec<f64>,
        mount: ArmMount,
    ) -> Result<Self, MechanismError> {
        if link_lengths_m.len() < 2 {
            return Err(MechanismError::invalid(
                "links",
                format!("{link_lengths_m:?}"),
                "the ball-gear arm needs at least two links",
            ));
        }
        for (i, l) in link_lengths_m.iter().enumerate() {
            Range::positive(100.0).check(&format!("links[{i}]"), *l)?;
        }
        Range::non_negative(100.0).check("mount.height_m", mount.height_m)?;
        if !mount.forward_m.is_finite() {
            return Err(MechanismError::invalid(
                "mount.forward_m",
                mount.forward_m,
                "must be finite",
            ));
        }
        validate(&spec, &link_lengths_m)?;
        let input_radii_m = spec.arm.input_radii_for(link_lengths_m.len() - 1);
        let layout = ArmLayout::new(&spec.arm, &link_lengths_m, &input_radii_m);
        let arm_bodies = ArmBodies::new(&spec.arm, &link_lengths_m, &layout);
        let platform_bodies = PlatformBodies::new(&spec.platform, Some(&mount));
        Ok(Self {
            spec,
            link_lengths_m,
            mount,
            input_radii_m,
            layout,
            arm_bodies,
            platform_bodies,
        })
    }

    /// The description.
    #[must_use]
    pub fn spec(&self) -> &PhysicalSpec {
        &self.spec
    }

    /// Link lengths l_1..l_n (m).
    #[must_use]
    pub fn link_lengths_m(&self) -> &[f64] {
        &self.link_lengths_m
    }

    /// The arm's mount on the chassis.
    #[must_use]
    pub fn mount(&self) -> ArmMount {
        self.mount
    }

    /// Input wheel radii of gears 1..n−1 (m), resolved from the description's defaults.
    #[must_use]
    pub fn input_radii_m(&self) -> &[f64] {
        &self.input_radii_m
    }

    /// The arm's layout.
    #[must_use]
    pub fn layout(&self) -> &ArmLayout {
        &self.layout
    }

    /// The arm's bodies as parts of named materials.
    #[must_use]
    pub fn arm_bodies(&self) -> &ArmBodies {
        &self.arm_bodies
    }

    /// The platform's bodies as parts of named materials.
    #[must_use]
    pub fn platform_bodies(&self) -> &PlatformBodies {
        &self.platform_bodies
    }

    /// The gear ratios a_2..a_n the geometry gives.
    #[must_use]
    pub fn gear_ratios(&self) -> Vec<f64> {
        self.layout.gear_ratios()
    }
}
