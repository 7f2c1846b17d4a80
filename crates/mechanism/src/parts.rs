//! Every body of the robot as parts of named materials, placed where the layout puts them, and
//! the counterweights that balance the friction-driven joints.
//!
//! Body frames follow the physical engine's assembly: a link's frame is K_i; a part on a link
//! has the link's orientation and its origin at the part's centre in the layout (a shaft's at
//! the midpoint of its two wheels); the platform's chassis frame has its origin at the axle
//! midpoint M, a drive wheel's at its centre with the axle along y.
//!
//! Balance. Joints 2..n are turned only through rolling contacts, and dry steel grips at
//! μ ≤ 0.8: holding the arm's weight through them would take preloads above the bearing steel's
//! static limit. Each link i ≥ 2 carries a steel counterweight opposite its subtree's first
//! moment, so the centre of mass of everything beyond joint i lies on joint i's axis in every
//! pose and those joints carry inertial torque only. Joint 1 is the motor's.

use crate::layout::ArmLayout;
use crate::mass::{PartBody, Shape, Solid};
use crate::material::{ALUMINIUM, BATTERY, BEARING_STEEL, NYLON, RUBBER, STEEL};
use crate::spec::{ArmSpec, PlatformSpec};
use dnmm_control::ArmMount;
use nalgebra::{Vector2, Vector3};

/// Axial width of a joint sphere's running ring (m).
const RING_WIDTH_M: f64 = 0.02;
/// Thickness of a joint sphere's hub disc and of a drive wheel's hub (m).
const HUB_THICKNESS_M: f64 = 0.01;
/// The mast that carries the arm's base: an aluminium tube Ø80 × 4 mm.
pub const MAST_RADIUS_M: f64 = 0.04;
const MAST_WALL_M: f64 = 0.004;
/// The mast stands beside the arm's plane, towards −n̂ (the chassis' left), clear of the gear
/// parts (which reach 6 cm to that side of the link axes); joint 1's axle spans the gap.
pub const MAST_SIDE_OFFSET_M: f64 = 0.12;

/// One gear's bodies.
#[derive(Clone, Debug, PartialEq)]
pub struct GearBodies {
    /// The ball.
    pub ball: PartBody,
    /// The sprung carrier the ball rides on (gears after the first).
    pub carrier: Option<PartBody>,
    /// The input wheel as its own body (gear 1: the u2 actuator's wheel).
    pub input_wheel: Option<PartBody>,
    /// The sine wheel.
    pub sine_wheel: PartBody,
    /// The sine shaft with W1 and W2.
    pub sine_shaft: PartBody,
    /// The next joint's sphere D: its running ring and hub, sliding on the joint's axis.
    pub joint_sphere: PartBody,
    /// The cosine shaft with its wheel and the next gear's input wheel (all gears but the last).
    pub cosine_shaft: Option<PartBody>,
}

/// The arm's bodies.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmBodies {
    /// Links 1..n, with their counterweights.
    pub links: Vec<PartBody>,
    /// Gears 1..n−1.
    pub gears: Vec<GearBodies>,
}

/// The platform's bodies.
#[derive(Clone, Debug, PartialEq)]
pub struct PlatformBodies {
    /// The chassis: a steel shell with the battery inside.
    pub chassis: PartBody,
    /// One drive wheel: a rubber tyre on an aluminium hub.
    pub wheel: PartBody,
    /// One caster ball.
    pub caster: PartBody,
    /// The mast in the chassis frame, when the arm's base is above the chassis top: its
    /// bottom and top centres (m).
    pub mast_m: Option<[Vector3<f64>; 2]>,
}

