//! `srdqn sweep` end to end: a grid on two threads, shards run apart and gathered, and a sweep
//! killed again and again (fault injection at every step of a checkpoint's swap and between
//! episodes) ends with the folders of an uninterrupted sweep.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn srdqn(args: &[&str], failpoint: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_srdqn"));
    c.args(args);
    match failpoint {
        Some(f) => c.env("SRDQN_FAILPOINT", f),
        None => c.env_remove("SRDQN_FAILPOINT"),
    };
    c.output().expect("srdqn runs")
}

const BASE: &str = "
checkpoint_freq = 600
checkpoint_secs = 0
[env]
name = \"officeworld\"
[budget]
total_timesteps = 3000
[eval]
eval_freq = 1500
n_eval_episodes = 2
[agent]
learning_starts = 300
buffer_size = 5000
";

const EXPERIMENT: &str = "
base = \"base.toml\"
seeds = 2
[variants.dqn]
[variants.srdqn]
\"advisor.mode\" = \"both\"
[axes]
\"agent.gamma\" = [0.9, 0.99]
";

/// Every run folder below `root` (by its id) with what must be identical across sweeps:
/// config, model, evaluations, episodes without the timing columns, the summary's counts.
fn folders(root: &Path) -> BTreeMap<String, Vec<String>> {
    fn walk(dir: &Path, root: &Path, out: &mut BTreeMap<String, Vec<String>>) {
        if dir.join("config.toml").is_file() {
            let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap_or_default();
            let episodes: Vec<String> = read("episodes.csv")
                .lines()
                .map(|l| l.rsplitn(3, ',').nth(2).unwrap_or("").to_string())
                .collect();
            let summary: serde_json::Value =
                serde_json::from_str(&read("summary.json")).unwrap_or_default();
            let model = std::fs::read(dir.join("model.bin")).unwrap_or_default();
            let id = dir.strip_prefix(root).unwrap().display().to_string();
            out.insert(
                id,
                vec![
                    read("config.toml"),
                    read("evals.csv"),
                    episodes.join("\n"),
                    format!(
                        "{} {} {}",
                        summary["steps"], summary["episodes"], summary["gradient_steps"]
                    ),
                    format!("{model:?}"),
                    format!("checkpoint left: {}", dir.join("checkpoint").exists()),
                ],
            );
            return;
        }
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, root, out);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(root, root, &mut out);
    out
}

