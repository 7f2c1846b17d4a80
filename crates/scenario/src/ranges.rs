//! The range of every number of a scenario's non-physical sections, in one table ([`ranges`]:
//! the ranges the schema's doc comments and docs/scenario.md state), checked before anything
//! is built; `[physical]` has its own in the mechanism crate ([`dnmm_mechanism::domain`]).
//! Both are [`Fields`] of the mechanism's [`Range`] and [`Count`], so every message prints its
//! bounds the same way.

use crate::bounds::{
    ANGLE, ARM_PATH, DURATION, GAIN_PER_S, PLATFORM_PATH, PathRanges, RATE_LIMIT, SIGMA_SINGULAR,
    TUNING,
};
use crate::error::ScenarioError;
use crate::types::{GearRatios, PathSpec, Scenario, SegmentToml};
use dnmm_mechanism::range::Fields;
use dnmm_mechanism::{Count, MechanismError, Range};

/// The numbers of a path, under `prefix`, with the ranges of the plane it lies in.
fn path(t: &mut Fields, prefix: &str, spec: &PathSpec, r: &PathRanges) {
    match spec {
        PathSpec::Line(l) => {
            t.each(&format!("{prefix}.origin_m"), &l.origin_m, r.position);
            t.real(format!("{prefix}.heading_rad"), l.heading_rad, ANGLE);
        }
        PathSpec::Circle(c) => {
            t.each(&format!("{prefix}.center_m"), &c.center_m, r.position);
            t.real(format!("{prefix}.radius_m"), c.radius_m, r.radius);
            t.real(
                format!("{prefix}.start_angle_rad"),
                c.start_angle_rad,
                ANGLE,
            );
        }
        PathSpec::Composite(c) => {
            t.each(&format!("{prefix}.start_m"), &c.start_m, r.position);
            t.real(format!("{prefix}.heading_rad"), c.heading_rad, ANGLE);
            let segments = format!("{prefix}.segments");
            t.count(
                segments.clone(),
                c.segments.len(),
                Count {
                    lo: 1,
                    hi: 10_000,
                    unit: "segments",
                },
            );
            for (i, seg) in c.segments.iter().enumerate() {
                let field = format!("{segments}[{i}]");
                match seg {
                    SegmentToml::Line(l) => {
                        t.real(format!("{field}.length_m"), l.length_m, r.length);
                    }
                    SegmentToml::Arc(a) => {
                        t.real(format!("{field}.radius_m"), a.radius_m, r.radius);
                        t.real(format!("{field}.angle_rad"), a.angle_rad, ANGLE);
                    }
                }
            }
        }
    }
}

