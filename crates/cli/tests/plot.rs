//! `srdqn plot` end to end on synthetic run folders: prefix shorthand, `--metric both` file
//! names, and an error naming the bad CSV line.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn srdqn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_srdqn"))
        .args(args)
        .output()
        .expect("srdqn runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("srdqn-cli-plot-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn write_run(dir: &Path, name: &str, final_return: f64) {
    let run = dir.join(name);
    fs::create_dir_all(&run).unwrap();
    fs::write(
        run.join("evals.csv"),
        format!(
            "step,mean_return,std_return,mean_length,success_rate\n100,0,0,50,0\n200,{final_return},0,20,1\n"
        ),
    )
    .unwrap();
    fs::write(
        run.join("episodes.csv"),
        "step,episode,return,discounted_return,length,epsilon,mean_loss,mean_max_q,terminated,\
         advised_share,followed_share,advisor_ms,wall_time\n\
         50,1,0,0,50,1,,,0,0.5,0.2,0.1,0.01\n\
         200,2,0.5,0.1,150,0.9,0.01,0.3,1,0.5,0.2,0.1,0.02\n",
    )
    .unwrap();
}

#[test]
fn plot_both_metrics_with_prefix_shorthand() {
    let dir = temp_dir("both");
    write_run(&dir, "srdqn-seed0", 0.8);
    write_run(&dir, "srdqn-seed1", 0.6);
    fs::write(dir.join("srdqn-seed0.log"), "not a run").unwrap();
    fs::write(
        dir.join("sb3-seed0.csv"),
        "step,mean_return,success_rate\n100,0.0,0.0\n200,0.4,0.5\n",
    )
    .unwrap();
    let out = dir.join("figs/curves.svg");
    let d = dir.display();
    let o = srdqn(&[
        "plot",
        "--metric",
        "both",
        "--title",
        "Synthetic",
        "--out",
        out.to_str().unwrap(),
        &format!("SR-DQN={d}/srdqn-seed*"),
        &format!("SB3={d}/sb3-seed0.csv"),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let eval = dir.join("figs/curves-eval.svg");
    let train = dir.join("figs/curves-train.svg");
    assert!(
        stdout.contains(&format!("wrote {}", eval.display())),
        "{stdout}"
    );
    assert!(
        stdout.contains(&format!("wrote {}", train.display())),
        "{stdout}"
    );
    // Final greedy return of SR-DQN: mean of 0.8 and 0.6 over the two seeds.
    assert!(
        stdout.contains("SR-DQN: 2 runs; greedy return at step 200: 0.700 ± 0.100"),
        "{stdout}"
    );
    let svg = fs::read_to_string(&eval).unwrap();
    assert!(svg.contains("SR-DQN (2 runs)") && svg.contains("SB3 (1 run)"));
    assert!(svg.contains("Synthetic (greedy evaluation)"));
    // The SB3 CSV has no training episodes: its curve is absent from the training chart.
    let svg = fs::read_to_string(&train).unwrap();
    assert!(svg.contains("SR-DQN (2 runs)") && !svg.contains("SB3 (1 run)"));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn plot_reports_the_bad_line() {
    let dir = temp_dir("bad");
    write_run(&dir, "r", 0.5);
    let evals = dir.join("r/evals.csv");
    let text = fs::read_to_string(&evals)
        .unwrap()
        .replace("200,0.5", "200,x");
    fs::write(&evals, text).unwrap();
    let out = dir.join("c.png");
    let o = srdqn(&[
        "plot",
        "--out",
        out.to_str().unwrap(),
        &format!("R={}", dir.join("r").display()),
    ]);
    assert_eq!(o.status.code(), Some(65));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains(&format!("{}:3:2:", evals.display())),
        "{stderr}"
    );
    assert!(!out.exists());
    let _ = fs::remove_dir_all(&dir);
}

/// The `srdqn plot` and `srdqn summary` commands of docs/sweeps.md and docs/results.md, run
/// as written from a folder holding runs where their patterns point (`*` in the middle of a
/// path among them).
#[test]
fn documented_plot_and_summary_commands_run_as_written() {
    let dir = temp_dir("docs");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut commands = Vec::new();
    for doc in ["docs/sweeps.md", "docs/results.md"] {
        let text = fs::read_to_string(root.join(doc)).unwrap();
        for line in text.lines() {
            for start in ["srdqn plot ", "srdqn summary "] {
                let Some(at) = line.find(start) else { continue };
                // To the end of the inline code, or of the command before its comment.
                let rest = &line[at + "srdqn ".len()..];
                let rest = rest.split('`').next().unwrap();
                let rest = rest.split("  #").next().unwrap().trim();
                commands.push(shell_words(rest));
            }
        }
    }
    let shown: Vec<String> = commands.iter().map(|c| c.join(" ")).collect();
    assert!(
        shown
            .iter()
            .any(|c| c.contains("runs/example/srdqn/*/seed*")),
        "{shown:#?}"
    );
    for command in &commands {
        // The runs the command names: each pattern made concrete (two folders for a `*` in
        // the middle of a path, seeds 0 and 1 for the last part), a summary's folder holding
        // two seeds of one variant.
        let mut expected = Vec::new();
        let mut args = command[1..].iter();
        while let Some(arg) = args.next() {
            if arg.starts_with("--") {
                args.next(); // the option's value
                continue;
            }
            let runs = match arg.split_once('=') {
                Some((label, pattern)) => {
                    let runs = concrete(pattern);
                    expected.push(format!("{label}: {} runs;", runs.len()));
                    runs
                }
                None => concrete(&format!("{arg}/dqn/seed*")),
            };
            for run in runs {
                write_run(&dir, &run, 0.5);
            }
        }
        let o = Command::new(env!("CARGO_BIN_EXE_srdqn"))
            .args(command)
            .current_dir(&dir)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{command:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        if command[0] == "plot" {
            assert!(stdout.contains("wrote "), "{command:?}: {stdout}");
            for e in &expected {
                assert!(stdout.contains(e), "{command:?}: {e}: {stdout}");
            }
        } else {
            assert!(stdout.contains("dqn (2)"), "{command:?}: {stdout}");
        }
    }
    let _ = fs::remove_dir_all(&dir);
}

/// A command line split as a shell does for the plain words and "double quotes" of the docs.
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut word, mut quoted) = (Vec::new(), String::new(), false);
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ' ' if !quoted => {
                if !word.is_empty() {
                    words.push(std::mem::take(&mut word));
                }
            }
            c => word.push(c),
        }
    }
    words.extend((!word.is_empty()).then_some(word));
    words
}

