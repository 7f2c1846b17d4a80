//! The strategy's entry table as an explicit, shared value.
//!
//! Why: the table (targets with orientation, kernel-following entries without) used to sit in a
//! process-wide cache keyed by formatted floats; now it is an `EntryTable` that sweeps compute
//! once and pass to every strategy of one arm and path. Checked here: a strategy built on a
//! shared table gives the same phases and commands, tick for tick, as one built by
//! `Strategy::new` (on the bench's setup: the paper's circle, the ideal arm integrated at 1 ms,
//! both laws, through steering into law (19) or kernel following), and one table serves
//! strategies whose other config fields differ. A table fits only the inputs it was computed
//! for: a changed v2 (even its sign of zero), link length, gear ratio, path, follow gain or
//! bound is detected, and `Strategy::with_entries` refuses a table that does not fit.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use dnmm_control::{
    ActuatorLimits, ArmGeometry, ArmLaw, ArmPhaseKind, Circle, Controller, EntryKey, EntryTable,
    Line, Path, PathFrame, PlatformPose, Projection, SamsonLaw, Sensors, Strategy, StrategyConfig,
    StrategyTuning, Turn,
};
use nalgebra::{Matrix2, Vector2};
use std::f64::consts::PI;
use std::sync::Arc;

fn arm() -> ArmGeometry {
    ArmGeometry::new(vec![0.65, 0.65, 0.2], vec![1.0, 2.0]).unwrap()
}

fn circle() -> Circle {
    Circle::new(Vector2::new(1.0, 0.6), 0.25, Turn::Right, 0.0).unwrap()
}

fn orientation() -> ArmLaw {
    ArmLaw::orientation(Matrix2::identity()).unwrap()
}

fn no_orientation(v2_m_s: f64) -> ArmLaw {
    ArmLaw::no_orientation(5.0, v2_m_s).unwrap()
}

/// The bench's controller (platform on a line, arm on the paper's circle) with `strategy`.
fn controller(law: ArmLaw, strategy: Strategy) -> Controller {
    Controller::new(
        Box::new(Line::new(Vector2::zeros(), PI / 4.0).unwrap()),
        SamsonLaw::new(1.0, 0.1, 1.0).unwrap(),
        arm(),
        Box::new(circle()),
        law,
        1e-3,
        ActuatorLimits::new(Some(3.0), Some(3.0), None, None).unwrap(),
    )
    .unwrap()
    .with_strategy(strategy)
}

/// Runs both controllers side by side on the ideal arm (Euler at 1 ms) for `ticks` from `q0`,
/// asserting equal outputs and states every tick; returns the phases seen.
fn same_run(a: &Controller, b: &Controller, q0: [f64; 3], ticks: u32) -> Vec<ArmPhaseKind> {
    let mut sensors = Sensors {
        platform: PlatformPose {
            x_m: 0.3,
            y_m: 1.2,
            theta_rad: 1.9,
        },
        joints_rad: q0.to_vec(),
    };
    let (mut sa, mut sb) = (a.initial_state(&sensors), b.initial_state(&sensors));
    assert_eq!(sa, sb);
    let mut seen = Vec::new();
    for k in 0..ticks {
        let t_s = f64::from(k) * 1e-3;
        let (oa, ob) = (a.evaluate(&sensors, &sa), b.evaluate(&sensors, &sb));
        assert_eq!(oa, ob, "tick {k}");
        // Bit for bit, not only `==` (which takes 0.0 for −0.0).
        assert_eq!(format!("{oa:?}"), format!("{ob:?}"), "tick {k}");
        if seen.last() != Some(&oa.arm_phase) {
            seen.push(oa.arm_phase);
        }
        let mut rates = [0.0; 3];
        a.arm()
            .joint_rates(&sensors.joints_rad, oa.command.arm, &mut rates);
        for (q, r) in sensors.joints_rad.iter_mut().zip(rates) {
            *q += 1e-3 * r;
        }
        sa = a.next_state(&sensors, &oa, &sa, t_s);
        sb = b.next_state(&sensors, &ob, &sb, t_s);
        assert_eq!(sa, sb, "tick {k}");
    }
    seen
}