/// Every number of the non-physical sections with its physical range, in the file's order.
/// The doc comments of `types.rs` state the same ranges (a unit test holds them together).
pub(crate) fn ranges(s: &Scenario) -> Fields {
    let mut t = Fields::default();
    let sim = &s.simulation;
    t.real("simulation.duration_s", sim.duration_s, DURATION);
    t.real(
        "simulation.control_period_s",
        sim.control_period_s,
        Range::closed(1e-6, 10.0).unit("s"),
    );
    let ideal = &s.ideal;
    t.count(
        "ideal.substeps",
        usize::try_from(ideal.substeps).unwrap_or(usize::MAX),
        Count {
            lo: 1,
            hi: 100_000,
            unit: "",
        },
    );
    t.real("ideal.rtol", ideal.rtol, Range::closed(1e-14, 1.0));
    t.real("ideal.atol", ideal.atol, Range::closed(1e-15, 1.0));
    let l = &s.limits;
    t.optional("limits.u1_rad_s", l.u1_rad_s, RATE_LIMIT);
    t.optional("limits.u2_rad_s", l.u2_rad_s, RATE_LIMIT);
    t.optional("limits.v_m_s", l.v_m_s, Range::positive(100.0).unit("m/s"));
    t.optional("limits.omega_rad_s", l.omega_rad_s, RATE_LIMIT);
    t.optional(
        "limits.accel_m_s2",
        l.accel_m_s2,
        Range::positive(100.0).unit("m/s²"),
    );
    t.optional(
        "limits.angular_accel_rad_s2",
        l.angular_accel_rad_s2,
        Range::positive(1000.0).unit("rad/s²"),
    );

    let p = &s.platform;
    t.real(
        "platform.initial.x_m",
        p.initial.x_m,
        PLATFORM_PATH.position,
    );
    t.real(
        "platform.initial.y_m",
        p.initial.y_m,
        PLATFORM_PATH.position,
    );
    t.real("platform.initial.theta_rad", p.initial.theta_rad, ANGLE);
    path(&mut t, "platform.path", &p.path, &PLATFORM_PATH);
    let c = &p.controller;
    t.real(
        "platform.controller.v_m_s",
        c.v_m_s,
        Range::within(100.0).unit("m/s"),
    );
    t.real(
        "platform.controller.k2_per_m2",
        c.k2_per_m2,
        Range::positive(1e4).unit("1/m²"),
    );
    t.real("platform.controller.k3_per_s", c.k3_per_s, GAIN_PER_S);

    let a = &s.arm;
    t.count(
        "arm.link_lengths_m",
        a.link_lengths_m.len(),
        Count {
            lo: 2,
            hi: 64,
            unit: "links",
        },
    );
    t.each(
        "arm.link_lengths_m",
        &a.link_lengths_m,
        Range::closed(1e-3, 100.0).unit("m"),
    );
    if let GearRatios::Listed(ratios) = &a.gear_ratios {
        t.each("arm.gear_ratios", ratios, Range::closed(1e-3, 1e3));
    }
    t.each("arm.initial_joints_rad", &a.initial_joints_rad, ANGLE);
    t.real(
        "arm.mount_m[0]",
        a.mount_m[0],
        Range::within(100.0).unit("m"),
    );
    t.real(
        "arm.mount_m[1]",
        a.mount_m[1],
        Range::closed(0.0, 100.0).unit("m"),
    );
    path(&mut t, "arm.path", &a.path, &ARM_PATH);
    let ac = &a.controller;
    for (i, row) in ac.lambda_per_s.iter().enumerate() {
        t.each(
            &format!("arm.controller.lambda_per_s[{i}]"),
            row,
            Range::within(1e3).unit("1/s"),
        );
    }
    t.real(
        "arm.controller.lambda_l_per_s",
        ac.lambda_l_per_s,
        GAIN_PER_S,
    );
    t.real(
        "arm.controller.v2_m_s",
        ac.v2_m_s,
        Range::within(10.0).unit("m/s"),
    );
    t.real(
        "arm.controller.singular_sigma_threshold",
        ac.singular_sigma_threshold,
        SIGMA_SINGULAR,
    );
    let st = &a.strategy;
    t.optional("arm.strategy.u_max_rad_s", st.u_max_rad_s, RATE_LIMIT);
    for f in &TUNING {
        t.real(
            format!("arm.strategy.{}", f.name),
            f.value(&st.tuning),
            f.range,
        );
    }
    t.optional(
        "arm.strategy.accel_max_rad_s2",
        st.accel_max_rad_s2,
        Range::positive(1e6).unit("rad/s²"),
    );
    t
}

/// Checks every number of [`ranges`] against its range, in the file's order.
///
/// # Errors
/// The first value outside its range, naming `file`, the field, the value and the range.
pub(crate) fn check(s: &Scenario, file: &str) -> Result<(), ScenarioError> {
    ranges(s).check().map_err(|e| in_file(file, e))
}

