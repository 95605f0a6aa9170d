//! The run library end to end: exact resume from every checkpoint, `--force` semantics,
//! foreign and damaged checkpoints refused by name, the writer's lock, sweeps' plans.

use std::path::{Path, PathBuf};

use srdqn_run::sweep::{Experiment, plan, shard};
use srdqn_run::{RunConfig, RunError, RunFolder, Silent, Start, TrainOptions, Trained, train};

const CONFIG: &str = "
seed = 5
checkpoint_freq = 700
checkpoint_secs = 0
[env]
name = \"officeworld\"
task = \"DeliverCoffee\"
[budget]
total_timesteps = 5000
[eval]
eval_freq = 2000
n_eval_episodes = 2
[agent]
learning_starts = 300
buffer_size = 10000
train_freq = 4
";

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("srdqn-run-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn config(sets: &[&str]) -> RunConfig {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    RunConfig::parse(CONFIG, "test.toml", &sets).unwrap()
}

fn fresh(force: bool) -> TrainOptions<'static> {
    TrainOptions {
        start: Start::Fresh { force },
        ..TrainOptions::default()
    }
}

/// Everything of a run folder that must be identical across reruns: config, model, evals,
/// and episodes.csv without its two timing columns.
fn learning_record(dir: &Path) -> Vec<String> {
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
    let episodes: Vec<String> = read("episodes.csv")
        .lines()
        .map(|l| l.rsplitn(3, ',').nth(2).unwrap().to_string())
        .collect();
    let model = std::fs::read(dir.join("model.bin")).unwrap();
    vec![
        read("config.toml"),
        read("evals.csv"),
        episodes.join("\n"),
        format!("model of {} bytes, crc {:08x}", model.len(), crc(&model)),
    ]
}

fn crc(bytes: &[u8]) -> u32 {
    // FNV-1a, enough to compare two files here.
    bytes.iter().fold(0x811c_9dc5u32, |h, &b| {
        (h ^ b as u32).wrapping_mul(0x0100_0193)
    })
}

fn stop_after(n: u64) -> TrainOptions<'static> {
    TrainOptions {
        start: Start::Fresh { force: true },
        stop_after_checkpoint: Some(n),
        ..TrainOptions::default()
    }
}

fn resume() -> TrainOptions<'static> {
    TrainOptions {
        start: Start::Resume,
        ..TrainOptions::default()
    }
}

