//! Assembly of the arm's bodies, joints, springs and colliders from the robot's layout, and
//! the settling of the preloads before t = 0.

use super::{Arm, MechanismContact, NamedBody, PreloadSpring};
use crate::convert::real_of;
use crate::convert::{from_rapier_pose, to_rapier};
use crate::platform::arm_structure_groups;
use crate::servo::Servo;
use crate::spring::SpringConstants;
use crate::world::{mass_properties, moving_body};
use dnmm_mechanism::mass::{PartBody, Shape};
use dnmm_mechanism::{ArmSpec, Robot};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;

/// Stroke of a sine shaft's axial spring each way (m). Its contact with the sine wheel is a
/// bevel pair pressed axially: a shaft free to slide centimetres can wedge W1 past the sine
/// wheel until the contact normal is nearly radial, where holding the axial preload takes
/// kilonewtons (measured: 3.2 kN, then the contact sank 5 mm and the guard stopped the run).
/// A stop 1 mm out keeps the wedge away and leaves the preload its travel (tenths of a
/// millimetre).
const AXIAL_SHAFT_TRAVEL_M: Real = 0.001;

/// The spin axis of a wheel's cylindrical joint (see `Builder::mounted_wheel`).
const INPUT_SPIN_AXIS: JointAxis = JointAxis::AngY;

fn rot_about_z(angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle)
}

fn pose_of(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation;
    Pose::from_parts(
        to_rapier(iso.translation.vector),
        Rotation::from_xyzw(real_of(q.i), real_of(q.j), real_of(q.k), real_of(q.w)),
    )
}

/// Damping ratio of the preload springs on the parts they carry: critical, so a contact that
/// opens closes again without ringing.
const SPRING_DAMPING_RATIO: f64 = 1.0;

struct Builder<'w> {
    world: &'w mut PhysicsWorld,
    spec: ArmSpec,
    bodies: Vec<NamedBody>,
    contacts: Vec<MechanismContact>,
    springs: Vec<PreloadSpring>,
    structure: Vec<(String, ColliderHandle)>,
    next_group: u32,
}

