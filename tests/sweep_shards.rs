//! Sharded sweeps through the binary: the parts of `--shard K/N`, merged by `dnmm sweep merge`,
//! equal row for row (but `wall_s`) what one `dnmm sweep` writes, failed rows and both engines
//! included; `merge` refuses parts of two sweeps, a missing or duplicated run and a cut-short
//! part with exit code 2 and a message naming the file; the Slurm and Kubernetes scripts of
//! `tools/cluster` split a sweep so that it merges whole. This is what lets a sweep run on many
//! machines and still be one result.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

mod common;

use common::{BIN, dnmm, stderr, sweep_rows as rows};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A small sweep with failed runs (a negative link) and both engines: 6 runs, 10 rows.
const GRID: &[&str] = &[
    "--scenario",
    "bounded-orientation",
    "--engine",
    "both",
    "--duration",
    "0.3",
    "--set",
    "arm.link_lengths_m[2]=0.2,-0.1,0.3",
    "--set",
    "arm.controller.lambda_l_per_s=0.5,1.0",
];

fn sweep(extra: &[&str], out: &Path) {
    sweep_of(GRID, extra, out);
}

fn sweep_of(grid: &[&str], extra: &[&str], out: &Path) {
    let mut args = vec!["sweep"];
    args.extend(grid);
    args.extend(extra);
    args.extend(["--quiet", "--out", out.to_str().unwrap()]);
    let o = dnmm(&args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
}

fn merge(parts: &[&Path], out: &Path) -> std::process::Output {
    let mut args = vec!["sweep", "merge", "--quiet", "--out", out.to_str().unwrap()];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    dnmm(&args)
}

#[test]
fn shards_merge_into_what_one_sweep_writes() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.csv");
    sweep(&["--jobs", "2"], &whole);
    let reference = rows(&whole);
    assert_eq!(
        reference.len(),
        10,
        "4 runs on two engines and two failed rows"
    );
    let parts: Vec<PathBuf> = (0..4)
        .map(|k| {
            let p = dir.path().join(format!("part{k}.csv"));
            sweep(&["--jobs", "1", "--shard", &format!("{k}/4")], &p);
            p
        })
        .collect();
    // Shard 3 of 4 holds run 3 only; a shard of a finer split with no run is a header alone.
    assert_eq!(rows(&parts[3]).len(), 1, "run 3 is the failed one");
    let empty = dir.path().join("empty.csv");
    sweep(&["--shard", "9/10"], &empty);
    assert!(rows(&empty).is_empty());
    let merged = dir.path().join("merged.csv");
    let shuffled = [&parts[2], &empty, &parts[0], &parts[3], &parts[1]].map(PathBuf::as_path);
    let o = merge(&shuffled, &merged);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(rows(&merged), reference);
    let header = |p: &Path| {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .next()
            .map(str::to_owned)
    };
    assert_eq!(header(&merged), header(&whole));
}