#[test]
fn a_run_resumed_from_any_checkpoint_equals_the_uninterrupted_one() {
    let dir = tmp("resume");
    let c = config(&[]);
    let whole = dir.join("whole");
    train(&c, &whole, fresh(false), &mut Silent).unwrap();
    let expected = learning_record(&whole);
    let episodes_with_loss = expected[2].lines().filter(|l| l.contains('.')).count();
    assert!(episodes_with_loss > 10);
    // Checkpoints fall at every kind of episode boundary, on training rounds or not: the
    // pending loss of the next episode must survive the resume (the first episode's
    // `mean_loss` differed before).
    for k in 1..=6 {
        let piece = dir.join(format!("piece{k}"));
        let err = train(&c, &piece, stop_after(k), &mut Silent).unwrap_err();
        assert!(err.to_string().contains("--stop-at-checkpoint"), "{err}");
        let Trained::Finished(summary) = train(&c, &piece, resume(), &mut Silent).unwrap() else {
            panic!("resume trains")
        };
        assert_eq!(summary.steps, 5000);
        assert_eq!(
            learning_record(&piece),
            expected,
            "resumed after checkpoint {k}"
        );
        // Timing adds up over the pieces: the resumed wall_time column goes on increasing.
        let text = std::fs::read_to_string(piece.join("episodes.csv")).unwrap();
        let times: Vec<f64> = text
            .lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
            .collect();
        assert!(times.windows(2).all(|w| w[0] <= w[1]), "wall_time restarts");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_rm_dqn_run_resumed_from_a_checkpoint_equals_the_uninterrupted_one() {
    let dir = tmp("resume-rm");
    for (name, sets) in [
        (
            "crm",
            &[
                "reward_machine.crm=true",
                "reward_machine.shaping=true",
                "env.observation=position",
            ][..],
        ),
        ("plain", &["reward_machine.crm=false"][..]),
    ] {
        let c = config(sets);
        assert_eq!(c.method(), "RM-DQN");
        let whole = dir.join(format!("{name}-whole"));
        train(&c, &whole, fresh(false), &mut Silent).unwrap();
        let expected = learning_record(&whole);
        // The machine's reward is recorded apart: the shaped runs add non-zero rewards.
        let text = std::fs::read_to_string(whole.join("episodes.csv")).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let col = header.iter().position(|&h| h == "rm_reward").unwrap();
        let added: f64 = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(col).unwrap().parse::<f64>().unwrap())
            .sum();
        // Shaping adds γ·Φ(u′) − Φ(u) > 0 at every self-loop of state 0.
        if name == "crm" {
            assert!(added > 0.0, "{name}: no machine reward recorded");
        }
        // Same seed, same record.
        let again = dir.join(format!("{name}-again"));
        train(&c, &again, fresh(false), &mut Silent).unwrap();
        assert_eq!(learning_record(&again), expected, "{name}: rerun");
        resumed_after_checkpoints_1_and_3_equal(&c, &dir, name, &expected);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `c` in pieces, stopped at checkpoint 1 (then 3) and resumed, into `dir/NAME-pieceK`,
/// and checks that each ends with the `expected` learning record.
fn resumed_after_checkpoints_1_and_3_equal(
    c: &RunConfig,
    dir: &Path,
    name: &str,
    expected: &[String],
) {
    for k in [1, 3] {
        let piece = dir.join(format!("{name}-piece{k}"));
        train(c, &piece, stop_after(k), &mut Silent).unwrap_err();
        train(c, &piece, resume(), &mut Silent).unwrap();
        assert_eq!(
            learning_record(&piece),
            expected,
            "{name}: resumed after {k}"
        );
    }
}

#[test]
fn force_removes_every_file_of_the_old_run() {
    let dir = tmp("force");
    let run = dir.join("run");
    // Seed 0 stopped with a checkpoint, then seed 1 forced into the same folder and stopped
    // before its first checkpoint: there is nothing of seed 0's left to resume.
    train(&config(&["seed=0"]), &run, stop_after(2), &mut Silent).unwrap_err();
    assert!(run.join("checkpoint").is_dir());
    let stop = std::sync::atomic::AtomicBool::new(true);
    let options = TrainOptions {
        start: Start::Fresh { force: true },
        stop: Some(&stop),
        ..TrainOptions::default()
    };
    // Asked to stop at once: it checkpoints at its first episode end, from seed 1's config.
    let err = train(&config(&["seed=1"]), &run, options, &mut Silent).unwrap_err();
    assert!(matches!(err, RunError::Interrupted { .. }), "{err}");
    train(&config(&[]), &run, resume(), &mut Silent).unwrap();
    let whole = dir.join("whole");
    train(&config(&["seed=1"]), &whole, fresh(false), &mut Silent).unwrap();
    assert_eq!(learning_record(&run), learning_record(&whole));
    // A complete run: --force and a stop before any checkpoint leave no old model behind.
    train(&config(&["seed=2"]), &run, stop_after(1), &mut Silent).unwrap_err();
    assert!(!run.join("model.bin").exists() && !run.join("summary.json").exists());
    // Without `force` an existing run is refused, by a message that states the fact and
    // leaves the command line's options to the binary.
    let err = train(&config(&[]), &run, fresh(false), &mut Silent).unwrap_err();
    assert!(matches!(err, RunError::Exists { .. }), "{err}");
    assert!(err.to_string().contains("already holds a run"), "{err}");
    assert!(!err.to_string().contains("--"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn foreign_and_damaged_checkpoints_are_refused_by_name() {
    let dir = tmp("damaged");
    let run = dir.join("run");
    train(&config(&[]), &run, stop_after(2), &mut Silent).unwrap_err();
    let keep = std::fs::read(run.join("checkpoint/replay.bin.lz4")).unwrap();
    // One flipped byte in the replay buffer.
    let mut bytes = keep.clone();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x10;
    std::fs::write(run.join("checkpoint/replay.bin.lz4"), &bytes).unwrap();
    let err = train(&config(&[]), &run, resume(), &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("replay.bin") && err.contains("damaged"),
        "{err}"
    );
    std::fs::write(run.join("checkpoint/replay.bin.lz4"), &keep).unwrap();
    // The folder's config.toml changed under the checkpoint.
    let path = run.join("config.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replace("gamma = 0.99", "gamma = 0.9")).unwrap();
    let err = train(&config(&[]), &run, resume(), &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("state.json") && err.contains("another configuration"),
        "{err}"
    );
    std::fs::write(&path, text).unwrap();
    // Restored, it resumes.
    train(&config(&[]), &run, resume(), &mut Silent).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_second_writer_is_refused() {
    let dir = tmp("lock");
    let run = dir.join("run");
    let held = RunFolder::lock(&run).unwrap();
    let err = train(&config(&[]), &run, fresh(false), &mut Silent).unwrap_err();
    assert!(matches!(err, RunError::Locked { .. }), "{err}");
    assert!(err.to_string().contains("another srdqn process"));
    drop(held);
    train(&config(&[]), &run, fresh(false), &mut Silent).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_experiment_expands_to_deterministic_disjoint_shards() {
    let dir = tmp("plan");
    std::fs::write(dir.join("base.toml"), CONFIG).unwrap();
    std::fs::write(
        dir.join("exp.toml"),
        "base = \"base.toml\"\nseeds = [3, 4]\n[set]\n\"budget.total_timesteps\" = 1000\n\
         [variants.dqn]\n[variants.srdqn]\nadvisor.mode = \"both\"\n[axes]\n\
         \"agent.gamma\" = [0.9, 0.99]\n\"env.task\" = [\"DeliverCoffee\", \"PatrolAB\"]\n",
    )
    .unwrap();
    let exp = Experiment::load(&dir.join("exp.toml")).unwrap();
    let runs = plan(&exp, Path::new("OUT")).unwrap();
    assert_eq!(runs.len(), 2 * 2 * 2 * 2);
    assert_eq!(
        runs[0].id,
        "dqn/agent.gamma=0.9,env.task=DeliverCoffee/seed3"
    );
    assert_eq!(
        runs[15].id,
        "srdqn/agent.gamma=0.99,env.task=PatrolAB/seed4"
    );
    assert_eq!(runs[15].dir, Path::new("OUT").join(&runs[15].id));
    assert!(runs[15].config.guided() && !runs[0].config.guided());
    assert_eq!(runs[15].config.agent.gamma, 0.99);
    assert_eq!(runs[15].config.budget.total_timesteps, Some(1000));
    assert_eq!(runs[15].config.seed, 4);
    let mut ids: Vec<String> = Vec::new();
    for i in 0..3 {
        ids.extend(shard(runs.clone(), i, 3).into_iter().map(|r| r.id));
    }
    ids.sort();
    let mut all: Vec<String> = runs.iter().map(|r| r.id.clone()).collect();
    all.sort();
    assert_eq!(ids, all, "shards are disjoint and complete");
    // Named axis values label the folders with their names, in name order.
    std::fs::write(
        dir.join("named.toml"),
        "base = \"base.toml\"\nseeds = 1\n[axes.\"agent.gamma\"]\nshort = 0.9\nlong = 0.99\n",
    )
    .unwrap();
    let named = plan(
        &Experiment::load(&dir.join("named.toml")).unwrap(),
        Path::new("O"),
    )
    .unwrap();
    let ids: Vec<(&str, f64)> = named
        .iter()
        .map(|r| (r.id.as_str(), r.config.agent.gamma))
        .collect();
    assert_eq!(
        ids,
        [
            ("run/agent.gamma=long/seed0", 0.99),
            ("run/agent.gamma=short/seed0", 0.9)
        ]
    );
    // A named setting of several keys: the axis name is a label, its values sets of overrides.
    std::fs::write(
        dir.join("settings.toml"),
        "base = \"base.toml\"\nseeds = 1\n[axes.setting]\nsmall = { \"budget.total_timesteps\" = 900, \
         \"agent.gamma\" = 0.5 }\nlarge = { \"budget.total_timesteps\" = 1800 }\n",
    )
    .unwrap();
    let settings = plan(
        &Experiment::load(&dir.join("settings.toml")).unwrap(),
        Path::new("O"),
    )
    .unwrap();
    let got: Vec<(&str, Option<u64>, f64)> = settings
        .iter()
        .map(|r| {
            (
                r.id.as_str(),
                r.config.budget.total_timesteps,
                r.config.agent.gamma,
            )
        })
        .collect();
    assert_eq!(
        got,
        [
            ("run/setting=large/seed0", Some(1800), 0.99),
            ("run/setting=small/seed0", Some(900), 0.5)
        ]
    );
    std::fs::write(
        dir.join("named.toml"),
        "base = \"base.toml\"\nseeds = 1\n[axes.\"agent.gamma\"]\n\"a/b\" = 0.9\n",
    )
    .unwrap();
    let err = Experiment::load(&dir.join("named.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("a/b") && err.contains("names a folder"),
        "{err}"
    );
    // Errors name the experiment file and the key.
    std::fs::write(
        dir.join("bad.toml"),
        "base = \"base.toml\"\nseeds = 2\n[axes]\n\"agent.gama\" = [1]\n",
    )
    .unwrap();
    let exp = Experiment::load(&dir.join("bad.toml")).unwrap();
    let err = plan(&exp, Path::new("OUT")).unwrap_err().to_string();
    assert!(err.contains("bad.toml") && err.contains("gama"), "{err}");
    std::fs::write(dir.join("bad.toml"), "base = \"base.toml\"\nseeds = 0\n").unwrap();
    let issue = config_issue(Experiment::load(&dir.join("bad.toml")).map(drop));
    assert_eq!(issue.key.as_deref(), Some("seeds"), "{issue}");
    std::fs::write(dir.join("bad.toml"), "base = \"base.toml\"\nseed = 2\n").unwrap();
    let issue = config_issue(Experiment::load(&dir.join("bad.toml")).map(drop));
    assert_eq!(
        (issue.line, issue.column, issue.key.as_deref()),
        (Some(2), Some(1), Some("seed")),
        "{issue}"
    );
    assert!(
        issue.source.as_deref().unwrap().ends_with("bad.toml"),
        "{issue}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_documented_run_folder_format_is_the_one_written() {
    use srdqn_run::folder::{EPISODE_COLUMNS, EVAL_COLUMNS, SUMMARY_FIELDS, header};
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/run-folder.md"),
    )
    .unwrap();
    // Every column is documented, in the order written.
    for columns in [&EPISODE_COLUMNS[..], &EVAL_COLUMNS[..]] {
        let mut at = 0;
        for (name, _) in columns {
            let found = doc[at..].find(&format!("| `{name}` |"));
            assert!(
                found.is_some(),
                "docs/run-folder.md lacks column {name} in order"
            );
            at += found.unwrap();
        }
    }
    for (name, _) in SUMMARY_FIELDS {
        assert!(
            doc.contains(&format!("`{name}`")),
            "docs/run-folder.md lacks {name}"
        );
    }
    // And the files hold exactly those columns and fields.
    let dir = tmp("format");
    let run = dir.join("run");
    train(&config(&[]), &run, fresh(false), &mut Silent).unwrap();
    let first = |f: &str| {
        let text = std::fs::read_to_string(run.join(f)).unwrap();
        let mut lines = text.lines();
        let head = lines.next().unwrap().to_string();
        let row = lines.next().unwrap().to_string();
        (head, row)
    };
    let (head, row) = first("episodes.csv");
    assert_eq!(head, header(&EPISODE_COLUMNS));
    assert_eq!(row.split(',').count(), EPISODE_COLUMNS.len());
    let (head, row) = first("evals.csv");
    assert_eq!(head, header(&EVAL_COLUMNS));
    assert_eq!(row.split(',').count(), EVAL_COLUMNS.len());
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run.join("summary.json")).unwrap()).unwrap();
    let keys: Vec<&str> = summary
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    let mut documented: Vec<&str> = SUMMARY_FIELDS.iter().map(|(n, _)| *n).collect();
    documented.sort();
    let mut keys = keys;
    keys.sort();
    assert_eq!(keys, documented);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn paper_rules_are_chosen_by_name_and_an_sr_dqn_run_with_them_trains() {
    use srdqn_run::domain::officeworld::office_sources;
    let names = |sets: &[&str]| -> Vec<String> {
        let c = config(sets);
        use srdqn_run::domain::Domain;
        let task = srdqn_run::domain::officeworld::OfficeDomain::read_config(&c.env)
            .unwrap()
            .task;
        office_sources(c.advisor.as_ref().unwrap(), task)
            .unwrap()
            .into_iter()
            .map(|(n, _)| n)
            .collect()
    };
    assert_eq!(
        names(&["advisor.mode=both"]),
        [
            "rules/officeworld/deliver_coffee.lp (built in)",
            "rules/officeworld/action_map.lp (built in)"
        ]
    );
    assert_eq!(
        names(&["advisor.rules=paper", "env.task=PatrolAB"]),
        [
            "rules/officeworld/paper/visit_ab.lp (built in)",
            "rules/officeworld/paper/action_map.lp (built in)"
        ]
    );
    // A short SR-DQN run with the paper's rules: it completes, the advice is there on most
    // steps, and config.toml records the choice (the default is left out).
    let dir = tmp("paper-rules");
    let c = config(&["advisor.rules=paper", "advisor.mode=both"]);
    assert!(matches!(
        train(&c, &dir, fresh(false), &mut Silent).unwrap(),
        Trained::Finished(_)
    ));
    let recorded = std::fs::read_to_string(dir.join("config.toml")).unwrap();
    assert!(recorded.contains("rules = \"paper\""), "{recorded}");
    let episodes = std::fs::read_to_string(dir.join("episodes.csv")).unwrap();
    let mut lines = episodes.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "advised_share").unwrap();
    let shares: Vec<f64> = lines
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect();
    let mean = shares.iter().sum::<f64>() / shares.len() as f64;
    assert!(
        mean > 0.5,
        "mean advised share {mean} over {} episodes",
        shares.len()
    );
    let shipped = config(&["advisor.mode=both"]).to_toml().unwrap();
    assert!(!shipped.contains("rules ="), "{shipped}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_archived_run_reports_what_the_full_run_does_and_a_sweep_skips_it() {
    let root = tmp("archive");
    let dir = root.join("runs/exp/run/seed5");
    // SR-DQN, so that the advisor's time is recorded too; 5000 steps: bins of 25 steps.
    let config = config(&["advisor.mode=both"]);
    train(&config, &dir, fresh(false), &mut Silent).unwrap();
    let archived = srdqn_run::archive::archive_runs(
        &root.join("runs"),
        std::slice::from_ref(&dir),
        &root.join("kept"),
    )
    .unwrap();
    assert_eq!(archived, vec![root.join("kept/exp/run/seed5")]);
    let kept = &archived[0];
    assert!(!kept.join("model.bin").exists() && !kept.join("checkpoint").exists());
    let rows = std::fs::read_to_string(kept.join("episodes.csv")).unwrap();
    assert!(rows.lines().count() <= 201, "{} rows", rows.lines().count());
    let (full, small) = (
        srdqn_run::report::RunReport::read(&dir).unwrap(),
        srdqn_run::report::RunReport::read(kept).unwrap(),
    );
    assert!(full.episodes > 200, "a run of more episodes than bins");
    assert_eq!(
        (small.steps, small.episodes, small.complete),
        (full.steps, full.episodes, true)
    );
    assert_eq!(small.evals, full.evals);
    for (a, b) in full.tenths.iter().zip(&small.tenths) {
        let (a, b) = (a.unwrap(), b.unwrap());
        assert_eq!(a.episodes, b.episodes);
        assert!(
            (a.discounted - b.discounted).abs() < 1e-12,
            "{a:?} vs {b:?}"
        );
        assert!((a.ret - b.ret).abs() < 1e-12, "{a:?} vs {b:?}");
    }
    let (a, b) = (full.advisor_share.unwrap(), small.advisor_share.unwrap());
    assert!(
        (a - b).abs() < 1e-6 * a.max(1e-9) + 1e-9,
        "advisor share {a} vs {b}"
    );
    // The archive is a complete run for training: rerunning it into the archive skips it.
    let again = train(
        &config,
        kept,
        TrainOptions {
            start: Start::Auto,
            ..TrainOptions::default()
        },
        &mut Silent,
    )
    .unwrap();
    assert!(matches!(again, Trained::AlreadyComplete));
    assert_eq!(
        std::fs::read_to_string(kept.join("episodes.csv")).unwrap(),
        rows
    );
    std::fs::remove_dir_all(&root).unwrap();
}

/// Every `*.toml` under `dir`, recursively, in a fixed order.
fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "toml") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The configurations and experiment files the project ships are what the README and the
/// docs tell users to run: each must load, and each of its runs must pass the check `train`
/// makes before it writes anything (environment, rules, network against the observation).
#[test]
fn every_shipped_config_and_experiment_would_train() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let configs = toml_files(&root.join("configs"));
    assert!(configs.len() >= 10, "{configs:?}");
    for path in &configs {
        let config =
            RunConfig::load(path, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        srdqn_run::check(&config).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    let experiments = toml_files(&root.join("experiments"));
    assert!(experiments.len() >= 20, "{experiments:?}");
    let mut runs = 0;
    for path in &experiments {
        let exp = Experiment::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for run in
            plan(&exp, Path::new("OUT")).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        {
            let notes = srdqn_run::check(&run.config)
                .unwrap_or_else(|e| panic!("{} {}: {e}", path.display(), run.id));
            // A strict experiment (the reproduction's) would refuse rules with notes.
            assert!(
                !run.strict || notes.is_empty(),
                "{} {}: {notes:?}",
                path.display(),
                run.id
            );
            runs += 1;
        }
    }
    assert!(runs >= 100, "{runs}");
}

/// Memory of past views is for the learner of a view: an RM-DQN run, whose machine state is
/// its memory, refuses both, by key, when its configuration is read (before anything is
/// written), and when one made in code is built.
#[test]
fn a_reward_machine_run_refuses_stacked_views_and_object_memory() {
    let text = "[env]\nname = \"doorkey\"\n[reward_machine]\ncrm = false\n";
    let doorkey = |sets: &[String]| RunConfig::parse(text, "rm.toml", sets);
    let plain = doorkey(&[]).unwrap();
    assert_eq!(plain.method(), "RM-DQN");
    assert!(srdqn_run::check(&plain).is_ok());
    for (set, key) in [
        (
            "agent.extensions.frame_stack=2",
            "agent.extensions.frame_stack",
        ),
        (
            "agent.extensions.object_memory=true",
            "agent.extensions.object_memory",
        ),
    ] {
        let issue = config_issue(doorkey(&[set.to_string()]).map(drop));
        assert_eq!(issue.key.as_deref(), Some(key), "{set}: {issue}");
    }
    let mut in_code = plain.clone();
    in_code.agent.extensions.object_memory = true;
    let issue = config_issue(srdqn_run::check(&in_code).map(drop));
    assert_eq!(
        issue.key.as_deref(),
        Some("agent.extensions.object_memory"),
        "{issue}"
    );
}

/// A run whose observation remembers (stacked views, the object memory) resumes exactly: the
/// memory starts afresh with each episode, and checkpoints fall between episodes.
#[test]
fn a_run_with_stacked_views_and_object_memory_resumes_exactly() {
    let dir = tmp("resume-memory");
    let text = "seed = 3\ncheckpoint_freq = 700\ncheckpoint_secs = 0\n\
        [env]\nname = \"doorkey\"\nsize = 6\nkeys = 2\nframe_stack = 2\nobject_memory = true\n\
        [budget]\ntotal_timesteps = 4000\n[eval]\neval_freq = 2000\nn_eval_episodes = 2\n\
        [agent]\nlearning_starts = 300\ntrain_freq = 4\nobs_encoding = \"one_hot_cells\"\n\
        [advisor]\nmode = \"both\"\nrho = 0.8\n";
    let c = RunConfig::parse(text, "memory.toml", &[]).unwrap();
    let whole = dir.join("whole");
    train(&c, &whole, fresh(false), &mut Silent).unwrap();
    let expected = learning_record(&whole);
    resumed_after_checkpoints_1_and_3_equal(&c, &dir, "memory", &expected);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_loaded_policy_replays_the_runs_own_final_evaluation_on_its_wrapped_environment() {
    // A DoorKey run with two stacked views and the object memory, and an RM-DQN run: the
    // loaded network plays the environment it was trained on (wrappers and machine state
    // included), so its evaluation of the run's evaluation layouts is the run's last one.
    let dir = tmp("policy");
    let doorkey = "seed = 3\nkeep_final = \"full\"\n[env]\nname = \"doorkey\"\nsize = 5\n\
                   frame_stack = 2\nobject_memory = true\n[budget]\ntotal_timesteps = 3000\n\
                   [eval]\neval_freq = 3000\nn_eval_episodes = 4\n[agent]\nlearning_starts = 500\n\
                   obs_encoding = \"one_hot_cells\"\n";
    let office = format!("{CONFIG}[reward_machine]\ncrm = false\n");
    // Stacking applies to every domain: OfficeWorld's last two observations.
    let stacked_office = CONFIG.replace("[env]\n", "[env]\nframe_stack = 2\n");
    for (name, text) in [
        ("doorkey", doorkey.to_string()),
        ("rm", office),
        ("stacked-office", stacked_office),
    ] {
        let c = RunConfig::parse(&text, "t.toml", &[]).unwrap();
        let run = dir.join(name);
        train(&c, &run, fresh(false), &mut Silent).unwrap();
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap())
                .unwrap();
        let recorded = summary["final_eval_mean_return"].as_f64().unwrap();
        // The keys in the documented order, whatever serde_json's features in the build.
        let text = std::fs::read_to_string(run.join("summary.json")).unwrap();
        let at = |key: &str| text.find(&format!("\"{key}\"")).unwrap();
        let order = [
            "steps",
            "episodes",
            "gradient_steps",
            "seconds",
            "wall_seconds",
            "gamma",
            "method",
        ];
        assert!(order.windows(2).all(|w| at(w[0]) < at(w[1])), "{text}");
        for folder in [run.clone(), run.join("checkpoint")] {
            if !folder.exists() {
                continue;
            }
            let policy = RunFolder::load_policy(&folder).unwrap();
            let options = srdqn_run::EvalOptions {
                first: 0,
                episodes: c.eval.n_eval_episodes,
                epsilon: c.eval.epsilon,
                seed: None,
            };
            let report = policy.evaluate(options).unwrap();
            assert_eq!(report.episodes.len(), c.eval.n_eval_episodes as usize);
            assert_eq!(
                report.mean_return(),
                recorded,
                "{name}: {}",
                folder.display()
            );
        }
        // Its environment, type-erased, is the one it was trained on.
        let policy = RunFolder::load_policy(&run).unwrap();
        let env = srdqn_run::build_env(&policy.config).unwrap();
        assert_eq!(env.spec().obs_len(), policy.spec.obs_len());
    }
    assert!(dir.join("doorkey/checkpoint").is_dir(), "keep_final = full");
    // A folder without a model is refused by name.
    let e = RunFolder::load_policy(&dir).unwrap_err();
    assert!(matches!(e, RunError::NoModel { .. }), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A `Progress` that keeps the steps of the checkpoints it is told of.
#[derive(Default)]
struct Checkpoints(Vec<u64>);

impl srdqn_run::Progress for Checkpoints {
    fn checkpointed(&mut self, step: u64) {
        self.0.push(step);
    }
}

#[test]
fn progress_is_told_of_each_checkpoint_a_resume_would_read() {
    let dir = tmp("told");
    let c = config(&[]);
    let run = dir.join("run");
    let mut told = Checkpoints::default();
    train(&c, &run, stop_after(3), &mut told).unwrap_err();
    assert_eq!(told.0.len(), 3, "{:?}", told.0);
    assert!(told.0.windows(2).all(|w| w[0] < w[1]), "{:?}", told.0);
    let folder = RunFolder::lock(&run).unwrap();
    assert_eq!(folder.checkpoint_step(), told.0.last().copied());
    drop(folder);
    // A resumed run first names the checkpoint it started from.
    let mut resumed = Checkpoints::default();
    train(&c, &run, resume(), &mut resumed).unwrap();
    assert_eq!(resumed.0.first(), told.0.last());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A rule file with a typo (`do(jump)`: no such action) or no rule at all trains as plain
/// DQN with notes in its log; a strict run refuses it before writing anything, and a strict
/// experiment makes every run strict.
#[test]
fn a_strict_run_refuses_rules_that_cannot_act() {
    let dir = tmp("strict");
    let typo = dir.join("typo.lp");
    std::fs::write(&typo, "do(jump) :- at(X, Y).\n").unwrap();
    let empty = dir.join("empty.lp");
    std::fs::write(&empty, "").unwrap();
    for (policy, says) in [(&typo, "do(jump)"), (&empty, "goto(X)")] {
        let c = config(&[
            "advisor.mode=both",
            &format!("advisor.policy={}", policy.display()),
            "budget.total_timesteps=600",
        ]);
        let out = dir.join("run");
        let strict = TrainOptions {
            strict: true,
            ..fresh(true)
        };
        let err = train(&c, &out, strict, &mut Silent).unwrap_err();
        assert!(matches!(err, RunError::Rules(_)), "{err}");
        assert!(
            err.to_string().contains("strict") && err.to_string().contains(says),
            "{err}"
        );
        assert!(!out.exists(), "a refused run writes nothing");
        // Without it the run trains, its notes in run.log.
        train(&c, &out, fresh(true), &mut Silent).unwrap();
        let log = std::fs::read_to_string(out.join("run.log")).unwrap();
        assert!(log.contains("info:") && log.contains(says), "{log}");
        std::fs::remove_dir_all(&out).unwrap();
    }
    // The shipped rules pass a strict run.
    let c = config(&["advisor.mode=both", "budget.total_timesteps=600"]);
    let strict = TrainOptions {
        strict: true,
        ..fresh(true)
    };
    train(&c, &dir.join("shipped"), strict, &mut Silent).unwrap();
    // `strict = true` in an experiment file.
    std::fs::write(dir.join("base.toml"), CONFIG).unwrap();
    std::fs::write(
        dir.join("exp.toml"),
        "base = \"base.toml\"\nseeds = 1\nstrict = true\n",
    )
    .unwrap();
    let runs = plan(&Experiment::load(&dir.join("exp.toml")).unwrap(), &dir).unwrap();
    assert!(runs.iter().all(|r| r.strict));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// One experiment across environments: a variant's own `base`, its folder and id as any
/// variant's, the experiment's overrides applied to it too.
#[test]
fn a_variant_may_have_its_own_base_config() {
    let dir = tmp("variant-base");
    std::fs::write(dir.join("office.toml"), CONFIG).unwrap();
    std::fs::write(
        dir.join("doorkey.toml"),
        "[env]\nname = \"doorkey\"\nsize = 5\n[agent]\nlearning_starts = 300\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("exp.toml"),
        "base = \"office.toml\"\nseeds = 2\n[set]\n\"agent.gamma\" = 0.9\n\
         [variants.office]\n[variants.doorkey]\nbase = \"doorkey.toml\"\n\"env.keys\" = 2\n",
    )
    .unwrap();
    let runs = plan(&Experiment::load(&dir.join("exp.toml")).unwrap(), &dir).unwrap();
    let ids: Vec<&str> = runs.iter().map(|r| r.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "doorkey/seed0",
            "doorkey/seed1",
            "office/seed0",
            "office/seed1"
        ]
    );
    let names: Vec<String> = runs
        .iter()
        .map(|r| format!("{:?}", r.config.env.name))
        .collect();
    assert_eq!(names, ["Doorkey", "Doorkey", "Officeworld", "Officeworld"]);
    assert!(runs.iter().all(|r| r.config.agent.gamma == 0.9));
    assert_eq!(runs[0].config.agent.learning_starts, 300);
    // A key of the other environment's base is an error naming the run and the key.
    std::fs::write(
        dir.join("bad.toml"),
        "base = \"office.toml\"\nseeds = 1\n[variants.doorkey]\nbase = \"doorkey.toml\"\n\
         \"env.task\" = \"PatrolAB\"\n",
    )
    .unwrap();
    let err = plan(&Experiment::load(&dir.join("bad.toml")).unwrap(), &dir).unwrap_err();
    assert!(
        err.to_string().contains("doorkey/seed0") && err.to_string().contains("task"),
        "{err}"
    );
    std::fs::write(
        dir.join("bad.toml"),
        "base = \"office.toml\"\nseeds = 1\n[variants.doorkey]\nbase = 3\n",
    )
    .unwrap();
    let issue = config_issue(Experiment::load(&dir.join("bad.toml")).map(drop));
    assert_eq!(
        issue.key.as_deref(),
        Some("variants.doorkey.base"),
        "{issue}"
    );
    assert!(
        issue
            .to_string()
            .contains("[variants.doorkey] base: 3 is not"),
        "{issue}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The records of a TensorBoard event file, each without its wall time (timing: a double
/// right after the event's first tag byte), and without the `time/` scalars (timing too).
fn events_without_wall_time(path: &Path) -> Vec<Vec<u8>> {
    let bytes = std::fs::read(path).unwrap();
    let mut at = 0;
    let mut records = Vec::new();
    while at < bytes.len() {
        let len = u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()) as usize;
        let data = &bytes[at + 12..at + 12 + len];
        assert_eq!(data[0], 0x09, "an event starts with its wall time");
        if !data.windows(5).any(|w| w == b"time/") {
            records.push(data[9..].to_vec());
        }
        at += 16 + len;
    }
    assert_eq!(at, bytes.len(), "whole records only");
    records
}

/// SB3's callbacks: `best_model.bin` holds the network of the first best evaluation (it
/// plays that evaluation's mean return again), `snapshot_freq` keeps the network every N
/// steps, and the TensorBoard events of a run resumed from a checkpoint equal an
/// uninterrupted run's.
#[test]
fn best_model_snapshots_and_tensorboard_events_survive_a_resume() {
    let dir = tmp("callbacks");
    let c = config(&[
        "eval.eval_freq=500",
        "snapshot_freq=2000",
        "tensorboard=true",
    ]);
    let whole = dir.join("whole");
    train(&c, &whole, fresh(false), &mut Silent).unwrap();
    // The best evaluation, and the network that plays it.
    let evals = std::fs::read_to_string(whole.join("evals.csv")).unwrap();
    let means: Vec<f64> = evals
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(means.len() >= 10, "{evals}");
    let best = means.iter().copied().fold(f64::MIN, f64::max);
    let policy = srdqn_run::TrainedPolicy::load_model(
        &whole.join("config.toml"),
        &whole.join("best_model.bin"),
    )
    .unwrap();
    let options = srdqn_run::EvalOptions {
        first: 0,
        episodes: c.eval.n_eval_episodes,
        epsilon: 0.0,
        seed: None,
    };
    assert_eq!(policy.evaluate(options).unwrap().mean_return(), best);
    let mut snapshots: Vec<String> = std::fs::read_dir(whole.join("snapshots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    snapshots.sort();
    assert_eq!(snapshots, ["model_2000_steps.bin", "model_4000_steps.bin"]);
    let events = events_without_wall_time(&whole.join("tensorboard/events.out.tfevents.srdqn"));
    let tagged = |tag: &str| {
        events
            .iter()
            .filter(|e| e.windows(tag.len()).any(|w| w == tag.as_bytes()))
            .count()
    };
    assert_eq!(tagged("eval/mean_reward"), means.len());
    assert!(tagged("rollout/ep_rew_mean") > 5 && tagged("rollout/exploration_rate") > 5);
    // Interrupted after its second checkpoint, then resumed: the same events and models.
    let piece = dir.join("piece");
    assert!(train(&c, &piece, stop_after(2), &mut Silent).is_err());
    train(&c, &piece, resume(), &mut Silent).unwrap();
    for file in [
        "best_model.bin",
        "model.bin",
        "snapshots/model_4000_steps.bin",
    ] {
        assert_eq!(
            std::fs::read(whole.join(file)).unwrap(),
            std::fs::read(piece.join(file)).unwrap(),
            "{file}"
        );
    }
    let resumed = events_without_wall_time(&piece.join("tensorboard/events.out.tfevents.srdqn"));
    let first = events.iter().zip(&resumed).position(|(a, b)| a != b);
    assert!(
        first.is_none(),
        "event {first:?} differs: {:?} vs {:?}",
        first.map(|i| String::from_utf8_lossy(&events[i]).into_owned()),
        first.map(|i| String::from_utf8_lossy(&resumed[i]).into_owned())
    );
    // Off by default: no event file, no snapshots.
    let plain = dir.join("plain");
    train(&config(&[]), &plain, fresh(false), &mut Silent).unwrap();
    assert!(!plain.join("tensorboard").exists() && !plain.join("snapshots").exists());
    assert!(plain.join("best_model.bin").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// What a run said (`Progress::message`).
#[derive(Default)]
struct Messages(Vec<String>);

impl srdqn_run::Progress for Messages {
    fn message(&mut self, text: &str) {
        self.0.push(text.to_string());
    }
}

/// `srdqn train --resume --total-timesteps N`: a complete run trained further is the run of
/// its new configuration (the larger budget, the first budget's schedule) trained in one go —
/// from the run's checkpoint when it kept one at an episode boundary, else from the start.
#[test]
fn a_run_trained_further_equals_the_longer_run_trained_in_one_go() {
    use srdqn_dqn::Budget;
    let dir = tmp("further");
    for (keep, from) in [("full", "from its checkpoint"), ("model", "from the start")] {
        let c = config(&[&format!("keep_final={keep}")]);
        let run = dir.join(format!("run-{keep}"));
        train(&c, &run, fresh(false), &mut Silent).unwrap();
        let mut said = Messages::default();
        let Trained::Finished(summary) = srdqn_run::train_further(
            &run,
            Budget::Timesteps(8000),
            TrainOptions::default(),
            &mut said,
        )
        .unwrap() else {
            panic!("trained further")
        };
        assert_eq!(summary.steps, 8000);
        let text = said.0.join("\n");
        assert!(text.contains(from), "{keep}: {text}");
        assert!(
            text.contains("epsilon keeps the schedule of 5000 env steps"),
            "{text}"
        );
        let longer = RunConfig::load(&run.join("config.toml"), &[]).unwrap();
        assert_eq!(
            (
                longer.budget.total_timesteps,
                longer.budget.schedule_timesteps
            ),
            (Some(8000), Some(5000))
        );
        let once = dir.join(format!("once-{keep}"));
        train(&longer, &once, fresh(false), &mut Silent).unwrap();
        assert_eq!(learning_record(&run), learning_record(&once), "{keep}");
    }
    // Not more than it has: refused by name; a folder without a run: refused.
    let e = srdqn_run::train_further(
        &dir.join("run-full"),
        Budget::Timesteps(8000),
        TrainOptions::default(),
        &mut Silent,
    )
    .unwrap_err();
    assert!(e.to_string().contains("needs more env steps"), "{e}");
    let e = srdqn_run::train_further(
        &dir.join("run-full"),
        Budget::Episodes(900),
        TrainOptions::default(),
        &mut Silent,
    )
    .unwrap_err();
    assert!(e.to_string().contains("[budget]"), "{e}");
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    assert!(
        srdqn_run::train_further(
            &dir.join("empty"),
            Budget::Timesteps(9000),
            TrainOptions::default(),
            &mut Silent,
        )
        .is_err()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The configuration issue of a result that must be one.
fn config_issue(result: Result<(), RunError>) -> srdqn_run::ConfigIssue {
    match result {
        Err(RunError::Config(issue)) => issue,
        other => panic!("expected a configuration error, got {other:?}"),
    }
}