impl PlatformBodies {
    /// The platform of `spec` carrying an arm whose base is at `mount` (no mast for `None`,
    /// or for a base on or below the chassis top).
    #[must_use]
    pub fn new(spec: &PlatformSpec, mount: Option<&ArmMount>) -> Self {
        let r = spec.wheel_radius_m;
        let top_m = 0.5 * spec.chassis_size_m[2];
        let mast_m = mount.and_then(|m| {
            let base_z = m.height_m - r;
            (base_z > top_m + MAST_RADIUS_M).then(|| {
                [
                    Vector3::new(m.forward_m, MAST_SIDE_OFFSET_M, top_m),
                    Vector3::new(m.forward_m, MAST_SIDE_OFFSET_M, base_z),
                ]
            })
        });
        let mast = mast_m.map(|[bottom, top]| {
            Solid::new(
                "mast",
                Shape::Tube {
                    radius_m: MAST_RADIUS_M,
                    wall_m: MAST_WALL_M,
                    length_m: top.z - bottom.z,
                },
                ALUMINIUM,
            )
            .along(Vector3::z())
            .at(0.5 * (bottom + top))
        });
        let chassis = PartBody::new(
            "chassis",
            [
                Solid::new(
                    "shell",
                    Shape::BoxShell {
                        size_m: spec.chassis_size_m,
                        wall_m: spec.chassis_wall_m,
                    },
                    STEEL,
                ),
                Solid::new(
                    "battery",
                    Shape::Cuboid {
                        size_m: spec.battery_size_m,
                    },
                    BATTERY,
                ),
            ]
            .into_iter()
            .chain(mast)
            .collect(),
        );
        let wheel = PartBody::new(
            "drive wheel",
            vec![
                Solid::new(
                    "tyre",
                    Shape::Tube {
                        radius_m: r,
                        wall_m: spec.tyre_thickness_m,
                        length_m: spec.tyre_width_m,
                    },
                    RUBBER,
                )
                .along(Vector3::y()),
                Solid::new(
                    "hub",
                    Shape::Rod {
                        radius_m: r - spec.tyre_thickness_m,
                        length_m: HUB_THICKNESS_M,
                    },
                    ALUMINIUM,
                )
                .along(Vector3::y()),
            ],
        );
        let caster = PartBody::new(
            "caster",
            vec![Solid::new(
                "ball",
                Shape::Sphere {
                    radius_m: spec.caster_radius_m,
                },
                NYLON,
            )],
        );
        Self {
            chassis,
            wheel,
            caster,
            mast_m,
        }
    }
}

fn ball(name: String, radius_m: f64) -> PartBody {
    PartBody::new(
        name,
        vec![Solid::new(
            "ball",
            Shape::Sphere { radius_m },
            BEARING_STEEL,
        )],
    )
}

/// A body's mass and centre of mass in the xy plane of the link frame it is placed in.
fn moment_in_link(body: &PartBody, origin_in_link_m: Vector3<f64>) -> (f64, Vector2<f64>) {
    let m = body.mass_model();
    let c = origin_in_link_m + m.com_m;
    (m.mass_kg, Vector2::new(c.x, c.y) * m.mass_kg)
}

