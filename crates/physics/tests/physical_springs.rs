//! The preload springs and travel stops of `dnmm_physics::spring`: a spring is applied as a
//! force, so its law (k, rest position, damping) and its stops are code of ours and not
//! Rapier's. On a one-part stand these check that a part hangs where the spring's law says and
//! that a stop, armed only near the end of the travel, still holds a part thrown at it; between
//! two free bodies, that the pair of forces leaves their momentum alone; in the robot, that every
//! spring `dnmm inspect` lists (all eleven, counted) is damped as its part needs and that no stop
//! is armed at rest.

#![allow(missing_docs, clippy::unwrap_used)]

use dnmm_mechanism::{Guard, PhysicalSpec, SolverSettings};
use dnmm_physics::joint::JointHandle;
use dnmm_physics::rigs::robot::robot_at_rest;
use dnmm_physics::spring::{self, PreloadSpring, SpringConstants};
use dnmm_physics::world::{moving_body, new_world, sphere_mass};
use rapier3d::prelude::*;

/// A 0.2 kg ball on a vertical slide (the joint's x is world z) under a fixed frame, its spring
/// of 2000 N/m critically damped.
fn stand(rest_m: Real, travel_m: Real) -> (PhysicsWorld, PreloadSpring, RigidBodyHandle) {
    let mut world = new_world(
        &SolverSettings::default(),
        [0.0, 0.0, -9.81],
        &Guard::default(),
    );
    let base = world.insert_body(RigidBodyBuilder::fixed());
    let part = world.insert_body(
        moving_body()
            .translation(Vector::new(0.0, 0.0, 1.0))
            .additional_mass_properties(sphere_mass(0.2, 0.02)),
    );
    let up = Rotation::from_rotation_y(-std::f64::consts::FRAC_PI_2);
    let joint = world.insert_impulse_joint(
        base,
        part,
        GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
            .local_frame1(Pose::from_parts(Vector::new(0.0, 0.0, 1.0), up))
            .local_frame2(Pose::from_parts(Vector::ZERO, up)),
    );
    let k = 2000.0;
    let spring = PreloadSpring::new(
        "test spring".into(),
        0.0,
        JointHandle::Impulse(joint),
        JointAxis::LinX,
        SpringConstants {
            stiffness_n_m: k,
            rest_m,
            damping_n_s_m: 2.0 * (k * 0.2).sqrt(),
            travel_m,
        },
    );
    (world, spring, part)
}

fn run(world: &mut PhysicsWorld, spring: &mut PreloadSpring, steps: usize) {
    for _ in 0..steps {
        spring::apply(world, &mut [std::slice::from_mut(spring)]);
        world.step();
    }
}

#[test]
fn a_part_hangs_where_its_spring_holds_its_weight() {
    let (mut world, mut spring, part) = stand(0.0, 0.01);
    run(&mut world, &mut spring, 500);
    let sag_m = 0.2 * 9.81 / 2000.0;
    let x = spring.position_m(&world).unwrap();
    println!("hangs at {x:.6} m, the law says {:.6} m", -sag_m);
    assert!((x + sag_m).abs() < 1e-5, "{x}");
    assert!(world.bodies[part].linvel().length() < 1e-3);
    assert!(!spring.stops_armed());
}

#[test]
fn a_stop_armed_near_its_end_holds_a_part_thrown_at_it() {
    // The spring's rest lies 10 cm up, its stop 2 mm: it throws the part at the stop with 200 N.
    let (mut world, mut spring, part) = stand(0.1, 0.002);
    let mut highest_m = Real::MIN;
    for _ in 0..200 {
        run(&mut world, &mut spring, 1);
        highest_m = highest_m.max(spring.position_m(&world).unwrap());
    }
    println!("highest {highest_m:.6} m against a stop at 0.002 m");
    assert!(spring.stops_armed());
    assert!(highest_m < 0.002 + 2e-4, "{highest_m}");
    assert!((spring.position_m(&world).unwrap() - 0.002).abs() < 1e-4);
    assert!(world.bodies[part].linvel().length() < 1e-2);
}

