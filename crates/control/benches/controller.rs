//! Cost of one controller evaluation: platform (Samson law on a line) and 3-link arm (law 19 on
//! the paper's circle), with projections, Frenet matrices, regularized solve and limits; and of
//! one control tick of the bounded steer-then-follow strategy in each of its phases (evaluate
//! plus the phase transition), and of a (re-)plan.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use dnmm_control::{
    ActuatorLimits, ArmGeometry, ArmLaw, ArmPhaseKind, Circle, Controller, Line, PlatformPose,
    SamsonLaw, Sensors, Strategy, StrategyConfig, Turn,
};
use nalgebra::{Matrix2, Vector2};
use std::f64::consts::PI;
use std::hint::black_box;

fn paper_controller(law: ArmLaw) -> Controller {
    Controller::new(
        Box::new(Line::new(Vector2::zeros(), PI / 4.0).unwrap()),
        SamsonLaw::new(1.0, 0.1, 1.0).unwrap(),
        ArmGeometry::new(vec![0.65, 0.65, 0.2], vec![1.0, 2.0]).unwrap(),
        Box::new(Circle::new(Vector2::new(1.0, 0.6), 0.25, Turn::Right, 0.0).unwrap()),
        law,
        1e-3,
        ActuatorLimits::new(Some(3.0), Some(3.0), None, None).unwrap(),
    )
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let sensors = Sensors {
        platform: PlatformPose {
            x_m: 0.3,
            y_m: 1.2,
            theta_rad: 1.9,
        },
        joints_rad: vec![0.2, 0.6, -1.0],
    };
    for (name, law) in [
        (
            "evaluate/orientation",
            ArmLaw::orientation(Matrix2::identity()).unwrap(),
        ),
        (
            "evaluate/no-orientation",
            ArmLaw::no_orientation(1.0, 0.1).unwrap(),
        ),
    ] {
        let ctl = paper_controller(law);
        let state = ctl.initial_state(&sensors);
        c.bench_function(name, |b| {
            b.iter(|| ctl.evaluate(black_box(&sensors), black_box(&state)));
        });
    }
}

fn with_strategy(law: ArmLaw) -> Controller {
    let ctl = paper_controller(law);
    let strategy = Strategy::new(
        ctl.arm(),
        ctl.arm_path(),
        ctl.arm_law(),
        StrategyConfig::new(1e-3, 3.0),
    )
    .unwrap();
    ctl.with_strategy(strategy)
}

/// A state in `phase`, reached by running the ideal arm (Euler at 1 ms is enough to get there).
fn state_in(
    ctl: &Controller,
    sensors: &mut Sensors,
    phase: ArmPhaseKind,
) -> (dnmm_control::ControllerState, f64) {
    let mut state = ctl.initial_state(sensors);
    for k in 0..60_000 {
        let t_s = f64::from(k) * 1e-3;
        let out = ctl.evaluate(sensors, &state);
        if out.arm_phase == phase {
            return (state, t_s);
        }
        let mut rates = [0.0; 3];
        ctl.arm()
            .joint_rates(&sensors.joints_rad, out.command.arm, &mut rates);
        for (q, r) in sensors.joints_rad.iter_mut().zip(rates) {
            *q += 1e-3 * r;
        }
        state = ctl.next_state(sensors, &out, &state, t_s);
    }
    panic!("never reached {phase:?}");
}

fn bench_strategy(c: &mut Criterion) {
    for (law, phases) in [
        (
            ArmLaw::orientation(Matrix2::identity()).unwrap(),
            [ArmPhaseKind::Steer, ArmPhaseKind::Local],
        ),
        (
            ArmLaw::no_orientation(5.0, 0.1).unwrap(),
            [ArmPhaseKind::Steer, ArmPhaseKind::Follow],
        ),
    ] {
        let ctl = with_strategy(law);
        for phase in phases {
            let mut sensors = Sensors {
                platform: PlatformPose {
                    x_m: 0.3,
                    y_m: 1.2,
                    theta_rad: 1.9,
                },
                joints_rad: vec![0.2, 0.6, -1.0],
            };
            let (state, t_s) = state_in(&ctl, &mut sensors, phase);
            c.bench_function(
                &format!("strategy tick/{law:?}/{phase:?}").replace(' ', ""),
                |b| {
                    b.iter(|| {
                        let out = ctl.evaluate(black_box(&sensors), black_box(&state));
                        ctl.next_state(&sensors, &out, &state, t_s)
                    });
                },
            );
        }
        let strategy = ctl.strategy().unwrap();
        c.bench_function(
            &format!("strategy plan/{} targets", strategy.target_count()),
            |b| b.iter(|| strategy.begin(black_box(&[0.2, 0.6, -1.0]), 0.0)),
        );
    }
}

criterion_group!(benches, bench, bench_strategy);
criterion_main!(benches);
