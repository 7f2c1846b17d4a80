//! The physical arm on a fixed base under open-loop inputs, against the ideal model (3)–(4)
//! with the gear ratios its geometry gives:
//! `cargo run --release -p dnmm-physics --example arm_open_loop -- [--inputs sine|constant|u1|hold|step|stages] [--trace [STEPS]] [--q0-rad θ1,θ2,θ3] [--set KEY=VALUE ...]`
//! (`--help` lists every option). `--set` takes the keys of a scenario's `[physical]` section
//! that the rig reads (`physical.arm.*`, `physical.solver.*`, `physical.gravity_m_s2`, e.g.
//! `--set physical.solver.substeps=16 --set physical.arm.gear_preload_n=300`), checked as
//! `dnmm check` checks them: a mistyped key is an error naming it. Prints the RMS joint-angle
//! difference over 10 s, the cost per physics step, and where the difference comes from: each
//! contact's slip as a fraction of its rolling speed, and each rolling stage's measured ratio
//! (spins about the joints' own axes, relative to the carrying link) against the ratio the
//! geometry gives. The comparison itself is `dnmm_physics::rigs::arm`, which
//! `tests/physical_arm.rs` checks.
#![allow(missing_docs, clippy::unwrap_used, clippy::panic)]

mod scenario_keys;

use clap::error::ErrorKind;
use clap::{CommandFactory, Parser, ValueEnum};
use dnmm_control::ArmInput;
use dnmm_physics::arm::ArmJoints;
use dnmm_physics::rigs::arm::{ArmRig, sine_inputs};
use dnmm_physics::rigs::robot::LINK_LENGTHS_M;
use rapier3d::prelude::*;

/// The keys of the `[physical]` section the rig reads.
const READ: [&str; 3] = ["physical.arm", "physical.solver", "physical.gravity_m_s2"];

/// What drives the arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Inputs {
    /// u1 and u2 as sines (`rigs::arm::sine_inputs`).
    Sine,
    /// u2 = 1 rad/s, u1 = 0.
    Constant,
    /// The sine u1 alone.
    U1,
    /// Both at rest.
    Hold,
    /// A steering move of θ1 by −0.68 rad from t = 1 s, ramped at 5 rad/s² up to 1.3 rad/s
    /// and down, then hold.
    Step,
    /// Each rolling stage's ratio at the start pose (`ArmRig::stage_ratios`), then stop.
    Stages,
}

#[derive(Parser, Debug)]
#[command(
    name = "arm_open_loop",
    about = "The physical arm on a fixed base against its ideal model (3)–(4)"
)]
struct Args {
    /// What drives the arm.
    #[arg(long, value_enum, default_value_t = Inputs::Sine)]
    inputs: Inputs,
    /// Print the state every STEPS physics steps (500 if given without a value).
    #[arg(long, value_name = "STEPS", num_args = 0..=1, default_missing_value = "500")]
    trace: Option<usize>,
    /// Joint angles at the start (rad).
    #[arg(long, value_name = "θ1,θ2,θ3", value_delimiter = ',',
          allow_negative_numbers = true, default_values_t = [0.3, 0.6732, -1.047_197_551_196_597_6])]
    q0_rad: Vec<f64>,
    /// u2 of `--inputs stages` (rad/s).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    stage_u2_rad_s: f64,
    /// A value of the scenario's `[physical]` section (repeatable), e.g.
    /// `physical.solver.substeps=16`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Rapier's `friction_in_bias_pass`, set after the assembly (an experiment; not a
    /// scenario value).
    #[arg(long, value_name = "BOOL")]
    rapier_friction_in_bias_pass: Option<bool>,
    /// Rapier's `warmstart_joints`, set after the assembly (an experiment).
    #[arg(long, value_name = "BOOL")]
    rapier_warmstart_joints: Option<bool>,
    /// Rapier's contacts' `warmstart_coefficient`, set after the assembly (an experiment).
    #[arg(long, value_name = "COEFFICIENT")]
    rapier_warmstart_coefficient: Option<f64>,
    /// Builds the arm as one Rapier multibody (reduced coordinates) instead of impulse joints
    /// (an experiment; not a scenario value).
    #[arg(long)]
    rapier_multibody: bool,
}

fn main() {
    let args = Args::parse();
    let spec = scenario_keys::physical_spec(&args.sets, &READ).unwrap_or_else(|e| {
        eprintln!("arm_open_loop: {e}");
        std::process::exit(2)
    });
    let (settings, gravity) = (spec.solver, spec.gravity_m_s2);
    let Ok(q0) = <[f64; 3]>::try_from(args.q0_rad.as_slice()) else {
        Args::command()
            .error(
                ErrorKind::WrongNumberOfValues,
                format!("--q0-rad takes 3 angles, got {:?}", args.q0_rad),
            )
            .exit()
    };
    let joints = if args.rapier_multibody {
        ArmJoints::Multibody
    } else {
        ArmJoints::Impulse
    };
    let mut rig = ArmRig::with_joints(
        spec.arm,
        LINK_LENGTHS_M.to_vec(),
        &settings,
        gravity,
        &q0,
        joints,
    )
    .unwrap_or_else(|e| {
        eprintln!("arm_open_loop: {e}");
        std::process::exit(2)
    });
    // Solver switches for experiments; the assembly ran with the defaults.
    let parameters = &mut rig.world.integration_parameters;
    if let Some(on) = args.rapier_friction_in_bias_pass {
        parameters.friction_in_bias_pass = on;
    }
    if let Some(on) = args.rapier_warmstart_joints {
        parameters.warmstart_joints = on;
    }
    if let Some(c) = args.rapier_warmstart_coefficient {
        parameters.warmstart_coefficient = c;
    }
    if args.inputs == Inputs::Stages {
        for st in rig.stage_ratios(0.5, 2.0, args.stage_u2_rad_s) {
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
    let u = |t: f64| match args.inputs {
        Inputs::Step => ArmInput {
            u1_rad_s: -1.3 * ((t - 1.0) / 0.26).min((1.78 - t) / 0.26).clamp(0.0, 1.0),
            u2_rad_s: 0.0,
        },
        Inputs::Hold => ArmInput {
            u1_rad_s: 0.0,
            u2_rad_s: 0.0,
        },
        Inputs::Constant => ArmInput {
            u1_rad_s: 0.0,
            u2_rad_s: 1.0,
        },
        Inputs::U1 => ArmInput {
            u2_rad_s: 0.0,
            ..sine_inputs(t)
        },
        Inputs::Sine | Inputs::Stages => sine_inputs(t),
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
                let (_, body1, _, data) =
                    dnmm_physics::joint::all(world).find(|j| j.2 == h).unwrap();
                let local = if a.ends_with(" sine shaft") {
                    Vector::X
                } else {
                    Vector::Y
                };
                let axis = world.bodies[body1].rotation() * (data.local_frame1.rotation * local);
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
        if args.trace.is_some_and(|e| e > 0 && k % e == e - 1) {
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
            let friction_use: Vec<String> = arm
                .contact_readings(world)
                .iter()
                .map(|r| {
                    format!(
                        "{:.2}",
                        r.traction_n / (arm.spec.friction * r.normal_force_n)
                    )
                })
                .collect();
            println!("  friction use (traction / μN): {}", friction_use.join(" "));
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
        args.inputs
            .to_possible_value()
            .map_or_else(String::new, |v| v.get_name().to_owned()),
        rms[0],
        rms[1],
        rms[2],
        started.elapsed().as_secs_f64() * 1e6 / steps as f64
    );
}
