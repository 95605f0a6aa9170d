//! `srdqn summary`: run folders side by side — the training curve by tenth of the run (mean
//! discounted return and return over seeds), greedy evaluations, final returns, throughput.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use clap::Args;
use srdqn_run::report::{RunReport, compare};

/// Arguments of `srdqn summary`.
#[derive(Args)]
pub struct SummaryArgs {
    /// Groups of run folders: `LABEL=GLOB` (e.g. `SR-DQN=runs/x/srdqn/*/seed*`, `*` in any
    /// part of the path) or a folder holding run folders (each of its run folders found below
    /// it, grouped by the path above `seed<N>`), or one run folder (labelled with its name).
    #[arg(required = true)]
    groups: Vec<String>,
}

/// Runs `srdqn summary`.
pub fn run(args: SummaryArgs) -> anyhow::Result<ExitCode> {
    let mut groups: Vec<(String, Vec<RunReport>)> = Vec::new();
    for spec in &args.groups {
        match spec.split_once('=') {
            Some(_) => {
                let parsed = srdqn_plot::CurveSpec::parse(spec)?;
                let runs = parsed
                    .paths
                    .iter()
                    .map(|d| RunReport::read(d))
                    .collect::<Result<Vec<_>, _>>()?;
                groups.push((parsed.label, runs));
            }
            None => {
                // A sweep's folder: every run folder under it, grouped by its setting.
                let root = PathBuf::from(spec);
                let mut found = Vec::new();
                find_runs(&root, &mut found).with_context(|| format!("reading {spec}"))?;
                found.sort();
                if found.is_empty() {
                    bail!("{spec}: no run folders (with episodes.csv) below it");
                }
                for dir in found {
                    let rel = dir.strip_prefix(&root).unwrap_or(&dir);
                    let label = label(&root, rel);
                    let report = RunReport::read(&dir)?;
                    match groups.iter_mut().find(|(l, _)| *l == label) {
                        Some((_, runs)) => runs.push(report),
                        None => groups.push((label, vec![report])),
                    }
                }
            }
        }
    }
    // Through `?`, so a closed pipe (`srdqn summary ... | head`) is not a panic.
    write!(std::io::stdout().lock(), "{}", compare(&groups))?;
    Ok(ExitCode::SUCCESS)
}

/// The group of the run folder `rel` below `root`: the path above it; for a run right below
/// `root` named `seed<N>`, or `root` itself, `root`'s name; else the run's own name.
fn label(root: &Path, rel: &Path) -> String {
    if let Some(parent) = rel.parent().filter(|p| !p.as_os_str().is_empty()) {
        return parent.display().to_string();
    }
    let name = rel.to_string_lossy();
    let is_seed = name
        .strip_prefix("seed")
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
    if !name.is_empty() && !is_seed {
        return name.into_owned();
    }
    // `.` or `..` have no name of their own: the folder's real one.
    let named = root
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .or_else(|| {
            let real = root.canonicalize().ok()?;
            real.file_name().map(|n| n.to_string_lossy().into_owned())
        });
    named.unwrap_or_else(|| root.display().to_string())
}

fn find_runs(dir: &Path, found: &mut Vec<PathBuf>) -> std::io::Result<()> {
    if dir.join("episodes.csv").is_file() {
        found.push(dir.to_path_buf());
        return Ok(());
    }
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            find_runs(&path, found)?;
        }
    }
    Ok(())
}
