//! `srdqn explain`: why the agent does what it does, step by step — the view, the facts of
//! the state, the rules that fired with their groundings, the suggested actions A_π, the
//! Q-values and their SR-Exploitation rescaling, and the action chosen.

use std::collections::HashMap;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, anyhow};
use clap::Args;
use srdqn_advisor::{Advisor, FeatureMap};
use srdqn_asp::Program;
use srdqn_asp::ast::{Literal, Statement, Term};
use srdqn_dqn::{Guidance, eval_seed, net_config};
use srdqn_nn::{QNetwork, argmax};
use srdqn_run::{AdvisorUse, Built, RunConfig, RunEnv, Sources, WithRun, build};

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
        explain(
            built.env,
            advisor,
            &built.sources,
            self.config,
            rho,
            self.args,
        )
    }
}

/// The answer set as strings: predicate name → argument lists.
type AnswerSet = HashMap<String, Vec<Vec<String>>>;

fn answer_set<F: FeatureMap>(advisor: &Advisor<F>) -> AnswerSet {
    let r = advisor.reasoner();
    let mut set: AnswerSet = HashMap::new();
    for p in r.predicates() {
        let (name, _) = r.signature(p);
        for atom in r.atoms(p) {
            let args = atom
                .iter()
                .map(|s| r.symbols().display(*s).to_string())
                .collect();
            set.entry(name.to_string()).or_default().push(args);
        }
    }
    set
}

fn atom_text(name: &str, args: &[String]) -> String {
    if args.is_empty() {
        name.to_string()
    } else {
        format!("{name}({})", args.join(","))
    }
}

/// Matches `term` against the value `v` under `binding`; `None` for terms this explainer does
/// not ground (arithmetic, intervals, nested functions).
fn unify(term: &Term, v: &str, binding: &mut Vec<(String, String)>) -> Option<bool> {
    match term {
        Term::Var(name, _) => match binding.iter().find(|(n, _)| n == name) {
            Some((_, bound)) => Some(bound == v),
            None => {
                binding.push((name.clone(), v.to_string()));
                Some(true)
            }
        },
        Term::Anon(_) => Some(true),
        Term::Int(i) => Some(i.to_string() == v),
        Term::Str(s) => Some(format!("{s:?}") == v),
        Term::Func(name, args) if args.is_empty() => Some(name == v),
        _ => None,
    }
}

fn ground(term: &Term, binding: &[(String, String)]) -> String {
    match term {
        Term::Var(name, _) => binding
            .iter()
            .find(|(n, _)| n == name)
            .map_or(name.clone(), |(_, v)| v.clone()),
        Term::Anon(_) => "_".into(),
        Term::Int(i) => i.to_string(),
        Term::Str(s) => format!("{s:?}"),
        Term::Func(name, args) if args.is_empty() => name.clone(),
        other => format!("{other:?}"),
    }
}

/// Every grounding of `body` true in `set` (positive literals joined left to right, negative
/// ones checked once bound).
fn groundings(body: &[Literal], set: &AnswerSet) -> Option<Vec<Vec<(String, String)>>> {
    let mut partial = vec![Vec::new()];
    for lit in body {
        let Literal::Pos(atom) = lit else { continue };
        let mut next = Vec::new();
        for binding in &partial {
            for args in set.get(&atom.name).into_iter().flatten() {
                if args.len() != atom.args.len() {
                    continue;
                }
                let mut b = binding.clone();
                let mut ok = true;
                for (t, v) in atom.args.iter().zip(args) {
                    ok &= unify(t, v, &mut b)?;
                }
                if ok {
                    next.push(b);
                }
            }
        }
        partial = next;
    }
    let negatives_hold = |b: &Vec<(String, String)>| {
        body.iter().all(|lit| match lit {
            Literal::Neg(atom) => {
                let args: Vec<String> = atom.args.iter().map(|t| ground(t, b)).collect();
                !set.get(&atom.name).is_some_and(|all| all.contains(&args))
            }
            _ => true,
        })
    };
    Some(partial.into_iter().filter(negatives_hold).collect())
}

fn literal_text(lit: &Literal, b: &[(String, String)]) -> String {
    let (neg, atom) = match lit {
        Literal::Pos(a) => ("", a),
        Literal::Neg(a) => ("not ", a),
        other => return format!("{other:?}"),
    };
    let args: Vec<String> = atom.args.iter().map(|t| ground(t, b)).collect();
    format!("{neg}{}", atom_text(&atom.name, &args))
}

fn explain<E: RunEnv, F: FeatureMap>(
    mut env: E,
    mut advisor: Advisor<F>,
    sources: &Sources,
    config: &RunConfig,
    rho: f64,
    args: &ExplainArgs,
) -> anyhow::Result<ExitCode> {
    advisor.set_memo(false); // so the reasoner holds every state's facts and answer
    let refs: Vec<(&str, &str)> = sources
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    let program = Program::parse(&refs).map_err(|e| anyhow!("{e}"))?;
    let rules: Vec<_> = program
        .ast()
        .statements
        .iter()
        .filter_map(|s| match s {
            Statement::Rule(r) if r.head.is_some() && !r.body.is_empty() => Some(r),
            _ => None,
        })
        .collect();
    let net = net_config(&config.agent, env.spec())?;
    let mut online = match &args.checkpoint {
        Some(dir) => {
            let path = dir.join("model.bin");
            let bytes =
                std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
            let mut q = QNetwork::zeroed(&net)?;
            srdqn_nn::decode_into(&bytes, &mut q, None)
                .with_context(|| format!("{}: not a model of this config", path.display()))?;
            q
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
                .flat_map(|(p, _)| {
                    set.get(*p)
                        .into_iter()
                        .flatten()
                        .map(move |a| atom_text(p, a))
                })
                .collect();
            writeln!(out, "facts: {}", inputs.join(" "))?;
            for rule in &rules {
                let head = rule.head.as_ref().expect("filtered");
                match groundings(&rule.body, &set) {
                    Some(all) => {
                        for b in all {
                            let h: Vec<String> = head.args.iter().map(|t| ground(t, &b)).collect();
                            let body: Vec<String> =
                                rule.body.iter().map(|l| literal_text(l, &b)).collect();
                            writeln!(
                                out,
                                "fired: {} :- {}.",
                                atom_text(&head.name, &h),
                                body.join(", ")
                            )?;
                        }
                    }
                    None => writeln!(out, "rule at {:?} not grounded by explain", rule.pos)?,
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