impl Builder<'_> {
    /// Inserts a joint of the mechanism. Impulse joints: as one multibody from link 1 down
    /// (reduced coordinates, 24 of them) the arm cost four times as much per step, most of it
    /// in the dense mass matrix Rapier rebuilds every substep, and its gears slipped.
    fn joint(
        &mut self,
        parent: RigidBodyHandle,
        child: RigidBodyHandle,
        joint: impl Into<GenericJoint>,
    ) -> ImpulseJointHandle {
        self.world.insert_impulse_joint(parent, child, joint)
    }

    /// A fresh collision group for one contact pair (bits 5..32; 1 and 2 are the ground's and
    /// the rollers', 3 and 4 the arm's and the platform's structure).
    fn pair_group(&mut self) -> Group {
        let bit = 4 + (self.next_group % 28);
        self.next_group += 1;
        Group::from_bits_truncate(1 << bit)
    }

    fn body(&mut self, part: &PartBody, pose: &Isometry3<f64>) -> RigidBodyHandle {
        let h = self.world.insert_body(
            moving_body()
                .pose(pose_of(pose))
                .additional_mass_properties(mass_properties(&part.mass_model()))
                .allow_fast_rotation(true)
                .can_sleep(false),
        );
        self.bodies.push(NamedBody {
            name: part.name.clone(),
            handle: h,
            part: part.clone(),
        });
        h
    }

    fn sphere(
        &mut self,
        body: RigidBodyHandle,
        local_m: Vector3<f64>,
        radius_m: f64,
        groups: Group,
    ) -> ColliderHandle {
        self.world.insert_collider(
            ColliderBuilder::ball(real_of(radius_m))
                .translation(to_rapier(local_m))
                .density(0.0)
                .friction(real_of(self.spec.friction))
                .collision_groups(InteractionGroups::new(
                    groups,
                    groups,
                    InteractionTestMode::And,
                )),
            Some(body),
        )
    }

    /// A joint from `link` to `child` (the part `carried`) at `center_link` whose frame is
    /// `basis`: `locked` axes are fixed, and along the frame's x a spring named `name` pushes
    /// with `force_n` (its rest position lies past the touching position), travel limited to
    /// ±`travel_m`.
    #[allow(clippy::too_many_arguments)]
    fn spring_joint(
        &mut self,
        name: String,
        carried: &PartBody,
        link: RigidBodyHandle,
        child: RigidBodyHandle,
        center_link: Vector3<f64>,
        basis: UnitQuaternion<f64>,
        locked: JointAxesMask,
        force_n: f64,
        travel_m: Real,
    ) -> PreloadSpring {
        let k = real_of(self.spec.spring_n_m);
        // From the part: the body's own mass is filled in only at the first step.
        let kg = real_of(carried.mass_model().mass_kg);
        let damping = 2.0 * real_of(SPRING_DAMPING_RATIO) * (k * kg).sqrt();
        let joint = GenericJointBuilder::new(locked)
            .local_frame1(pose_of(&Isometry3::from_parts(
                Translation3::from(center_link),
                basis,
            )))
            .local_frame2(pose_of(&Isometry3::from_parts(
                Translation3::identity(),
                basis,
            )))
            .contacts_enabled(false);
        let joint = self.joint(link, child, joint);
        PreloadSpring::new(
            name,
            force_n.abs(),
            joint,
            JointAxis::LinX,
            SpringConstants {
                stiffness_n_m: k,
                rest_m: real_of(force_n) / k,
                damping_n_s_m: damping,
                travel_m,
            },
        )
    }

    /// A mount at `center_link` (link frame) that slides only along `dir_link`, where a
    /// constant-target spring pushes it with `force_n` (N, signed along `dir_link`).
    fn spring_mount(
        &mut self,
        part: &PartBody,
        link: RigidBodyHandle,
        world_from_link: &Isometry3<f64>,
        center_link: Vector3<f64>,
        dir_link: Vector3<f64>,
        force_n: f64,
    ) -> RigidBodyHandle {
        let pose = world_from_link * Translation3::from(center_link);
        let mount = self.body(part, &pose);
        let basis = UnitQuaternion::rotation_between(&Vector3::x(), &dir_link.normalize())
            .unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
            });
        let spring = self.spring_joint(
            part.name.clone(),
            part,
            link,
            mount,
            center_link,
            basis,
            JointAxesMask::LOCKED_PRISMATIC_AXES,
            force_n,
            0.01,
        );
        self.springs.push(spring);
        mount
    }

    /// A wheel spinning about `axis_link` at `center_link` (link frame), held by one
    /// cylindrical joint to the link: free spin about its axis and free travel along the
    /// spring direction, where a constant-target spring pushes it with `spring.1` newtons
    /// along `spring.0`. One joint and no mount body: every extra body in a chain of stiff
    /// constraints costs the solver accuracy. The spin is the joint's `AngY` axis.
    #[allow(clippy::too_many_arguments)]
    fn mounted_wheel(
        &mut self,
        part: &PartBody,
        link: RigidBodyHandle,
        world_from_link: &Isometry3<f64>,
        center_link: Vector3<f64>,
        axis_link: Vector3<f64>,
        spring: (Vector3<f64>, f64),
    ) -> (RigidBodyHandle, RigidBodyHandle, ImpulseJointHandle) {
        let spin = axis_link.normalize();
        let along = spring.0.normalize();
        // The travel must be normal to the spin axis; push harder along it so the component
        // along the requested direction is the requested force.
        let travel = (along - spin * along.dot(&spin)).normalize();
        let force_n = spring.1 / travel.dot(&along).max(0.2);
        let basis = joint_basis(travel, spin);
        // Spin about the frame's y, travel along its x.
        let locked = JointAxesMask::LIN_Y
            | JointAxesMask::LIN_Z
            | JointAxesMask::ANG_X
            | JointAxesMask::ANG_Z;
        let (wheel, j) = self.sprung_body(
            part,
            (link, world_from_link, center_link),
            basis,
            locked,
            (force_n, 0.05),
        );
        (link, wheel, j)
    }

    /// A body at `center_link` on `link`, joined by a joint of frame `basis` with the `locked`
    /// axes fixed and a constant-target spring of `force_n` along the frame's x.
    fn sprung_body(
        &mut self,
        part: &PartBody,
        (link, world_from_link, center_link): (RigidBodyHandle, &Isometry3<f64>, Vector3<f64>),
        basis: UnitQuaternion<f64>,
        locked: JointAxesMask,
        (force_n, travel_m): (f64, Real),
    ) -> (RigidBodyHandle, ImpulseJointHandle) {
        let pose = world_from_link * Translation3::from(center_link);
        let body = self.body(part, &pose);
        let spring = self.spring_joint(
            format!("{} spring", part.name),
            part,
            link,
            body,
            center_link,
            basis,
            locked,
            force_n,
            travel_m,
        );
        let joint = spring.joint;
        self.springs.push(spring);
        (body, joint)
    }
}

