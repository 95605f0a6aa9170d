//! The SR-DQN paper's reproduction (Veronese, Farinelli, Meli, AAMAS 2026): its experiment
//! files in the order they run, the scales they run at (full, `--quick`, and the tests' tiny
//! one), the figures (one per panel of the paper, plus the tuning searches), and the report:
//! run status, final-return tables with their statistics ([`srdqn_run::stats`]), the ceilings,
//! the execution-time table and a verdict per claim ([`claims`](mod@claims)), each computed by a rule the
//! report writes next to it.
//!
//! It is **not** the machinery of runs: planning, running, reading run folders, statistics and
//! ceilings are `srdqn-run`'s, which knows nothing of this paper; everything here that names an
//! experiment, a variant or a setting of `experiments/paper/` lives in this crate.
//!
//! The expected runs are the experiment files' plans ([`srdqn_run::sweep::plan`]) at the chosen
//! scale, so a missing or unfinished run is known and marked, never guessed: the report works
//! on any part of the results. Figures are drawn by the caller (the binary, with
//! `srdqn-plot`) from the run folders that [`Panel`] lists, into the files it names.

#![forbid(unsafe_code)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use srdqn_advisor::Mode;

use srdqn_env::officeworld::OfficeTask;
use srdqn_run::ceiling::Ceiling;
use srdqn_run::config::RunConfig;
use srdqn_run::folder::{EPISODES_FILE, SUMMARY_FILE};
use srdqn_run::report::RunReport;
use srdqn_run::stats;
use srdqn_run::sweep::{Experiment, PlannedRun, plan};
use srdqn_run::{ConfigIssue, RunError};

pub mod claims;
pub mod keys;

pub use keys::{GroupKey, Setting, Study, Variant};

pub use claims::{
    ACCEPTABLE_SHARE, BASELINE_VARIANTS, Baselines, CLOSE, Claim, Judgement, LEARNS_SHARE, Metric,
    OVERHEAD_PERCENT, SIMILAR, SettingCeiling, Side, Verdict, claims, variant_label,
};

/// The experiment files of the reproduction (`experiments/paper/<name>.toml`), in the order
/// they run: the tuning searches first (their results fix the base configs), then the
/// scalability studies, then the ablations ([`Study::ALL`]).
pub const EXPERIMENTS: [Study; 8] = Study::ALL;

/// The folder of the experiment files, relative to the workspace root.
pub const EXPERIMENTS_DIR: &str = "experiments/paper";

/// How large the runs are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// The experiment files as written.
    Full,
    /// `--quick`: every budget and evaluation period ÷ 10, at most 10 evaluation episodes, the
    /// first 2 seeds of each file.
    Quick,
    /// The tests' scale: 1,000 env steps per run, episodes of at most 100 steps, an evaluation
    /// of 2 episodes every 500 steps, learning from step 200, the first seed only.
    Tiny,
}

impl Scale {
    /// `full`, `quick` or `tiny`.
    pub fn name(self) -> &'static str {
        match self {
            Scale::Full => "full",
            Scale::Quick => "quick",
            Scale::Tiny => "tiny",
        }
    }

    /// The seeds run at this scale out of a file's `seeds`.
    pub fn seeds(self, seeds: &[u64]) -> Vec<u64> {
        let keep = match self {
            Scale::Full => seeds.len(),
            Scale::Quick => 2,
            Scale::Tiny => 1,
        };
        seeds.iter().copied().take(keep).collect()
    }

    /// Applies the scale's overrides to a planned run's configuration (after every override
    /// of the experiment file, its axes included), then checks it again.
    pub fn apply(self, config: &mut RunConfig) -> Result<(), ConfigIssue> {
        match self {
            Scale::Full => {}
            Scale::Quick => {
                if let Some(t) = config.budget.total_timesteps.as_mut() {
                    *t = (*t / 10).max(1);
                }
                config.eval.eval_freq = (config.eval.eval_freq / 10).max(1);
                config.eval.n_eval_episodes = config.eval.n_eval_episodes.min(10);
            }
            Scale::Tiny => {
                config.budget.total_timesteps = Some(1000);
                config.budget.episodes = None;
                config.eval.eval_freq = 500;
                config.eval.n_eval_episodes = 2;
                // Every domain's section has `max_steps`.
                config
                    .env
                    .keys
                    .insert("max_steps".into(), toml::Value::Integer(100));
                config.agent.learning_starts = config.agent.learning_starts.min(200);
                config.agent.buffer_size = config.agent.buffer_size.min(1000);
            }
        }
        config.validate()
    }
}

/// One experiment file's runs at a scale.
#[derive(Clone, Debug)]
pub struct ExperimentPlan {
    /// Its name (the file's stem, one of [`EXPERIMENTS`]).
    pub name: String,
    /// The experiment, read (`seeds` already cut to the scale).
    pub experiment: Experiment,
    /// Its runs' folder: `RUNS/<name>`.
    pub out: PathBuf,
    /// Its runs, in plan order, with the scale applied.
    pub runs: Vec<PlannedRun>,
}

/// Plans `DIR/<name>.toml` with its runs in `runs_root/<name>` at `scale`.
pub fn plan_experiment(
    experiments_dir: &Path,
    name: &str,
    runs_root: &Path,
    scale: Scale,
) -> Result<ExperimentPlan, RunError> {
    let file = experiments_dir.join(format!("{name}.toml"));
    let mut experiment = Experiment::load(&file)?;
    experiment.seeds = scale.seeds(&experiment.seeds);
    let out = runs_root.join(name);
    let mut runs = plan(&experiment, &out)?;
    for run in &mut runs {
        scale.apply(&mut run.config).map_err(|e| {
            e.in_source(format!(
                "{}: run {} at the {} scale",
                file.display(),
                run.id,
                scale.name()
            ))
        })?;
    }
    Ok(ExperimentPlan {
        name: name.to_string(),
        experiment,
        out,
        runs,
    })
}

/// Every experiment of [`EXPERIMENTS`] planned, in order.
pub fn plan_all(
    experiments_dir: &Path,
    runs_root: &Path,
    scale: Scale,
) -> Result<Vec<ExperimentPlan>, RunError> {
    EXPERIMENTS
        .iter()
        .map(|study| plan_experiment(experiments_dir, study.name(), runs_root, scale))
        .collect()
}

/// A run id's group (`variant` and `setting`, the axis part; empty without axes) and seed.
fn split_id(id: &str) -> (String, String) {
    let parts: Vec<&str> = id.split('/').collect();
    let variant = parts.first().copied().unwrap_or("").to_string();
    let setting = if parts.len() > 2 {
        parts[1..parts.len() - 1].join("/")
    } else {
        String::new()
    };
    (variant, setting)
}

/// The method a configuration runs, as the figures and tables name it.
pub fn method_of(config: &RunConfig) -> &'static str {
    match config.advisor.as_ref().map(|a| a.mode) {
        Some(Mode::Exploration) if config.reward_machine.is_none() => "SR-Exploration",
        Some(Mode::Exploitation) if config.reward_machine.is_none() => "SR-Exploitation",
        _ => config.method(),
    }
}

/// A group's method as its table row names it: OfficeWorld's SR-DQN with the shipped rules
/// apart from the one with the paper's, and each baseline variant by its own name.
fn method_label(g: &Group) -> &'static str {
    match OFFICE_SHIPPED_RULES
        .iter()
        .find(|(v, _)| v.name() == g.variant)
    {
        Some((_, label)) => label,
        None => variant_label(&g.experiment, &g.variant).unwrap_or(g.method),
    }
}

