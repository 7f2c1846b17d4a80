//! The physical arm on a fixed base under open-loop inputs, against the ideal model (3)–(4)
//! with the gear ratios its geometry gives:
//! `cargo run --release -p dnmm-physics --example arm_open_loop -- [gravity_m_s2] [substeps] [pgs] [sine|constant|u1|hold] [trace | trace-interval-in-steps]`,
//! and any of `counterweight=… balance=0|1 ball=… sine=… cosine=… input1=… joint_sphere=… gear_preload=… drive_preload=…
//! friction=… motor_gain=… motor_torque=… motor_integral=… spring=… shaft_far=… shaft_near=…`
//! and `q0=θ1,θ2,θ3`
//! to change the mechanism, `contact_hz=… dt=… fbias=0|1 stab=… warmstart_joints=0|1 warmstart=…` (contacts' warm-start coefficient) for the solver (`stage_u2=…` sets
//! the input rate of `stages`). Prints the RMS
//! joint-angle difference over 10 s, the cost per physics step, and where the difference comes
//! from: each contact's slip as a fraction of its rolling speed, and each rolling stage's
//! measured ratio (spins about the joints' own axes, relative to the carrying link) against the
//! ratio the geometry gives. The comparison itself is `dnmm_physics::rigs::arm`, which
//! `tests/physical_arm.rs` checks.
#![allow(missing_docs, clippy::unwrap_used, clippy::panic)]

use dnmm_control::ArmInput;
use dnmm_mechanism::ArmSpec;
use dnmm_mechanism::SolverSettings;
use dnmm_physics::rigs::arm::{ArmRig, sine_inputs};
use rapier3d::prelude::*;