impl ArmBodies {
    /// The bodies of the arm of `spec` on links `link_lengths_m` laid out as `layout`.
    #[must_use]
    pub fn new(spec: &ArmSpec, link_lengths_m: &[f64], layout: &ArmLayout) -> Self {
        let n = link_lengths_m.len();
        let rb = spec.ball_radius_m;
        let shell = |part, radius_m| {
            Solid::new(
                part,
                Shape::Shell {
                    radius_m,
                    wall_m: spec.shell_wall_m,
                },
                BEARING_STEEL,
            )
        };
        let mut gears = Vec::with_capacity(layout.gears.len());
        for (g, gl) in layout.gears.iter().enumerate() {
            let gear = g + 1;
            let (w1, w2, c) = (gl.w1_in_link_m, gl.w2_in_link_m, gl.shaft_in_link_m);
            let sine_shaft = PartBody::new(
                format!("gear {gear} sine shaft"),
                vec![
                    Solid::new(
                        "shaft",
                        Shape::Rod {
                            radius_m: spec.shaft_radius_m,
                            length_m: (w2 - w1).norm(),
                        },
                        STEEL,
                    )
                    .along(gl.shaft_axis),
                    shell("W1", gl.w1_radius_m).at(w1 - c),
                    shell("W2", gl.w2_radius_m).at(w2 - c),
                ],
            );
            // D's running ring sits where W2 touches it; the ring turns with the next joint.
            let d_in_link = gl.sphere_in_next_m + Vector3::new(link_lengths_m[g], 0.0, 0.0);
            let rel = gl.contact_w2_sphere_in_link_m - d_in_link;
            let ring_radius = rel.x.hypot(rel.y);
            let ring_at = Vector3::new(0.0, 0.0, rel.z);
            let joint_sphere = PartBody::new(
                format!("joint {} sphere mount", gear + 1),
                vec![
                    Solid::new(
                        "running ring",
                        Shape::Tube {
                            radius_m: ring_radius + 0.5 * spec.shell_wall_m,
                            wall_m: spec.shell_wall_m,
                            length_m: RING_WIDTH_M,
                        },
                        BEARING_STEEL,
                    )
                    .along(Vector3::z())
                    .at(ring_at),
                    Solid::new(
                        "hub",
                        Shape::Rod {
                            radius_m: ring_radius,
                            length_m: HUB_THICKNESS_M,
                        },
                        ALUMINIUM,
                    )
                    .along(Vector3::z())
                    .at(ring_at),
                ],
            );
            let cosine_shaft = gl.cosine.as_ref().map(|cs| {
                let mid = cs.center_in_link_m;
                PartBody::new(
                    format!("gear {gear} cosine shaft"),
                    vec![
                        Solid::new(
                            "shaft",
                            Shape::Rod {
                                radius_m: spec.shaft_radius_m,
                                length_m: (cs.far_in_link_m - cs.wheel_in_link_m).norm(),
                            },
                            STEEL,
                        )
                        .along(cs.axis),
                        Solid::new(
                            "cosine wheel",
                            Shape::Sphere {
                                radius_m: cs.wheel_radius_m,
                            },
                            BEARING_STEEL,
                        )
                        .at(cs.wheel_in_link_m - mid),
                        Solid::new(
                            "next input wheel",
                            Shape::Sphere {
                                radius_m: cs.far_radius_m,
                            },
                            BEARING_STEEL,
                        )
                        .at(cs.far_in_link_m - mid),
                    ],
                )
            });
            gears.push(GearBodies {
                ball: ball(format!("gear {gear} ball"), rb),
                carrier: (g > 0).then(|| {
                    PartBody::new(
                        format!("gear {gear} ball mount"),
                        vec![Solid::new(
                            "carrier",
                            Shape::Cuboid {
                                size_m: [2.0 * rb; 3],
                            },
                            STEEL,
                        )],
                    )
                }),
                input_wheel: (g == 0)
                    .then(|| ball(format!("gear {gear} input wheel"), gl.input_radius_m)),
                sine_wheel: ball(format!("gear {gear} sine wheel"), gl.sine_radius_m),
                sine_shaft,
                joint_sphere,
                cosine_shaft,
            });
        }
        let mut links: Vec<PartBody> = link_lengths_m
            .iter()
            .enumerate()
            .map(|(i, l)| {
                PartBody::new(
                    format!("link {}", i + 1),
                    vec![
                        Solid::new(
                            "tube",
                            Shape::Tube {
                                radius_m: spec.link_radius_m,
                                wall_m: spec.link_wall_m,
                                length_m: *l,
                            },
                            ALUMINIUM,
                        )
                        .at(Vector3::new(0.5 * l, 0.0, 0.0)),
                    ],
                )
            })
            .collect();
        // From the tip in: the subtree beyond joint k+1 is balanced, so it weighs on link k
        // as a point mass on joint k+1.
        let mut distal_kg = 0.0;
        for k in (0..n).rev() {
            let mut on_link = vec![moment_in_link(&links[k], Vector3::zeros())];
            if let Some(gl) = layout.gears.get(k) {
                let gb = &gears[k];
                on_link.push(moment_in_link(&gb.sine_wheel, gl.sine_in_link_m));
                on_link.push(moment_in_link(&gb.sine_shaft, gl.shaft_in_link_m));
                if let (Some(cs), Some(cb)) = (&gl.cosine, &gb.cosine_shaft) {
                    on_link.push(moment_in_link(cb, cs.center_in_link_m));
                }
            }
            if let Some(prev) = k.checked_sub(1).and_then(|p| layout.gears.get(p)) {
                on_link.push(moment_in_link(
                    &gears[k - 1].joint_sphere,
                    prev.sphere_in_next_m,
                ));
            }
            if let (Some(gl), Some(gb)) = (layout.gears.get(k + 1), gears.get(k + 1)) {
                let at = Vector3::new(link_lengths_m[k], 0.0, 0.0) + gl.ball_in_joint_m;
                on_link.push(moment_in_link(&gb.ball, at));
                if let Some(carrier) = &gb.carrier {
                    on_link.push(moment_in_link(carrier, at));
                }
            }
            on_link.push((distal_kg, Vector2::new(link_lengths_m[k], 0.0) * distal_kg));
            let mass_kg: f64 = on_link.iter().map(|(m, _)| m).sum();
            let moment: Vector2<f64> = on_link.iter().map(|(_, s)| s).sum();
            let mut total = mass_kg;
            if spec.balance_joints && k > 0 && moment.norm() > 0.0 {
                let d = spec.counterweight_offset_m;
                let cw_kg = moment.norm() / d;
                let at = -moment.normalize() * d;
                let radius_m = (cw_kg / STEEL.density_kg_m3 / (2.0 * std::f64::consts::PI)).cbrt();
                links[k].solids.push(
                    Solid::new(
                        "counterweight",
                        Shape::Rod {
                            radius_m,
                            length_m: 2.0 * radius_m,
                        },
                        STEEL,
                    )
                    .along(Vector3::z())
                    .at(Vector3::new(at.x, at.y, 0.0)),
                );
                total += cw_kg;
            }
            distal_kg = total;
        }
        Self { links, gears }
    }