#[test]
fn merge_refuses_what_is_not_one_whole_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    let half = |k: u32, extra: &[&str], name: &str| {
        let mut a = vec!["--shard"];
        let shard = format!("{k}/2");
        a.push(&shard);
        a.extend(extra);
        sweep(&a, &p(name));
        p(name)
    };
    let (a, b) = (half(0, &[], "a.csv"), half(1, &[], "b.csv"));
    // Another sweep with the same columns: other gains.
    let other = p("other.csv");
    let mut grid = GRID.to_vec();
    *grid.last_mut().unwrap() = "arm.controller.lambda_l_per_s=0.5,2.0";
    sweep_of(&grid, &["--shard", "1/2"], &other);
    // A part that lost one engine's row of a run.
    let lost = p("lost.csv");
    let text = std::fs::read_to_string(&b).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("5,") || !l.contains(",physical,"))
        .collect();
    assert_eq!(kept.len() + 1, text.lines().count());
    std::fs::write(&lost, kept.join("\n") + "\n").unwrap();
    let third = p("third.csv");
    sweep(&["--shard", "0/3"], &third);
    let cut = p("cut.csv");
    let text = std::fs::read_to_string(&b).unwrap();
    std::fs::write(&cut, &text[..text.len() - 10]).unwrap();
    let not_csv = p("notes.csv");
    std::fs::write(&not_csv, "hello\n").unwrap();
    let out = p("out.csv");
    for (parts, says) in [
        (vec![&a, &other], "different sweeps"),
        (
            vec![&a, &lost],
            "run 5 has rows for [ideal] where run 0 has [ideal, physical]",
        ),
        (vec![&a], "miss 3 of the sweep's 6 runs: 1, 3, 5"),
        (vec![&a, &b, &third], "run 0 is duplicated"),
        (vec![&a, &cut], "cut short"),
        (vec![&a, &not_csv], "not a dnmm sweep summary"),
        (vec![&a, &b, &p("gone.csv")], "No such file"),
    ] {
        let parts: Vec<&Path> = parts.iter().map(|p| p.as_path()).collect();
        let o = merge(&parts, &out);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{parts:?}: {err}");
        assert!(err.contains(says), "{parts:?}: {err}");
        assert!(!out.exists(), "a refused merge writes nothing");
    }
    for target in [a.clone(), dir.path().join("sub/../a.csv")] {
        std::fs::create_dir_all(dir.path().join("sub")).unwrap();
        let o = merge(&[&a, &b], &target);
        assert_eq!(o.status.code(), Some(2), "{target:?}");
        assert!(stderr(&o).contains("one of the parts"), "{}", stderr(&o));
    }
    // What an editor may do to a part is still one sweep: CRLF line ends, a blank last line.
    let edited = p("edited.csv");
    std::fs::write(&edited, text.replace('\n', "\r\n") + "\r\n").unwrap();
    let o = merge(&[&a, &edited], &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let whole = p("whole.csv");
    sweep(&[], &whole);
    assert_eq!(rows(&out), rows(&whole));
    assert!(!std::fs::read_to_string(&out).unwrap().contains('\r'));
}

#[test]
fn the_fingerprint_follows_the_runs_not_the_spelling() {
    let plan = |args: &[&str]| -> String {
        let mut all = vec!["sweep", "--plan"];
        all.extend(args);
        let o = dnmm(&all);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["sweep"].as_str().unwrap().to_owned()
    };
    let base = plan(&["--set", "limits.u1_rad_s=2,3"]);
    assert_eq!(base, plan(&["--set", "limits.u1_rad_s= 2, 3"]), "spaces");
    assert_eq!(
        base,
        plan(&["--set", "limits.u1_rad_s=2,3", "--seed", "9"]),
        "a grid has no seed"
    );
    assert_ne!(base, plan(&["--set", "limits.u1_rad_s=2,4"]));
    assert_ne!(
        base,
        plan(&["--set", "limits.u1_rad_s=2,3", "--duration", "5"])
    );
    let draws = |seed: &str| {
        plan(&[
            "--set",
            "limits.u1_rad_s=2..3",
            "--draws",
            "4",
            "--seed",
            seed,
        ])
    };
    assert_ne!(draws("1"), draws("2"), "draws depend on the seed");
}

#[test]
fn bad_shards_are_refused_and_the_plan_lists_a_shard() {
    for (shard, says) in [
        ("4/4", "must be below N"),
        ("0/0", "at least 1"),
        ("a/2", "not a whole number"),
        ("3", "not K/N"),
    ] {
        let o = dnmm(&["sweep", "--shard", shard, "--out", "/dev/null"]);
        assert_eq!(o.status.code(), Some(2), "{shard}");
        assert!(stderr(&o).contains(says), "{shard}: {}", stderr(&o));
    }
    let mut args = vec!["sweep"];
    args.extend(GRID);
    args.extend(["--shard", "1/4", "--plan"]);
    let o = dnmm(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(plan["runs"], 6);
    assert_eq!(plan["sweep"].as_str().map(str::len), Some(16));
    let runs: Vec<u64> = plan["planned"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["run"].as_u64().unwrap())
        .collect();
    assert_eq!(runs, [1, 5]);
    assert_eq!(plan["planned"][1]["values"][0], "0.3");
}

/// The value after `key:` on the first line that has it, in the job file.
fn yaml_value<'a>(text: &'a str, key: &str) -> &'a str {
    text.lines()
        .find_map(|l| l.trim().strip_prefix(key))
        .map(|v| v.split('#').next().unwrap().trim().trim_matches('"'))
        .unwrap_or_else(|| panic!("{key} missing from the job file"))
}

