//! What the viewer receives, decoded from a recording the binary wrote with `--save`: the
//! entity paths a user navigates exist for both engines, the transforms of the platform's
//! chassis and of every arm link follow the engine's state at the sampled ticks (as the CSV
//! reports it: pose of M and joint angles, put through the arm's forward kinematics here), and
//! each scalar series has one value per logged tick equal to the CSV's value at that tick; the
//! gap view is physical − ideal of the CSV's values; the contact force arrows are the CSV's
//! forces; the 2D figures exist and the figure views hide their legends; and the ghost has the
//! physical robot's dimensions.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::rrd::decode;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::collections::BTreeMap;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_dnmm");

/// v rotated by the unit quaternion q = (x, y, z, w).
fn rotate(q: &[f64], v: [f64; 3]) -> [f64; 3] {
    let (u, w) = ([q[0], q[1], q[2]], q[3]);
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [0, 1, 2].map(|i| v[i] + w * t[i] + ut[i])
}

/// The paper scenario's arm: link lengths (m) and the base [ahead of M, height] (m), as in
/// `assets/scenarios/paper-orientation.toml`.
const LINKS_M: [f64; 3] = [0.65, 0.65, 0.2];
const MOUNT_M: [f64; 2] = [0.0, 1.7];

#[test]
fn a_saved_recording_matches_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, csv) = (dir.path().join("run.rrd"), dir.path().join("run.csv"));
    let out = Command::new(BIN)
        .args([
            "run",
            "--engine",
            "both",
            "--duration",
            "0.5",
            "--log-every",
            "10",
            "--save",
            rrd.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (entities, scalars, translations, rotations) = decode(&rrd);
    for path in [
        "/world",
        "/world/ground",
        "/world/platform_path",
        "/world/ideal/platform/chassis",
        "/world/ideal/arm/link_1",
        "/world/ideal/arm_base/arm_path",
        "/world/physical/platform/chassis",
        "/world/physical/arm/link_3",
        "/world/physical/platform_trail",
        "/world/physical/arm_base/reach",
        "/plots/platform/l/ideal",
        "/plots/arm/l_m/physical",
        "/plots/inputs/u2/ideal",
        "/plots/diagnostics/roll/physical",
    ] {
        assert!(
            entities.contains_key(path),
            "missing entity {path}; have {:?}",
            entities.keys().collect::<Vec<_>>()
        );
    }
    // The layout's 3D camera follows the physical robot's arm (its reach circle).
    let eye = entities
        .keys()
        .find(|k| k.starts_with("blueprint:/view/") && k.ends_with("/EyeControls3D"));
    assert!(eye.is_some(), "the blueprint sets a 3D camera");
    // CSV rows by (engine, tick): the recording logs ticks 0, 10, 20, … (50 ticks: 0..=50).
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // The chassis' roll and pitch (rad); the ideal engine has none.
    let tilt = |row: &[String]| -> [f64; 2] {
        ["roll", "pitch"].map(|c| {
            header
                .iter()
                .position(|h| *h == c)
                .and_then(|i| row[i].parse().ok())
                .unwrap_or(0.0)
        })
    };
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    for engine in ["ideal", "physical"] {
        let csv_rows: Vec<&Vec<String>> = rows.iter().filter(|r| r[0] == engine).collect();
        assert_eq!(csv_rows.len(), 501);
        let logged: Vec<&&Vec<String>> = csv_rows.iter().step_by(10).collect();
        for (series, column) in [
            ("platform/l", "l"),
            ("arm/l_m", "l_m"),
            ("inputs/u2", "u2"),
            ("platform/theta_err", "theta_err"),
        ] {
            let values = &scalars[&format!("/plots/{series}/{engine}")];
            assert_eq!(
                values.len(),
                logged.len(),
                "{series}/{engine}: one value per logged tick"
            );
            for ((t_ns, v), row) in values.iter().zip(&logged) {
                let expected: f64 = row[col(column)].parse().unwrap();
                let t: f64 = row[col("t")].parse().unwrap();
                assert_eq!(v.len(), 1);
                assert!(
                    (v[0] - expected).abs() <= 1e-12 * (1.0 + expected.abs()),
                    "{series}/{engine} at t = {t}: {} vs {expected}",
                    v[0]
                );
                assert!(
                    (*t_ns as f64 * 1e-9 - t).abs() < 1e-6,
                    "time {t_ns} ns vs {t} s"
                );
            }
        }
        // The chassis is drawn at the engine's pose: (x, y) of M.
        let chassis = &translations[&format!("/world/{engine}/platform/chassis")];
        assert_eq!(chassis.len(), logged.len());
        for ((_, tr), row) in chassis.iter().zip(&logged) {
            let (x, y): (f64, f64) = (
                row[col("x")].parse().unwrap(),
                row[col("y")].parse().unwrap(),
            );
            assert!(
                (tr[0] - x).abs() < 1e-3 && (tr[1] - y).abs() < 1e-3,
                "{engine}: chassis at {tr:?}, M at ({x}, {y})"
            );
        }
        // Each link is drawn at its midpoint, its x axis along the link, from the engine's
        // pose, its chassis' roll and pitch (the physical chassis tilts on its sprung wheels, by
        // tenths of a degree, which at the top of the 1.7 m mast is centimetres) and the joint
        // angles. The physical links lie in planes stacked along the joint axes: millimetres.
        let tol_m = if engine == "ideal" { 1e-4 } else { 5e-3 };
        for (i, l) in LINKS_M.iter().enumerate() {
            let path = format!("/world/{engine}/arm/link_{}", i + 1);
            let (tr, rot) = (&translations[&path], &rotations[&path]);
            assert_eq!(
                tr.len(),
                logged.len(),
                "{path}: one transform per logged tick"
            );
            for ((((_, p), (_, q)), (_, m)), row) in tr.iter().zip(rot).zip(chassis).zip(&logged) {
                let v = |c: &str| -> f64 { row[col(c)].parse().unwrap() };
                let (heading, [roll, pitch]) = (v("theta"), tilt(&row[..]));
                let (mut ahead, mut up, mut angle) = (MOUNT_M[0], MOUNT_M[1], 0.0);
                for (j, lj) in LINKS_M.iter().enumerate().take(i + 1) {
                    angle += v(&format!("q{}", j + 1));
                    let part = if j == i { 0.5 * lj } else { *lj };
                    ahead += part * angle.cos();
                    up += part * angle.sin();
                }
                // Chassis frame to world: heading, then pitch (x up by `pitch`) and roll (y up
                // by `roll`); small angles, so their order does not matter here.
                let world = |c: [f64; 3]| {
                    let (fx, fz) = (c[0] - pitch * c[2], c[2] + pitch * c[0] + roll * c[1]);
                    let fy = c[1] - roll * c[2];
                    [
                        fx * heading.cos() - fy * heading.sin(),
                        fx * heading.sin() + fy * heading.cos(),
                        fz,
                    ]
                };
                let offset = world([ahead, 0.0, up - m[2]]);
                let expected = [m[0] + offset[0], m[1] + offset[1], m[2] + offset[2]];
                let axis = rotate(q, [1.0, 0.0, 0.0]);
                let along = world([angle.cos(), 0.0, angle.sin()]);
                let err = (0..3)
                    .map(|k| (p[k] - expected[k]).abs())
                    .fold(0.0, f64::max);
                let dir = (0..3)
                    .map(|k| (axis[k] - along[k]).abs())
                    .fold(0.0, f64::max);
                assert!(
                    err < tol_m && dir < 10.0 * tol_m / l,
                    "{path} at t = {}: at {p:?} along {axis:?}, expected {expected:?} along {along:?}",
                    v("t")
                );
            }
        }
    }
    // The gap view: physical − ideal at every logged tick, in mm and degrees.
    let by_engine = |engine: &str| -> Vec<&Vec<String>> {
        rows.iter().filter(|r| r[0] == engine).step_by(10).collect()
    };
    let (ideal, physical) = (by_engine("ideal"), by_engine("physical"));
    for (series, column, scale) in [
        ("gap/l_mm", "l", 1e3),
        ("gap/joints/theta_1", "q1", 180.0 / std::f64::consts::PI),
        ("gap/joints/theta_3", "q3", 180.0 / std::f64::consts::PI),
    ] {
        let values = &scalars[&format!("/plots/{series}")];
        assert_eq!(
            values.len(),
            ideal.len(),
            "{series}: one value per logged tick"
        );
        for ((_, v), (i, p)) in values.iter().zip(ideal.iter().zip(&physical)) {
            let at = |r: &Vec<String>| -> f64 { r[col(column)].parse().unwrap() };
            let expected = scale * (at(p) - at(i));
            assert!(
                (v[0] - expected).abs() <= 1e-9 * (1.0 + expected.abs()),
                "{series} at t = {}: {} vs {expected}",
                i[col("t")],
                v[0]
            );
        }
    }
    for path in [
        "/figs/platform_path/desired",
        "/figs/platform_path/physical",
        "/figs/arm_path/ideal",
        "/plots/gap/end_effector_mm",
    ] {
        assert!(entities.contains_key(path), "missing entity {path}");
    }
    // Contact forces: one arrow per rolling contact, as long as the CSV's force at the
    // viewer's scale, the wheels' pointing up.
    let arrows = arrow_vectors(&rrd, "/world/physical/contact_forces");
    let forces: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.ends_with("_force"))
        .map(|(i, _)| i)
        .collect();
    assert!(forces.len() >= 10, "{forces:?}");
    assert_eq!(
        arrows.len(),
        physical.len(),
        "one set of arrows per logged tick"
    );
    for (set, row) in arrows.iter().zip(&physical) {
        assert_eq!(set.len(), forces.len());
        for (v, &c) in set.iter().zip(&forces) {
            let expected: f64 = row[c].parse().unwrap();
            let length = v.iter().map(|x| x * x).sum::<f64>().sqrt() / dnmm_viz::ARROW_M_PER_N;
            assert!(
                (length - expected).abs() <= 1e-3 * (1.0 + expected),
                "{} at t = {}: arrow {length} N, CSV {expected} N",
                header[c],
                row[col("t")]
            );
        }
        for wheel in set[..2].iter().filter(|v| v.iter().any(|x| *x != 0.0)) {
            assert!(
                wheel[2] > 0.0,
                "a wheel's ground force points up: {wheel:?}"
            );
        }
    }
    // The figure views hide their legends: the engines' colours name them.
    let hidden = entities
        .keys()
        .filter(|k| k.starts_with("blueprint:/view/") && k.ends_with("/PlotLegend"))
        .count();
    assert!(hidden >= 10, "{hidden} views hide their legend");
}