    /// Every body, links first.
    pub fn all(&self) -> impl Iterator<Item = &PartBody> {
        self.links.iter().chain(self.gears.iter().flat_map(|g| {
            [
                Some(&g.ball),
                g.carrier.as_ref(),
                g.input_wheel.as_ref(),
                Some(&g.sine_wheel),
                Some(&g.sine_shaft),
                Some(&g.joint_sphere),
                g.cosine_shaft.as_ref(),
            ]
            .into_iter()
            .flatten()
        }))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::{PhysicalSpec, Robot};
    use nalgebra::Vector3;

    fn robot() -> Robot {
        Robot::new(
            PhysicalSpec::default(),
            vec![0.65, 0.65, 0.2],
            ArmMount {
                forward_m: 0.0,
                height_m: 0.3,
            },
        )
        .unwrap()
    }

    /// The centre of mass beyond joint `j` (1-based) in K_{j−1}'s xy plane, at joint angles
    /// `th`, relative to joint j.
    fn distal_com(r: &Robot, th: &[f64], j: usize) -> (f64, Vector3<f64>) {
        let links = r.link_lengths_m();
        let layout = r.layout();
        let bodies = r.arm_bodies();
        let frames = dnmm_control::world_from_links(nalgebra::Isometry3::identity(), links, th);
        let mut m = 0.0;
        let mut s = Vector3::zeros();
        let mut add = |k: usize, b: &PartBody, at: Vector3<f64>| {
            if k + 1 < j {
                return;
            }
            let mm = b.mass_model();
            m += mm.mass_kg;
            s += (frames[k] * nalgebra::Point3::from(at + mm.com_m)).coords * mm.mass_kg;
        };
        for (k, l) in bodies.links.iter().enumerate() {
            add(k, l, Vector3::zeros());
        }
        for (g, (gl, gb)) in layout.gears.iter().zip(&bodies.gears).enumerate() {
            add(g, &gb.sine_wheel, gl.sine_in_link_m);
            add(g, &gb.sine_shaft, gl.shaft_in_link_m);
            add(g + 1, &gb.joint_sphere, gl.sphere_in_next_m);
            if let (Some(cs), Some(cb)) = (&gl.cosine, &gb.cosine_shaft) {
                add(g, cb, cs.center_in_link_m);
            }
            if g > 0 {
                let at = Vector3::new(links[g - 1], 0.0, 0.0) + gl.ball_in_joint_m;
                add(g - 1, &gb.ball, at);
                add(g - 1, gb.carrier.as_ref().unwrap(), at);
            }
        }
        let joint = frames[j - 1].translation.vector;
        (m, s / m - joint)
    }

    #[test]
    fn the_friction_driven_joints_carry_no_weight_in_any_pose() {
        let r = robot();
        for th in [[0.3, 0.6, -1.0], [1.2, -2.0, 2.5], [-0.4, 3.0, 0.1]] {
            for j in [2, 3] {
                let (m, c) = distal_com(&r, &th, j);
                // Weight's lever about joint j: what it would hang on the friction drive.
                let lever = c.x.hypot(c.y);
                assert!(
                    lever * m * 9.81 < 1e-9,
                    "joint {j} at {th:?}: {lever} m × {m} kg"
                );
            }
        }
        // Without balance the second joint carries newton-metres.
        let mut spec = PhysicalSpec::default();
        spec.arm.balance_joints = false;
        let r = Robot::new(spec, vec![0.65, 0.65, 0.2], r.mount()).unwrap();
        let (m, c) = distal_com(&r, &[0.0, 0.0, 0.0], 2);
        assert!(m * 9.81 * c.x.hypot(c.y) > 1.0);
    }

    #[test]
    fn parts_weigh_what_their_shapes_weigh_in_their_materials() {
        let r = robot();
        let b = r.arm_bodies();
        // A 40 mm bearing ball, an Ø40×3 aluminium tube of 0.65 m.
        assert!((b.gears[0].ball.mass_model().mass_kg - 0.2617).abs() < 1e-3);
        let tube = &b.links[0].solids[0];
        let expected =
            2700.0 * std::f64::consts::PI * (0.02_f64.powi(2) - 0.017_f64.powi(2)) * 0.65;
        assert!((tube.mass_kg() - expected).abs() < 1e-9);
        // Link 1 has no counterweight; links 2 and 3 have one each.
        assert_eq!(b.links[0].solids.len(), 1);
        assert!(b.links[1..].iter().all(|l| l.solids.len() == 2));
        let p = PlatformBodies::new(&r.spec().platform, Some(&r.mount()));
        // A base 0.3 m up stands on a 0.14 m mast above the 0.16 m chassis top.
        let [bottom, top] = p.mast_m.unwrap();
        assert!((top.z - bottom.z - 0.14).abs() < 1e-12);
        let low = ArmMount {
            forward_m: 0.0,
            height_m: 0.15,
        };
        assert!(
            PlatformBodies::new(&r.spec().platform, Some(&low))
                .mast_m
                .is_none()
        );
        assert!((p.caster.mass_model().mass_kg - 0.3056).abs() < 1e-3);
    }
}