impl Builder<'_> {
    /// A shaft spinning about `axis_link` at `center_link`, held by one cylindrical joint whose
    /// travel is along the spin axis itself, where a constant-target spring pushes it with
    /// `force_n` (signed along `axis_link`). Sliding along its own axis moves none of the
    /// shaft's contact points along a rolling direction (those are all normal to the axis), so
    /// the preload mount cannot stand in for a rolling contact.
    #[allow(clippy::too_many_arguments)]
    fn axial_shaft(
        &mut self,
        part: &PartBody,
        link: RigidBodyHandle,
        world_from_link: &Isometry3<f64>,
        center_link: Vector3<f64>,
        axis_link: Vector3<f64>,
        force_n: f64,
    ) -> RigidBodyHandle {
        let axis = axis_link.normalize();
        let any = if axis.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let side = axis.cross(&any).normalize();
        let basis = joint_basis(axis, side);
        // Spin about and travel along the frame's x: a cylindrical joint.
        let locked = JointAxesMask::LIN_Y
            | JointAxesMask::LIN_Z
            | JointAxesMask::ANG_Y
            | JointAxesMask::ANG_Z;
        self.sprung_body(
            part,
            (link, world_from_link, center_link),
            basis,
            locked,
            (force_n, AXIAL_SHAFT_TRAVEL_M),
        )
        .0
    }
}

/// The rotation whose frame has unit axes `x` and `y` (orthogonal) and z = x × y.
fn joint_basis(x: Vector3<f64>, y: Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_matrix(&nalgebra::Matrix3::from_columns(&[x, y, x.cross(&y)]))
}

/// What [`Arm::build`] needs to know about where the arm sits.
pub struct ArmPlacement {
    /// The body the arm is mounted on (the chassis).
    pub base: RigidBodyHandle,
    /// Arm base frame K_0 in the base body's frame.
    pub base_from_k0: Isometry3<f64>,
    /// Initial joint angles (rad).
    pub joints_rad: Vec<f64>,
}