fn main() {
    let (named, args): (Vec<String>, Vec<String>) =
        std::env::args().skip(1).partition(|a| a.contains('='));
    let num = |i: usize, d: f64| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let gravity = num(0, 0.0);
    let defaults = SolverSettings::default();
    let mut settings = SolverSettings {
        substeps: num(1, defaults.substeps as f64) as usize,
        pgs_iterations: num(2, defaults.pgs_iterations as f64) as usize,
        ..defaults
    };
    let constant = args.get(3).is_some_and(|a| a == "constant");
    let only_u1 = args.get(3).is_some_and(|a| a == "u1");
    let hold = args.get(3).is_some_and(|a| a == "hold");
    // `step`: a steering move of θ1 by −0.68 rad from t = 1 s, ramped at 5 rad/s² up to
    // 1.3 rad/s and down, then hold.
    let step = args.get(3).is_some_and(|a| a == "step");
    let mut spec = ArmSpec::default();
    let mut q0 = [0.3, 0.6732, -1.047_197_551_196_597_6];
    let (mut friction_in_bias, mut stab) = (None, None);
    let mut stage_u2_rad_s = 1.0;
    let mut warmstart_joints = None;
    let mut warmstart = None;
    for a in &named {
        let (k, v) = a.split_once('=').unwrap();
        if k == "q0" {
            let q: Vec<f64> = v.split(',').map(|x| x.parse().unwrap()).collect();
            q0 = [q[0], q[1], q[2]];
            continue;
        }
        let v: f64 = v.parse().unwrap();
        match k {
            "contact_hz" => settings.contact_hz = v,
            "dt" => settings.dt_s = v,
            "fbias" => friction_in_bias = Some(v as usize),
            "stab" => stab = Some(v as usize),
            "stage_u2" => stage_u2_rad_s = v,
            "warmstart_joints" => warmstart_joints = Some(v as usize),
            "warmstart" => warmstart = Some(v),
            "counterweight" => spec.counterweight_offset_m = v,
            "ball" => spec.ball_radius_m = v,
            "sine" => spec.sine_radius_m = v,
            "cosine" => spec.cosine_radius_m = v,
            "input1" => spec.input_radii_m = vec![v, 0.02],
            "balance" => spec.balance_joints = v != 0.0,
            "joint_sphere" => spec.joint_sphere_radius_m = v,
            "gear_preload" => spec.gear_preload_n = v,
            "drive_preload" => spec.drive_preload_n = v,
            "friction" => spec.friction = v,
            "motor_gain" => spec.motor_gain_n_m_s = v,
            "motor_torque" => spec.motor_max_torque_n_m = v,
            "motor_integral" => spec.motor_integral_n_m_rad = v,
            "spring" => spec.spring_n_m = v,
            "shaft_far" => spec.shaft_far_radius_m = v,
            "shaft_near" => spec.shaft_near_radius_m = v,
            _ => panic!("unknown parameter {k}"),
        }
    }
    let mut rig = ArmRig::new(spec, vec![0.65, 0.65, 0.2], &settings, gravity, &q0).unwrap();
    // Solver switches for experiments; the assembly ran with the defaults.
    if let Some(f) = friction_in_bias {
        rig.world.integration_parameters.friction_in_bias_pass = f == 1;
    }
    if let Some(w) = warmstart_joints {
        rig.world.integration_parameters.warmstart_joints = w == 1;
    }
    if let Some(w) = warmstart {
        rig.world.integration_parameters.warmstart_coefficient = w;
    }
    if let Some(n) = stab {
        rig.world
            .integration_parameters
            .num_internal_stabilization_iterations = n;
    }
    if args.get(3).is_some_and(|a| a == "stages") {
        for st in rig.stage_ratios(0.5, 2.0, stage_u2_rad_s) {
            println!(
                "{}: measured {:.5} design {:.5} error {:+.3} %",
                st.name,
                st.measured,
                st.design,
                100.0 * st.error()
            );
        }
        for b in &rig.arm.bodies {
            let w = rig.world.bodies[b.handle].angvel();
            let p = rig.world.bodies[b.handle].translation();
            println!(
                "  {}: ω ({:.4} {:.4} {:.4}) at ({:.4} {:.4} {:.4})",
                b.name, w.x, w.y, w.z, p.x, p.y, p.z
            );
        }
        return;
    }
    let u = |t: f64| {
        if step {
            ArmInput {
                u1_rad_s: -1.3 * ((t - 1.0) / 0.26).min((1.78 - t) / 0.26).clamp(0.0, 1.0),
                u2_rad_s: 0.0,
            }
        } else if hold {
            ArmInput {
                u1_rad_s: 0.0,
                u2_rad_s: 0.0,
            }
        } else if constant {
            ArmInput {
                u1_rad_s: 0.0,
                u2_rad_s: 1.0,
            }
        } else if only_u1 {
            ArmInput {
                u2_rad_s: 0.0,
                ..sine_inputs(t)
            }
        } else {
            sine_inputs(t)
        }
    };
    let dt = settings.dt_s;
    let mut sq = [0.0; 3];
    let steps = (10.0 / dt) as usize;
    let started = std::time::Instant::now();
    // Per-stage measured ratios: Σ|ω_out| against Σ|ω_in · f(θ)|, spins relative to the carrier.
    let named_bodies = rig.arm.bodies.clone();
    let body = |name: &str| {
        named_bodies
            .iter()
            .find(|b| b.name == name)
            .map(|b| b.handle)
    };
    let mut stage_sums = [[0.0_f64; 2]; 7];
    let mut last_q = q0.to_vec();
    for k in 0..steps {
        let cmd = u(k as f64 * dt);
        rig.step(cmd);
        let phys = rig.physical_rad().to_vec();
        let ideal = rig.ideal_rad().to_vec();
        let (world, arm) = (&rig.world, &rig.arm);
        {
            let w =
                |h: Option<RigidBodyHandle>| h.map_or(Vector::ZERO, |h| world.bodies[h].angvel());
            // Spin about the body's joint axis (x of an axial shaft's frame, y of a wheel's).
            let rel = |a: &str, parent: &str| {
                let h = body(a).unwrap();
                let (_, j) = world
                    .impulse_joints
                    .iter()
                    .find(|(_, j)| j.body2() == h)
                    .unwrap();
                let local = if a.ends_with(" sine shaft") {
                    Vector::X
                } else {
                    Vector::Y
                };
                let axis =
                    world.bodies[j.body1()].rotation() * (j.data.local_frame1.rotation * local);
                let pw = if parent.is_empty() {
                    Vector::ZERO
                } else {
                    w(body(parent))
                };
                (w(Some(h)) - pw).dot(axis).abs()
            };
            let qdot: Vec<f64> = (0..3).map(|i| (phys[i] - last_q[i]) / dt).collect();
            let iw1 = rel("gear 1 input wheel", "");
            let ows1 = rel("gear 1 sine wheel", "link 1");
            let sh1 = rel("gear 1 sine shaft", "link 1");
            let cs1 = rel("gear 1 cosine shaft", "link 1");
            let ows2 = rel("gear 2 sine wheel", "link 2");
            let sh2 = rel("gear 2 sine shaft", "link 2");
            let pairs = [
                (ows1, iw1 * phys[0].sin().abs()),
                (sh1, ows1),
                (qdot[1].abs(), sh1),
                (cs1, iw1 * phys[0].cos().abs()),
                (ows2, cs1 * phys[1].sin().abs()),
                (sh2, ows2),
                (qdot[2].abs(), sh2),
            ];
            for (s, (o, i)) in stage_sums.iter_mut().zip(pairs) {
                s[0] += o;
                s[1] += i;
            }
            last_q.clone_from(&phys);
        }
        for i in 0..3 {
            sq[i] += (phys[i] - ideal[i]).powi(2);
        }
        let every = args.get(4).map(|a| a.parse::<usize>().unwrap_or(500));
        if every.is_some_and(|e| k % e == e - 1) {
            println!(
                "t {:.1}: θ phys {:?} ideal {:?}",
                (k + 1) as f64 * dt,
                phys.iter()
                    .map(|v| (v * 1e6).round() / 1e6)
                    .collect::<Vec<_>>(),
                ideal
                    .iter()
                    .map(|v| (v * 1e6).round() / 1e6)
                    .collect::<Vec<_>>()
            );
            let forces: Vec<String> = arm
                .contact_readings(world)
                .iter()
                .map(|r| format!("{:.0}", r.normal_force_n))
                .collect();
            println!("  contact forces (N): {}", forces.join(" "));
            let slips: Vec<String> = arm
                .contact_readings(world)
                .iter()
                .map(|r| format!("{:.1}", r.slip_m_s * 1e3))
                .collect();
            println!("  contact slips (mm/s): {}", slips.join(" "));
            let springs: Vec<String> = arm
                .springs
                .iter()
                .filter_map(|spring| {
                    let x = spring.position_m(world)?;
                    Some(format!("{:.1}mm/{:.0}N", x * 1e3, spring.elastic_n(x)))
                })
                .collect();
            println!("  spring travel/force: {}", springs.join(" "));
            let spins: Vec<String> = arm
                .bodies
                .iter()
                .map(|b| {
                    let w = world.bodies[b.handle].angvel();
                    format!("{}: ({:.2} {:.2} {:.2})", b.name, w.x, w.y, w.z)
                })
                .collect();
            println!("  angvel (world, rad/s): {}", spins.join(", "));
        }
    }
    let rms = sq.map(|s| (s / steps as f64).sqrt().to_degrees());
    let (world, arm) = (&rig.world, &rig.arm);
    let forces: Vec<String> = arm
        .contact_readings(world)
        .iter()
        .zip(&arm.contacts)
        .map(|(r, c)| format!("{}: {:.1} N", c.name, r.normal_force_n))
        .collect();
    println!("gear ratios from the geometry {:?}", arm.gear_ratios);
    let rs = &arm.spec;
    let radii = rs.input_radii_for(2);
    let design = [
        radii[0] / rs.sine_radius_m,
        arm.stage_ratios[0][0].abs(),
        arm.stage_ratios[0][1].abs(),
        radii[0] / rs.cosine_radius_m,
        radii[1] / rs.sine_radius_m,
        arm.stage_ratios[1][0].abs(),
        arm.stage_ratios[1][1].abs(),
    ];
    for (i, (s, d)) in stage_sums.iter().zip(design).enumerate() {
        let m = s[0] / s[1];
        println!(
            "stage {i}: measured {m:.5} design {d:.5} error {:+.3} %",
            (m / d - 1.0) * 100.0
        );
    }
    println!("final contact forces: {}", forces.join(", "));
    let gaps: Vec<String> = arm
        .contact_gaps_m(world)
        .iter()
        .map(|g| format!("{:.3}", g * 1e3))
        .collect();
    println!("final contact gaps (mm): {}", gaps.join(" "));
    println!(
        "gravity {gravity} m/s², {} substeps, {} PGS, {} inputs: RMS joint-angle difference {:.2}°, {:.2}°, {:.2}°; {:.1} µs per physics step",
        settings.substeps,
        settings.pgs_iterations,
        args.get(3).map_or("sine", String::as_str),
        rms[0],
        rms[1],
        rms[2],
        started.elapsed().as_secs_f64() * 1e6 / steps as f64
    );
}
