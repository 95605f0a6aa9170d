//! `srdqn reproduce` end to end at the tests' tiny scale (every experiment file of the paper,
//! 1,000 steps per run, one seed): every file of the report exists, its tables have one row
//! per setting and method, its claims are judged; then `srdqn report` on the same runs with
//! one run removed marks it missing and the claims that need it "not run".

use std::path::{Path, PathBuf};
use std::process::Command;

fn srdqn(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_srdqn"))
        .args(args)
        .env_remove("SRDQN_FAILPOINT")
        .output()
        .expect("srdqn runs")
}

fn experiments() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/paper")
}

/// The Markdown table rows under the `### \`name\`` heading of the final-return section.
fn table_rows(report: &str, name: &str) -> Vec<String> {
    let finals = report
        .split("## Final returns")
        .nth(1)
        .expect("final returns section");
    let section = finals
        .split(&format!("### `{name}`"))
        .nth(1)
        .unwrap_or_else(|| panic!("no table for {name}"));
    let section = section.split("\n### ").next().unwrap_or("");
    section
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| setting"))
        .map(str::to_string)
        .collect()
}

#[test]
fn tiny_reproduction_writes_every_figure_table_and_verdict() {
    let tmp = std::env::temp_dir().join(format!("srdqn-reproduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let out = tmp.join("runs");
    let exp = experiments();
    let o = srdqn(&[
        "reproduce",
        "--tiny",
        "--quiet",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--experiments",
        exp.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("59 of 59 planned runs complete; 13 of 13 figures drawn"),
        "{stderr}"
    );
    let report_dir = out.join("report");
    for f in ["report.md", "runs.csv", "final_returns.csv", "times.csv"] {
        assert!(report_dir.join(f).is_file(), "{f}");
    }
    let panels = [
        "office_DeliverCoffeeAndMail",
        "office_PatrolABC",
        "doorkey_8x8_1key",
        "doorkey_8x8_2keys",
        "doorkey_8x8_4keys",
        "doorkey_16x16_1key",
        "doorkey_16x16_2keys",
        "ablation_components",
        "ablation_epsilon",
        "ablation_rho",
        "tune_doorkey",
        "tune_office_DeliverCoffee",
        "tune_office_PatrolAB",
    ];
    let report = std::fs::read_to_string(report_dir.join("report.md")).unwrap();
    for p in panels {
        for file in [
            format!("{p}_train.png"),
            format!("{p}_train.svg"),
            format!("{p}_train_return.png"),
            format!("{p}_train_return.svg"),
            format!("{p}_eval.png"),
            format!("{p}_eval.svg"),
        ] {
            let path = report_dir.join("figures").join(&file);
            assert!(
                std::fs::metadata(&path).is_ok_and(|m| m.len() > 1000),
                "{file}"
            );
            if file.ends_with(".png") {
                assert!(report.contains(&format!("![](figures/{file})")), "{file}");
            }
        }
    }
    // One row per setting and method (the ablations with the doorkey runs they share).
    for (name, rows) in [
        ("tune_doorkey", 4),
        ("tune_office", 8),
        ("office", 12),
        ("doorkey", 15),
        ("doorkey_baselines", 9),
        ("ablation_components", 4),
        ("ablation_epsilon", 6),
        ("ablation_rho", 5),
    ] {
        let got = table_rows(&report, name);
        assert_eq!(got.len(), rows, "{name}: {got:#?}");
        assert!(
            got.iter().all(|r| r.contains("| 1/1 |")),
            "{name}: {got:#?}"
        );
    }
    assert!(report.contains("| DoorKey 16x16, 2 keys |"));
    // Every claim judged (all its runs exist), none "not run".
    let claims: Vec<&str> = report
        .lines()
        .filter(|l| l.starts_with("| ") && l.contains("**"))
        .collect();
    // Claim 6 is judged in two parts.
    assert_eq!(claims.len(), 9, "{claims:#?}");
    assert!(
        claims.iter().all(|c| !c.contains("**not run**")),
        "{claims:#?}"
    );
    let runs_csv = std::fs::read_to_string(report_dir.join("runs.csv")).unwrap();
    assert_eq!(runs_csv.lines().count(), 1 + 59);
    assert_eq!(runs_csv.matches(",complete,").count(), 59);

    // Partial results: one run removed, the report says so and judges nothing from guesses.
    std::fs::remove_dir_all(out.join("doorkey/srdqn/setting=8x8_4keys/seed0")).unwrap();
    let second = tmp.join("report2");
    let o = srdqn(&[
        "report",
        "--tiny",
        "--runs",
        out.to_str().unwrap(),
        "--out",
        second.to_str().unwrap(),
        "--experiments",
        exp.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(second.join("report.md")).unwrap();
    assert!(
        report.contains("| `doorkey` | 15 | 14 | 0 | 1 | 0 |"),
        "{report}"
    );
    let not_run: Vec<&str> = report
        .lines()
        .filter(|l| l.contains("**not run**"))
        .map(|l| l.split(" |").next().unwrap_or(""))
        .collect();
    // Claims 2, 5, 6 and 7 read DoorKey 8x8 with 4 keys' SR-DQN, and 8 every SR-DQN time.
    assert_eq!(
        not_run,
        ["| 2", "| 5", "| 6a", "| 6b", "| 7", "| 8"],
        "{report}"
    );
    assert!(
        table_rows(&report, "doorkey")
            .iter()
            .any(|r| r.contains("0/1 (not run)"))
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// Run outside the repository's root, `report` and `reproduce` say where they looked for the
/// experiment files and that `--experiments DIR` chooses another folder.
#[test]
fn outside_the_repository_the_error_names_the_folder_and_the_option() {
    let tmp = std::env::temp_dir().join(format!("srdqn-report-where-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    for args in [&["report"][..], &["reproduce", "--tiny", "--quiet"]] {
        let o = Command::new(env!("CARGO_BIN_EXE_srdqn"))
            .args(args)
            .current_dir(&tmp)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(65), "{args:?}: {stderr}");
        assert!(
            stderr.contains("cannot read experiments/paper/")
                && stderr.contains("read from experiments/paper")
                && stderr.contains(&tmp.display().to_string())
                && stderr.contains("--experiments DIR"),
            "{args:?}: {stderr}"
        );
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
    }
    // Nothing was run or written.
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0);
    std::fs::remove_dir_all(&tmp).unwrap();
}
