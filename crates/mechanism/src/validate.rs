//! The domain of every field of the description: each number has a physical range, and a value
//! outside it is refused with the field named.

use crate::error::MechanismError;
use crate::material::{BEARING_STEEL, CONCRETE, Material, NYLON, RUBBER, friction_range};
use crate::range::{Count, Fields, Range};
use crate::spec::PhysicalSpec;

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

/// Counts of solver iterations a run may ask for.
const ITERATIONS: Count = Count {
    lo: 1,
    hi: 1000,
    unit: "",
};

/// Every number of `spec` with its range, in the order of the section, for an arm of `gears`
/// gears: the domain `validate` checks first (docs/scenario.md states the same ranges, a test
/// of the scenario crate holds them together).
#[must_use]
pub fn domain(spec: &PhysicalSpec, gears: usize) -> Fields {
    let mut t = Fields::default();
    t.real(
        "gravity_m_s2",
        spec.gravity_m_s2,
        Range::non_negative(100.0),
    );
    let s = &spec.solver;
    t.real("solver.dt_s", s.dt_s, Range::positive(0.1));
    t.count("solver.substeps", s.substeps, ITERATIONS);
    t.count("solver.pgs_iterations", s.pgs_iterations, ITERATIONS);
    t.count(
        "solver.stabilization_iterations",
        s.stabilization_iterations,
        ITERATIONS,
    );
    t.real("solver.contact_hz", s.contact_hz, Range::positive(1e6));
    t.real(
        "solver.ground_contact_hz",
        s.ground_contact_hz,
        Range::positive(1e6),
    );
    t.real(
        "solver.length_unit_m",
        s.length_unit_m,
        Range::positive(10.0),
    );

    let p = &spec.platform;
    t.each(
        "platform.chassis_size_m",
        &p.chassis_size_m,
        Range::positive(10.0),
    );
    t.real(
        "platform.chassis_wall_m",
        p.chassis_wall_m,
        Range::positive(0.1),
    );
    t.each(
        "platform.battery_size_m",
        &p.battery_size_m,
        Range::positive(10.0),
    );
    t.real(
        "platform.wheel_radius_m",
        p.wheel_radius_m,
        Range::positive(5.0),
    );
    t.real(
        "platform.wheel_separation_m",
        p.wheel_separation_m,
        Range::positive(10.0),
    );
    t.real(
        "platform.tyre_width_m",
        p.tyre_width_m,
        Range::positive(2.0),
    );
    t.real(
        "platform.tyre_thickness_m",
        p.tyre_thickness_m,
        Range::positive(p.wheel_radius_m),
    );
    // `_n_m` alone would read as a torque's N·m.
    t.real(
        "platform.wheel_spring_n_m",
        p.wheel_spring_n_m,
        Range::positive(1e8).unit("N/m"),
    );
    t.real(
        "platform.wheel_preload_n",
        p.wheel_preload_n,
        Range::non_negative(1e5),
    );
    t.real(
        "platform.caster_radius_m",
        p.caster_radius_m,
        Range::positive(5.0),
    );
    t.real(
        "platform.caster_offset_m",
        p.caster_offset_m,
        Range::positive(10.0),
    );
    t.real(
        "platform.motor_gain_n_m_s",
        p.motor_gain_n_m_s,
        Range::positive(1e6),
    );
    t.real(
        "platform.motor_max_torque_n_m",
        p.motor_max_torque_n_m,
        Range::positive(1e6),
    );
    t.real(
        "platform.motor_integral_n_m_rad",
        p.motor_integral_n_m_rad,
        Range::non_negative(1e8),
    );

    let a = &spec.arm;
    t.real("arm.link_radius_m", a.link_radius_m, Range::positive(0.5));
    t.real(
        "arm.link_wall_m",
        a.link_wall_m,
        Range::positive(a.link_radius_m),
    );
    t.real("arm.ball_radius_m", a.ball_radius_m, Range::positive(1.0));
    t.each(
        "arm.input_radii_m",
        &a.input_radii_for(gears),
        Range::positive(1.0),
    );
    t.real("arm.sine_radius_m", a.sine_radius_m, Range::positive(1.0));
    t.real(
        "arm.cosine_radius_m",
        a.cosine_radius_m,
        Range::positive(1.0),
    );
    t.real(
        "arm.shaft_near_radius_m",
        a.shaft_near_radius_m,
        Range::positive(1.0),
    );
    t.real(
        "arm.shaft_far_radius_m",
        a.shaft_far_radius_m,
        Range::positive(1.0),
    );
    t.real(
        "arm.joint_sphere_radius_m",
        a.joint_sphere_radius_m,
        Range::positive(1.0),
    );
    t.real(
        "arm.gear_preload_n",
        a.gear_preload_n,
        Range::non_negative(1e6),
    );
    t.real(
        "arm.drive_preload_n",
        a.drive_preload_n,
        Range::non_negative(1e6),
    );
    t.real(
        "arm.spring_n_m",
        a.spring_n_m,
        Range::positive(1e9).unit("N/m"),
    );
    t.real("arm.shaft_radius_m", a.shaft_radius_m, Range::positive(0.1));
    t.real("arm.shell_wall_m", a.shell_wall_m, Range::positive(0.1));
    t.real(
        "arm.counterweight_offset_m",
        a.counterweight_offset_m,
        Range::positive(1.0),
    );
    t.real(
        "arm.motor_gain_n_m_s",
        a.motor_gain_n_m_s,
        Range::positive(1e6),
    );
    t.real(
        "arm.motor_max_torque_n_m",
        a.motor_max_torque_n_m,
        Range::positive(1e6),
    );
    t.real(
        "arm.motor_integral_n_m_rad",
        a.motor_integral_n_m_rad,
        Range::non_negative(1e8),
    );

    let g = &spec.guard;
    t.real("guard.max_speed_m_s", g.max_speed_m_s, Range::positive(1e4));
    t.real(
        "guard.max_spin_rad_s",
        g.max_spin_rad_s,
        Range::positive(1e6),
    );
    t.real(
        "guard.max_penetration_m",
        g.max_penetration_m,
        Range::positive(1.0),
    );
    t
}

/// Checks every field of `spec` against its range ([`domain`]), then the rules between fields
/// and the geometry that must fit the arm's `link_lengths_m` (the cosine shaft reaches the
/// next ball only on a long enough link).
///
/// # Errors
/// The first field out of its range, else the first rule broken.
pub fn validate(spec: &PhysicalSpec, link_lengths_m: &[f64]) -> Result<(), MechanismError> {
    let gears = link_lengths_m.len().saturating_sub(1);
    domain(spec, gears).check()?;
    let p = &spec.platform;
    for (i, v) in p.battery_size_m.iter().enumerate() {
        let inside = p.chassis_size_m[i] - 2.0 * p.chassis_wall_m;
        if *v > inside {
            return Err(MechanismError::invalid(
                format!("platform.battery_size_m[{i}]"),
                v,
                format!("the battery must fit inside the chassis shell ({inside} m)"),
            ));
        }
    }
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
    let input_radii = a.input_radii_for(gears);
    if input_radii.len() != gears {
        return Err(MechanismError::invalid(
            "arm.input_radii_m",
            format!("{:?}", a.input_radii_m),
            format!("needs one radius per gear ({gears})"),
        ));
    }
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

    Ok(())
}