/// A range's error with the file added (the field is already the file's dotted path).
fn in_file(file: &str, e: MechanismError) -> ScenarioError {
    match e {
        MechanismError::Invalid {
            field,
            value,
            reason,
        } => ScenarioError::Invalid {
            file: file.to_owned(),
            field,
            value,
            reason,
        },
        other => ScenarioError::Invalid {
            file: file.to_owned(),
            field: String::new(),
            value: String::new(),
            reason: other.to_string(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dnmm_mechanism::range::Bounded;

    /// The file that declares `[arm.strategy]`'s gains and thresholds.
    const TUNING_SOURCE: &str = include_str!("../../control/src/strategy/tuning.rs");

    /// The doc comment of every `pub` field of `types.rs` and the tuning, by field name (a name such as
    /// `radius_m` has several).
    fn field_docs() -> Vec<(String, String)> {
        let mut docs = Vec::new();
        let mut doc = String::new();
        let schema = [include_str!("types.rs"), TUNING_SOURCE];
        for line in schema.iter().flat_map(|s| s.lines()).map(str::trim) {
            if let Some(d) = line.strip_prefix("///") {
                doc.push_str(d);
                doc.push(' ');
            } else if !line.starts_with("#[") {
                // An attribute sits between a doc comment and its field; anything else ends it.
                if let Some((name, _)) = line.strip_prefix("pub ").and_then(|l| l.split_once(':')) {
                    docs.push((name.to_owned(), doc.clone()));
                }
                doc.clear();
            }
        }
        docs
    }

    /// The numeric fields of `types.rs` and the tuning, by name.
    fn numeric_fields() -> Vec<String> {
        let mut names = Vec::new();
        let schema = [include_str!("types.rs"), TUNING_SOURCE];
        for line in schema.iter().flat_map(|s| s.lines()).map(str::trim) {
            if let Some((name, ty)) = line.strip_prefix("pub ").and_then(|l| l.split_once(':'))
                && name.chars().all(|c| c.is_alphanumeric() || c == '_')
                && ["f64", "u32"].iter().any(|t| ty.contains(t))
            {
                names.push(name.to_owned());
            }
        }
        names
    }

    /// Scenarios that between them hold every kind of path in both places and every optional
    /// number.
    fn covering() -> Vec<Scenario> {
        let (name, text) = crate::builtin("bounded-orientation").unwrap();
        let composite = "{kind = \"composite\", start_m = [0.0, 0.0], heading_rad = 0.0, \
                         segments = [{kind = \"line\", length_m = 1.0}, \
                         {kind = \"arc\", radius_m = 1.0, angle_rad = 1.0}]}";
        let line = "{kind = \"line\", origin_m = [0.0, 0.0], heading_rad = 0.0}";
        let mut all = Vec::new();
        for (platform, arm) in [(line, composite), (composite, line)] {
            let sets = [
                format!("platform.path={platform}"),
                format!("arm.path={arm}"),
                "arm.strategy.u_max_rad_s=2.0".to_owned(),
            ];
            all.push(crate::load_str(&name, text, &sets).unwrap());
        }
        all.push(crate::load_str(&name, text, &[]).unwrap());
        all
    }

    /// Strips indices and the parents: `arm.path.segments[1].radius_m` → `radius_m`.
    fn leaf(field: &str) -> &str {
        let last = field.rsplit('.').next().unwrap_or(field);
        last.split('[').next().unwrap_or(last)
    }

    #[test]
    fn the_schema_docs_state_every_range_that_is_checked() {
        let docs = field_docs();
        for s in covering() {
            for (field, bounded) in ranges(&s).0 {
                let range = match bounded {
                    Bounded::Real(_, r) => r.to_string(),
                    Bounded::Count(_, c) => c.to_string(),
                };
                let name = leaf(&field);
                assert!(
                    docs.iter()
                        .any(|(n, d)| n == name && d.contains(&format!("`{range}`"))),
                    "no doc comment of a field `{name}` in types.rs states `{range}` ({field})"
                );
            }
        }
    }

    #[test]
    fn every_numeric_field_has_a_range() {
        let checked: Vec<String> = covering()
            .iter()
            .flat_map(|s| ranges(s).0)
            .map(|(f, _)| leaf(&f).to_owned())
            .collect();
        for name in numeric_fields() {
            assert!(
                checked.contains(&name),
                "`{name}` has no range in build::ranges"
            );
        }
    }

    #[test]
    fn a_range_without_a_unit_is_of_a_field_whose_name_has_none() {
        // The mechanism's check prints the unit of a field's name for a range without one; a
        // range here states its own, which must agree, so either way the message is the same.
        for s in covering() {
            for (field, bounded) in ranges(&s).0 {
                if let Bounded::Real(_, r) = bounded {
                    assert_eq!(
                        r.unit,
                        dnmm_mechanism::range::unit_of(&field),
                        "{field}: range {r}"
                    );
                }
            }
        }
    }

    #[test]
    fn docs_scenario_md_states_every_range_that_is_checked() {
        let doc = include_str!("../../../docs/scenario.md");
        for s in covering() {
            for (field, bounded) in ranges(&s).0 {
                let bounds = match bounded {
                    Bounded::Real(_, r) => r.unit("").to_string(),
                    Bounded::Count(_, c) => Count { unit: "", ..c }.to_string(),
                };
                let name = format!("`{}`", leaf(&field));
                assert!(
                    doc.lines().any(|l| l.starts_with('|')
                        && l.contains(&name)
                        && l.contains(&format!("`{bounds}`"))),
                    "no row of {name} in docs/scenario.md states `{bounds}` ({field})"
                );
            }
        }
    }

    #[test]
    fn docs_scenario_md_states_every_physical_range() {
        let doc = include_str!("../../../docs/scenario.md");
        let spec = dnmm_mechanism::PhysicalSpec::default();
        for (field, bounded) in dnmm_mechanism::domain(&spec, 2).0 {
            let name = format!("`{}`", leaf(&field));
            let bounds = match bounded {
                // Bounded by another field, which the page names instead of its value.
                _ if field == "platform.tyre_thickness_m" => "(0, wheel_radius_m]".to_owned(),
                _ if field == "arm.link_wall_m" => "(0, link_radius_m]".to_owned(),
                Bounded::Real(_, r) => r.unit("").to_string(),
                Bounded::Count(_, c) => Count { unit: "", ..c }.to_string(),
            };
            assert!(
                doc.lines().any(|l| l.starts_with('|')
                    && l.contains(&name)
                    && l.contains(&format!("`{bounds}`"))),
                "no row of {name} in docs/scenario.md states `{bounds}` (physical.{field})"
            );
        }
    }
}