/// Where a run stands.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// `summary.json` written.
    Complete,
    /// Started (episodes recorded) but not complete: running, stopped or failed.
    Incomplete,
    /// No folder, or nothing recorded yet.
    Missing,
    /// Its files could not be read (the message names the file).
    Unreadable(String),
}

impl RunStatus {
    /// `complete`, `incomplete`, `missing` or `unreadable`.
    pub fn name(&self) -> &'static str {
        match self {
            RunStatus::Complete => "complete",
            RunStatus::Incomplete => "incomplete",
            RunStatus::Missing => "missing",
            RunStatus::Unreadable(_) => "unreadable",
        }
    }
}

/// One planned run and what its folder says.
#[derive(Clone, Debug)]
pub struct RunRecord {
    /// The experiment's name.
    pub experiment: String,
    /// The variant (method) name of the experiment file.
    pub variant: String,
    /// The axis part of the run's id (`setting=8x8_2keys`; empty without axes).
    pub setting: String,
    /// The seed.
    pub seed: u64,
    /// The method ([`method_of`]).
    pub method: &'static str,
    /// The run folder.
    pub dir: PathBuf,
    /// Where it stands.
    pub status: RunStatus,
    /// Mean discounted return of the training episodes per tenth of the run (complete runs).
    pub tenths: [Option<f64>; 10],
    /// Mean undiscounted return of the same episodes.
    pub tenths_undiscounted: [Option<f64>; 10],
    /// The last greedy evaluation's mean return (complete runs).
    pub final_eval: Option<f64>,
    /// Seconds of training (`seconds` of `summary.json`).
    pub seconds: Option<f64>,
    /// The advisor's share of the training time, timed inside the run (`advisor_ms` over
    /// `seconds`; 0 without an advisor).
    pub advisor_share: Option<f64>,
    /// Env steps done.
    pub steps: u64,
}

impl RunRecord {
    /// The final return: the mean discounted return of the training episodes that ended in
    /// the last tenth of the run's env steps.
    pub fn final_train(&self) -> Option<f64> {
        self.tenths[9]
    }

    /// The tenths under a metric.
    pub fn tenths_of(&self, metric: Metric) -> &[Option<f64>; 10] {
        match metric {
            Metric::Discounted => &self.tenths,
            Metric::Undiscounted => &self.tenths_undiscounted,
        }
    }

    fn group(&self) -> (&str, &str, &str) {
        (&self.experiment, &self.variant, &self.setting)
    }
}

/// Reads every planned run's folder.
pub fn collect(plans: &[ExperimentPlan]) -> Vec<RunRecord> {
    let mut records = Vec::new();
    for p in plans {
        for run in &p.runs {
            let (variant, setting) = split_id(&run.id);
            let mut record = RunRecord {
                experiment: p.name.clone(),
                variant,
                setting,
                seed: run.config.seed,
                method: method_of(&run.config),
                dir: run.dir.clone(),
                status: RunStatus::Missing,
                tenths: [None; 10],
                tenths_undiscounted: [None; 10],
                final_eval: None,
                seconds: None,
                advisor_share: None,
                steps: 0,
            };
            if run.dir.join(SUMMARY_FILE).is_file() {
                match RunReport::read(&run.dir) {
                    Ok(r) => {
                        record.status = RunStatus::Complete;
                        for (i, s) in r.tenths.iter().enumerate() {
                            record.tenths[i] = s.map(|s| s.discounted);
                            record.tenths_undiscounted[i] = s.map(|s| s.ret);
                        }
                        record.final_eval = r.final_eval();
                        record.seconds = r.seconds;
                        record.advisor_share = r.advisor_share;
                        record.steps = r.steps;
                    }
                    Err(e) => record.status = RunStatus::Unreadable(srdqn_run::error_chain(&e)),
                }
            } else if run.dir.join(EPISODES_FILE).is_file() {
                record.status = RunStatus::Incomplete;
            }
            records.push(record);
        }
    }
    records
}

/// Statistics of one value over the complete runs of a group.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stat {
    /// Runs with a value.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1).
    pub std: f64,
    /// 95% percentile-bootstrap interval of the mean.
    pub ci: (f64, f64),
    /// Interquartile mean.
    pub iqm: f64,
}

/// The seed of every bootstrap of the report.
pub const BOOTSTRAP_SEED: u64 = 0;

impl Stat {
    /// The statistics of `values` (non-finite ones left out); `None` for none.
    pub fn of(values: &[f64]) -> Option<Stat> {
        let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        Some(Stat {
            n: v.len(),
            mean: stats::mean(&v)?,
            std: stats::sample_std(&v)?,
            ci: stats::bootstrap_ci(&v, 0.95, stats::BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED)?,
            iqm: stats::iqm(&v)?,
        })
    }
}

/// The runs of one setting and method.
#[derive(Clone, Debug)]
pub struct Group {
    /// The experiment's name.
    pub experiment: String,
    /// The variant name.
    pub variant: String,
    /// The axis part of the ids.
    pub setting: String,
    /// The method.
    pub method: &'static str,
    /// Runs planned.
    pub planned: usize,
    /// Runs complete.
    pub complete: usize,
    /// Runs started but not complete.
    pub incomplete: usize,
    /// Final training discounted return (last tenth) over complete runs.
    pub train: Option<Stat>,
    /// Final training undiscounted return over complete runs.
    pub train_undiscounted: Option<Stat>,
    /// Last greedy evaluation over complete runs.
    pub eval: Option<Stat>,
    /// The complete runs, for the claims' per-seed comparisons.
    pub runs: Vec<RunRecord>,
    /// Mean training seconds over complete runs.
    pub seconds: Option<f64>,
    /// Mean over complete runs of the advisor's share of the training time.
    pub advisor_share: Option<f64>,
}

impl Group {
    /// Whether some run is complete (the group has numbers).
    pub fn has_numbers(&self) -> bool {
        self.complete > 0
    }

    /// One value per complete run (runs without it left out).
    fn per_run(&self, metric: Metric, f: impl Fn(&[Option<f64>; 10]) -> Option<f64>) -> Vec<f64> {
        self.runs
            .iter()
            .filter_map(|r| f(r.tenths_of(metric)))
            .filter(|x| x.is_finite())
            .collect()
    }

    /// The final returns (last tenth) of the complete runs.
    pub fn finals(&self, metric: Metric) -> Vec<f64> {
        self.per_run(metric, |t| t[9])
    }

    /// The first tenth's returns.
    pub fn first_tenths(&self, metric: Metric) -> Vec<f64> {
        self.per_run(metric, |t| t[0])
    }

    /// The mean of each run's ten tenths: the area under its curve.
    pub fn aucs(&self, metric: Metric) -> Vec<f64> {
        self.per_run(metric, |t| {
            stats::mean(&t.iter().flatten().copied().collect::<Vec<_>>())
        })
    }

    /// Each run's late oscillation: the (population) standard deviation of its last five
    /// tenths' returns.
    pub fn late_stds(&self, metric: Metric) -> Vec<f64> {
        self.per_run(metric, |t| {
            population_std(&t[5..].iter().flatten().copied().collect::<Vec<_>>())
        })
    }
}