#[test]
fn connecting_to_nobody_is_refused_not_silently_dropped() {
    let out = Command::new(BIN)
        .args([
            "run",
            "--duration",
            "0.1",
            "--connect",
            "rerun+http://127.0.0.1:1/proxy",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no Rerun viewer answers"));
}

/// The chunks of the recording's data store (the blueprint's left out).
fn recording_chunks(path: &std::path::Path) -> Vec<Chunk> {
    let file = std::fs::File::open(path).unwrap();
    DecoderApp::decode_lazy(std::io::BufReader::new(file))
        .filter_map(|msg| match msg.unwrap() {
            LogMsg::ArrowMsg(store, arrow)
                if store.kind() == rerun::external::re_log_types::StoreKind::Recording =>
            {
                Some(Chunk::from_arrow_msg(&arrow).unwrap())
            }
            _ => None,
        })
        .collect()
}

/// The arrows' vectors logged at `entity`, one list per logged time (m).
fn arrow_vectors(path: &std::path::Path, entity: &str) -> Vec<Vec<[f64; 3]>> {
    let id = rerun::Arrows3D::descriptor_vectors().component;
    let mut sets = Vec::new();
    for chunk in recording_chunks(path) {
        if chunk.entity_path().to_string() != entity {
            continue;
        }
        for row in chunk.iter_slices::<[f32; 3]>(id) {
            sets.push(row.iter().map(|v| v.map(f64::from)).collect());
        }
    }
    sets
}

/// Per entity path of the recording: the sizes its static shape was logged with (box or
/// ellipsoid half sizes, capsule length then radius), in m.
fn shape_sizes(path: &std::path::Path) -> BTreeMap<String, Vec<f64>> {
    let mut sizes = BTreeMap::new();
    let halves = [
        rerun::Boxes3D::descriptor_half_sizes().component,
        rerun::Ellipsoids3D::descriptor_half_sizes().component,
    ];
    let capsule = [
        rerun::Capsules3D::descriptor_lengths().component,
        rerun::Capsules3D::descriptor_radii().component,
    ];
    for chunk in recording_chunks(path) {
        let mut v: Vec<f64> = Vec::new();
        for id in halves {
            for row in chunk.iter_slices::<[f32; 3]>(id) {
                v.extend(row.iter().flat_map(|h| h.iter().map(|x| f64::from(*x))));
            }
        }
        for id in capsule {
            for row in chunk.iter_slices::<f32>(id) {
                v.extend(row.iter().map(|x| f64::from(*x)));
            }
        }
        if !v.is_empty() {
            sizes.insert(chunk.entity_path().to_string(), v);
        }
    }
    sizes
}

/// The ideal twin is drawn with the physical robot's dimensions, so that where the engines
/// agree the ghost overlays the robot: chassis box, drive wheels, link tubes and gear balls of
/// both engines have the same sizes in the recording.
#[test]
fn the_ghost_has_the_physical_robots_dimensions() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let out = Command::new(BIN)
        .args(["run", "--engine", "both", "--duration", "0.01", "--quiet"])
        .arg("--save")
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sizes = shape_sizes(&rrd);
    let size = |path: &str| -> &Vec<f64> {
        sizes
            .get(path)
            .unwrap_or_else(|| panic!("no shape at {path}; have {:?}", sizes.keys()))
    };
    let mut pairs: Vec<(String, String)> = [
        ("platform/chassis", "platform/chassis"),
        ("platform/left_wheel", "platform/left_wheel_1"),
        ("platform/right_wheel", "platform/right_wheel_1"),
        ("arm/gear_1_ball", "arm/gear_1_ball_1"),
        ("arm/gear_2_ball", "arm/gear_2_ball_1"),
    ]
    .map(|(a, b)| (a.to_owned(), b.to_owned()))
    .into();
    pairs.extend((1..=LINKS_M.len()).map(|i| (format!("arm/link_{i}"), format!("arm/link_{i}"))));
    for (ideal, physical) in pairs {
        let (a, b) = (
            size(&format!("/world/ideal/{ideal}")),
            size(&format!("/world/physical/{physical}")),
        );
        assert_eq!(a.len(), b.len(), "{ideal}: {a:?} vs {b:?}");
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-6, "{ideal}: ideal {a:?}, physical {b:?}");
        }
    }
    // The links are as long as the scenario says.
    for (i, l) in LINKS_M.iter().enumerate() {
        let s = size(&format!("/world/ideal/arm/link_{}", i + 1));
        assert!((s[0] - l).abs() < 1e-6, "link {}: {s:?}", i + 1);
    }
}