#[test]
fn sweeps_plan_shard_and_survive_kills() {
    let tmp = std::env::temp_dir().join(format!("srdqn-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    std::fs::write(tmp.join("base.toml"), BASE).unwrap();
    let exp = tmp.join("exp.toml");
    std::fs::write(&exp, EXPERIMENT).unwrap();
    let e = exp.to_str().unwrap();
    let out = |name: &str| -> PathBuf { tmp.join(name) };

    // The plan: 2 variants × 2 values × 2 seeds, deterministic ids.
    let p = srdqn(&["sweep", e, "--out", "OUT", "--plan"], None);
    assert!(p.status.success());
    let plan = String::from_utf8(p.stdout).unwrap();
    let ids: Vec<&str> = plan
        .lines()
        .map(|l| l.split('\t').next().unwrap())
        .collect();
    assert_eq!(ids.len(), 8);
    assert_eq!(ids[0], "dqn/agent.gamma=0.9/seed0");
    assert_eq!(ids[7], "srdqn/agent.gamma=0.99/seed1");

    // One uninterrupted sweep on two threads.
    let a = out("a");
    let done = srdqn(
        &[
            "sweep",
            e,
            "--out",
            a.to_str().unwrap(),
            "--jobs",
            "2",
            "--quiet",
        ],
        None,
    );
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let expected = folders(&a);
    assert_eq!(expected.len(), 8);
    assert!(expected.values().all(|v| v[5] == "checkpoint left: false"));
    assert!(a.join(ids[7]).join("run.log").is_file());
    // Rerun: every run is complete and skipped.
    let again = srdqn(&["sweep", e, "--out", a.to_str().unwrap(), "--quiet"], None);
    assert!(String::from_utf8_lossy(&again.stderr).contains("0 trained, 8 already complete"));

    // The experiment edited (a setting that names no folder): the complete runs of the old
    // settings are neither skipped as if current nor replaced; each is an error.
    let edited = tmp.join("edited.toml");
    std::fs::write(
        &edited,
        format!("{EXPERIMENT}[set]\n\"eval.n_eval_episodes\" = 3\n"),
    )
    .unwrap();
    let r = srdqn(
        &[
            "sweep",
            edited.to_str().unwrap(),
            "--out",
            a.to_str().unwrap(),
            "--quiet",
        ],
        None,
    );
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(
        err.contains("0 trained, 0 already complete, 8 failed"),
        "{err}"
    );
    assert!(err.contains("another configuration"), "{err}");
    assert_eq!(folders(&a), expected, "nothing of the old runs changed");
    std::fs::remove_file(&edited).unwrap();
    // Three shards, each into its own tree, then gathered.
    let gathered = out("gathered");
    for i in 0..3 {
        let shard_out = out(&format!("shard{i}"));
        let s = srdqn(
            &[
                "sweep",
                e,
                "--out",
                shard_out.to_str().unwrap(),
                "--shard",
                &format!("{i}/3"),
                "--quiet",
            ],
            None,
        );
        assert!(s.status.success());
        for (id, _) in folders(&shard_out) {
            let to = gathered.join(&id);
            assert!(!to.exists(), "{id} ran in two shards");
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            std::fs::rename(shard_out.join(&id), &to).unwrap();
        }
    }
    assert_eq!(folders(&gathered), expected, "gathered shards = one sweep");

    // Killed again and again — between episodes and at every step of a checkpoint's swap —
    // and rerun until it finishes: the same folders.
    let c = out("killed");
    let points = [
        "episode:7",
        "checkpoint-written:2",
        "checkpoint-swapped-out:3",
        "checkpoint-swapped-in:2",
        "episode:30",
        "checkpoint-swapped-out:1",
        "checkpoint-written:5",
        "checkpoint-swapped-in:4",
    ];
    let mut kills = 0;
    for round in 0..40 {
        let point = points[round % points.len()];
        let r = srdqn(
            &[
                "sweep",
                e,
                "--out",
                c.to_str().unwrap(),
                "--jobs",
                "2",
                "--quiet",
            ],
            Some(point),
        );
        if r.status.success() {
            break;
        }
        assert!(
            r.status.code().is_none(),
            "killed by a signal: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        kills += 1;
    }
    assert!(
        kills >= points.len(),
        "each fault point was hit ({kills} kills)"
    );
    let last = srdqn(&["sweep", e, "--out", c.to_str().unwrap(), "--quiet"], None);
    assert!(last.status.success());
    assert_eq!(folders(&c), expected, "killed and resumed = uninterrupted");
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// A run that fails is named once on standard error (not a terminal here: the progress line
/// is hidden), and the others go on.
#[test]
fn a_failed_run_is_named_once() {
    let tmp = std::env::temp_dir().join(format!("srdqn-sweep-failed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    std::fs::write(
        tmp.join("base.toml"),
        BASE.replace("total_timesteps = 3000", "total_timesteps = 600"),
    )
    .unwrap();
    let exp = tmp.join("exp.toml");
    std::fs::write(&exp, "base = \"base.toml\"\nseeds = 2\n").unwrap();
    let out = tmp.join("out");
    // The third episode row of the whole sweep cannot be written: one run, on one thread,
    // fails there, the other does not.
    let r = srdqn(
        &[
            "sweep",
            exp.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "1",
        ],
        Some("episode:3:error"),
    );
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{err}");
    let failed: Vec<&str> = err.lines().filter(|l| l.starts_with("failed:")).collect();
    assert_eq!(failed.len(), 1, "{err}");
    assert!(
        failed[0].contains("seed0") && failed[0].contains("injected failure"),
        "{err}"
    );
    assert!(
        err.contains("1 trained, 0 already complete, 1 failed"),
        "{err}"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}