fn population_std(v: &[f64]) -> Option<f64> {
    let m = stats::mean(v)?;
    Some((v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt())
}

/// The records grouped by experiment, variant and setting, in plan order.
pub fn groups(records: &[RunRecord]) -> Vec<Group> {
    let mut keys: Vec<(&str, &str, &str)> = Vec::new();
    for r in records {
        if !keys.contains(&r.group()) {
            keys.push(r.group());
        }
    }
    keys.into_iter()
        .map(|key| {
            let runs: Vec<&RunRecord> = records.iter().filter(|r| r.group() == key).collect();
            let done: Vec<&RunRecord> = runs
                .iter()
                .copied()
                .filter(|r| r.status == RunStatus::Complete)
                .collect();
            let pick = |f: &dyn Fn(&RunRecord) -> Option<f64>| -> Vec<f64> {
                done.iter().filter_map(|r| f(r)).collect()
            };
            Group {
                experiment: key.0.to_string(),
                variant: key.1.to_string(),
                setting: key.2.to_string(),
                method: runs[0].method,
                planned: runs.len(),
                complete: done.len(),
                incomplete: runs
                    .iter()
                    .filter(|r| r.status == RunStatus::Incomplete)
                    .count(),
                train: Stat::of(&pick(&RunRecord::final_train)),
                train_undiscounted: Stat::of(&pick(&|r| r.tenths_undiscounted[9])),
                eval: Stat::of(&pick(&|r| r.final_eval)),
                runs: done.iter().map(|r| (*r).clone()).collect(),
                seconds: stats::mean(&pick(&|r| r.seconds)),
                advisor_share: stats::mean(&pick(&|r| r.advisor_share)),
            }
        })
        .collect()
}

/// The group of `key`.
pub fn find(groups: &[Group], key: GroupKey) -> Option<&Group> {
    let setting = key.setting.id();
    groups.iter().find(|g| {
        g.experiment == key.study.name() && g.variant == key.variant.name() && g.setting == setting
    })
}

/// One line of a figure: a label and the run folders (seeds) it averages.
#[derive(Clone, Debug)]
pub struct PanelLine {
    /// The legend's label.
    pub label: String,
    /// The experiment the runs belong to.
    pub experiment: String,
    /// The variant.
    pub variant: String,
    /// The setting.
    pub setting: String,
    /// The planned run folders (some may not exist yet).
    pub dirs: Vec<PathBuf>,
}

/// One figure: a panel of the paper (or a tuning search), drawn three times — training
/// discounted return, training undiscounted return and greedy evaluation return — each as PNG
/// and SVG.
#[derive(Clone, Debug)]
pub struct Panel {
    /// File stem: `figures/<name>_train.png` and so on.
    pub name: String,
    /// The chart's title.
    pub title: String,
    /// The paper's figure this panel stands beside.
    pub paper: String,
    /// Its lines, in legend order.
    pub lines: Vec<PanelLine>,
}

/// The three charts of a panel: training discounted return (the paper's), training return
/// (undiscounted), greedy evaluation.
pub const PANEL_METRICS: [&str; 3] = ["train", "train_return", "eval"];

impl Panel {
    /// The file of a chart: `figures/<name>_<metric>.<ext>`, relative to the report.
    pub fn file(&self, metric: &str, ext: &str) -> PathBuf {
        PathBuf::from("figures").join(format!("{}_{metric}.{ext}", self.name))
    }
}

/// The line of the group `key`.
fn line(plans: &[ExperimentPlan], label: &str, key: GroupKey) -> PanelLine {
    line_of(
        plans,
        label,
        key.study.name(),
        key.variant.name(),
        &key.setting.id(),
    )
}

/// The line of a group named as the plans name it (the tuning and ablation searches, whose
/// groups are read from the plans).
fn line_of(
    plans: &[ExperimentPlan],
    label: &str,
    experiment: &str,
    variant: &str,
    setting: &str,
) -> PanelLine {
    let dirs = plans
        .iter()
        .filter(|p| p.name == experiment)
        .flat_map(|p| p.runs.iter())
        .filter(|r| split_id(&r.id) == (variant.to_string(), setting.to_string()))
        .map(|r| r.dir.clone())
        .collect();
    PanelLine {
        label: label.to_string(),
        experiment: experiment.to_string(),
        variant: variant.to_string(),
        setting: setting.to_string(),
        dirs,
    }
}

/// The groups (variant, setting) of an experiment's plan, in plan order.
fn plan_groups(plans: &[ExperimentPlan], experiment: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for p in plans.iter().filter(|p| p.name == experiment) {
        for r in &p.runs {
            let g = split_id(&r.id);
            if !out.contains(&g) {
                out.push(g);
            }
        }
    }
    out
}

/// The scalability settings: (study, setting), in the figures' order.
pub const SCALABILITY: [(Study, Setting); 7] = [
    (
        Study::Office,
        Setting::Office(OfficeTask::DeliverCoffeeAndMail),
    ),
    (Study::Office, Setting::Office(OfficeTask::PatrolABC)),
    (Study::Doorkey, Setting::DoorKey { size: 8, keys: 1 }),
    (Study::Doorkey, Setting::DoorKey { size: 8, keys: 2 }),
    (Study::Doorkey, Setting::DoorKey { size: 8, keys: 4 }),
    (Study::Doorkey, Setting::DoorKey { size: 16, keys: 1 }),
    (Study::Doorkey, Setting::DoorKey { size: 16, keys: 2 }),
];

/// The methods of the scalability studies: (variant, label).
pub const METHODS: [(Variant, &str); 3] = [
    (Variant::Dqn, "DQN"),
    (Variant::RmDqn, "RM-DQN"),
    (Variant::Srdqn, "SR-DQN"),
];

/// OfficeWorld's SR-DQN with the shipped variants of the paper's rules: (variant, label).
pub const OFFICE_SHIPPED_RULES: [(Variant, &str); 1] =
    [(Variant::SrdqnShippedRules, "SR-DQN, shipped rules")];

/// The reference setting of the ablations (DoorKey 8x8, 4 keys, of `doorkey`).
pub const ABLATION_REFERENCE: Setting = Setting::DoorKey { size: 8, keys: 4 };

/// The reference runs of the ablations: `doorkey`'s `variant` at [`ABLATION_REFERENCE`].
fn reference(variant: Variant) -> GroupKey {
    GroupKey::new(Study::Doorkey, variant, ABLATION_REFERENCE)
}

/// `f0.1_r0.3` → `ε_f = 0.1, ε_r = 0.3`.
fn epsilon_label(setting: &str) -> String {
    let value = setting.split_once('=').map_or(setting, |(_, v)| v);
    match value.strip_prefix('f').and_then(|v| v.split_once("_r")) {
        Some((f, r)) => format!("ε_f = {f}, ε_r = {r}"),
        None => value.to_string(),
    }
}

/// The figures: every panel of the paper's OfficeWorld, DoorKey and ablation figures, then
/// one per tuning search (per task for OfficeWorld).
pub fn panels(plans: &[ExperimentPlan]) -> Vec<Panel> {
    let mut out = Vec::new();
    for (study, setting) in SCALABILITY {
        out.push(Panel {
            name: format!("{}_{}", study.name(), setting.value()),
            title: setting.title(),
            paper: if study == Study::Office {
                "OfficeWorld figure".into()
            } else {
                "DoorKey figure".into()
            },
            // OfficeWorld's SR-DQN runs with the paper's rules as printed; its runs with the
            // shipped variants of those rules are drawn beside them, and so are the baselines'
            // variants where they run.
            lines: METHODS
                .iter()
                .chain(
                    OFFICE_SHIPPED_RULES
                        .iter()
                        .filter(|_| study == Study::Office),
                )
                .map(|&(v, label)| line(plans, label, GroupKey::new(study, v, setting)))
                .chain(
                    BASELINE_VARIANTS
                        .iter()
                        .filter(|(e, v, _)| {
                            plan_groups(plans, e.name())
                                .contains(&(v.name().to_string(), setting.id()))
                        })
                        .map(|&(e, v, label)| line(plans, label, GroupKey::new(e, v, setting))),
                )
                .collect(),
        });
    }
    out.push(Panel {
        name: Study::AblationComponents.name().into(),
        title: "Ablation: SR-DQN's components (DoorKey 8x8, 4 keys)".into(),
        paper: "ablation figure, left".into(),
        lines: vec![
            line(plans, "DQN", reference(Variant::Dqn)),
            line(
                plans,
                "SR-Exploration",
                GroupKey::new(
                    Study::AblationComponents,
                    Variant::Exploration,
                    Setting::None,
                ),
            ),
            line(
                plans,
                "SR-Exploitation",
                GroupKey::new(
                    Study::AblationComponents,
                    Variant::Exploitation,
                    Setting::None,
                ),
            ),
            line(plans, "SR-DQN", reference(Variant::Srdqn)),
        ],
    });
    let mut eps = vec![line(
        plans,
        "ε_f = 0.3, ε_r = 0.3",
        reference(Variant::Srdqn),
    )];
    let epsilon = Study::AblationEpsilon.name();
    for (variant, setting) in plan_groups(plans, epsilon) {
        eps.push(line_of(
            plans,
            &epsilon_label(&setting),
            epsilon,
            &variant,
            &setting,
        ));
    }
    out.push(Panel {
        name: Study::AblationEpsilon.name().into(),
        title: "Ablation: ε_f and ε_r (DoorKey 8x8, 4 keys)".into(),
        paper: "ablation figure, centre".into(),
        lines: eps,
    });
    let mut rho: Vec<(f64, PanelLine)> =
        vec![(0.8, line(plans, "ρ = 0.8", reference(Variant::Srdqn)))];
    let ablation_rho = Study::AblationRho.name();
    for (variant, setting) in plan_groups(plans, ablation_rho) {
        let value = setting.split_once('=').map_or(setting.as_str(), |(_, v)| v);
        let x = value.parse::<f64>().unwrap_or(f64::INFINITY);
        rho.push((
            x,
            line_of(
                plans,
                &format!("ρ = {value}"),
                ablation_rho,
                &variant,
                &setting,
            ),
        ));
    }
    rho.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.push(Panel {
        name: ablation_rho.into(),
        title: "Ablation: ρ (DoorKey 8x8, 4 keys)".into(),
        paper: "ablation figure, right".into(),
        lines: rho.into_iter().map(|(_, l)| l).collect(),
    });
    // The tuning searches: one panel per task.
    for experiment in [Study::TuneDoorkey.name(), Study::TuneOffice.name()] {
        let mut by_task: Vec<(String, Vec<PanelLine>)> = Vec::new();
        for (variant, setting) in plan_groups(plans, experiment) {
            let (task, rest): (Vec<&str>, Vec<&str>) = setting
                .split(',')
                .partition(|p| p.starts_with(keys::TASK_AXIS));
            let task = task.first().map_or(String::new(), |t| {
                t.trim_start_matches(keys::TASK_AXIS).to_string()
            });
            let label = rest
                .iter()
                .map(|p| p.trim_start_matches("agent."))
                .collect::<Vec<_>>()
                .join(", ");
            let l = line_of(plans, &label, experiment, &variant, &setting);
            match by_task.iter_mut().find(|(t, _)| *t == task) {
                Some((_, lines)) => lines.push(l),
                None => by_task.push((task, vec![l])),
            }
        }
        for (task, lines) in by_task {
            let (name, title) = if task.is_empty() {
                (
                    experiment.to_string(),
                    "Tuning: DQN on DoorKey 8x8, 1 key".to_string(),
                )
            } else {
                (
                    format!("{experiment}_{task}"),
                    format!("Tuning: DQN on OfficeWorld {task}"),
                )
            };
            out.push(Panel {
                name,
                title,
                paper: "the paper's tuning (not shown in the paper)".into(),
                lines,
            });
        }
    }
    out
}

/// What became of a panel's charts: `None` when drawn, else why not (no data yet).
pub type FigureOutcome = Option<String>;

fn short(setting: &str) -> &str {
    setting.split_once('=').map_or(setting, |(_, v)| v)
}

fn train_mean(g: &Group) -> f64 {
    g.train.map_or(f64::NAN, |s| s.mean)
}

/// One row of the execution-time table.
#[derive(Clone, Debug)]
pub struct TimeRow {
    /// The setting's title.
    pub setting: String,
    /// DQN's mean seconds.
    pub dqn: Option<f64>,
    /// SR-DQN's mean seconds.
    pub srdqn: Option<f64>,
    /// SR-DQN's mean advisor share of its training time (timed inside its runs).
    pub advisor_share: Option<f64>,
}

impl TimeRow {
    /// SR-DQN's increment over DQN, in percent.
    pub fn increment(&self) -> Option<f64> {
        Some(100.0 * (self.srdqn? - self.dqn?) / self.dqn?)
    }

    /// SR's own overhead in percent: the advisor's time over the rest of SR-DQN's time.
    pub fn overhead(&self) -> Option<f64> {
        self.advisor_share.map(overhead_percent)
    }
}

/// The advisor's time over the rest of the training time, in percent, from its share of it.
pub fn overhead_percent(share: f64) -> f64 {
    100.0 * share / (1.0 - share).max(1e-9)
}

/// The execution-time table: DQN against SR-DQN wall time per scalability setting.
pub fn times(groups: &[Group]) -> Vec<TimeRow> {
    SCALABILITY
        .iter()
        .map(|&(e, s)| {
            let srdqn = find(groups, GroupKey::new(e, Variant::Srdqn, s));
            TimeRow {
                setting: s.title(),
                dqn: find(groups, GroupKey::new(e, Variant::Dqn, s)).and_then(|g| g.seconds),
                srdqn: srdqn.and_then(|g| g.seconds),
                advisor_share: srdqn.and_then(|g| g.advisor_share),
            }
        })
        .collect()
}

/// The rows of an experiment's final-return table: its own groups, and for an ablation the
/// reference runs of `doorkey` it shares (with the note that says so).
pub fn table_rows<'a>(groups: &'a [Group], experiment: &str) -> Vec<(&'a Group, &'static str)> {
    let mut rows: Vec<(&Group, &str)> = Vec::new();
    let shared: &[Variant] = match Study::from_name(experiment) {
        Some(Study::AblationComponents) => &[Variant::Dqn, Variant::Srdqn],
        Some(Study::AblationEpsilon | Study::AblationRho) => &[Variant::Srdqn],
        _ => &[],
    };
    for &variant in shared {
        if let Some(g) = find(groups, reference(variant)) {
            rows.push((g, " (doorkey.toml)"));
        }
    }
    rows.extend(
        groups
            .iter()
            .filter(|g| g.experiment == experiment)
            .map(|g| (g, "")),
    );
    rows
}