#[test]
fn a_shared_table_gives_the_same_phases_and_commands_as_the_convenience_constructor() {
    let config = StrategyConfig::new(1e-3, 3.0);
    for (law, after) in [
        (orientation(), ArmPhaseKind::Local),
        (no_orientation(0.1), ArmPhaseKind::Follow),
    ] {
        let entries = Arc::new(EntryTable::new(&arm(), &circle(), &law, &config).unwrap());
        let own = Strategy::new(&arm(), &circle(), &law, config).unwrap();
        assert_eq!(**own.entries(), *entries, "{law:?}");
        let shared =
            Strategy::with_entries(&arm(), &circle(), &law, config, Arc::clone(&entries)).unwrap();
        assert!(Arc::ptr_eq(shared.entries(), &entries));
        assert_eq!(shared.target_count(), own.target_count());
        let (a, b) = (controller(law, own), controller(law, shared));
        for q0 in [[0.2, 0.6, -1.0], [1.0, -0.5, 0.3]] {
            let seen = same_run(&a, &b, q0, 12_000);
            assert!(
                seen.starts_with(&[ArmPhaseKind::Steer]) && seen.contains(&after),
                "{law:?} from {q0:?}: {seen:?}"
            );
        }
    }
}

#[test]
fn one_table_serves_strategies_whose_other_config_fields_differ() {
    let law = no_orientation(0.1);
    let base = StrategyConfig::new(1e-3, 3.0);
    let entries = Arc::new(EntryTable::new(&arm(), &circle(), &law, &base).unwrap());
    let mut strategies = Vec::new();
    for config in [
        StrategyConfig {
            tuning: StrategyTuning {
                steer_gain: 1.0,
                ..base.tuning
            },
            ..base
        },
        StrategyConfig {
            period_s: 2e-3,
            accel_max_rad_s2: 40.0,
            tuning: StrategyTuning {
                follow_integral_per_s2: 3.0,
                ..base.tuning
            },
            ..base
        },
    ] {
        let shared =
            Strategy::with_entries(&arm(), &circle(), &law, config, Arc::clone(&entries)).unwrap();
        let own = Strategy::new(&arm(), &circle(), &law, config).unwrap();
        for q in [[0.2, 0.6, -1.0], [-0.4, 1.2, 2.0]] {
            assert_eq!(shared.begin(&q, 0.5), own.begin(&q, 0.5));
        }
        strategies.push(shared);
    }
    // Every strategy holds the one table, none a copy.
    assert!(
        strategies
            .iter()
            .all(|s| Arc::ptr_eq(s.entries(), &entries))
    );
    assert_eq!(Arc::strong_count(&entries), 1 + strategies.len());
}