#[test]
fn a_spring_between_two_free_bodies_leaves_their_momentum_alone() {
    let mut world = new_world(&SolverSettings::default(), [0.0; 3], &Guard::default());
    let heavy = world.insert_body(
        moving_body()
            .translation(Vector::new(0.3, 0.2, 1.0))
            .rotation(Vector::new(0.2, -0.4, 0.7))
            .linvel(Vector::new(0.1, 0.0, -0.05))
            .additional_mass_properties(sphere_mass(2.0, 0.05)),
    );
    let light = world.insert_body(
        moving_body()
            .translation(Vector::new(0.3, 0.2, 1.0))
            .additional_mass_properties(sphere_mass(0.2, 0.02)),
    );
    let frame = Pose::from_parts(Vector::new(0.05, 0.0, 0.0), Rotation::IDENTITY);
    let joint = world.insert_impulse_joint(
        heavy,
        light,
        GenericJointBuilder::new(JointAxesMask::LOCKED_PRISMATIC_AXES)
            .local_frame1(frame)
            .local_frame2(Pose::IDENTITY)
            .contacts_enabled(false),
    );
    let mut spring = PreloadSpring::new(
        "test spring".into(),
        0.0,
        JointHandle::Impulse(joint),
        JointAxis::LinX,
        SpringConstants {
            stiffness_n_m: 2000.0,
            rest_m: 0.004,
            damping_n_s_m: 40.0,
            travel_m: 0.01,
        },
    );
    dnmm_physics::world::fill_mass_properties(&mut world);
    let momentum = |w: &PhysicsWorld| {
        let b = [&w.bodies[heavy], &w.bodies[light]];
        b[0].linvel() * b[0].mass() + b[1].linvel() * b[1].mass()
    };
    let before = momentum(&world);
    run(&mut world, &mut spring, 400);
    let after = momentum(&world);
    let x = spring.position_m(&world).unwrap();
    println!("momentum {before:?} → {after:?}; the spring settled at {x:.6} m of 0.004");
    assert!((after - before).length() < 1e-4, "{before:?} {after:?}");
    // The light part's own inertia keeps it a little short of the spring's rest under rotation.
    assert!((x - 0.004).abs() < 2e-4, "{x}");
}

/// Damping ratio of the wheels' suspension on the load its preload carries (`platform.rs`:
/// a vehicle's shock absorbers); the arm's springs are critically damped on their parts.
const SUSPENSION_DAMPING_RATIO: f64 = 0.7;

/// Springs of the default robot: on the arm, gear 1's input wheel, sine wheel, sine shaft and
/// cosine shaft, gear 2's ball mount, sine wheel and sine shaft, and the sphere mounts of
/// joints 2 and 3 (nine); on the platform, the two drive wheels' suspensions.
const EXPECTED_SPRINGS: usize = 11;

#[test]
fn every_spring_of_the_robot_is_damped_for_its_part_and_no_stop_is_armed_at_rest() {
    let engine = robot_at_rest(PhysicalSpec::default()).unwrap();
    // What `dnmm inspect` lists, and the scene's springs it is read from.
    let listed = engine.inventory().springs;
    let arm = &engine.arm.springs;
    let suspension = &engine.platform.suspension;
    for entry in &listed {
        let named = |s: &&PreloadSpring| s.name == entry.name;
        // The mass a spring carries and the damping ratio it is built for.
        let (spring, part_kg, ratio) = if let Some(spring) = arm.iter().find(named) {
            let part = engine
                .arm
                .bodies
                .iter()
                .find(|b| spring.name == b.name || spring.name == format!("{} spring", b.name))
                .unwrap_or_else(|| panic!("{}: no part of the arm carries it", spring.name));
            (spring, part.part.mass_model().mass_kg, 1.0)
        } else if let Some(spring) = suspension.iter().find(named) {
            let sprung_kg = (spring.preload_n / 9.81).max(1.0);
            (spring, sprung_kg, SUSPENSION_DAMPING_RATIO)
        } else {
            panic!("{}: listed, but no spring of the scene", entry.name);
        };
        let c = &spring.constants;
        let expected = 2.0 * ratio * (c.stiffness_n_m * part_kg).sqrt();
        println!(
            "{}: {:.1} N·s/m ({part_kg:.3} kg, {:.2} of critical), stops {}",
            spring.name,
            c.damping_n_s_m,
            ratio * c.damping_n_s_m / expected,
            if spring.stops_armed() {
                "armed"
            } else {
                "clear"
            }
        );
        assert!(part_kg.is_finite() && part_kg > 0.0, "{}", spring.name);
        assert_eq!(
            entry.stiffness_n_m.to_bits(),
            c.stiffness_n_m.to_bits(),
            "{}",
            spring.name
        );
        assert!(
            (c.damping_n_s_m / expected - 1.0).abs() < 1e-3,
            "{}: {} N·s/m, {expected} expected",
            spring.name,
            c.damping_n_s_m
        );
        assert!(!spring.stops_armed(), "{}", spring.name);
    }
    assert_eq!(
        listed.len(),
        arm.len() + suspension.len(),
        "`dnmm inspect` lists every spring of the scene"
    );
    assert_eq!(suspension.len(), 2, "one suspension per drive wheel");
    assert_eq!(listed.len(), EXPECTED_SPRINGS, "springs checked");
}
