//! The `srdqn` binary end to end: determinism of `train`, exact `--resume`, config errors,
//! `env replay` against the recorded MiniGrid traces, `eval`.

use std::path::Path;
use std::process::{Command, Output};

fn srdqn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_srdqn"))
        .args(args)
        .output()
        .expect("srdqn runs")
}

const CONFIG: &str = r#"
seed = 5
checkpoint_freq = 1500
[env]
name = "officeworld"
task = "DeliverCoffee"
[budget]
total_timesteps = 6000
[eval]
eval_freq = 2000
n_eval_episodes = 3
[agent]
learning_starts = 500
buffer_size = 10000
"#;

/// The CSV without its timing columns (the last two of episodes.csv).
fn metrics(dir: &Path, file: &str) -> String {
    let text = std::fs::read_to_string(dir.join(file)).unwrap();
    text.lines()
        .map(|l| match file {
            "episodes.csv" => {
                let cut = l.rfind(',').unwrap();
                &l[..l[..cut].rfind(',').unwrap()]
            }
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `srdqn train --resume --out DIR`, which must succeed (`context` names the case).
fn resume(dir: &Path, context: &str) {
    let o = srdqn(&[
        "train",
        "--resume",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "{context}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn train_is_deterministic_and_resumes_exactly() {
    let tmp = std::env::temp_dir().join(format!("srdqn-cli-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let config = tmp.join("run.toml");
    std::fs::write(&config, CONFIG).unwrap();
    let c = config.to_str().unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = tmp.join(name);
        let mut args = vec![
            "train",
            "--config",
            c,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        (srdqn(&args), out)
    };
    let (a, out_a) = run("a", &[]);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let (b, out_b) = run("b", &[]);
    assert!(b.status.success());
    for f in ["episodes.csv", "evals.csv"] {
        assert_eq!(
            metrics(&out_a, f),
            metrics(&out_b, f),
            "{f}: same seed, same bytes"
        );
    }
    assert_eq!(
        std::fs::read(out_a.join("model.bin")).unwrap(),
        std::fs::read(out_b.join("model.bin")).unwrap()
    );

    // A crash right after the second checkpoint, then --resume.
    let (c1, out_c) = run("c", &["--stop-at-checkpoint", "2"]);
    assert!(!c1.status.success());
    assert!(String::from_utf8_lossy(&c1.stderr).contains("stopped after checkpoint 2"));
    let partial = metrics(&out_c, "episodes.csv");
    assert!(partial.lines().count() < metrics(&out_a, "episodes.csv").lines().count());
    resume(&out_c, "");
    for f in ["episodes.csv", "evals.csv"] {
        assert_eq!(
            metrics(&out_a, f),
            metrics(&out_c, f),
            "{f}: resumed = uninterrupted"
        );
    }
    assert_eq!(
        std::fs::read(out_a.join("model.bin")).unwrap(),
        std::fs::read(out_c.join("model.bin")).unwrap()
    );

    // An existing run is not overwritten; a finished one cannot be resumed.
    let (again, _) = run("a", &[]);
    assert_eq!(again.status.code(), Some(65));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let done = srdqn(&[
        "train",
        "--resume",
        "--quiet",
        "--out",
        out_a.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&done.stderr).contains("already complete"));
    assert!(String::from_utf8_lossy(&done.stderr).contains("--total-timesteps"));

    // eval reads the run folder.
    let eval = srdqn(&[
        "eval",
        "--checkpoint",
        out_a.to_str().unwrap(),
        "--episodes",
        "2",
    ]);
    assert!(eval.status.success());
    assert!(String::from_utf8_lossy(&eval.stdout).contains("over 2 greedy episodes"));
    // --json: the loops, and where they closed, add up.
    let eval = srdqn(&[
        "eval",
        "--checkpoint",
        out_a.to_str().unwrap(),
        "--episodes",
        "6",
        "--quiet",
        "--json",
    ]);
    assert!(eval.status.success());
    let summary: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    let by_state = summary["looped_by_state"].as_object().unwrap();
    let closed: u64 = by_state.values().map(|n| n.as_u64().unwrap()).sum();
    assert_eq!(closed, summary["looped"].as_u64().unwrap());
    // A few thousand steps leave a network that loops: the breakdown is not vacuous.
    assert!(closed > 0, "{summary}");
    // This is OfficeWorld: a state says what the agent holds and has visited.
    for state in by_state.keys() {
        assert!(
            state.contains("coffee") && state.contains("visited"),
            "{state}"
        );
    }

    // A finished run trained further: its config now says the new budget and the old schedule.
    let further = srdqn(&[
        "train",
        "--resume",
        "--quiet",
        "--out",
        out_a.to_str().unwrap(),
        "--total-timesteps",
        "8000",
    ]);
    assert!(
        further.status.success(),
        "{}",
        String::from_utf8_lossy(&further.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 8000);
    let config = std::fs::read_to_string(out_a.join("config.toml")).unwrap();
    assert!(
        config.contains("total_timesteps = 8000") && config.contains("schedule_timesteps = 6000"),
        "{config}"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn config_errors_name_file_key_and_line() {
    let tmp = std::env::temp_dir().join(format!("srdqn-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let config = tmp.join("bad.toml");
    std::fs::write(
        &config,
        "[env]\nname = \"doorkey\"\n[agent]\nlerning_rate = 0.1\n",
    )
    .unwrap();
    let out = srdqn(&[
        "train",
        "--config",
        config.to_str().unwrap(),
        "--out",
        tmp.join("o").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(65));
    let err = String::from_utf8_lossy(&out.stderr);
    // As a compiler names a place: file:line:column, then the key.
    assert!(
        err.contains(&format!(
            "{}:4:1: [agent] lerning_rate: unknown field",
            config.display()
        )),
        "{err}"
    );
    let out = srdqn(&[
        "train",
        "--set",
        "agent.gamma=7",
        "--out",
        tmp.join("o").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(65));
    assert!(String::from_utf8_lossy(&out.stderr).contains("gamma"));
    for sets in [
        &["agent.extensions.frame_stack=0"][..],
        &[
            "agent.extensions.frame_stack=2",
            "agent.extensions.obs_encoding=one_hot_cells",
            "env.observation=full",
            "advisor.mode=both",
        ],
        &["agent.extensions.obs_encoding=one_hot_cells"],
        &["agent.extensions.object_memory=true"],
        &[
            "agent.extensions.object_memory=true",
            "env.observation=full",
        ],
        &[
            "agent.extensions.object_memory=true",
            "agent.policy=CnnPolicy",
        ],
    ] {
        let mut args = vec!["train".to_string()];
        if sets.len() == 1 && sets[0] != "agent.extensions.frame_stack=0" {
            // Only DoorKey has cells to encode, or objects to remember.
            let office = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../configs/officeworld_coffee_dqn.toml");
            args.extend(["--config".to_string(), office.to_str().unwrap().to_string()]);
        }
        for s in sets {
            args.extend(["--set".to_string(), s.to_string()]);
        }
        args.extend([
            "--out".to_string(),
            tmp.join("o").to_str().unwrap().to_string(),
        ]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = srdqn(&args);
        assert_eq!(out.status.code(), Some(65), "{sets:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            [
                "frame_stack",
                "partial",
                "obs_encoding",
                "object_memory",
                "CnnPolicy"
            ]
            .iter()
            .any(|key| err.contains(key)),
            "{sets:?}: {err}"
        );
    }
    assert!(!tmp.join("o").exists(), "nothing written on bad input");
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// A rule file with a syntax error is clingo's one line, `FILE:LINE:COL: error: ...`, not
/// prefixed with a second `error:`.
#[test]
fn a_rule_syntax_error_says_error_once() {
    let tmp = std::env::temp_dir().join(format!("srdqn-syn-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let rules = tmp.join("syn.lp");
    std::fs::write(
        &rules,
        "do(left) :- notcarrying.\ndo(right) :- carrying\nx.\n",
    )
    .unwrap();
    let policy = format!("advisor.policy={}", rules.display());
    let out = srdqn(&[
        "train",
        "--set",
        "advisor.mode=both",
        "--set",
        &policy,
        "--out",
        tmp.join("o").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(65));
    let err = String::from_utf8_lossy(&out.stderr);
    let first = err.lines().next().unwrap_or("");
    assert!(
        first.starts_with(&format!("{}:3:1: error: syntax error", rules.display())),
        "{err}"
    );
    assert_eq!(err.matches("error:").count(), 1, "{err}");
    // Other errors keep their prefix.
    let out = srdqn(&["train", "--config", tmp.join("none.toml").to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: "));
    assert!(!tmp.join("o").exists(), "nothing written on bad input");
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn env_replay_reproduces_minigrid_traces() {
    let traces =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../env/tests/data/doorkey_traces.jsonl");
    let out = srdqn(&["env", "replay", traces.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ours: Vec<serde_json::Value> = String::from_utf8(out.stdout.clone())
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let theirs: Vec<serde_json::Value> = std::fs::read_to_string(&traces)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(ours.len(), 88);
    for (o, t) in ours.iter().zip(&theirs) {
        assert_eq!(o["image"], t["image"]);
        let (os, ts) = (
            o["steps"].as_array().unwrap(),
            t["steps"].as_array().unwrap(),
        );
        assert_eq!(os.len(), ts.len());
        for (a, b) in os.iter().zip(ts) {
            for key in ["image", "dir", "pos", "carrying", "terminated", "truncated"] {
                assert_eq!(a[key], b[key], "{key}");
            }
            assert!((a["reward"].as_f64().unwrap() - b["reward"].as_f64().unwrap()).abs() < 1e-9);
        }
    }
    // Same format out: the replay of MiniGrid's traces is their file, byte for byte (key
    // order, number formatting, layout fields kept as read).
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        std::fs::read_to_string(&traces).unwrap()
    );
    // The verdict, on standard error.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.ends_with("88 episodes replayed identically, 0 differed\n"),
        "{stderr}"
    );
    // Traces that our DoorKey does not replay: a recorded step's direction and the initial
    // image altered, and a line without recorded steps.
    let tmp = std::env::temp_dir().join(format!("srdqn-replay-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut lines: Vec<serde_json::Map<String, serde_json::Value>> = theirs
        .iter()
        .take(4)
        .map(|t| t.as_object().unwrap().clone())
        .collect();
    let dir = lines[1]["steps"][2]["dir"].as_u64().unwrap();
    lines[1]["steps"][2]["dir"] = ((dir + 1) % 4).into();
    lines[3]["image"][0] = 9.into();
    lines[2].remove("steps");
    let text: Vec<String> = lines
        .iter()
        .map(|l| serde_json::Value::Object(l.clone()).to_string())
        .collect();
    let altered = tmp.join("altered.jsonl");
    std::fs::write(&altered, text.join("\n") + "\n").unwrap();
    let out = srdqn(&["env", "replay", altered.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(
            "1 episode replayed identically, 2 differed (line 2: step 3: dir; line 4: \
             initial image), 1 without recorded steps to compare"
        ),
        "{stderr}"
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 4);
    std::fs::remove_dir_all(&tmp).unwrap();
    let bad = srdqn(&["env", "replay", "/nonexistent.jsonl"]);
    assert_eq!(bad.status.code(), Some(65));
}

/// MiniGrid's key/door/box/ball family, read through gzip: each line's `env` picks the
/// environment, built from the line's `seed`; the output is the file, byte for byte. A line
/// whose seed builds another layout, or with an unknown id, is caught.
#[test]
fn env_replay_reproduces_the_minigrid_family_traces_from_their_seeds() {
    let traces =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../env/tests/data/family_traces.jsonl.gz");
    let out = srdqn(&["env", "replay", traces.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.ends_with("144 episodes replayed identically, 0 differed\n"),
        "{stderr}"
    );
    let mut original = String::new();
    std::io::Read::read_to_string(
        &mut flate2::read::GzDecoder::new(std::fs::File::open(&traces).unwrap()),
        &mut original,
    )
    .unwrap();
    assert_eq!(String::from_utf8_lossy(&out.stdout), original);
    let envs: std::collections::BTreeSet<String> = original
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["env"].to_string())
        .collect();
    assert_eq!(envs.len(), 12, "{envs:?}");
    // Another seed builds another layout; an unknown id is an error naming the line.
    let tmp = std::env::temp_dir().join(format!("srdqn-replay-family-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut first: serde_json::Value =
        serde_json::from_str(original.lines().next().unwrap()).unwrap();
    first["seed"] = 1000.into();
    let altered = tmp.join("altered.jsonl");
    std::fs::write(&altered, format!("{first}\n")).unwrap();
    let out = srdqn(&["env", "replay", altered.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("(line 1: initial layout: grid)"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    first["env"] = "MiniGrid-Nothing-v0".into();
    std::fs::write(&altered, format!("{first}\n")).unwrap();
    let out = srdqn(&["env", "replay", altered.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(65));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("altered.jsonl:1") && err.contains("MiniGrid-Nothing-v0"),
        "{err}"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn sr_dqn_trains_deterministically_and_explains() {
    let tmp = std::env::temp_dir().join(format!("srdqn-sr-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let rules = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../rules/officeworld");
    let config = tmp.join("sr.toml");
    std::fs::write(
        &config,
        format!(
            "seed = 2\n[env]\nname = \"officeworld\"\n[budget]\ntotal_timesteps = 3000\n\
             [eval]\nn_eval_episodes = 2\n[agent]\nlearning_starts = 500\nbuffer_size = 5000\n\
             exploration_schedule = \"paper\"\n[advisor]\nrho = 0.8\n\
             policy = [\"{}\"]\n",
            rules.join("deliver_coffee.lp").display()
        ),
    )
    .unwrap();
    let c = config.to_str().unwrap();
    let run = |name: &str| {
        let out = tmp.join(name);
        let o = srdqn(&[
            "train",
            "--config",
            c,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("SR-DQN"));
        out
    };
    let (a, b) = (run("a"), run("b"));
    assert_eq!(metrics(&a, "episodes.csv"), metrics(&b, "episodes.csv"));
    // The advisor was consulted: some steps had advice, most of them followed it early on.
    let text = std::fs::read_to_string(a.join("episodes.csv")).unwrap();
    let advised: f64 = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(9).unwrap().parse::<f64>().unwrap())
        .sum();
    assert!(advised > 0.0);

    let out = srdqn(&[
        "explain",
        "--config",
        c,
        "--checkpoint",
        a.to_str().unwrap(),
        "--max-steps",
        "2",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "facts: coffee(coffee",
        "fired: goto(coffee",
        "fired: do(",
        "A_pi: {",
        "rescaled:",
        "chosen:",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }

    // Guided evaluation: Q rescaled by the advice.
    let out = srdqn(&[
        "eval",
        "--checkpoint",
        a.to_str().unwrap(),
        "--episodes",
        "2",
        "--guided",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("guided: Q rescaled with epsilon"));

    // A network of the right shape from another environment is explained, with a note.
    let other = tmp.join("other.toml");
    let text = std::fs::read_to_string(&config).unwrap();
    let text = text.replace(
        "name = \"officeworld\"",
        "name = \"officeworld\"\ntask = \"PatrolAB\"",
    );
    std::fs::write(&other, text).unwrap();
    let out = srdqn(&[
        "explain",
        "--config",
        other.to_str().unwrap(),
        "--checkpoint",
        a.to_str().unwrap(),
        "--max-steps",
        "1",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && err.contains("trained on another environment"),
        "{err}"
    );
    let same = srdqn(&[
        "explain",
        "--config",
        c,
        "--checkpoint",
        a.to_str().unwrap(),
        "--max-steps",
        "1",
    ]);
    assert!(!String::from_utf8_lossy(&same.stderr).contains("another environment"));

    // A rule file with an error names file, line and column.
    let bad = tmp.join("bad.lp");
    std::fs::write(&bad, "goto(X) :- coffee(X), not hasCoffee\n").unwrap();
    let bad_config = tmp.join("bad.toml");
    std::fs::write(
        &bad_config,
        format!(
            "[env]\nname = \"officeworld\"\n[advisor]\npolicy = [\"{}\"]\n",
            bad.display()
        ),
    )
    .unwrap();
    let out = srdqn(&[
        "train",
        "--config",
        bad_config.to_str().unwrap(),
        "--out",
        tmp.join("x").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(65));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.lp:2:"), "{err}");
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn observe_mode_is_dqn_step_for_step() {
    let tmp = std::env::temp_dir().join(format!("srdqn-obs-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let base = "seed = 4\n[env]\nname = \"doorkey\"\nsize = 6\nkeys = 2\nactions = \"paper\"\n\
                [budget]\ntotal_timesteps = 4000\n[eval]\nn_eval_episodes = 2\n\
                [agent]\nlearning_starts = 500\nbuffer_size = 5000\n";
    let dqn = tmp.join("dqn.toml");
    std::fs::write(&dqn, base).unwrap();
    let observe = tmp.join("observe.toml");
    std::fs::write(&observe, format!("{base}[advisor]\nmode = \"observe\"\n")).unwrap();
    let run = |config: &Path, name: &str| {
        let out = tmp.join(name);
        let o = srdqn(&[
            "train",
            "--config",
            config.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (a, b) = (run(&dqn, "dqn"), run(&observe, "observe"));
    // The learning columns (all but advised/followed shares and the timings) are identical.
    let learning = |dir: &Path| -> Vec<String> {
        std::fs::read_to_string(dir.join("episodes.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').take(9).collect::<Vec<_>>().join(","))
            .collect()
    };
    assert_eq!(learning(&a), learning(&b));
    assert_eq!(metrics(&a, "evals.csv"), metrics(&b, "evals.csv"));
    let advised: f64 = std::fs::read_to_string(b.join("episodes.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(9).unwrap().parse::<f64>().unwrap())
        .sum();
    assert!(advised > 0.0, "the advisor was consulted");
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn overhead_times_alternate_blocks_of_one_run() {
    let tmp = std::env::temp_dir().join(format!("srdqn-overhead-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let base = "seed = 2\n[env]\nname = \"doorkey\"\nsize = 6\nkeys = 2\nactions = \"paper\"\n\
                [budget]\ntotal_timesteps = 4000\n[agent]\nlearning_starts = 600\n\
                buffer_size = 5000\n";
    let with = tmp.join("srdqn.toml");
    std::fs::write(&with, format!("{base}[advisor]\nmode = \"both\"\n")).unwrap();
    let without = tmp.join("dqn.toml");
    std::fs::write(&without, base).unwrap();
    let run = |config: &Path, extra: &[&str]| {
        let mut args = vec!["overhead", "--config", config.to_str().unwrap()];
        args.extend_from_slice(extra);
        srdqn(&args)
    };

    // Blocks from the first boundary after learning_starts (1000): 1000..4000 is three pairs.
    let o = run(&with, &["--block", "500", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["pairs"], 3);
    assert_eq!(json["block"], 500);
    assert!(json["dqn_us_per_step"].as_f64().unwrap() > 0.0);
    assert!(json["dqn_with_advisor_us_per_step"].as_f64().unwrap() > 0.0);
    assert!(json["advisor_ns_per_step"].as_f64().unwrap() >= 0.0);
    assert!(json["overhead"].as_f64().unwrap().is_finite());
    assert_eq!(json["mode"], "observe");
    let o = run(&with, &["--block", "500", "--json", "--keep-mode"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (json["mode"].as_str(), json["pairs"].as_u64()),
        (Some("both"), Some(3))
    );

    let o = run(&with, &["--block", "2000"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("too few steps"), "{err}");

    let o = run(&without, &[]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no [advisor] section"), "{err}");

    let o = run(&with, &["--keep-mode", "--set", "advisor.mode=none"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("mode = \"none\"") && err.contains("never be asked"),
        "{err}"
    );

    let o = run(&with, &["--block", "0"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--block"));
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn rule_paths_follow_where_they_are_written() {
    // In the file: relative to the file's folder. With --set: relative to the current folder.
    let tmp = std::env::temp_dir().join(format!("srdqn-paths-{}", std::process::id()));
    let (conf, rules) = (tmp.join("conf"), tmp.join("rules"));
    std::fs::create_dir_all(&conf).unwrap();
    std::fs::create_dir_all(&rules).unwrap();
    let policy = "pickup(X) :- key(X), samecolor(X,Y), door(Y), notcarrying.\n";
    std::fs::write(rules.join("mine.lp"), policy).unwrap();
    let base = "[env]\nname = \"doorkey\"\nsize = 5\nactions = \"paper\"\n[budget]\n\
                total_timesteps = 300\n[eval]\nn_eval_episodes = 0\n[agent]\n\
                learning_starts = 100\nbuffer_size = 1000\n";
    // A single file (not a list) in the config, relative to it.
    std::fs::write(
        conf.join("file.toml"),
        format!("{base}[advisor]\npolicy = \"../rules/mine.lp\"\n"),
    )
    .unwrap();
    std::fs::write(conf.join("bare.toml"), base).unwrap();
    let run = |config: &str, extra: &[&str]| {
        let out = tmp.join("out");
        let mut args = vec!["train", "--config", config, "--quiet", "--force", "--out"];
        args.push(out.to_str().unwrap());
        args.extend_from_slice(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_srdqn"))
            .args(&args)
            .current_dir(&tmp)
            .output()
            .unwrap();
        let written = std::fs::read_to_string(out.join("config.toml")).unwrap_or_default();
        (o, written)
    };
    let want = std::fs::canonicalize(rules.join("mine.lp")).unwrap();
    let recorded = format!("policy = [{:?}]", want.display().to_string());
    let (o, written) = run("conf/file.toml", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(written.contains(&recorded), "{written}");
    let (o, written) = run("conf/bare.toml", &["--set", "advisor.policy=rules/mine.lp"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(written.contains(&recorded), "{written}");
    // Relative to the config's folder it would not exist: the error names key and path.
    let (o, _) = run("conf/bare.toml", &["--set", "advisor.policy=mine.lp"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("[advisor] policy") && err.contains("mine.lp"),
        "{err}"
    );
    // The shipped rules define every body atom: nothing to report.
    let (o, _) = run("conf/bare.toml", &["--set", "advisor.mode=both"]);
    assert!(o.status.success());
    assert!(!String::from_utf8_lossy(&o.stderr).contains("info:"));
    // A typo in a body makes its rule dead: reported as clingo does, with the inputs.
    std::fs::write(
        rules.join("typo.lp"),
        policy.replace("notcarrying", "notcarying"),
    )
    .unwrap();
    let (o, _) = run("conf/bare.toml", &["--set", "advisor.policy=rules/typo.lp"]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("typo.lp:1:47: info: atom does not occur in any rule head: notcarying")
            && err.contains("note: the feature map writes door/1, key/1"),
        "{err}"
    );
    std::fs::write(
        conf.join("bad.toml"),
        format!("{base}[advisor]\npolicy = 5\n"),
    )
    .unwrap();
    let (o, _) = run("conf/bad.toml", &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("conf/bad.toml:13:10: [advisor] policy: invalid type")
            && err.contains("rule file path or a list"),
        "{err}"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn bad_sizes_are_errors_not_aborts() {
    let show = srdqn(&["env", "show", "--size", "100000"]);
    assert_eq!(show.status.code(), Some(65));
    let err = String::from_utf8_lossy(&show.stderr);
    assert!(err.contains("[env] size") && err.contains("64"), "{err}");
    let train = srdqn(&[
        "train",
        "--set",
        "env.size=1000",
        "--quiet",
        "--out",
        "/nonexistent/x",
    ]);
    assert_eq!(train.status.code(), Some(65));
    let err = String::from_utf8_lossy(&train.stderr);
    assert!(err.contains("size") && err.contains("64"), "{err}");
    let train = srdqn(&[
        "train",
        "--set",
        "env.max_steps=0",
        "--quiet",
        "--out",
        "/nonexistent/x",
    ]);
    assert!(String::from_utf8_lossy(&train.stderr).contains("max_steps"));
    let plot = srdqn(&[
        "plot",
        "--bins",
        "0",
        "--out",
        "/nonexistent/x.png",
        "A=/nonexistent",
    ]);
    assert!(!plot.status.success());
    assert!(String::from_utf8_lossy(&plot.stderr).contains("at least 1"));
}

#[test]
fn sigint_and_sigterm_checkpoint_and_the_run_resumes_exactly() {
    use std::io::{BufRead, BufReader};
    let tmp = std::env::temp_dir().join(format!("srdqn-term-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let config = tmp.join("run.toml");
    let text = CONFIG
        .replace("total_timesteps = 6000", "total_timesteps = 40000")
        .replace("checkpoint_freq = 1500", "keep_final = \"full\"");
    std::fs::write(&config, text).unwrap();
    let c = config.to_str().unwrap();
    // Ctrl-C (SIGINT) and a batch scheduler's SIGTERM: each stops the run with a checkpoint.
    let mut stopped = Vec::new();
    for signal in ["-INT", "-TERM"] {
        let out = tmp.join(format!("stopped{signal}"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_srdqn"))
            .args([
                "train",
                "--config",
                c,
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ])
            .stderr(std::process::Stdio::piped())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // The run has started (its handler is installed before this line is printed).
        let mut stderr = BufReader::new(child.stderr.take().unwrap());
        let mut line = String::new();
        while stderr.read_line(&mut line).unwrap() > 0 && !line.contains("training DQN") {
            line.clear();
        }
        assert!(line.contains("training DQN"), "{line}");
        let kill = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let mut rest = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "{signal}: {rest}");
        assert!(rest.contains("--resume --out"), "{signal}: {rest}");
        assert!(out.join("checkpoint/state.json").is_file());
        assert!(!out.join("summary.json").exists());
        resume(&out, "");
        stopped.push(out);
    }
    let whole = tmp.join("whole");
    let w = srdqn(&[
        "train",
        "--config",
        c,
        "--quiet",
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(w.status.success());
    for out in &stopped {
        for f in ["episodes.csv", "evals.csv"] {
            assert_eq!(metrics(&whole, f), metrics(out, f), "{f}");
        }
    }
    // keep_final = "full": the final checkpoint stays, and eval reads it as well as the run.
    for dir in [whole.clone(), whole.join("checkpoint")] {
        let eval = srdqn(&[
            "eval",
            "--checkpoint",
            dir.to_str().unwrap(),
            "--episodes",
            "2",
        ]);
        assert!(
            eval.status.success(),
            "{}",
            String::from_utf8_lossy(&eval.stderr)
        );
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}

#[test]
fn injected_write_and_rename_failures_are_errors_and_the_run_resumes_exactly() {
    let tmp = std::env::temp_dir().join(format!("srdqn-inject-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let config = tmp.join("run.toml");
    std::fs::write(
        &config,
        CONFIG.replace("checkpoint_freq = 1500", "checkpoint_freq = 1000"),
    )
    .unwrap();
    let c = config.to_str().unwrap();
    let whole = tmp.join("whole");
    assert!(
        srdqn(&[
            "train",
            "--config",
            c,
            "--quiet",
            "--out",
            whole.to_str().unwrap()
        ])
        .status
        .success()
    );
    // A full disk while writing the buffer, a failed rename at either step of the swap, a
    // failed write of state.json, a failed row: each is an error naming the file, and the run
    // resumes from what is on disk to the uninterrupted result.
    for (point, file) in [
        ("replay-written:2:error", "replay.bin"),
        ("checkpoint-written:3:error", "state.json"),
        ("checkpoint-swapped-out:2:error", "checkpoint.tmp"),
        ("checkpoint-swapped-in:4:error", "checkpoint.old"),
        ("episode:30:error", "episodes.csv"),
    ] {
        let out = tmp.join(point.replace(':', "_"));
        let failed = Command::new(env!("CARGO_BIN_EXE_srdqn"))
            .args([
                "train",
                "--config",
                c,
                "--quiet",
                "--out",
                out.to_str().unwrap(),
            ])
            .env("SRDQN_FAILPOINT", point)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&failed.stderr);
        assert_eq!(failed.status.code(), Some(65), "{point}: {err}");
        assert!(
            err.contains(file) && err.contains("injected failure"),
            "{point}: {err}"
        );
        // No half-written checkpoint is left, and the error says which one a resume reads.
        assert!(!out.join("checkpoint.tmp").exists(), "{point}");
        let state: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("checkpoint/state.json")).unwrap())
                .unwrap();
        let hint = format!(
            "; the last checkpoint, at step {}, is kept in {}; continue with `srdqn train \
             --resume --out {}`",
            state["step"],
            out.display(),
            out.display()
        );
        assert!(err.contains(&hint), "{point}: {err}");
        resume(&out, point);
        for f in ["episodes.csv", "evals.csv"] {
            assert_eq!(metrics(&whole, f), metrics(&out, f), "{point}: {f}");
        }
        assert_eq!(
            std::fs::read(whole.join("model.bin")).unwrap(),
            std::fs::read(out.join("model.bin")).unwrap(),
            "{point}"
        );
    }
    // The first checkpoint fails: nothing of it is left, and there is none to resume from.
    let out = tmp.join("first");
    let failed = Command::new(env!("CARGO_BIN_EXE_srdqn"))
        .args([
            "train",
            "--config",
            c,
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .env("SRDQN_FAILPOINT", "replay-written:1:error")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&failed.stderr);
    assert!(err.contains("; no checkpoint was written yet"), "{err}");
    assert!(!out.join("checkpoint.tmp").exists() && !out.join("checkpoint").exists());
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// A reader that closes its end early (`srdqn ... | head`, `2>&1 | head`) ends a command
/// quietly and successfully, on standard output and on standard error alike: the pipe's read
/// end is closed before the command starts, so its first write meets it closed.
#[test]
fn a_closed_pipe_ends_commands_quietly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let traces = root.join("crates/env/tests/data/doorkey_traces.jsonl");
    let example = root.join("experiments/example.toml");
    let rules = root.join("rules/doorkey/policy.lp");
    let commands: [&[&str]; 5] = [
        &["sweep", example.to_str().unwrap(), "--plan"],
        &["env", "show", "--steps", "200"],
        &["env", "replay", traces.to_str().unwrap()],
        &["reason", rules.to_str().unwrap()],
        &["--help"],
    ];
    for args in commands {
        for closed in ["stdout", "stderr"] {
            let (reader, writer) = std::io::pipe().unwrap();
            drop(reader);
            let mut command = Command::new(env!("CARGO_BIN_EXE_srdqn"));
            command.args(args);
            if closed == "stdout" {
                command.stdout(writer).stderr(std::process::Stdio::piped());
            } else {
                command.stdout(std::process::Stdio::null()).stderr(writer);
            }
            let out = command.output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(
                !stderr.contains("panicked"),
                "{args:?}, {closed} closed: {stderr}"
            );
            // `reason` exits 10 for a satisfiable program, as clingo, when it gets that far.
            let ok = if args[0] == "reason" { [0, 10] } else { [0, 0] };
            assert!(
                ok.contains(&out.status.code().unwrap_or(-1)),
                "{args:?}, {closed} closed: {:?} {stderr}",
                out.status
            );
        }
    }
}

#[test]
fn eval_plays_the_layouts_it_is_given() {
    let dir = std::env::temp_dir().join(format!("srdqn-eval-layouts-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = dir.join("run");
    let run_s = run.to_str().unwrap();
    let o = srdqn(&[
        "train",
        "--set",
        "budget.total_timesteps=600",
        "--set",
        "agent.learning_starts=200",
        "--set",
        "eval.eval_freq=600",
        "--set",
        "env.max_steps=20",
        "--out",
        run_s,
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let eval = |extra: &[&str]| {
        let mut args = vec!["eval", "--checkpoint", run_s, "--render"];
        args.extend_from_slice(extra);
        let o = srdqn(&args);
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    // The layouts of episodes 3 and 4 are layouts 2..4, seeds eval_seed(seed, 2..4).
    let (code, all, _) = eval(&["--episodes", "4"]);
    assert_eq!(code, Some(0));
    let (code, some, _) = eval(&["--layouts", "2..4"]);
    assert_eq!(code, Some(0));
    let seed_line = |text: &str, episode: u64| {
        text.lines()
            .find(|l| l.starts_with(&format!("episode {episode} (seed ")))
            .map(str::to_string)
    };
    for episode in [3, 4] {
        assert_eq!(
            seed_line(&all, episode),
            seed_line(&some, episode),
            "{some}"
        );
        assert!(seed_line(&all, episode).is_some());
    }
    assert_eq!(seed_line(&some, 1), None, "layouts 0 and 1 are not played");
    assert!(some.contains("over 2 greedy episodes"), "{some}");
    // Another seed: other layouts.
    let (_, other, _) = eval(&["--episodes", "1", "--seed", "77"]);
    let first = seed_line(&all, 1).unwrap();
    assert_ne!(seed_line(&other, 1).unwrap(), first);
    // No episodes, an empty or reversed range, and both options at once are refused.
    for bad in [
        &["--episodes", "0"][..],
        &["--layouts", "4..4"],
        &["--layouts", "5..2"],
        &["--layouts", "x"],
        &["--layouts", "0..2", "--episodes", "3"],
    ] {
        let (code, _, stderr) = eval(bad);
        assert_eq!(code, Some(2), "{bad:?}: {stderr}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_buffer_too_large_for_memory_is_refused_before_the_folder_is_written() {
    let dir = std::env::temp_dir().join(format!("srdqn-big-buffer-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("run");
    let o = srdqn(&[
        "train",
        "--set",
        "agent.buffer_size=1000000000",
        "--set",
        "budget.total_timesteps=2000000000",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(65));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("buffer_size") && err.contains("GB"), "{err}");
    assert!(!out.exists(), "nothing written");
    // So the corrected rerun needs no --force.
    let o = srdqn(&[
        "train",
        "--set",
        "budget.total_timesteps=600",
        "--set",
        "agent.learning_starts=200",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `srdqn env show` draws a family task from `--id`, with its mission; a wrong id is an error
/// naming the key and the ids.
#[test]
fn env_show_draws_a_family_task() {
    let out = srdqn(&[
        "env",
        "show",
        "--env",
        "minigrid",
        "--id",
        "MiniGrid-KeyCorridorS3R1-v0",
        "--steps",
        "0",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.starts_with("MiniGrid-KeyCorridorS3R1-v0 (seed 0)")
            && text.contains("mission: pick up the"),
        "{text}"
    );
    let bad = srdqn(&[
        "env",
        "show",
        "--env",
        "minigrid",
        "--id",
        "MiniGrid-Nope-v0",
    ]);
    assert_eq!(bad.status.code(), Some(65));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("[env] id") && err.contains("MiniGrid-Unlock-v0"),
        "{err}"
    );
}