#[test]
fn a_table_fits_only_the_inputs_it_was_computed_for() {
    let config = StrategyConfig::new(1e-3, 3.0);
    let law = no_orientation(0.1);
    let table = EntryTable::new(&arm(), &circle(), &law, &config).unwrap();
    assert!(table.fits(&arm(), &circle(), &law, &config));
    assert_eq!(
        *table.key(),
        EntryKey::new(&arm(), &circle(), &law, &config)
    );
    // Inputs the search does not read may change.
    let other_gains = StrategyConfig {
        period_s: 5e-3,
        tuning: StrategyTuning {
            steer_gain: 0.9,
            landing_l_m: 0.05,
            ..config.tuning
        },
        ..config
    };
    assert!(table.fits(&arm(), &circle(), &law, &other_gains));
    assert!(table.fits(
        &arm(),
        &circle(),
        &ArmLaw::no_orientation(2.0, 0.1).unwrap(),
        &config
    ));
    // Those it reads may not.
    let longer = ArmGeometry::new(vec![0.65, 0.66, 0.2], vec![1.0, 2.0]).unwrap();
    let geared = ArmGeometry::new(vec![0.65, 0.65, 0.2], vec![1.0, 2.5]).unwrap();
    let wider = Circle::new(Vector2::new(1.0, 0.6), 0.26, Turn::Right, 0.0).unwrap();
    let line = Line::new(Vector2::new(0.9, 0.0), PI / 2.0).unwrap();
    let misfits: [(&str, ArmGeometry, &dyn Path, ArmLaw, StrategyConfig); 7] = [
        ("v2", arm(), &circle(), no_orientation(0.2), config),
        ("link length", longer, &circle(), law, config),
        ("gear ratio", geared, &circle(), law, config),
        ("path radius", arm(), &wider, law, config),
        ("path type", arm(), &line, law, config),
        ("with orientation", arm(), &circle(), orientation(), config),
        (
            "follow gain",
            arm(),
            &circle(),
            law,
            StrategyConfig {
                tuning: StrategyTuning {
                    follow_lambda_per_s: 4.0,
                    ..config.tuning
                },
                ..config
            },
        ),
    ];
    for (what, geometry, path, law, config) in misfits {
        assert!(!table.fits(&geometry, path, &law, &config), "{what}");
        let refused =
            Strategy::with_entries(&geometry, path, &law, config, Arc::new(table.clone()));
        assert_eq!(refused.unwrap_err().field(), "entries", "{what}");
    }
    let slower = StrategyConfig {
        u_max_rad_s: 2.0,
        ..config
    };
    assert!(!table.fits(&arm(), &circle(), &law, &slower));
    // v2's sign of zero changes the orbits (through v2's sign): the keys tell them apart.
    assert_ne!(
        EntryKey::new(&arm(), &circle(), &no_orientation(0.0), &config),
        EntryKey::new(&arm(), &circle(), &no_orientation(-0.0), &config)
    );
    // With orientation the targets depend on the arm and the path alone.
    let targets = EntryTable::new(&arm(), &circle(), &orientation(), &config).unwrap();
    assert!(targets.fits(&arm(), &circle(), &orientation(), &slower));
    assert!(!targets.fits(&arm(), &wider, &orientation(), &config));
}

/// A path of a type outside the crate (the circle, wrapped).
#[derive(Debug)]
struct Wrapped(Circle);

impl Path for Wrapped {
    fn length_m(&self) -> f64 {
        self.0.length_m()
    }
    fn is_closed(&self) -> bool {
        self.0.is_closed()
    }
    fn frame(&self, s_m: f64) -> PathFrame {
        self.0.frame(s_m)
    }
    fn max_left_curvature_per_m(&self) -> f64 {
        self.0.max_left_curvature_per_m()
    }
    fn max_right_curvature_per_m(&self) -> f64 {
        self.0.max_right_curvature_per_m()
    }
    fn project(&self, point_m: Vector2<f64>, s_guess_m: f64) -> Projection {
        self.0.project(point_m, s_guess_m)
    }
    fn project_global(&self, point_m: Vector2<f64>) -> Projection {
        self.0.project_global(point_m)
    }
}

#[test]
fn a_path_type_from_outside_the_crate_builds_but_never_fits_a_shared_table() {
    let config = StrategyConfig::new(1e-3, 3.0);
    let path = Wrapped(circle());
    // Same targets as the circle it wraps: the convenience constructor works as before.
    let own = Strategy::new(&arm(), &path, &orientation(), config).unwrap();
    let circle_table = EntryTable::new(&arm(), &circle(), &orientation(), &config).unwrap();
    assert_eq!(own.target_count(), circle_table.target_count());
    // Its key cannot be compared, so no table is taken for it, not even its own.
    assert!(!own.entries().fits(&arm(), &path, &orientation(), &config));
    assert!(!circle_table.fits(&arm(), &path, &orientation(), &config));
    let refused = Strategy::with_entries(
        &arm(),
        &path,
        &orientation(),
        config,
        Arc::clone(own.entries()),
    );
    assert!(refused.is_err());
}
