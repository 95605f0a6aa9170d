//! The paper's claims and the rules that judge them.
//!
//! A claim is an ordering ("SR-DQN's final return above DQN's", "more than twice", "at least
//! 90% of"), and with five seeds a difference of means says little by itself. So every ordering
//! is judged on the 95% percentile-bootstrap interval of `mean(a) − k·mean(b)`
//! ([`stats::bootstrap_diff_ci`]): on the paper's side when the whole interval is above 0,
//! against it when the whole interval is below 0, inconclusive otherwise. A claim is
//! *reproduced* when each of its orderings is on the paper's side, *contradicted* when one is
//! against it, and *inconclusive* otherwise.
//!
//! Each claim is judged four times: on the discounted return (the run's γ, the paper's metric)
//! and on MiniGrid's own undiscounted return, each against the reproduction's own baselines and
//! against the strongest variant of each baseline (for DoorKey-8x8 DQN and RM-DQN also with
//! Stable-Baselines3's ε, RM-DQN with shaping; on OfficeWorld RM-DQN with shaping and over the
//! flags observation). The headline verdict is the paper's metric against the strongest
//! baselines; the other three show what flips it.

use srdqn_run::stats;

use crate::keys::{GroupKey, Setting, Study, Variant};
use crate::{ABLATION_REFERENCE, Group, SCALABILITY, find, overhead_percent};
use srdqn_env::officeworld::OfficeTask;

/// The return a claim reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    /// Σ γᵗ·rₜ with the run's γ: the paper's metric.
    Discounted,
    /// Σ rₜ: MiniGrid's own return.
    Undiscounted,
}

impl Metric {
    /// Both, the paper's first.
    pub const ALL: [Metric; 2] = [Metric::Discounted, Metric::Undiscounted];

    /// As the report names it.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Discounted => "discounted",
            Metric::Undiscounted => "undiscounted",
        }
    }
}

/// Which variant of a baseline a claim compares with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Baselines {
    /// The reproduction's own: DQN and RM-DQN of the scalability experiments (on DoorKey with
    /// the ε schedule every method shares; on OfficeWorld RM-DQN as its authors run it).
    Default,
    /// In each setting, the variant of each baseline with the highest mean final return under
    /// the metric judged.
    Strongest,
}

impl Baselines {
    /// Both, the default first.
    pub const ALL: [Baselines; 2] = [Baselines::Default, Baselines::Strongest];

    /// As the report names it.
    pub fn name(self) -> &'static str {
        match self {
            Baselines::Default => "default baselines",
            Baselines::Strongest => "strongest baselines",
        }
    }
}

/// A baseline method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Dqn,
    RmDqn,
}

/// Variants of the baselines beside the reproduction's own: (study, variant, label).
/// DoorKey-8x8 only for the DoorKey ones (`experiments/paper/doorkey_baselines.toml`).
pub const BASELINE_VARIANTS: [(Study, Variant, &str); 5] = [
    (Study::DoorkeyBaselines, Variant::DqnSb3Eps, "DQN (SB3 ε)"),
    (
        Study::DoorkeyBaselines,
        Variant::RmDqnSb3Eps,
        "RM-DQN (SB3 ε)",
    ),
    (
        Study::DoorkeyBaselines,
        Variant::RmDqnShaping,
        "RM-DQN with shaping",
    ),
    (Study::Office, Variant::RmDqnShaping, "RM-DQN with shaping"),
    (
        Study::Office,
        Variant::RmDqnFlags,
        "RM-DQN, flags observation",
    ),
];

/// The DoorKey settings where the extra baselines run.
const DOORKEY_8X8: [Setting; 3] = [
    Setting::DoorKey { size: 8, keys: 1 },
    Setting::DoorKey { size: 8, keys: 2 },
    Setting::DoorKey { size: 8, keys: 4 },
];

/// The baselines' forms that play `role`.
fn plays(role: Role, variant: Variant) -> bool {
    match role {
        Role::Dqn => matches!(variant, Variant::Dqn | Variant::DqnSb3Eps),
        Role::RmDqn => matches!(
            variant,
            Variant::RmDqn | Variant::RmDqnSb3Eps | Variant::RmDqnShaping | Variant::RmDqnFlags
        ),
    }
}

