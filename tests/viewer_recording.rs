//! What the viewer receives, decoded from a recording the binary wrote with `--save`: the
//! entity paths a user navigates exist for both engines, the platform's chassis transform
//! follows the engine's pose at the sampled ticks (as the CSV reports it), and each scalar series
//! has one value per logged tick equal to the CSV's value at that tick.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use std::collections::BTreeMap;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_dnmm");

/// Per entity path: (time ns, values) of every row, and whether it was logged static.
type Columns = BTreeMap<String, Vec<(i64, Vec<f64>)>>;

fn decode(path: &std::path::Path) -> (BTreeMap<String, bool>, Columns, Columns) {
    let file = std::fs::File::open(path).unwrap();
    let (mut entities, mut scalars, mut translations) =
        (BTreeMap::new(), Columns::new(), Columns::new());
    for msg in DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        let msg = msg.unwrap();
        let LogMsg::ArrowMsg(store, arrow) = &msg else {
            continue;
        };
        if store.kind() != rerun::external::re_log_types::StoreKind::Recording {
            continue;
        }
        let chunk = Chunk::from_arrow_msg(arrow).unwrap();
        let path = chunk.entity_path().to_string();
        entities.insert(path.clone(), chunk.is_static());
        let times: Vec<i64> = chunk
            .timelines()
            .iter()
            .find(|(n, _)| n.as_str() == "sim_time")
            .map(|(_, c)| c.times_raw().to_vec())
            .unwrap_or_default();
        let scalar_id = rerun::Scalars::descriptor_scalars().component;
        for (i, row) in chunk.iter_slices::<f64>(scalar_id).enumerate() {
            scalars
                .entry(path.clone())
                .or_default()
                .push((times.get(i).copied().unwrap_or(-1), row.to_vec()));
        }
        let tr_id = rerun::Transform3D::descriptor_translation().component;
        for (i, row) in chunk.iter_slices::<[f32; 3]>(tr_id).enumerate() {
            let v: Vec<f64> = row
                .iter()
                .flat_map(|t| t.iter().map(|x| f64::from(*x)))
                .collect();
            translations
                .entry(path.clone())
                .or_default()
                .push((times.get(i).copied().unwrap_or(-1), v));
        }
    }
    (entities, scalars, translations)
}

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
    let (entities, scalars, translations) = decode(&rrd);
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
    // CSV rows by (engine, tick): the recording logs ticks 0, 10, 20, … (50 ticks: 0..=50).
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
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
    }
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