fn stat_cells(s: Option<Stat>) -> [String; 3] {
    match s {
        Some(s) => [
            format!("{:.3} ± {:.3}", s.mean, s.std),
            format!("[{:.3}, {:.3}]", s.ci.0, s.ci.1),
            format!("{:.3}", s.iqm),
        ],
        None => ["–".into(), "–".into(), "–".into()],
    }
}

fn setting_text(g: &Group) -> String {
    if g.setting.is_empty() {
        "–".into()
    } else if !g.setting.contains(',') {
        short(&g.setting).to_string()
    } else {
        g.setting.clone()
    }
}

fn runs_cell(g: &Group) -> String {
    let mut s = format!("{}/{}", g.complete, g.planned);
    if g.complete == 0 {
        s.push_str(if g.incomplete > 0 {
            " (running)"
        } else {
            " (not run)"
        });
    } else if g.complete < g.planned {
        s.push_str(" (partial)");
    }
    s
}

/// The tuning search's choice: the setting (without the task) with the highest mean final
/// return, averaged over the tasks where there are several; `None` until every group has a
/// complete run.
pub fn tuning_choice(groups: &[Group], experiment: &str) -> Option<(String, f64)> {
    let mine: Vec<&Group> = groups
        .iter()
        .filter(|g| g.experiment == experiment)
        .collect();
    if mine.is_empty() || mine.iter().any(|g| g.train.is_none()) {
        return None;
    }
    let mut sums: Vec<(String, f64, usize)> = Vec::new();
    for g in mine {
        let key = g
            .setting
            .split(',')
            .filter(|p| !p.starts_with(keys::TASK_AXIS))
            .collect::<Vec<_>>()
            .join(",");
        let v = train_mean(g);
        match sums.iter_mut().find(|(k, _, _)| *k == key) {
            Some(e) => {
                e.1 += v;
                e.2 += 1;
            }
            None => sums.push((key, v, 1)),
        }
    }
    sums.into_iter()
        .map(|(k, s, n)| (k, s / n as f64))
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// The report's inputs, gathered.
#[derive(Clone, Debug)]
pub struct Reproduction {
    /// The runs' root folder.
    pub runs_root: PathBuf,
    /// The scale the runs were planned at.
    pub scale: Scale,
    /// The plans, in [`EXPERIMENTS`] order.
    pub plans: Vec<ExperimentPlan>,
    /// Every planned run.
    pub records: Vec<RunRecord>,
    /// The groups of the records.
    pub groups: Vec<Group>,
    /// The ceiling of each scalability setting, per final ε its runs use.
    pub ceilings: Vec<CeilingRow>,
}

/// The ceiling of one setting at one final ε.
#[derive(Clone, Debug)]
pub struct CeilingRow {
    /// The study.
    pub study: Study,
    /// The setting.
    pub setting: Setting,
    /// The setting's title (and the ε).
    pub title: String,
    /// The ceiling.
    pub ceiling: Ceiling,
}

/// Layouts of the report's ceilings (the tests' tiny scale uses 2).
pub const CEILING_LAYOUTS: usize = 100;
/// Episodes per layout of the ε-ceiling (the tests' tiny scale uses 2).
pub const CEILING_EPISODES: usize = 20;

/// The ceilings of the scalability settings: for each, every distinct final ε among its planned
/// runs, from the configuration of the first run that uses it.
pub fn ceilings(plans: &[ExperimentPlan], scale: Scale) -> Result<Vec<CeilingRow>, RunError> {
    let (layouts, episodes) = match scale {
        Scale::Tiny => (2, 2),
        Scale::Full | Scale::Quick => (CEILING_LAYOUTS, CEILING_EPISODES),
    };
    let mut out: Vec<CeilingRow> = Vec::new();
    for (study, setting) in SCALABILITY {
        let id = setting.id();
        let runs = plans
            .iter()
            .filter(|p| {
                p.name == study.name()
                    || (study == Study::Doorkey && p.name == Study::DoorkeyBaselines.name())
            })
            .flat_map(|p| p.runs.iter())
            .filter(|r| split_id(&r.id).1 == id);
        for run in runs {
            let eps = run.config.agent.exploration_final_eps;
            if out
                .iter()
                .any(|c| c.study == study && c.setting == setting && c.ceiling.epsilon == eps)
            {
                continue;
            }
            out.push(CeilingRow {
                study,
                setting,
                title: setting.title(),
                ceiling: srdqn_run::ceiling::ceiling(&run.config, layouts, episodes)?,
            });
        }
    }
    Ok(out)
}

impl Reproduction {
    /// Plans every experiment of `experiments_dir` at `scale` under `runs_root` and reads
    /// every planned run's folder.
    pub fn gather(
        experiments_dir: &Path,
        runs_root: &Path,
        scale: Scale,
    ) -> Result<Reproduction, RunError> {
        let plans = plan_all(experiments_dir, runs_root, scale)?;
        let records = collect(&plans);
        let groups = groups(&records);
        let ceilings = ceilings(&plans, scale)?;
        Ok(Reproduction {
            runs_root: runs_root.to_path_buf(),
            scale,
            plans,
            records,
            groups,
            ceilings,
        })
    }

    /// The ε-ceilings claim 3 reads: of each setting at the ε the SR-DQN runs use.
    pub fn setting_ceilings(&self) -> Vec<SettingCeiling> {
        self.ceilings
            .iter()
            .filter(|c| {
                self.plans
                    .iter()
                    .filter(|p| p.name == c.study.name())
                    .flat_map(|p| p.runs.iter())
                    .any(|r| {
                        split_id(&r.id) == (Variant::Srdqn.name().to_string(), c.setting.id())
                            && r.config.agent.exploration_final_eps == c.ceiling.epsilon
                    })
            })
            .map(|c| SettingCeiling {
                study: c.study,
                setting: c.setting,
                with_epsilon: [
                    c.ceiling.with_epsilon.discounted,
                    c.ceiling.with_epsilon.undiscounted,
                ],
            })
            .collect()
    }

    /// The report's figures.
    pub fn panels(&self) -> Vec<Panel> {
        panels(&self.plans)
    }

    /// `runs.csv`: one line per planned run.
    pub fn runs_csv(&self) -> String {
        let mut s = String::from(
            "experiment,variant,setting,seed,method,status,steps,final_train_discounted_return,final_train_return,final_eval_return,seconds\n",
        );
        for r in &self.records {
            let o = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x}"));
            let _ = writeln!(
                s,
                "{},{},\"{}\",{},{},{},{},{},{},{},{}",
                r.experiment,
                r.variant,
                r.setting,
                r.seed,
                r.method,
                r.status.name(),
                r.steps,
                o(r.final_train()),
                o(r.tenths_undiscounted[9]),
                o(r.final_eval),
                o(r.seconds)
            );
        }
        s
    }

    /// `final_returns.csv`: one line per setting and method.
    pub fn groups_csv(&self) -> String {
        let mut s = String::from(
            "experiment,variant,setting,method,planned,complete,train_mean,train_std,train_ci_low,train_ci_high,train_iqm,train_undiscounted_mean,train_undiscounted_std,train_undiscounted_ci_low,train_undiscounted_ci_high,train_undiscounted_iqm,eval_mean,eval_std,eval_ci_low,eval_ci_high,eval_iqm,seconds\n",
        );
        let o = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x}"));
        for g in &self.groups {
            let st = |s: Option<Stat>| {
                [
                    o(s.map(|s| s.mean)),
                    o(s.map(|s| s.std)),
                    o(s.map(|s| s.ci.0)),
                    o(s.map(|s| s.ci.1)),
                    o(s.map(|s| s.iqm)),
                ]
                .join(",")
            };
            let _ = writeln!(
                s,
                "{},{},\"{}\",{},{},{},{},{},{},{}",
                g.experiment,
                g.variant,
                g.setting,
                g.method,
                g.planned,
                g.complete,
                st(g.train),
                st(g.train_undiscounted),
                st(g.eval),
                o(g.seconds)
            );
        }
        s
    }

    /// `times.csv`: the execution-time table.
    pub fn times_csv(&self) -> String {
        let mut s = String::from(
            "setting,dqn_seconds,srdqn_seconds,increment_percent,srdqn_advisor_overhead_percent\n",
        );
        let o = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x}"));
        for t in times(&self.groups) {
            // Settings name their keys after a comma ("DoorKey 8x8, 1 key"): quoted.
            let _ = writeln!(
                s,
                "\"{}\",{},{},{},{}",
                t.setting,
                o(t.dqn),
                o(t.srdqn),
                o(t.increment()),
                o(t.overhead())
            );
        }
        s
    }

    /// `report.md`. `figures` holds each panel's outcome, in [`Reproduction::panels`] order.
    pub fn markdown(&self, panels: &[Panel], figures: &[FigureOutcome]) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# SR-DQN: reproduction report\n");
        let _ = writeln!(
            s,
            "Runs: `{}` at the **{}** scale{}; the experiment files are \
             `{EXPERIMENTS_DIR}/*.toml`; written by `srdqn report`. Tables: `runs.csv` (one line per run), \
             `final_returns.csv` (per setting and method), `times.csv`.\n",
            self.runs_root.display(),
            self.scale.name(),
            match self.scale {
                Scale::Full => "",
                Scale::Quick =>
                    " (budgets and evaluation periods ÷ 10, 2 seeds: a check of the machinery, not of the paper)",
                Scale::Tiny => " (1,000 steps per run, 1 seed: the tests' check of the machinery)",
            }
        );
        // Status.
        let _ = writeln!(s, "## Status\n");
        let _ = writeln!(
            s,
            "| experiment | runs planned | complete | incomplete | missing | unreadable |\n|---|---|---|---|---|---|"
        );
        for p in &self.plans {
            let mine: Vec<&RunRecord> = self
                .records
                .iter()
                .filter(|r| r.experiment == p.name)
                .collect();
            let count =
                |f: &dyn Fn(&RunStatus) -> bool| mine.iter().filter(|r| f(&r.status)).count();
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} | {} | {} |",
                p.name,
                mine.len(),
                count(&|x| *x == RunStatus::Complete),
                count(&|x| *x == RunStatus::Incomplete),
                count(&|x| *x == RunStatus::Missing),
                count(&|x| matches!(x, RunStatus::Unreadable(_))),
            );
        }
        for r in &self.records {
            if let RunStatus::Unreadable(m) = &r.status {
                let _ = writeln!(s, "\n- unreadable: `{}`: {m}", r.dir.display());
            }
        }
        s.push('\n');
        // Definitions.
        let _ = writeln!(s, "## Definitions\n");
        let _ = writeln!(
            s,
            "- **Final return** of a run: the mean return of the training episodes that ended \
             in the last tenth of its env steps, **discounted** (Σ γᵗ·rₜ with the run's γ, the \
             paper's metric) and **undiscounted** (Σ rₜ, MiniGrid's own). **Final greedy \
             return**: the mean (undiscounted) return of its last greedy evaluation.\n\
             - Only complete runs (`summary.json` written) count; a row with fewer complete \
             runs than planned is marked *partial*, one with none *not run* (or *running*).\n\
             - Over the seeds of a setting and method: mean ± sample standard deviation \
             (n − 1); 95% percentile-bootstrap interval of the mean ({} resamples, seed {}); \
             IQM, the interquartile mean (mean of the middle 50%: ⌊n/4⌋ runs cut from each \
             end, scipy's `trim_mean(x, 0.25)`), as rliable recommends.\n\
             - **Ceiling** of a setting: an optimal agent (breadth-first search for the \
             shortest rewarded episode) on {CEILING_LAYOUTS} of the runs' evaluation layouts, \
             and the same agent taking a uniformly random action with the run's final ε \
             ({CEILING_EPISODES} episodes per layout): the most a training return could reach.\n\
             - **Verdicts**: every ordering of a rule (a > k·b) is judged on the 95% bootstrap \
             interval of mean(a) − k·mean(b) over seeds (each method resampled apart, {} \
             resamples, seed {}): on the paper's side when the whole interval is above 0, \
             against it when below, inconclusive otherwise. A claim is *reproduced* when every \
             ordering is on the paper's side, *contradicted* when one is against it, else \
             *inconclusive*. Each claim is judged on both returns, against the reproduction's \
             own baselines and against the strongest variant of each baseline in each setting \
             (DoorKey-8x8: DQN and RM-DQN with Stable-Baselines3's ε, RM-DQN with shaping; \
             OfficeWorld: RM-DQN with shaping and over the flags observation); the headline \
             verdict is the paper's metric against the strongest baselines, whose numbers are \
             shown.\n\
             - Figures: x = env steps; y = training return (discounted, and undiscounted \
             beside it), mean per 1% of the steps, smoothed over 5 such bins, mean over seeds \
             with a ± std band clipped to the seeds' range; then the greedy evaluations (mean ± \
             std over seeds).\n",
            stats::BOOTSTRAP_RESAMPLES,
            BOOTSTRAP_SEED,
            stats::BOOTSTRAP_RESAMPLES,
            BOOTSTRAP_SEED
        );
        // Claims.
        let _ = writeln!(s, "## Claims\n");
        let _ = writeln!(
            s,
            "| # | claim | rule | numbers (discounted, strongest baselines) | verdict | \
             discounted, default baselines | undiscounted, default baselines | undiscounted, \
             strongest baselines |\n|---|---|---|---|---|---|---|---|"
        );
        for c in claims(&self.groups, &self.setting_ceilings()) {
            let other = |m, b| c.judgement(m, b).verdict.text();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | **{}**{} | {} | {} | {} |",
                c.id,
                c.claim,
                c.rule,
                c.headline().numbers,
                c.verdict().text(),
                if c.partial { " (partial runs)" } else { "" },
                other(Metric::Discounted, Baselines::Default),
                other(Metric::Undiscounted, Baselines::Default),
                other(Metric::Undiscounted, Baselines::Strongest),
            );
        }
        s.push('\n');
        // Ceilings.
        let _ = writeln!(s, "## Ceilings\n");
        let _ = writeln!(
            s,
            "| setting | layouts solvable | optimal: discounted | optimal: undiscounted | ε | \
             with ε random actions: discounted | with ε: undiscounted |\n|---|---|---|---|---|---|---|"
        );
        for c in &self.ceilings {
            let _ = writeln!(
                s,
                "| {} | {}/{} | {:.3} | {:.3} | {} | {:.3} | {:.3} |",
                c.title,
                c.ceiling.solvable,
                c.ceiling.layouts,
                c.ceiling.optimal.discounted,
                c.ceiling.optimal.undiscounted,
                c.ceiling.epsilon,
                c.ceiling.with_epsilon.discounted,
                c.ceiling.with_epsilon.undiscounted,
            );
        }
        s.push('\n');
        // Execution time.
        let _ = writeln!(s, "## Execution time\n");
        let _ = writeln!(
            s,
            "Seconds of training (`seconds` of `summary.json`), mean over complete seeds, as the \
             paper's table; sweeps run two jobs at once, and the two methods' runs learn \
             differently (episode lengths, evaluation lengths), so the wall-time increment \
             mixes SR's cost with those. SR's own overhead is timed inside each SR-DQN run: \
             the advisor's time (feature map, reasoning) over the rest of the run's time.\n"
        );
        let _ = writeln!(
            s,
            "| setting | DQN (s) | SR-DQN (s) | wall-time increment | SR's overhead (in-run) |\n\
             |---|---|---|---|---|"
        );
        for t in times(&self.groups) {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                t.setting,
                t.dqn.map_or("–".into(), |x| format!("{x:.1}")),
                t.srdqn.map_or("–".into(), |x| format!("{x:.1}")),
                t.increment().map_or("–".into(), |x| format!("{x:+.2}%")),
                t.overhead().map_or("–".into(), |x| format!("{x:+.2}%"))
            );
        }
        s.push('\n');
        // Figures.
        let _ = writeln!(s, "## Figures\n");
        for (panel, outcome) in panels.iter().zip(figures) {
            let _ = writeln!(s, "### {} ({})\n", panel.title, panel.paper);
            match outcome {
                None => {
                    let _ = writeln!(
                        s,
                        "| training discounted return | training return (undiscounted) | greedy evaluation |\n|---|---|---|\n| ![]({}) | ![]({}) | ![]({}) |\n\nSVG: {}\n",
                        panel.file("train", "png").display(),
                        panel.file("train_return", "png").display(),
                        panel.file("eval", "png").display(),
                        PANEL_METRICS
                            .iter()
                            .map(|m| format!("[{0}]({0})", panel.file(m, "svg").display()))
                            .collect::<Vec<_>>()
                            .join(", "),
                    );
                }
                Some(why) => {
                    let _ = writeln!(s, "*Not drawn: {why}*\n");
                }
            }
        }
        // Final returns.
        let _ = writeln!(s, "## Final returns\n");
        for p in &self.plans {
            let _ = writeln!(s, "### `{}`\n", p.name);
            if let Some((choice, v)) = tuning_choice(&self.groups, &p.name).filter(|_| {
                [Study::TuneDoorkey, Study::TuneOffice]
                    .iter()
                    .any(|t| t.name() == p.name)
            }) {
                let _ = writeln!(
                    s,
                    "Chosen (highest mean final return{}): `{choice}` ({v:.3}).\n",
                    if p.name == Study::TuneOffice.name() {
                        ", averaged over the two tasks"
                    } else {
                        ""
                    }
                );
            }
            let _ = writeln!(
                s,
                "| setting | method | runs | final return, discounted: mean ± std | 95% CI | IQM | undiscounted: mean ± std | 95% CI | IQM | final greedy mean ± std | 95% CI | IQM |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
            );
            for (g, note) in table_rows(&self.groups, &p.name) {
                let t = stat_cells(g.train);
                let u = stat_cells(g.train_undiscounted);
                let e = stat_cells(g.eval);
                let _ = writeln!(
                    s,
                    "| {}{note} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    setting_text(g),
                    method_label(g),
                    runs_cell(g),
                    t[0],
                    t[1],
                    t[2],
                    u[0],
                    u[1],
                    u[2],
                    e[0],
                    e[1],
                    e[2]
                );
            }
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_split_into_variant_and_setting() {
        assert_eq!(
            split_id("dqn/setting=8x8_1key/seed3"),
            ("dqn".into(), "setting=8x8_1key".into())
        );
        assert_eq!(
            split_id("exploration/seed0"),
            ("exploration".into(), String::new())
        );
        assert_eq!(epsilon_label("epsilon=f0.5_r0.3"), "ε_f = 0.5, ε_r = 0.3");
    }

    /// A group of complete runs whose every tenth is `discounted[i]` (and `undiscounted[i]`
    /// undiscounted), 5 planned, `complete` of them counted complete.
    fn group_with(
        experiment: &str,
        variant: &str,
        setting: &str,
        discounted: &[f64],
        undiscounted: &[f64],
        complete: usize,
    ) -> Group {
        let records: Vec<RunRecord> = discounted
            .iter()
            .zip(undiscounted)
            .enumerate()
            .map(|(seed, (&d, &u))| RunRecord {
                experiment: experiment.into(),
                variant: variant.into(),
                setting: setting.into(),
                seed: seed as u64,
                method: "DQN",
                dir: PathBuf::new(),
                status: RunStatus::Complete,
                tenths: [Some(d); 10],
                tenths_undiscounted: [Some(u); 10],
                final_eval: Some(u),
                seconds: Some(100.0),
                advisor_share: Some(0.0),
                steps: 1000,
            })
            .collect();
        let mut g = groups(&records).remove(0);
        g.planned = 5;
        g.complete = complete;
        g
    }

    fn group(
        experiment: &str,
        variant: &str,
        setting: &str,
        train: &[f64],
        complete: usize,
    ) -> Group {
        group_with(experiment, variant, setting, train, train, complete)
    }

    fn claim_of(groups: &[Group], id: &str) -> Claim {
        claims(groups, &[])
            .into_iter()
            .find(|c| c.id == id)
            .unwrap()
    }

    #[test]
    fn claim_two_follows_its_rule_and_is_not_run_without_runs() {
        let mut g = Vec::new();
        for s in ["setting=8x8_2keys", "setting=8x8_4keys"] {
            g.push(group("doorkey", "dqn", s, &[0.1, 0.12], 5));
            g.push(group("doorkey", "rm_dqn", s, &[0.2], 5));
            g.push(group("doorkey", "srdqn", s, &[0.3, 0.31], 5));
        }
        let c = claim_of(&g, "2");
        assert_eq!(c.verdict(), Verdict::Reproduced, "{}", c.headline().numbers);
        assert!(!c.partial);
        // SR-DQN about twice DQN in one setting: its interval of SR − 2×DQN straddles 0.
        g[5] = group("doorkey", "srdqn", "setting=8x8_4keys", &[0.2, 0.21], 3);
        let c = claim_of(&g, "2");
        assert_eq!(
            c.verdict(),
            Verdict::Inconclusive,
            "{}",
            c.headline().numbers
        );
        assert!(c.partial, "3 of 5 runs");
        // Clearly below twice DQN: contradicted.
        g[5] = group("doorkey", "srdqn", "setting=8x8_4keys", &[0.15, 0.16], 5);
        assert_eq!(claim_of(&g, "2").verdict(), Verdict::Contradicted);
        // No complete run of one group: not run, never guessed.
        g[3].complete = 0;
        let c = claim_of(&g, "2");
        assert_eq!(c.verdict(), Verdict::NotRun);
        assert!(
            c.headline()
                .numbers
                .contains("doorkey/dqn/setting=8x8_4keys"),
            "{}",
            c.headline().numbers
        );
        // Nothing at all: every claim is not run, under every metric and baselines.
        assert!(
            claims(&[], &[])
                .iter()
                .all(|c| c.judgements.iter().all(|j| j.verdict == Verdict::NotRun))
        );
    }

    #[test]
    fn the_strongest_baseline_and_the_metric_can_each_flip_a_verdict() {
        let mut g = Vec::new();
        for s in ["setting=8x8_2keys", "setting=8x8_4keys"] {
            // Discounted: SR-DQN well above twice DQN; undiscounted: not.
            g.push(group_with(
                "doorkey",
                "dqn",
                s,
                &[0.05, 0.06],
                &[0.4, 0.42],
                5,
            ));
            g.push(group("doorkey", "rm_dqn", s, &[0.02, 0.03], 5));
            g.push(group_with(
                "doorkey",
                "srdqn",
                s,
                &[0.3, 0.31],
                &[0.5, 0.52],
                5,
            ));
        }
        let c = claim_of(&g, "2");
        let v = |m, b| c.judgement(m, b).verdict;
        assert_eq!(
            v(Metric::Discounted, Baselines::Default),
            Verdict::Reproduced
        );
        assert_eq!(
            v(Metric::Undiscounted, Baselines::Default),
            Verdict::Contradicted
        );
        // Without the SB3-ε runs the strongest baseline is the default one.
        assert_eq!(
            v(Metric::Discounted, Baselines::Strongest),
            Verdict::Reproduced
        );
        // DQN with SB3's ε, far stronger: judged against it, the claim is contradicted, and
        // the numbers name it.
        for s in ["setting=8x8_2keys", "setting=8x8_4keys"] {
            g.push(group(
                "doorkey_baselines",
                "dqn_sb3_eps",
                s,
                &[0.25, 0.26],
                5,
            ));
        }
        let c = claim_of(&g, "2");
        assert_eq!(
            c.verdict(),
            Verdict::Contradicted,
            "{}",
            c.headline().numbers
        );
        assert!(
            c.headline().numbers.contains("DQN (SB3 ε)"),
            "{}",
            c.headline().numbers
        );
        assert_eq!(
            c.judgement(Metric::Discounted, Baselines::Default).verdict,
            Verdict::Reproduced
        );
    }

    #[test]
    fn claim_four_counts_the_seeds_that_learn() {
        let mut g = Vec::new();
        for s in ["env.task=DeliverCoffeeAndMail", "env.task=PatrolABC"] {
            // DQN: two of five seeds learn; SR-DQN all five, and above RM-DQN throughout.
            g.push(group("office", "dqn", s, &[0.0, 0.0, 0.0, 0.2, 0.25], 5));
            g.push(group(
                "office",
                "rm_dqn",
                s,
                &[0.01, 0.02, 0.0, 0.01, 0.02],
                5,
            ));
            g.push(group(
                "office",
                "srdqn",
                s,
                &[0.3, 0.28, 0.31, 0.29, 0.3],
                5,
            ));
        }
        let c = claim_of(&g, "4");
        assert_eq!(c.verdict(), Verdict::Reproduced, "{}", c.headline().numbers);
        assert!(c.headline().numbers.contains("SR-DQN 5/5, DQN 2/5"));
        // DQN learning in every seed as well: the spread no longer tells them apart.
        g[0] = group(
            "office",
            "dqn",
            "env.task=DeliverCoffeeAndMail",
            &[0.1; 5],
            5,
        );
        assert_eq!(claim_of(&g, "4").verdict(), Verdict::Inconclusive);
    }

    #[test]
    fn every_panel_line_and_claim_group_is_planned_by_the_shipped_experiment_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let plans = plan_all(
            &root.join(EXPERIMENTS_DIR),
            Path::new("/nonexistent"),
            Scale::Full,
        )
        .expect("the shipped experiment files plan");
        // The typed names are the files' own: every variant a file plans is a `Variant`, and
        // every `Variant` is planned by some file.
        let named: std::collections::BTreeSet<String> = plans
            .iter()
            .flat_map(|p| p.runs.iter().map(|r| split_id(&r.id).0))
            .collect();
        for v in Variant::ALL {
            assert!(named.contains(v.name()), "{v:?} is planned by no file");
        }
        for n in &named {
            assert!(
                Variant::from_name(n).is_some(),
                "variant {n} has no `Variant`"
            );
        }
        let panels = panels(&plans);
        // 2 OfficeWorld + 5 DoorKey + 3 ablation panels, then tuning: DoorKey and 2 tasks.
        assert_eq!(panels.len(), 13);
        for p in &panels {
            for l in &p.lines {
                let seeds = if p.name.starts_with("tune") { 3 } else { 5 };
                assert_eq!(l.dirs.len(), seeds, "{}: {}", p.name, l.label);
            }
        }
        assert_eq!(panels[8].lines.len(), 6, "5 ε settings and the reference");
        let labels: Vec<&str> = panels[9].lines.iter().map(|l| l.label.as_str()).collect();
        assert_eq!(
            labels,
            ["ρ = 0.5", "ρ = 0.6", "ρ = 0.8", "ρ = 0.9", "ρ = 0.99"]
        );
        // With every planned group complete (fabricated numbers), no claim is "not run":
        // each claim's groups are named as the plans name them.
        let records = collect(&plans);
        let mut g = groups(&records);
        for x in &mut g {
            let (e, v, st) = (x.experiment.clone(), x.variant.clone(), x.setting.clone());
            *x = group(&e, &v, &st, &[0.5, 0.5, 0.5], 5);
            x.planned = 5;
            x.advisor_share = Some(0.005);
            x.seconds = Some(10.0);
        }
        for c in claims(&g, &[]) {
            for j in &c.judgements {
                assert_ne!(j.verdict, Verdict::NotRun, "claim {}: {}", c.id, j.numbers);
            }
        }
        // Claim 1 holds for equal returns, claim 2 does not.
        assert_eq!(claim_of(&g, "1").verdict(), Verdict::Reproduced);
        assert_eq!(claim_of(&g, "2").verdict(), Verdict::Contradicted);
        assert!(records.iter().all(|r| r.status == RunStatus::Missing));
        // Quick: 2 seeds, budgets ÷ 10.
        let quick = plan_experiment(
            &root.join(EXPERIMENTS_DIR),
            "doorkey",
            Path::new("/x"),
            Scale::Quick,
        )
        .unwrap();
        assert_eq!(quick.runs.len(), 3 * 5 * 2);
        let run = quick
            .runs
            .iter()
            .find(|r| r.id == "dqn/setting=8x8_1key/seed1")
            .expect("seed 1 planned");
        assert_eq!(run.config.budget.total_timesteps, Some(300_000));
        assert_eq!(run.config.eval.eval_freq, 30_000);
        assert!(!quick.runs.iter().any(|r| r.config.seed > 1));
    }

    #[test]
    fn claim_eight_judges_the_overhead_timed_inside_the_runs_not_the_wall_time() {
        let setup = |share: f64, sr_seconds: f64| {
            let mut g = Vec::new();
            for (e, s) in SCALABILITY {
                let (e, s) = (e.name(), s.id());
                g.push(group(e, "dqn", &s, &[0.1], 5));
                let mut sr = group(e, "srdqn", &s, &[0.2], 5);
                sr.advisor_share = Some(share);
                sr.seconds = Some(sr_seconds);
                g.push(sr);
            }
            claim_of(&g, "8")
        };
        // 0.5% of the time in the advisor: within 5%, however much longer the runs took.
        let c = setup(0.005, 130.0);
        assert_eq!(c.verdict(), Verdict::Reproduced, "{}", c.headline().numbers);
        assert!(
            c.headline().numbers.contains("+30.0%"),
            "the wall time is shown: {}",
            c.headline().numbers
        );
        // A tenth of the time: 11% over the rest, however fast the runs were.
        let c = setup(0.1, 90.0);
        assert_eq!(
            c.verdict(),
            Verdict::Contradicted,
            "{}",
            c.headline().numbers
        );
    }

    #[test]
    fn times_give_the_increment() {
        let t = TimeRow {
            setting: "x".into(),
            dqn: Some(200.0),
            srdqn: Some(202.0),
            advisor_share: Some(0.2),
        };
        assert!((t.increment().unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(
            TimeRow {
                srdqn: None,
                ..t.clone()
            }
            .increment(),
            None
        );
        // A fifth of the time in the advisor is a quarter on top of the rest.
        assert!((t.overhead().unwrap() - 25.0).abs() < 1e-9);
    }
}
