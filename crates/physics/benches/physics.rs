//! Cost of 1 ms of simulated time of the whole robot (platform, 3-link arm on its 1.7 m mast,
//! two ball gears: 20 bodies, 13 rolling contacts) at a few solver settings, with all four
//! actuators driven: the real-time factor of a physical run is 1 ms over this cost.

#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use dnmm_control::{ArmInput, Command, PlatformPose, PlatformVelocity};
use dnmm_engine::Engine;
use dnmm_mechanism::{Guard, Mount, PhysicalSpec, Robot, SolverSettings};
use dnmm_physics::engine::PhysicalEngine;

fn robot(solver: SolverSettings) -> PhysicalEngine {
    let spec = PhysicalSpec {
        solver,
        guard: Guard {
            max_speed_m_s: 1e4,
            max_spin_rad_s: 1e6,
            max_penetration_m: 1.0,
        },
        ..PhysicalSpec::default()
    };
    // The built-in scenarios' mount: on the mast, clear of the chassis and the floor.
    let mount = Mount {
        forward_m: 0.0,
        height_m: 1.7,
    };
    let robot = Robot::new(spec, vec![0.65, 0.65, 0.2], mount).unwrap();
    let mut engine =
        PhysicalEngine::new(robot, PlatformPose::default(), &[0.3, 0.6732, -1.047]).unwrap();
    engine.actuate(&Command {
        platform: PlatformVelocity {
            v_m_s: 1.0,
            omega_rad_s: 0.3,
        },
        arm: ArmInput {
            u1_rad_s: 0.3,
            u2_rad_s: 1.0,
        },
    });
    engine
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("robot-step");
    group.sample_size(30);
    // One iteration advances 1 ms of simulated time (several steps when dt < 1 ms), so a cost of
    // 50 µs is 20× real time.
    let setting = |dt_s, substeps, pgs_iterations| SolverSettings {
        dt_s,
        substeps,
        pgs_iterations,
        ..SolverSettings::default()
    };
    for settings in [
        SolverSettings::default(),
        setting(1e-3, 12, 6),
        setting(1e-3, 16, 6),
        setting(1e-3, 16, 8),
        setting(5e-4, 16, 4),
        setting(5e-4, 16, 2),
        setting(1e-3, 8, 8),
        setting(5e-4, 16, 1),
        setting(2.5e-4, 8, 1),
        setting(1e-3, 8, 2),
        setting(1e-3, 4, 2),
    ] {
        let label = format!(
            "1ms-of-sim/dt{}ms-{}sub-{}pgs",
            settings.dt_s * 1e3,
            settings.substeps,
            settings.pgs_iterations
        );
        let mut engine = robot(settings);
        group.bench_function(&label, |b| b.iter(|| engine.step(1e-3)));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
