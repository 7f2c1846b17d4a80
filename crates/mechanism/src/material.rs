//! The named materials the robot is built of, with the published properties the physical
//! engine and its checks use: density (every part's mass and inertia follow from it), elastic
//! constants and the static contact-pressure limit (Hertz checks of the rolling contacts), and
//! the published friction range of each pair of materials that touch.

use crate::range::Range;

/// A material with its published properties.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Its name, as inventories print it.
    pub name: &'static str,
    /// Density (kg/m³).
    pub density_kg_m3: f64,
    /// Young's modulus (Pa).
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Largest Hertz contact pressure it carries without permanent set (Pa): ISO 76's static
    /// limit for bearing steel, the compressive strength for the others.
    pub contact_limit_pa: f64,
}

/// Through-hardened bearing steel (AISI 52100): every rolling part of the arm.
pub const BEARING_STEEL: Material = Material {
    name: "bearing steel (AISI 52100)",
    density_kg_m3: 7_810.0,
    youngs_modulus_pa: 210e9,
    poisson_ratio: 0.3,
    contact_limit_pa: 4.2e9,
};

/// Structural steel (S235): shafts, counterweights, the chassis shell, the ball carriers.
pub const STEEL: Material = Material {
    name: "structural steel (S235)",
    density_kg_m3: 7_850.0,
    youngs_modulus_pa: 210e9,
    poisson_ratio: 0.3,
    contact_limit_pa: 0.9e9,
};

/// Aluminium alloy 6061-T6: link tubes, wheel hubs, the joint spheres' hubs.
pub const ALUMINIUM: Material = Material {
    name: "aluminium 6061-T6",
    density_kg_m3: 2_700.0,
    youngs_modulus_pa: 68.9e9,
    poisson_ratio: 0.33,
    contact_limit_pa: 0.4e9,
};

/// Natural rubber tyre (about 60 Shore A).
pub const RUBBER: Material = Material {
    name: "rubber (NR, 60 Shore A)",
    density_kg_m3: 1_100.0,
    youngs_modulus_pa: 5e6,
    poisson_ratio: 0.49,
    contact_limit_pa: 15e6,
};

/// Cast nylon (PA6): the caster balls.
pub const NYLON: Material = Material {
    name: "nylon (PA6)",
    density_kg_m3: 1_140.0,
    youngs_modulus_pa: 2.7e9,
    poisson_ratio: 0.39,
    contact_limit_pa: 90e6,
};

/// An AGM lead-acid battery block (a 12 V 100 A·h block: 30 kg in 12.6 L).
pub const BATTERY: Material = Material {
    name: "AGM lead-acid battery",
    density_kg_m3: 2_400.0,
    youngs_modulus_pa: 10e9,
    poisson_ratio: 0.3,
    contact_limit_pa: 10e6,
};

/// A concrete floor.
pub const CONCRETE: Material = Material {
    name: "concrete floor",
    density_kg_m3: 2_400.0,
    youngs_modulus_pa: 30e9,
    poisson_ratio: 0.2,
    contact_limit_pa: 30e6,
};

/// The published range of the friction coefficient between `a` and `b`, and its source, or
/// `None` for a pair that is not meant to touch.
#[must_use]
pub fn friction_range(a: &Material, b: &Material) -> Option<(Range, &'static str)> {
    let pair = |x: &Material, y: &Material| {
        (a.name == x.name && b.name == y.name) || (a.name == y.name && b.name == x.name)
    };
    if pair(&BEARING_STEEL, &BEARING_STEEL) {
        // A traction fluid's 0.05–0.1 up to dry hardened steel's static 0.8.
        Some((
            Range::closed(0.05, 0.8),
            "steel on steel: 0.05–0.1 with a traction fluid, 0.5–0.8 dry (static)",
        ))
    } else if pair(&RUBBER, &CONCRETE) {
        Some((
            Range::closed(0.5, 1.0),
            "rubber on dry concrete: 0.6–1.0, 0.5 dusty",
        ))
    } else if pair(&NYLON, &CONCRETE) {
        Some((Range::closed(0.2, 0.6), "nylon on concrete: 0.3–0.5"))
    } else {
        None
    }
}

/// Peak pressure and approach of a Hertz point contact between spheres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzContact {
    /// Peak pressure at the contact's centre (Pa).
    pub pressure_pa: f64,
    /// Approach of the two centres (m): how far real parts of these materials sink.
    pub depth_m: f64,
}

/// Hertz contact of a sphere of `r1_m` in `m1` on a sphere of `r2_m` in `m2` (a radius of
/// `f64::INFINITY` is a plane) under `force_n`.
#[must_use]
pub fn hertz(
    force_n: f64,
    (r1_m, m1): (f64, &Material),
    (r2_m, m2): (f64, &Material),
) -> HertzContact {
    let inv_e = (1.0 - m1.poisson_ratio.powi(2)) / m1.youngs_modulus_pa
        + (1.0 - m2.poisson_ratio.powi(2)) / m2.youngs_modulus_pa;
    let e_star = 1.0 / inv_e;
    let r_star = 1.0 / (1.0 / r1_m + 1.0 / r2_m);
    let f = force_n.max(0.0);
    let a = (3.0 * f * r_star / (4.0 * e_star)).cbrt();
    let pressure_pa = if a > 0.0 {
        3.0 * f / (2.0 * std::f64::consts::PI * a * a)
    } else {
        0.0
    };
    HertzContact {
        pressure_pa,
        depth_m: a * a / r_star,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn hertz_matches_the_closed_form_for_two_steel_spheres() {
        // 300 N between 20 mm and 10 mm steel spheres: 2.59 GPa, 8.3 µm (handbook formula).
        let c = hertz(300.0, (0.02, &BEARING_STEEL), (0.01, &BEARING_STEEL));
        assert!((c.pressure_pa / 1e9 - 2.59).abs() < 0.02, "{c:?}");
        assert!((c.depth_m * 1e6 - 8.3).abs() < 0.2, "{c:?}");
    }

    #[test]
    fn every_touching_pair_has_a_published_range() {
        assert!(friction_range(&BEARING_STEEL, &BEARING_STEEL).is_some());
        assert!(friction_range(&CONCRETE, &RUBBER).is_some());
        assert!(friction_range(&NYLON, &CONCRETE).is_some());
        assert!(friction_range(&ALUMINIUM, &CONCRETE).is_none());
        let (steel, _) = friction_range(&BEARING_STEEL, &BEARING_STEEL).unwrap();
        assert!(!steel.contains(2.0) && steel.contains(0.6));
    }
}
