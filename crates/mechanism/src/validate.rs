//! The domain of every field of the description: each number has a physical range, and a value
//! outside it is refused with the field named.

use crate::error::MechanismError;
use crate::material::{BEARING_STEEL, CONCRETE, Material, NYLON, RUBBER, friction_range};
use crate::spec::PhysicalSpec;

/// An interval of allowed values: `[lo, hi]`, or `(lo, hi]` when `lo_open`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Whether the lower end itself is refused.
    pub lo_open: bool,
    /// Upper end (allowed).
    pub hi: f64,
}

impl Range {
    /// `(0, hi]`: a positive quantity.
    #[must_use]
    pub const fn positive(hi: f64) -> Self {
        Self {
            lo: 0.0,
            lo_open: true,
            hi,
        }
    }

    /// `[0, hi]`: a quantity that may be zero (off).
    #[must_use]
    pub const fn non_negative(hi: f64) -> Self {
        Self {
            lo: 0.0,
            lo_open: false,
            hi,
        }
    }

    /// `[lo, hi]`.
    #[must_use]
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
        }
    }

    /// Whether `v` lies in the range (never for NaN).
    #[must_use]
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        above && v <= self.hi
    }

    /// `v`, or an error naming `field` and the range.
    ///
    /// # Errors
    /// `v` outside the range, or not finite.
    pub fn check(&self, field: &str, v: f64) -> Result<(), MechanismError> {
        if self.contains(v) {
            Ok(())
        } else {
            let unit = unit_of(field);
            let unit = if unit.is_empty() {
                String::new()
            } else {
                format!(" {unit}")
            };
            Err(MechanismError::invalid(
                field,
                v,
                format!("must be in {self}{unit}"),
            ))
        }
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let open = if self.lo_open { '(' } else { '[' };
        write!(f, "{open}{}, {}]", short(self.lo), short(self.hi))
    }
}