/// Two concrete paths for each `*` of a pattern: `a`/`b` in a folder's name, `0`/`1` in the
/// last part.
fn concrete(pattern: &str) -> Vec<String> {
    let parts: Vec<&str> = pattern.split('/').collect();
    let mut paths = vec![String::new()];
    for (i, part) in parts.iter().enumerate() {
        let fills: &[&str] = if !part.contains('*') {
            &[""]
        } else if i + 1 == parts.len() {
            &["0", "1"]
        } else {
            &["a", "b"]
        };
        paths = paths
            .iter()
            .flat_map(|p| {
                fills.iter().map(move |f| {
                    let part = part.replace('*', f);
                    if p.is_empty() {
                        part
                    } else {
                        format!("{p}/{part}")
                    }
                })
            })
            .collect();
    }
    paths
}

#[test]
fn summary_of_one_run_folder_is_labelled_with_its_name() {
    let dir = temp_dir("summary-one");
    write_run(&dir, "runs/x/dqn/seed3", 0.5);
    write_run(&dir, "runs/x/dqn/seed4", 0.25);
    let o = srdqn(&["summary", dir.join("runs/x/dqn/seed3").to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("  seed3 (1)"), "{stdout}");
    // Seeds right below the folder: one group, the folder's name.
    let o = srdqn(&["summary", dir.join("runs/x/dqn").to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("  dqn (2)"), "{stdout}");
    // From inside the folder, `.` is named as the folder is.
    let o = Command::new(env!("CARGO_BIN_EXE_srdqn"))
        .args(["summary", "."])
        .current_dir(dir.join("runs/x/dqn/seed4"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("  seed4 (1)"), "{stdout}");
    let _ = fs::remove_dir_all(&dir);
}

/// A chart that cannot be written is one line naming the file and the OS's reason, also for
/// root (for whom a read-only mode does not stop writes): a folder where no file can be made
/// (`/proc`), a folder below a file, and a file name that is a folder.
#[test]
fn an_unwritable_chart_is_a_one_line_error_naming_the_file() {
    let dir = temp_dir("unwritable");
    write_run(&dir, "r", 0.5);
    let run = format!("R={}", dir.join("r").display());
    fs::write(dir.join("somefile"), "a file").unwrap();
    fs::create_dir_all(dir.join("taken.png/inside")).unwrap();
    fs::create_dir_all(dir.join("taken.svg/inside")).unwrap();
    let mut cases = vec![
        (dir.join("somefile/x.png"), "somefile"),
        (dir.join("taken.png"), "taken.png"),
        (dir.join("taken.svg"), "taken.svg"),
    ];
    if Path::new("/proc/self").is_dir() {
        cases.push((
            PathBuf::from("/proc/srdqn-chart.png"),
            "/proc/srdqn-chart.png",
        ));
        cases.push((
            PathBuf::from("/proc/srdqn-chart.svg"),
            "/proc/srdqn-chart.svg",
        ));
    }
    for (out, reason) in cases {
        let o = srdqn(&["plot", "--out", out.to_str().unwrap(), &run]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(65), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.starts_with("error: "), "{stderr}");
        assert!(
            stderr.contains(reason) && stderr.contains("(os error "),
            "{stderr}"
        );
        assert!(
            !stderr.contains("Os {") && !stderr.contains("Error("),
            "{stderr}"
        );
    }
    // Nothing left behind: no temporary chart beside the folder in the way.
    let left: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    let _ = fs::remove_dir_all(&dir);
}