#[test]
fn slurm_and_kubernetes_shards_merge_whole() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.csv");
    sweep(&[], &whole);
    let run = |script: &Path, env: &[(&str, String)], parts: &Path| {
        let o = Command::new("bash")
            .arg(script)
            .args(GRID)
            .env("DNMM", BIN)
            .env("DNMM_PARTS", parts)
            .env("SLURM_SUBMIT_DIR", root)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .envs(env.iter().map(|(k, v)| (*k, v.as_str())))
            .output()
            .unwrap();
        assert!(o.status.success(), "{script:?} {env:?}: {}", stderr(&o));
    };
    let merged_parts = |parts: &Path| {
        let mut names: Vec<PathBuf> = std::fs::read_dir(parts)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        names.sort();
        let out = parts.with_extension("csv");
        let o = merge(
            &names.iter().map(PathBuf::as_path).collect::<Vec<_>>(),
            &out,
        );
        assert!(o.status.success(), "{}", stderr(&o));
        (names.len(), rows(&out))
    };
    // A Slurm array --array=1-4: task IDs 1..4, shard index from the array's minimum.
    let slurm = dir.path().join("slurm");
    for id in 1..=4 {
        let env = [
            ("SLURM_ARRAY_TASK_ID", id.to_string()),
            ("SLURM_ARRAY_TASK_MIN", "1".to_owned()),
            ("SLURM_ARRAY_TASK_COUNT", "4".to_owned()),
        ];
        run(&root.join("tools/cluster/slurm-sweep.sbatch"), &env, &slurm);
    }
    assert_eq!(merged_parts(&slurm), (4, rows(&whole)));
    // Shard 2 of 4 again, alone (`DNMM_SHARDS=4 DNMM_FIRST_TASK=0 sbatch --array=2`).
    let again = dir.path().join("again");
    let env = [
        ("SLURM_ARRAY_TASK_ID", "2".to_owned()),
        ("SLURM_ARRAY_TASK_MIN", "2".to_owned()),
        ("SLURM_ARRAY_TASK_COUNT", "1".to_owned()),
        ("DNMM_SHARDS", "4".to_owned()),
        ("DNMM_FIRST_TASK", "0".to_owned()),
    ];
    run(&root.join("tools/cluster/slurm-sweep.sbatch"), &env, &again);
    assert_eq!(
        rows(&again.join("part-2.csv")),
        rows(&slurm.join("part-2.csv"))
    );
    // An array with holes (--array=0,2) cannot be split by its count.
    let o = Command::new("bash")
        .arg(root.join("tools/cluster/dnmm-shard.sh"))
        .env("DNMM", BIN)
        .env_remove("DNMM_SHARDS")
        .envs([
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not contiguous"), "{}", stderr(&o));
    // The Kubernetes job as written: indexed, DNMM_SHARDS equal to its completions.
    let job = std::fs::read_to_string(root.join("tools/cluster/k8s-sweep-job.yaml")).unwrap();
    assert_eq!(yaml_value(&job, "completionMode:"), "Indexed");
    let completions = yaml_value(&job, "completions:");
    let shards_line = job.lines().position(|l| l.contains("DNMM_SHARDS")).unwrap();
    let shards = job.lines().nth(shards_line + 1).unwrap();
    assert_eq!(
        yaml_value(shards, "value:"),
        completions,
        "DNMM_SHARDS = completions"
    );
    assert!(job.contains(r#"command: ["dnmm-shard.sh"]"#));
    let k8s = dir.path().join("k8s");
    for index in 0..3 {
        let env = [
            ("JOB_COMPLETION_INDEX", index.to_string()),
            ("DNMM_SHARDS", "3".to_owned()),
        ];
        run(&root.join("tools/cluster/dnmm-shard.sh"), &env, &k8s);
    }
    assert_eq!(merged_parts(&k8s), (3, rows(&whole)));
    // Outside a batch system the script says what it needs.
    let o = Command::new("bash")
        .arg(root.join("tools/cluster/dnmm-shard.sh"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("JOB_COMPLETION_INDEX"),
        "{}",
        stderr(&o)
    );
}
