//! `srdqn explain`: why the agent does what it does, step by step — the view, the facts of
//! the state, the rules that fired with their groundings, the suggested actions A_π, the
//! Q-values and their SR-Exploitation rescaling, and the action chosen.

use std::collections::HashMap;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use srdqn_advisor::{Advisor, FeatureMap};
use srdqn_dqn::{Guidance, eval_seed, net_config};
use srdqn_nn::{QNetwork, argmax};
use srdqn_run::{AdvisorUse, Built, RunConfig, RunEnv, TrainedPolicy, WithRun, build};

/// Arguments of `srdqn explain`.
#[derive(Args)]
pub struct ExplainArgs {
    /// Run configuration (TOML); its `[advisor]` section, or the domain's defaults.
    #[arg(long)]
    config: PathBuf,
    /// A run folder of `srdqn train` whose model gives the Q-values (untrained otherwise).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Episodes to explain.
    #[arg(long, default_value_t = 1)]
    episodes: u64,
    /// Most steps per episode.
    #[arg(long, default_value_t = 50)]
    max_steps: u64,
    /// ε of the SR-Exploitation rescaling Q·(1 + ε·w); default: the config's final ε.
    #[arg(long)]
    epsilon: Option<f64>,
}

/// Runs `srdqn explain`.
pub fn run(args: ExplainArgs) -> anyhow::Result<ExitCode> {
    let config = RunConfig::load(&args.config, &[])?;
    build(
        &config,
        AdvisorUse::Always(None),
        Explain {
            config: &config,
            args: &args,
        },
    )?
}

struct Explain<'a> {
    config: &'a RunConfig,
    args: &'a ExplainArgs,
}

impl WithRun for Explain<'_> {
    type Output = anyhow::Result<ExitCode>;

    fn run<E: RunEnv, F: FeatureMap + Send + 'static>(self, built: Built<E, F>) -> Self::Output {
        for note in &built.notes {
            eprintln!("{note}");
        }
        let advisor = built.advisor.expect("AdvisorUse::Always builds one");
        let rho = self.config.advisor.clone().unwrap_or_default().rho;
        explain(built.env, advisor, self.config, rho, self.args)
    }
}

/// The atoms of the answer set as clingo prints them, by predicate name.
fn answer_set<F: FeatureMap>(advisor: &Advisor<F>) -> HashMap<String, Vec<String>> {
    let r = advisor.reasoner();
    let mut set: HashMap<String, Vec<String>> = HashMap::new();
    for p in r.predicates() {
        let (name, _) = r.signature(p);
        for atom in r.atoms(p) {
            set.entry(name.to_string())
                .or_default()
                .push(r.display_atom(p, atom).to_string());
        }
    }
    set
}

fn explain<E: RunEnv, F: FeatureMap>(
    mut env: E,
    mut advisor: Advisor<F>,
    config: &RunConfig,
    rho: f64,
    args: &ExplainArgs,
) -> anyhow::Result<ExitCode> {
    advisor.set_memo(false); // so the reasoner holds every state's facts and answer
    let net = net_config(&config.agent, env.spec())?;
    let mut online = match &args.checkpoint {
        Some(dir) => {
            // A run folder or a checkpoint folder inside one, as `srdqn eval` takes.
            let trained = TrainedPolicy::load(dir)?;
            // A network of the right shape may still come from another environment: say so.
            let built = |c: &RunConfig| srdqn_run::domain::describe(c).ok();
            if built(&trained.config) != built(config) {
                let (a, b) = (
                    toml::to_string(&trained.config.env),
                    toml::to_string(&config.env),
                );
                eprintln!(
                    "note: {} was trained on another environment than {} describes:\n  \
                     trained: {}\n  explained: {}",
                    dir.display(),
                    args.config.display(),
                    a.unwrap_or_default().trim().replace('\n', ", "),
                    b.unwrap_or_default().trim().replace('\n', ", ")
                );
            }
            if trained.spec.obs_len() != env.spec().obs_len()
                || trained.spec.num_actions() != env.spec().num_actions()
            {
                anyhow::bail!(
                    "{}: the network takes {} observation entries and {} actions; {} \
                     builds {} and {}",
                    trained.model_path.display(),
                    trained.spec.obs_len(),
                    trained.spec.num_actions(),
                    args.config.display(),
                    env.spec().obs_len(),
                    env.spec().num_actions()
                );
            }
            trained.network()
        }
        None => QNetwork::new(&net, config.seed)?,
    };
    let epsilon = args.epsilon.unwrap_or(config.agent.exploration_final_eps);
    let names = env.spec().action_names.clone();
    let mut obs = vec![0u8; env.spec().obs_len()];
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    writeln!(
        out,
        "{}: rho {}, epsilon {epsilon}, Q from {}",
        env.spec().name,
        rho,
        args.checkpoint
            .as_ref()
            .map_or("an untrained network".into(), |d| d.display().to_string())
    )?;
    for k in 0..args.episodes {
        let seed = eval_seed(config.seed, k);
        env.reset(Some(seed), &mut obs);
        advisor.on_reset(&obs);
        writeln!(out, "\n=== episode {} (seed {seed}) ===", k + 1)?;
        for t in 1..=args.max_steps {
            writeln!(out, "\n--- step {t} ---\n{}", env.render())?;
            advisor.advise(&obs);
            let set = answer_set(&advisor);
            let inputs: Vec<String> = advisor
                .features()
                .inputs()
                .iter()
                .flat_map(|(p, _)| set.get(*p).into_iter().flatten().cloned())
                .collect();
            writeln!(out, "facts: {}", inputs.join(" "))?;
            // The reasoner's own record of the ground rules that fired (rules with a body;
            // the feature map's static facts are not rules of the policy).
            for f in advisor.fired_rules() {
                if f.rule.contains(":-") {
                    writeln!(out, "{}", crate::cmd::reason::fired_line(&f))?;
                }
            }
            let suggested: Vec<&str> = advisor.suggested().map(|a| names[a]).collect();
            writeln!(out, "A_pi: {{{}}}", suggested.join(", "))?;
            let q = online.q_values_one(&obs)?.to_vec();
            let mut rescaled = q.clone();
            advisor.rescale_q(epsilon, &mut rescaled);
            let row = |v: &[f32]| {
                v.iter()
                    .zip(&names)
                    .map(|(q, n)| format!("{n} {q:.4}"))
                    .collect::<Vec<_>>()
                    .join("  ")
            };
            writeln!(out, "Q:        {}", row(&q))?;
            writeln!(out, "rescaled: {}", row(&rescaled))?;
            let action = argmax(&rescaled);
            let step = env.step(action, &mut obs);
            writeln!(
                out,
                "chosen: {}  (reward {:.4})",
                names[action], step.reward
            )?;
            if step.done() {
                writeln!(
                    out,
                    "episode over: return {:.4} after {t} steps",
                    step.reward
                )?;
                break;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