/// A bound as a user writes it: `1e6`, not `1000000`.
fn short(v: f64) -> String {
    if v.abs() >= 1e4 {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// The unit a field's name ends in (`_m_s` → m/s), for messages.
fn unit_of(field: &str) -> &'static str {
    const UNITS: [(&str, &str); 11] = [
        ("_n_m_rad", "N·m/rad"),
        ("_n_m_s", "N·m·s/rad"),
        ("_n_m", "N·m"),
        ("_m_s2", "m/s²"),
        ("_rad_s", "rad/s"),
        ("_m_s", "m/s"),
        ("_kg", "kg"),
        ("_hz", "Hz"),
        ("_n", "N"),
        ("_s", "s"),
        ("_m", "m"),
    ];
    let name = field.split('[').next().unwrap_or(field);
    UNITS
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map_or("", |(_, unit)| unit)
}

/// `mu` in the published range of the pair `a`–`b`.
fn friction(field: &str, mu: f64, a: &Material, b: &Material) -> Result<(), MechanismError> {
    let Some((range, source)) = friction_range(a, b) else {
        return Ok(());
    };
    if range.contains(mu) {
        Ok(())
    } else {
        Err(MechanismError::invalid(
            field,
            mu,
            format!(
                "must be in {range}, the published range for {} on {} ({source})",
                a.name, b.name
            ),
        ))
    }
}

/// Smallest rolling part the layout may size (m).
const MIN_WHEEL_RADIUS_M: f64 = 1e-3;

/// Most counts of solver iterations a run may ask for.
const MAX_ITERATIONS: usize = 1000;

/// Checks every field of `spec` against its range, and the geometry that must fit the arm's
/// `link_lengths_m` (the cosine shaft reaches the next ball only on a long enough link).
///
/// # Errors
/// The first field out of its range.
pub fn validate(spec: &PhysicalSpec, link_lengths_m: &[f64]) -> Result<(), MechanismError> {
    Range::non_negative(100.0).check("gravity_m_s2", spec.gravity_m_s2)?;
    let s = &spec.solver;
    Range::positive(0.1).check("solver.dt_s", s.dt_s)?;
    Range::positive(1e6).check("solver.contact_hz", s.contact_hz)?;
    Range::positive(1e6).check("solver.ground_contact_hz", s.ground_contact_hz)?;
    Range::positive(10.0).check("solver.length_unit_m", s.length_unit_m)?;
    for (field, v) in [
        ("solver.substeps", s.substeps),
        ("solver.pgs_iterations", s.pgs_iterations),
        (
            "solver.stabilization_iterations",
            s.stabilization_iterations,
        ),
    ] {
        if v == 0 || v > MAX_ITERATIONS {
            return Err(MechanismError::invalid(
                field,
                v,
                format!("must be between 1 and {MAX_ITERATIONS}"),
            ));
        }
    }

    let p = &spec.platform;
    for (i, v) in p.chassis_size_m.iter().enumerate() {
        Range::positive(10.0).check(&format!("platform.chassis_size_m[{i}]"), *v)?;
    }
    for (field, v, range) in [
        (
            "platform.chassis_wall_m",
            p.chassis_wall_m,
            Range::positive(0.1),
        ),
        (
            "platform.tyre_width_m",
            p.tyre_width_m,
            Range::positive(2.0),
        ),
        (
            "platform.wheel_radius_m",
            p.wheel_radius_m,
            Range::positive(5.0),
        ),
        (
            "platform.wheel_separation_m",
            p.wheel_separation_m,
            Range::positive(10.0),
        ),
        (
            "platform.caster_radius_m",
            p.caster_radius_m,
            Range::positive(5.0),
        ),
        (
            "platform.caster_offset_m",
            p.caster_offset_m,
            Range::positive(10.0),
        ),
        (
            "platform.wheel_spring_n_m",
            p.wheel_spring_n_m,
            Range::positive(1e8),
        ),
        (
            "platform.wheel_preload_n",
            p.wheel_preload_n,
            Range::non_negative(1e5),
        ),
        (
            "platform.motor_gain_n_m_s",
            p.motor_gain_n_m_s,
            Range::positive(1e6),
        ),
        (
            "platform.motor_max_torque_n_m",
            p.motor_max_torque_n_m,
            Range::positive(1e6),
        ),
        (
            "platform.motor_integral_n_m_rad",
            p.motor_integral_n_m_rad,
            Range::non_negative(1e8),
        ),
    ] {
        range.check(field, v)?;
    }
    for (i, v) in p.battery_size_m.iter().enumerate() {
        Range::positive(10.0).check(&format!("platform.battery_size_m[{i}]"), *v)?;
        let inside = p.chassis_size_m[i] - 2.0 * p.chassis_wall_m;
        if *v > inside {
            return Err(MechanismError::invalid(
                format!("platform.battery_size_m[{i}]"),
                v,
                format!("the battery must fit inside the chassis shell ({inside} m)"),
            ));
        }
    }
    Range::positive(p.wheel_radius_m).check("platform.tyre_thickness_m", p.tyre_thickness_m)?;
    friction(
        "platform.wheel_friction",
        p.wheel_friction,
        &RUBBER,
        &CONCRETE,
    )?;
    friction(
        "platform.caster_friction",
        p.caster_friction,
        &NYLON,
        &CONCRETE,
    )?;
    if p.caster_radius_m > p.wheel_radius_m {
        return Err(MechanismError::invalid(
            "platform.caster_radius_m",
            p.caster_radius_m,
            "a caster larger than the drive wheels lifts them off the ground",
        ));
    }

    let a = &spec.arm;
    let gears = link_lengths_m.len().saturating_sub(1);
    let input_radii = a.input_radii_for(gears);
    if input_radii.len() != gears {
        return Err(MechanismError::invalid(
            "arm.input_radii_m",
            format!("{:?}", a.input_radii_m),
            format!("needs one radius per gear ({gears})"),
        ));
    }
    for (i, r) in input_radii.iter().enumerate() {
        Range::positive(1.0).check(&format!("arm.input_radii_m[{i}]"), *r)?;
    }
    for (field, v, range) in [
        ("arm.link_radius_m", a.link_radius_m, Range::positive(0.5)),
        ("arm.shaft_radius_m", a.shaft_radius_m, Range::positive(0.1)),
        ("arm.shell_wall_m", a.shell_wall_m, Range::positive(0.1)),
        (
            "arm.counterweight_offset_m",
            a.counterweight_offset_m,
            Range::positive(1.0),
        ),
        ("arm.ball_radius_m", a.ball_radius_m, Range::positive(1.0)),
        ("arm.sine_radius_m", a.sine_radius_m, Range::positive(1.0)),
        (
            "arm.cosine_radius_m",
            a.cosine_radius_m,
            Range::positive(1.0),
        ),
        (
            "arm.shaft_near_radius_m",
            a.shaft_near_radius_m,
            Range::positive(1.0),
        ),
        (
            "arm.shaft_far_radius_m",
            a.shaft_far_radius_m,
            Range::positive(1.0),
        ),
        (
            "arm.joint_sphere_radius_m",
            a.joint_sphere_radius_m,
            Range::positive(1.0),
        ),
        (
            "arm.gear_preload_n",
            a.gear_preload_n,
            Range::non_negative(1e6),
        ),
        (
            "arm.drive_preload_n",
            a.drive_preload_n,
            Range::non_negative(1e6),
        ),
        ("arm.spring_n_m", a.spring_n_m, Range::positive(1e9)),
        (
            "arm.motor_gain_n_m_s",
            a.motor_gain_n_m_s,
            Range::positive(1e6),
        ),
        (
            "arm.motor_max_torque_n_m",
            a.motor_max_torque_n_m,
            Range::positive(1e6),
        ),
        (
            "arm.motor_integral_n_m_rad",
            a.motor_integral_n_m_rad,
            Range::non_negative(1e8),
        ),
    ] {
        range.check(field, v)?;
    }
    Range::positive(a.link_radius_m).check("arm.link_wall_m", a.link_wall_m)?;
    friction("arm.friction", a.friction, &BEARING_STEEL, &BEARING_STEEL)?;
    // The hollow wheels must be hollow, and the shafts thinner than their wheels.
    let smallest_shell = a.shaft_near_radius_m.min(a.shaft_far_radius_m);
    if a.shell_wall_m >= smallest_shell {
        return Err(MechanismError::invalid(
            "arm.shell_wall_m",
            a.shell_wall_m,
            format!("must be thinner than the shaft wheels' radius ({smallest_shell} m)"),
        ));
    }
    if a.shaft_radius_m >= a.sine_radius_m.min(smallest_shell) {
        return Err(MechanismError::invalid(
            "arm.shaft_radius_m",
            a.shaft_radius_m,
            "must be smaller than the wheels it carries",
        ));
    }
    // The cosine shaft is offset from its joint by r_b + r_OWc, which must fit within every
    // geared link with room for the next ball.
    let offset = a.ball_radius_m + a.cosine_radius_m;
    if let Some((i, l)) = link_lengths_m
        .iter()
        .take(gears)
        .enumerate()
        .find(|(_, l)| **l <= 2.0 * offset + a.ball_radius_m)
    {
        return Err(MechanismError::invalid(
            "arm.cosine_radius_m",
            a.cosine_radius_m,
            format!(
                "with ball radius {} m the cosine shaft cannot reach the next ball on link {} ({l} m)",
                a.ball_radius_m,
                i + 1
            ),
        ));
    }

    // Later cosine wheels are sized by the common δ: r_OWc,i = l_i sin δ − r_b must leave a wheel.
    let sin_delta = offset / link_lengths_m.first().copied().unwrap_or(1.0);
    if let Some((i, l)) = link_lengths_m
        .iter()
        .enumerate()
        .take(gears.saturating_sub(1))
        .skip(1)
        .find(|(_, l)| **l * sin_delta - a.ball_radius_m < MIN_WHEEL_RADIUS_M)
    {
        return Err(MechanismError::invalid(
            format!("links[{i}]"),
            l,
            format!(
                "too short for its cosine wheel: at the common δ (sin δ = {sin_delta:.4}, set by \
                 link 1) its radius l sin δ − r_b would be {:.4} m",
                l * sin_delta - a.ball_radius_m
            ),
        ));
    }

    let g = &spec.guard;
    Range::positive(1e4).check("guard.max_speed_m_s", g.max_speed_m_s)?;
    Range::positive(1e6).check("guard.max_spin_rad_s", g.max_spin_rad_s)?;
    Range::positive(1.0).check("guard.max_penetration_m", g.max_penetration_m)?;
    Ok(())
}
