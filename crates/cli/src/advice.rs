//! Builds the SR-DQN advisor a run configuration asks for.

use std::path::PathBuf;

use anyhow::{Context, anyhow};
use srdqn_advisor::{Advisor, DoorKeyFeatures, FeatureMap, Mode, OfficeFeatures, rules};
use srdqn_env::{DoorKey, Environment, OfficeTask, OfficeWorld};

use crate::config::AdvisorSection;

/// Rule sources: (name, text).
pub type Sources = Vec<(String, String)>;

fn read(paths: &[PathBuf]) -> anyhow::Result<Sources> {
    paths
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("[advisor] cannot read {}", p.display()))?;
            Ok((p.display().to_string(), text))
        })
        .collect()
}

fn builtin(name: &str, text: &str) -> (String, String) {
    (format!("{name} (built in)"), text.to_string())
}

/// The policy and action-map sources: the configured files, or the shipped defaults.
fn sources(
    section: &AdvisorSection,
    default_policy: anyhow::Result<(String, String)>,
    default_map: (String, String),
) -> anyhow::Result<Sources> {
    let mut all = match &section.policy {
        Some(paths) => read(paths)?,
        None => vec![default_policy?],
    };
    match &section.action_map {
        Some(path) => all.extend(read(std::slice::from_ref(path))?),
        None => all.push(default_map),
    }
    Ok(all)
}

fn build<F: FeatureMap>(
    features: F,
    sources: &Sources,
    env: &impl Environment,
    section: &AdvisorSection,
) -> anyhow::Result<Advisor<F>> {
    let mode = Mode::from_name(&section.mode)
        .ok_or_else(|| anyhow!("[advisor] mode: `{}` is unknown", section.mode))?;
    let refs: Vec<(&str, &str)> = sources
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_str()))
        .collect();
    let mut advisor =
        Advisor::new(features, &refs, env.spec(), section.rho, mode).map_err(|e| anyhow!("{e}"))?;
    advisor.set_memo(section.memo);
    // As clingo: a body atom nothing defines makes its rule dead — most often a typo, so say
    // where, and what the feature map does write; likewise `do(c)` for no action `c`.
    let undefined = advisor.reasoner().infos().len();
    for info in advisor.diagnostics() {
        eprintln!("{info}");
    }
    if undefined > 0 {
        let inputs: Vec<String> = advisor
            .features()
            .inputs()
            .iter()
            .map(|(name, arity)| format!("{name}/{arity}"))
            .collect();
        eprintln!("note: the feature map writes {}", inputs.join(", "));
    }
    Ok(advisor)
}

/// The DoorKey rule sources: the configured files or the shipped defaults.
pub fn doorkey_sources(section: &AdvisorSection) -> anyhow::Result<Sources> {
    sources(
        section,
        Ok(builtin("rules/doorkey/policy.lp", rules::DOORKEY_POLICY)),
        builtin("rules/doorkey/action_map.lp", rules::DOORKEY_ACTION_MAP),
    )
}

/// The DoorKey advisor (default policy: the paper's, learned on 5x5 with one key).
pub fn doorkey(
    section: &AdvisorSection,
    env: &DoorKey,
) -> anyhow::Result<Advisor<DoorKeyFeatures>> {
    build(
        DoorKeyFeatures::new(),
        &doorkey_sources(section)?,
        env,
        section,
    )
}

/// The OfficeWorld rule sources for `task`: the configured files, or the shipped defaults —
/// the paper's DeliverCoffee policy for the delivery tasks with coffee, VisitAB for PatrolAB
/// and PatrolABC (the paper's transfers).
pub fn office_sources(section: &AdvisorSection, task: OfficeTask) -> anyhow::Result<Sources> {
    let policy = match task {
        OfficeTask::DeliverCoffee | OfficeTask::DeliverCoffeeAndMail => Ok(builtin(
            "rules/officeworld/deliver_coffee.lp",
            rules::OFFICE_DELIVER_COFFEE,
        )),
        OfficeTask::PatrolAB | OfficeTask::PatrolABC => Ok(builtin(
            "rules/officeworld/visit_ab.lp",
            rules::OFFICE_VISIT_AB,
        )),
        other => Err(anyhow!(
            "[advisor] no shipped policy for {}: name one with `policy = [\"FILE.lp\"]`",
            other.name()
        )),
    };
    sources(
        section,
        policy,
        builtin("rules/officeworld/action_map.lp", rules::OFFICE_ACTION_MAP),
    )
}

/// The OfficeWorld advisor.
pub fn office(
    section: &AdvisorSection,
    env: &OfficeWorld,
) -> anyhow::Result<Advisor<OfficeFeatures>> {
    build(
        OfficeFeatures::new(env.map()),
        &office_sources(section, env.task())?,
        env,
        section,
    )
}

/// Whether the section asks for any guidance.
pub fn wanted(section: Option<&AdvisorSection>) -> bool {
    section.is_some_and(|s| s.mode != "none")
}
