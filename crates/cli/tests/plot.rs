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