impl Arm {
    /// Builds the arm of `robot` on `placement.base` at `placement.joints_rad` (one angle per
    /// link, checked by the caller), from the robot's layout.
    #[must_use]
    pub fn build(world: &mut PhysicsWorld, robot: &Robot, placement: &ArmPlacement) -> Self {
        let spec = robot.spec().arm.clone();
        let links_m = robot.link_lengths_m();
        let layout = robot.layout();
        let n = links_m.len();
        let rb = spec.ball_radius_m;
        let world_from_base = from_rapier_pose(world.bodies[placement.base].position());
        // K_0 has x forward, y up, z = n̂ = −Y of the base (right).
        let world_from_k0 = world_from_base * placement.base_from_k0;
        let (es, ec) = (layout.e_s, layout.e_c);
        let nz = Vector3::z();
        // World poses of the kinematic frames K_1..K_n.
        let mut k_frames = Vec::with_capacity(n);
        let mut frame = world_from_k0;
        for (i, th) in placement.joints_rad.iter().enumerate() {
            if i > 0 {
                frame *= Translation3::new(links_m[i - 1], 0.0, 0.0);
            }
            frame *= rot_about_z(*th);
            k_frames.push(frame);
        }
        let mut b = Builder {
            world,
            spec: spec.clone(),
            bodies: Vec::new(),
            contacts: Vec::new(),
            springs: Vec::new(),
            structure: Vec::new(),
            next_group: 0,
        };
        let mut links = Vec::with_capacity(n);
        let mut joints = Vec::with_capacity(n);
        let parts = robot.arm_bodies();
        for i in 0..n {
            let h = b.body(&parts.links[i], &k_frames[i]);
            // The tube as a capsule from joint to joint, and its counterweight.
            let l = real_of(links_m[i]);
            let tube = b.world.insert_collider(
                ColliderBuilder::capsule_x(0.5 * l, real_of(spec.link_radius_m))
                    .translation(Vector::new(0.5 * l, 0.0, 0.0))
                    .density(0.0)
                    .collision_groups(arm_structure_groups()),
                Some(h),
            );
            b.structure.push((format!("link {}", i + 1), tube));
            for solid in parts.links[i]
                .solids
                .iter()
                .filter(|s| s.part == "counterweight")
            {
                if let Shape::Rod { radius_m, length_m } = solid.shape {
                    let c = b.world.insert_collider(
                        ColliderBuilder::cylinder(real_of(0.5 * length_m), real_of(radius_m))
                            .translation(to_rapier(solid.center_m))
                            // Rapier's cylinder is along its y; the counterweight's axis is n̂.
                            .rotation(Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0))
                            .density(0.0)
                            .collision_groups(arm_structure_groups()),
                        Some(h),
                    );
                    b.structure
                        .push((format!("link {} counterweight", i + 1), c));
                }
            }
            let (parent, anchor1) = if i == 0 {
                (placement.base, placement.base_from_k0.translation.vector)
            } else {
                (links[i - 1], Vector3::new(links_m[i - 1], 0.0, 0.0))
            };
            // The joint axis n̂ seen from the parent: for the base, K_0's z in base coordinates.
            let axis1 = if i == 0 {
                placement.base_from_k0.rotation * nz
            } else {
                nz
            };
            let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(pose_of(&Isometry3::from_parts(
                    Translation3::from(anchor1),
                    UnitQuaternion::rotation_between(&Vector3::x(), &axis1)
                        .unwrap_or_else(UnitQuaternion::identity),
                )))
                .local_frame2(pose_of(&Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::rotation_between(&Vector3::x(), &nz)
                        .unwrap_or_else(UnitQuaternion::identity),
                )))
                // Link 1 may hit the chassis it is mounted on; consecutive links meet only at
                // their joint, where their capsules' ends overlap by design.
                .contacts_enabled(i == 0);
            if i == 0 {
                joint = joint
                    .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                    .motor_velocity(JointAxis::AngX, 0.0, real_of(spec.motor_gain_n_m_s))
                    .motor_max_force(JointAxis::AngX, real_of(spec.motor_max_torque_n_m));
            }
            joints.push(b.joint(parent, h, joint));
            links.push(h);
        }
        // Gears.
        let mut balls = Vec::new();
        let mut first_input: Option<(RigidBodyHandle, RigidBodyHandle, ImpulseJointHandle)> = None;
        let mut upstream_input: Option<ColliderHandle> = None; // IW_{i} collider on the previous cos shaft
        let fg = spec.gear_preload_n;
        for (g, (gl, gp)) in layout.gears.iter().zip(&parts.gears).enumerate() {
            let gear = g + 1; // gear at joint `gear`, between link g (0 = base) and link g+1
            let r_iw = gl.input_radius_m;
            let ball_local = gl.ball_in_joint_m;
            // The ball hangs on the previous link (or the base) at joint `gear`.
            let (prev_body, world_from_prev, prev_from_joint) = if g == 0 {
                (placement.base, world_from_base, placement.base_from_k0)
            } else {
                (
                    links[g - 1],
                    k_frames[g - 1],
                    Isometry3::translation(links_m[g - 1], 0.0, 0.0),
                )
            };
            let ball_in_prev = prev_from_joint * Point3::from(ball_local);
            let world_from_joint = world_from_prev * prev_from_joint;
            let ball_pose = world_from_joint * Translation3::from(ball_local);
            let ball = b.body(&gp.ball, &ball_pose);
            // Gear 1's ball is held by the base; later balls ride a carrier that a spring
            // pushes along the joint axis into the input wheel above them (the cosine shaft
            // has only one spring, towards its own ball).
            let (holder, anchor) = if let Some(carrier_part) = &gp.carrier {
                let carrier = b.spring_mount(
                    carrier_part,
                    prev_body,
                    &world_from_prev,
                    ball_in_prev.coords,
                    nz,
                    fg,
                );
                (carrier, Vector3::zeros())
            } else {
                (prev_body, ball_in_prev.coords)
            };
            b.joint(
                holder,
                ball,
                SphericalJointBuilder::new()
                    .local_anchor1(to_rapier(anchor))
                    .local_anchor2(Vector::ZERO)
                    .contacts_enabled(false),
            );
            balls.push(ball);
            let group_in = b.pair_group();
            let group_s = b.pair_group();
            let group_c = b.pair_group();
            let group_w1 = b.pair_group();
            let group_d = b.pair_group();
            let last = gl.cosine.is_none();
            let ball_groups = group_in | group_s | if last { Group::NONE } else { group_c };
            let ball_collider = b.sphere(ball, Vector3::zeros(), rb, ball_groups);
            // Input wheel: on the base for gear 1 (the u2 actuator), else the previous cos shaft's far wheel.
            let input_collider = if let Some(input_part) = &gp.input_wheel {
                let (mount, wheel, joint) = b.mounted_wheel(
                    input_part,
                    placement.base,
                    &world_from_base,
                    (placement.base_from_k0 * Point3::from(gl.input_in_joint_m)).coords,
                    placement.base_from_k0.rotation * es,
                    (placement.base_from_k0.rotation * nz, -fg),
                );
                let c = b.sphere(wheel, Vector3::zeros(), r_iw, group_in);
                if let Some(j) = b.world.impulse_joints.get_mut(joint, false) {
                    j.data
                        .set_motor_model(INPUT_SPIN_AXIS, MotorModel::ForceBased)
                        .set_motor_velocity(INPUT_SPIN_AXIS, 0.0, real_of(spec.motor_gain_n_m_s))
                        .set_motor_max_force(INPUT_SPIN_AXIS, real_of(spec.motor_max_torque_n_m));
                }
                first_input = Some((mount, wheel, joint));
                c
            } else {
                let c = upstream_input.take().unwrap_or(ball_collider);
                // Add this pair's group to the upstream wheel's collider.
                if let Some(col) = b.world.colliders.get_mut(c) {
                    let groups = col.collision_groups();
                    let g2 = groups.memberships | group_in;
                    col.set_collision_groups(InteractionGroups::new(
                        g2,
                        g2,
                        InteractionTestMode::And,
                    ));
                }
                c
            };
            b.contacts.push(MechanismContact {
                name: format!("gear {gear}: ball – input wheel"),
                colliders: [ball_collider, input_collider],
            });

            // Link g+1 carries the output side.
            let out_link = links[g];
            let world_from_out = k_frames[g];
            let r_os = gl.sine_radius_m;
            // Sine wheel: pushed into the ball along −e_s (W1 pushes it there too).
            let (_, ow_s, _) = b.mounted_wheel(
                &gp.sine_wheel,
                out_link,
                &world_from_out,
                gl.sine_in_link_m,
                gl.sine_axis,
                (es, -gl.sine_push_n),
            );
            let ow_s_collider = b.sphere(ow_s, Vector3::zeros(), r_os, group_s | group_w1);
            b.contacts.push(MechanismContact {
                name: format!("gear {gear}: ball – sine wheel"),
                colliders: [ball_collider, ow_s_collider],
            });
            // The sine shaft's mount pushes it along its axis: W1 into the sine wheel (its
            // contact normal has an axial part, a bevel pair); D's own spring presses it into W2.
            let (w1, w2, shaft_center) = (gl.w1_in_link_m, gl.w2_in_link_m, gl.shaft_in_link_m);
            let shaft = b.axial_shaft(
                &gp.sine_shaft,
                out_link,
                &world_from_out,
                shaft_center,
                gl.shaft_axis,
                gl.shaft_push_n,
            );
            let w1_collider = b.sphere(shaft, w1 - shaft_center, gl.w1_radius_m, group_w1);
            let w2_collider = b.sphere(shaft, w2 - shaft_center, gl.w2_radius_m, group_d);
            b.contacts.push(MechanismContact {
                name: format!("gear {gear}: sine wheel – shaft"),
                colliders: [ow_s_collider, w1_collider],
            });
            let next_link = links[g + 1];
            // D slides along joint gear+1's axis (so it stays on it), pushed into W2.
            let d_mount = b.spring_mount(
                &gp.joint_sphere,
                next_link,
                &k_frames[g + 1],
                gl.sphere_in_next_m,
                nz,
                gl.sphere_push_n,
            );
            let d_collider = b.sphere(d_mount, Vector3::zeros(), gl.sphere_radius_m, group_d);
            b.contacts.push(MechanismContact {
                name: format!("joint {}: shaft – joint sphere", gear + 1),
                colliders: [w2_collider, d_collider],
            });

            if let (Some(cs), Some(cs_part)) = (&gl.cosine, &gp.cosine_shaft) {
                let shaft_mid = cs.center_in_link_m;
                let (_, cos_shaft, _) = b.mounted_wheel(
                    cs_part,
                    out_link,
                    &world_from_out,
                    shaft_mid,
                    cs.axis,
                    (ec, -fg),
                );
                let oc_collider = b.sphere(
                    cos_shaft,
                    cs.wheel_in_link_m - shaft_mid,
                    cs.wheel_radius_m,
                    group_c,
                );
                b.contacts.push(MechanismContact {
                    name: format!("gear {gear}: ball – cosine wheel"),
                    colliders: [ball_collider, oc_collider],
                });
                let far_collider = b.sphere(
                    cos_shaft,
                    cs.far_in_link_m - shaft_mid,
                    cs.far_radius_m,
                    Group::NONE,
                );
                upstream_input = Some(far_collider);
            }
        }
        let (input_mount, input_wheel, input_joint) =
            first_input.unwrap_or((placement.base, placement.base, joints[0]));
        let Builder {
            world,
            bodies,
            contacts,
            springs,
            structure,
            ..
        } = b;
        let servo = |joint, axis| {
            Servo::new(
                world,
                joint,
                axis,
                spec.motor_gain_n_m_s,
                spec.motor_integral_n_m_rad,
                spec.motor_max_torque_n_m,
            )
        };
        let servos = [
            servo(joints[0], JointAxis::AngX),
            servo(input_joint, INPUT_SPIN_AXIS),
        ];
        Self {
            spec,
            links,
            joints,
            input_joint,
            input_wheel,
            input_mount,
            balls,
            bodies,
            contacts,
            gear_ratios: layout.gear_ratios(),
            stage_ratios: layout.gears.iter().map(|g| g.stage_ratios).collect(),
            delta_rad: layout.delta_rad,
            base_from_k0: placement.base_from_k0,
            last_angles: placement.joints_rad.clone(),
            springs,
            structure,
            servos,
        }
    }

    /// Assembly: with the passive joints clamped (fixed joints, not motors) and the two arm
    /// servos holding their angles, steps the world until the preload springs have pressed every
    /// wheel into its partner, then removes the clamps. Without it the springs' first push kicks
    /// the passive joints by tenths of a radian at t = 0. Run before the simulation clock starts.
    /// `others` are the scene's other springs (the platform's suspension), applied with the
    /// arm's.
    pub fn assemble(
        &mut self,
        world: &mut PhysicsWorld,
        steps: usize,
        others: &mut [PreloadSpring],
    ) {
        // A spring's force turns a body about its centre of mass, which Rapier fills in only at
        // the first step: until then it sits at the world's origin.
        crate::world::fill_mass_properties(world);
        self.drive(world, 0.0, 0.0);
        let mut clamps = Vec::new();
        for pair in self.links.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let pa = *world.bodies[a].position();
            let pb = *world.bodies[b].position();
            let rel = pa.inverse() * pb;
            clamps.push(
                world.insert_impulse_joint(
                    a,
                    b,
                    FixedJointBuilder::new()
                        .local_frame1(rel)
                        .local_frame2(Pose::IDENTITY)
                        .contacts_enabled(false),
                ),
            );
        }
        for _ in 0..steps {
            self.step_servos(world);
            crate::spring::apply(world, &mut [&mut self.springs, others]);
            world.step();
        }
        for c in clamps {
            world.impulse_joints.remove(c, true);
        }
    }
}