/// The candidates for a baseline in a setting of `study`, the reproduction's own first.
fn candidates(role: Role, study: Study, setting: Setting) -> Vec<(Study, Variant)> {
    let own = match role {
        Role::Dqn => Variant::Dqn,
        Role::RmDqn => Variant::RmDqn,
    };
    let own_study = if study == Study::Office {
        Study::Office
    } else {
        Study::Doorkey
    };
    let mut out = vec![(own_study, own)];
    let doorkey_8x8 = study == Study::Doorkey && DOORKEY_8X8.contains(&setting);
    for (e, v, _) in BASELINE_VARIANTS {
        let fits = plays(role, v)
            && match e {
                Study::DoorkeyBaselines => doorkey_8x8,
                Study::Office => study == Study::Office,
                _ => false,
            };
        if fits {
            out.push((e, v));
        }
    }
    out
}

/// The label of a group's variant in tables and figures, when it is not its method's name.
pub fn variant_label(experiment: &str, variant: &str) -> Option<&'static str> {
    BASELINE_VARIANTS
        .iter()
        .find(|(e, v, _)| e.name() == experiment && v.name() == variant)
        .map(|(_, _, l)| *l)
}

/// Where the 95% interval of an ordering lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Entirely on the paper's side.
    Paper,
    /// Entirely on the other side.
    Against,
    /// It straddles the boundary.
    Inconclusive,
}

impl Side {
    /// Every part on the paper's side: the paper's; one against: against; else inconclusive.
    fn all(sides: &[Side]) -> Side {
        if sides.contains(&Side::Against) {
            Side::Against
        } else if sides.iter().all(|&s| s == Side::Paper) {
            Side::Paper
        } else {
            Side::Inconclusive
        }
    }

    /// One part on the paper's side suffices; all against: against.
    fn any(sides: &[Side]) -> Side {
        if sides.contains(&Side::Paper) {
            Side::Paper
        } else if !sides.is_empty() && sides.iter().all(|&s| s == Side::Against) {
            Side::Against
        } else {
            Side::Inconclusive
        }
    }

    fn of_bool(holds: bool) -> Side {
        if holds { Side::Paper } else { Side::Against }
    }
}

/// A claim's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Every ordering of the rule on the paper's side.
    Reproduced,
    /// Some ordering of the rule on the other side.
    Contradicted,
    /// Neither: some interval straddles its boundary.
    Inconclusive,
    /// Some group the rule needs has no complete run.
    NotRun,
}

impl Verdict {
    /// As the report writes it.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Contradicted => "contradicted",
            Verdict::Inconclusive => "inconclusive",
            Verdict::NotRun => "not run",
        }
    }

    fn of(side: Side) -> Verdict {
        match side {
            Side::Paper => Verdict::Reproduced,
            Side::Against => Verdict::Contradicted,
            Side::Inconclusive => Verdict::Inconclusive,
        }
    }
}

/// One judgement of a claim: under a metric, against a choice of baselines.
#[derive(Clone, Debug)]
pub struct Judgement {
    /// The metric read.
    pub metric: Metric,
    /// The baselines compared with.
    pub baselines: Baselines,
    /// The verdict.
    pub verdict: Verdict,
    /// The numbers the rule read (or what is missing).
    pub numbers: String,
}

/// One claim of the paper, judged.
#[derive(Clone, Debug)]
pub struct Claim {
    /// `1` to `8`; claim 6 is judged in two parts, `6a` and `6b`.
    pub id: &'static str,
    /// The paper's claim.
    pub claim: &'static str,
    /// The rule that decides it.
    pub rule: &'static str,
    /// Every metric × baselines, in [`Metric::ALL`] × [`Baselines::ALL`] order.
    pub judgements: Vec<Judgement>,
    /// Whether some group it read has fewer complete runs than planned.
    pub partial: bool,
}

impl Claim {
    /// The headline: the paper's metric against the strongest baselines.
    pub fn headline(&self) -> &Judgement {
        self.judgement(Metric::Discounted, Baselines::Strongest)
    }

    /// The judgement under `metric` against `baselines`.
    pub fn judgement(&self, metric: Metric, baselines: Baselines) -> &Judgement {
        self.judgements
            .iter()
            .find(|j| j.metric == metric && j.baselines == baselines)
            .expect("every claim is judged under every metric and baselines")
    }

    /// The headline verdict.
    pub fn verdict(&self) -> Verdict {
        self.headline().verdict
    }
}

/// The ceiling of a setting's training return under each metric: an optimal agent taking the
/// run's final ε of random actions (`srdqn_run::ceiling`), for claim 3's "acceptable".
#[derive(Clone, Debug)]
pub struct SettingCeiling {
    /// The study.
    pub study: Study,
    /// The setting.
    pub setting: Setting,
    /// Its discounted and undiscounted ε-ceiling.
    pub with_epsilon: [f64; 2],
}

/// Looks groups up for a claim, remembering what is missing or partial.
struct Needs<'a> {
    groups: &'a [Group],
    metric: Metric,
    baselines: Baselines,
    missing: Vec<String>,
    partial: bool,
}

impl<'a> Needs<'a> {
    fn get(&mut self, study: Study, variant: Variant, setting: Setting) -> Option<&'a Group> {
        let key = GroupKey::new(study, variant, setting);
        let g = find(self.groups, key).filter(|g| g.has_numbers());
        match g {
            Some(g) => {
                self.partial |= g.complete < g.planned;
                Some(g)
            }
            None => {
                self.missing.push(key.path());
                None
            }
        }
    }

    /// A baseline: the reproduction's own, or the strongest of its variants that have runs
    /// (the own one must have runs). Its label names the variant.
    fn baseline(&mut self, role: Role, study: Study, setting: Setting) -> Option<Picked<'a>> {
        let all = candidates(role, study, setting);
        let (own_e, own_v) = all[0];
        let own = self.get(own_e, own_v, setting)?;
        let mut best = own;
        if self.baselines == Baselines::Strongest {
            for &(e, v) in &all[1..] {
                let key = GroupKey::new(e, v, setting);
                if let Some(g) = find(self.groups, key).filter(|g| g.has_numbers()) {
                    self.partial |= g.complete < g.planned;
                    if mean(&g.finals(self.metric)) > mean(&best.finals(self.metric)) {
                        best = g;
                    }
                }
            }
        }
        Some(Picked {
            group: best,
            label: variant_label(&best.experiment, &best.variant).unwrap_or(best.method),
        })
    }
}

/// A baseline picked for a claim, with its label.
struct Picked<'a> {
    group: &'a Group,
    label: &'static str,
}

fn mean(v: &[f64]) -> f64 {
    stats::mean(v).unwrap_or(f64::NAN)
}

/// The ordering `mean(a) > k·mean(b)`, judged on its interval; with its text.
fn ordering(a: &[f64], b: &[f64], k: f64, name_a: &str, name_b: &str) -> (Side, String) {
    let ci = stats::bootstrap_diff_ci(
        a,
        b,
        k,
        0.95,
        stats::BOOTSTRAP_RESAMPLES,
        crate::BOOTSTRAP_SEED,
    );
    let (side, interval) = match ci {
        Some((lo, hi)) => (
            if lo > 0.0 {
                Side::Paper
            } else if hi < 0.0 {
                Side::Against
            } else {
                Side::Inconclusive
            },
            format!("[{lo:.3}, {hi:.3}]"),
        ),
        None => (Side::Inconclusive, "–".into()),
    };
    let scaled = if k == 1.0 {
        name_b.to_string()
    } else {
        format!("{k}×{name_b}")
    };
    (side, format!("{name_a} − {scaled} {interval}"))
}

/// Judges one claim under every metric and choice of baselines.
fn claim(
    id: &'static str,
    claim: &'static str,
    rule: &'static str,
    groups: &[Group],
    judge: impl Fn(&mut Needs<'_>) -> Option<(Side, String)>,
) -> Claim {
    let mut judgements = Vec::new();
    let mut partial = false;
    for metric in Metric::ALL {
        for baselines in Baselines::ALL {
            let mut needs = Needs {
                groups,
                metric,
                baselines,
                missing: Vec::new(),
                partial: false,
            };
            let judged = judge(&mut needs);
            let (verdict, numbers) = match judged {
                Some((side, numbers)) if needs.missing.is_empty() => (Verdict::of(side), numbers),
                _ => (
                    Verdict::NotRun,
                    format!("no complete run of {}", needs.missing.join(", ")),
                ),
            };
            partial |= needs.partial && verdict != Verdict::NotRun;
            judgements.push(Judgement {
                metric,
                baselines,
                verdict,
                numbers,
            });
        }
    }
    Claim {
        id,
        claim,
        rule,
        judgements,
        partial,
    }
}

/// Threshold of claim 1: every method at least this share of the best.
pub const SIMILAR: f64 = 0.8;
/// Threshold of claim 3: an acceptable final return is at least this share of the setting's
/// ε-ceiling.
pub const ACCEPTABLE_SHARE: f64 = 0.1;
/// Threshold of claim 5: exploitation alone "comes close": at least this share of SR-DQN's.
pub const CLOSE: f64 = 0.9;
/// Threshold of claim 8: SR's time overhead, in percent.
pub const OVERHEAD_PERCENT: f64 = 5.0;
/// A seed "learns" when its final return exceeds this share of the best seed's in its setting.
pub const LEARNS_SHARE: f64 = 0.1;

fn short(setting: Setting) -> String {
    setting.value()
}

/// Every claim of the paper, judged on `groups`; `ceilings` gives claim 3 its threshold.
pub fn claims(groups: &[Group], ceilings: &[SettingCeiling]) -> Vec<Claim> {
    let dk = Study::Doorkey;
    let office = Study::Office;
    let srdqn = Variant::Srdqn;
    let mut out = Vec::new();
    out.push(claim(
        "1",
        "DoorKey 8x8 with 1 key: all methods similar.",
        "at 8x8_1key, each of DQN, RM-DQN and SR-DQN has a final return above 0.8 × the best \
         of the three (the interval of each method − 0.8×best above 0)",
        groups,
        |n| {
            let s = Setting::DoorKey { size: 8, keys: 1 };
            let d = n.baseline(Role::Dqn, dk, s);
            let r = n.baseline(Role::RmDqn, dk, s);
            let sr = n.get(dk, srdqn, s);
            let (d, r, sr) = (d?, r?, sr?);
            let m = n.metric;
            let all = [
                (d.label, d.group.finals(m)),
                (r.label, r.group.finals(m)),
                ("SR-DQN", sr.finals(m)),
            ];
            let best = all
                .iter()
                .max_by(|a, b| mean(&a.1).total_cmp(&mean(&b.1)))
                .expect("three methods");
            let mut sides = Vec::new();
            let mut text = vec![means_text(&all)];
            for (label, v) in all.iter().filter(|x| x.0 != best.0) {
                let (side, t) = ordering(v, &best.1, SIMILAR, label, best.0);
                sides.push(side);
                text.push(t);
            }
            Some((Side::all(&sides), text.join("; ")))
        },
    ));
    out.push(claim(
        "2",
        "DoorKey 8x8 with 2 and 4 keys: SR-DQN's final return more than twice DQN's and above RM-DQN's.",
        "in both 8x8_2keys and 8x8_4keys: the intervals of SR-DQN − 2×DQN and of SR-DQN − RM-DQN \
         above 0",
        groups,
        |n| {
            let mut sides = Vec::new();
            let mut text = Vec::new();
            for s in [
                Setting::DoorKey { size: 8, keys: 2 },
                Setting::DoorKey { size: 8, keys: 4 },
            ] {
                let d = n.baseline(Role::Dqn, dk, s);
                let r = n.baseline(Role::RmDqn, dk, s);
                let sr = n.get(dk, srdqn, s);
                let (d, r, sr) = (d?, r?, sr?);
                let m = n.metric;
                let (a, t1) = ordering(&sr.finals(m), &d.group.finals(m), 2.0, "SR-DQN", d.label);
                let (b, t2) = ordering(&sr.finals(m), &r.group.finals(m), 1.0, "SR-DQN", r.label);
                sides.extend([a, b]);
                text.push(format!(
                    "{}: {}; {t1}; {t2}",
                    short(s),
                    means_text(&[
                        ("SR-DQN", sr.finals(m)),
                        (d.label, d.group.finals(m)),
                        (r.label, r.group.finals(m)),
                    ])
                ));
            }
            Some((Side::all(&sides), text.join("; ")))
        },
    ));
    out.push(claim(
        "3",
        "DoorKey 16x16 with 1 and 2 keys: only SR-DQN reaches an acceptable return.",
        "in both 16x16 settings, on the training return the paper plots: the intervals of \
         SR-DQN − DQN and SR-DQN − RM-DQN above 0, and of SR-DQN − 0.1 × the ceiling (an \
         optimal agent taking the final ε of random actions) above 0",
        groups,
        |n| {
            let mut sides = Vec::new();
            let mut text = Vec::new();
            for s in [
                Setting::DoorKey { size: 16, keys: 1 },
                Setting::DoorKey { size: 16, keys: 2 },
            ] {
                let d = n.baseline(Role::Dqn, dk, s);
                let r = n.baseline(Role::RmDqn, dk, s);
                let sr = n.get(dk, srdqn, s);
                let (d, r, sr) = (d?, r?, sr?);
                let m = n.metric;
                let (a, t1) = ordering(&sr.finals(m), &d.group.finals(m), 1.0, "SR-DQN", d.label);
                let (b, t2) = ordering(&sr.finals(m), &r.group.finals(m), 1.0, "SR-DQN", r.label);
                sides.extend([a, b]);
                let mut t = format!(
                    "{}: {}; {t1}; {t2}",
                    short(s),
                    means_text(&[
                        ("SR-DQN", sr.finals(m)),
                        (d.label, d.group.finals(m)),
                        (r.label, r.group.finals(m)),
                    ])
                );
                let ceiling = ceilings
                    .iter()
                    .find(|c| c.study == dk && c.setting == s)
                    .map(|c| c.with_epsilon[(m == Metric::Undiscounted) as usize]);
                match ceiling {
                    Some(c) => {
                        let (side, t3) =
                            ordering(&sr.finals(m), &[c], ACCEPTABLE_SHARE, "SR-DQN", "ceiling");
                        sides.push(side);
                        t.push_str(&format!("; ceiling {c:.3}; {t3}"));
                    }
                    None => {
                        sides.push(Side::Inconclusive);
                        t.push_str("; no ceiling computed");
                    }
                }
                text.push(t);
            }
            Some((Side::all(&sides), text.join("; ")))
        },
    ));
    out.push(claim(
        "4",
        "OfficeWorld, both tasks: SR-DQN has the highest final return with lower spread than DQN; RM-DQN converges slower and lower.",
        "in both tasks: the intervals of SR-DQN − DQN and SR-DQN − RM-DQN (final return) and of \
         SR-DQN − RM-DQN on the mean of the ten tenths (area under the curve) above 0; spread \
         as the share of seeds that learn (final return above 0.1 × the best seed's of the \
         setting): SR-DQN's above DQN's (below: against; equal: inconclusive)",
        groups,
        |n| {
            let mut sides = Vec::new();
            let mut text = Vec::new();
            for s in [
                Setting::Office(OfficeTask::DeliverCoffeeAndMail),
                Setting::Office(OfficeTask::PatrolABC),
            ] {
                let d = n.baseline(Role::Dqn, office, s);
                let r = n.baseline(Role::RmDqn, office, s);
                let sr = n.get(office, srdqn, s);
                let (d, r, sr) = (d?, r?, sr?);
                let m = n.metric;
                let (a, t1) = ordering(&sr.finals(m), &d.group.finals(m), 1.0, "SR-DQN", d.label);
                let (b, t2) = ordering(&sr.finals(m), &r.group.finals(m), 1.0, "SR-DQN", r.label);
                let (c, t3) = ordering(&sr.aucs(m), &r.group.aucs(m), 1.0, "SR-DQN", r.label);
                let best = [sr.finals(m), d.group.finals(m), r.group.finals(m)]
                    .iter()
                    .flatten()
                    .copied()
                    .fold(0.0f64, f64::max);
                let learn = |v: &[f64]| {
                    let k = v.iter().filter(|&&x| x > LEARNS_SHARE * best && x > 0.0).count();
                    (k, v.len())
                };
                let (ks, ns) = learn(&sr.finals(m));
                let (kd, nd) = learn(&d.group.finals(m));
                let (fs, fd) = (ks as f64 / ns as f64, kd as f64 / nd as f64);
                let spread = if fs > fd {
                    Side::Paper
                } else if fs < fd {
                    Side::Against
                } else {
                    Side::Inconclusive
                };
                sides.extend([a, b, c, spread]);
                text.push(format!(
                    "{}: {}; {t1}; {t2}; area {t3}; seeds that learn SR-DQN {ks}/{ns}, {} {kd}/{nd}",
                    short(s),
                    means_text(&[
                        ("SR-DQN", sr.finals(m)),
                        (d.label, d.group.finals(m)),
                        (r.label, r.group.finals(m)),
                    ]),
                    d.label
                ));
            }
            Some((Side::all(&sides), text.join("; ")))
        },
    ));
    out.push(claim(
        "5",
        "Each SR component alone beats DQN; exploitation alone comes close to the full method; exploration alone grows faster at the very start.",
        "DoorKey 8x8, 4 keys: the intervals of SR-Exploration − DQN, SR-Exploitation − DQN, \
         SR-Exploitation − 0.9×SR-DQN (final return) and SR-Exploration − SR-Exploitation \
         (first tenth) above 0",
        groups,
        |n| {
            let d = n.baseline(Role::Dqn, dk, ABLATION_REFERENCE);
            let full = n.get(dk, srdqn, ABLATION_REFERENCE);
            let components = Study::AblationComponents;
            let x = n.get(components, Variant::Exploration, Setting::None);
            let t = n.get(components, Variant::Exploitation, Setting::None);
            let (d, full, x, t) = (d?, full?, x?, t?);
            let m = n.metric;
            let parts = [
                ordering(&x.finals(m), &d.group.finals(m), 1.0, "SR-Exploration", d.label),
                ordering(&t.finals(m), &d.group.finals(m), 1.0, "SR-Exploitation", d.label),
                ordering(&t.finals(m), &full.finals(m), CLOSE, "SR-Exploitation", "SR-DQN"),
                ordering(
                    &x.first_tenths(m),
                    &t.first_tenths(m),
                    1.0,
                    "SR-Exploration",
                    "SR-Exploitation (first tenth)",
                ),
            ];
            let mut text = vec![means_text(&[
                (d.label, d.group.finals(m)),
                ("SR-Exploration", x.finals(m)),
                ("SR-Exploitation", t.finals(m)),
                ("SR-DQN", full.finals(m)),
            ])];
            text.extend(parts.iter().map(|p| p.1.clone()));
            let sides: Vec<Side> = parts.iter().map(|p| p.0).collect();
            Some((Side::all(&sides), text.join("; ")))
        },
    ));
    out.push(claim(
        "6a",
        "Lower ε_f and ε_r degrade the result.",
        "DoorKey 8x8, 4 keys: the intervals of (0.3/0.3) − (0.1/0.1) and (0.3/0.3) − (0.2/0.2) \
         of ε_f/ε_r (final return) above 0",
        groups,
        |n| {
            let (e, run) = (Study::AblationEpsilon, Variant::Run);
            let reference = n.get(dk, srdqn, ABLATION_REFERENCE);
            let low1 = n.get(e, run, epsilon(1, 1));
            let low2 = n.get(e, run, epsilon(2, 2));
            let (reference, low1, low2) = (reference?, low1?, low2?);
            let m = n.metric;
            Some(reference_above(
                ("0.3/0.3", reference),
                [("0.1/0.1", low1), ("0.2/0.2", low2)],
                m,
            ))
        },
    ));
    out.push(claim(
        "6b",
        "Too high an ε_f makes the result unstable.",
        "DoorKey 8x8, 4 keys: the late oscillation of a run — the standard deviation of its \
         last five tenths' mean training returns — higher at ε_f = 0.5 (0.5/0.3 or 0.5/0.5) \
         than at 0.3/0.3: the interval of either difference above 0 (both below: against)",
        groups,
        |n| {
            let (e, run) = (Study::AblationEpsilon, Variant::Run);
            let reference = n.get(dk, srdqn, ABLATION_REFERENCE);
            let hi1 = n.get(e, run, epsilon(5, 3));
            let hi2 = n.get(e, run, epsilon(5, 5));
            let (reference, hi1, hi2) = (reference?, hi1?, hi2?);
            let m = n.metric;
            let a = ordering(
                &hi1.late_stds(m),
                &reference.late_stds(m),
                1.0,
                "0.5/0.3",
                "0.3/0.3",
            );
            let b = ordering(
                &hi2.late_stds(m),
                &reference.late_stds(m),
                1.0,
                "0.5/0.5",
                "0.3/0.3",
            );
            Some((
                Side::any(&[a.0, b.0]),
                format!(
                    "late oscillation {}; {}; {}",
                    means_text4(&[
                        ("0.3/0.3", reference.late_stds(m)),
                        ("0.5/0.3", hi1.late_stds(m)),
                        ("0.5/0.5", hi2.late_stds(m)),
                    ]),
                    a.1,
                    b.1
                ),
            ))
        },
    ));
    out.push(claim(
        "7",
        "ρ ≤ 0.5 and ρ near 1 do worse than 0.8.",
        "DoorKey 8x8, 4 keys: the intervals of (ρ 0.8) − (ρ 0.5) and (ρ 0.8) − (ρ 0.99) \
         (final return) above 0",
        groups,
        |n| {
            let reference = n.get(dk, srdqn, ABLATION_REFERENCE);
            let low = n.get(Study::AblationRho, Variant::Run, Setting::Rho(50));
            let high = n.get(Study::AblationRho, Variant::Run, Setting::Rho(99));
            let (reference, low, high) = (reference?, low?, high?);
            let m = n.metric;
            Some(reference_above(
                ("ρ 0.8", reference),
                [("ρ 0.5", low), ("ρ 0.99", high)],
                m,
            ))
        },
    ));
    out.push(claim(
        "8",
        "SR's time overhead stays within 5% (the authors': within 1%).",
        "in every scalability setting: SR's overhead — the advisor's time (feature map, \
         reasoning), timed inside each SR-DQN run, over the rest of its training time, mean \
         over seeds — ≤ 5%. The wall-time increment over DQN is shown beside it, not judged: \
         it also carries the methods' different episodes and evaluations, and whatever else \
         the machine ran. It reads no return, so every column agrees",
        groups,
        |n| {
            let (mut worst, mut worst_wall) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
            let mut all = true;
            for (e, s) in SCALABILITY {
                let (Some(d), Some(sr)) = (n.get(e, Variant::Dqn, s), n.get(e, srdqn, s)) else {
                    all = false;
                    continue;
                };
                match sr.advisor_share {
                    Some(share) => worst = worst.max(overhead_percent(share)),
                    None => all = false,
                }
                if let (Some(a), Some(b)) = (d.seconds, sr.seconds) {
                    worst_wall = worst_wall.max(100.0 * (b - a) / a);
                }
            }
            all.then(|| {
                (
                    Side::of_bool(worst <= OVERHEAD_PERCENT),
                    format!(
                        "largest overhead {worst:+.2}% (within 1%: {}); largest wall-time \
                         increment over DQN {worst_wall:+.1}%",
                        if worst <= 1.0 { "yes" } else { "no" }
                    ),
                )
            })
        },
    ));
    out
}

/// The ablation's setting of ε_f and ε_r, in tenths.
fn epsilon(f_tenths: u8, r_tenths: u8) -> Setting {
    Setting::Epsilon { f_tenths, r_tenths }
}

/// The reference setting's final return above each of two others' (both orderings on the
/// paper's side), with the means and the intervals as text.
fn reference_above(
    reference: (&str, &Group),
    others: [(&str, &Group); 2],
    m: Metric,
) -> (Side, String) {
    let (label, group) = reference;
    let parts: Vec<(Side, String)> = others
        .iter()
        .map(|(l, g)| ordering(&group.finals(m), &g.finals(m), 1.0, label, l))
        .collect();
    let means = means_text(&[
        (others[0].0, others[0].1.finals(m)),
        (others[1].0, others[1].1.finals(m)),
        (label, group.finals(m)),
    ]);
    (
        Side::all(&[parts[0].0, parts[1].0]),
        format!("{means}; {}; {}", parts[0].1, parts[1].1),
    )
}

/// `A 0.123, B 0.045`: the means of each method's values.
fn means_text(v: &[(&str, Vec<f64>)]) -> String {
    v.iter()
        .map(|(l, x)| format!("{l} {:.3}", mean(x)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// As [`means_text`], with four decimals (small quantities).
fn means_text4(v: &[(&str, Vec<f64>)]) -> String {
    v.iter()
        .map(|(l, x)| format!("{l} {:.4}", mean(x)))
        .collect::<Vec<_>>()
        .join(", ")
}
