//! The reproduction's names, typed: its experiment files ([`Study`]), their variants
//! ([`Variant`]) and the settings its claims and panels read ([`Setting`]).
//!
//! A run's id is `variant/setting/seedN` under its study's folder, the setting being the
//! sweep's axis part (`setting=8x8_2keys`, `env.task=PatrolABC`); the groups read from the run
//! folders carry those as text. The claims and panels name them only through these types, so
//! each spelling lives here once, and a test plans the shipped experiment files and finds
//! every group a claim or a panel reads.

use srdqn_env::officeworld::OfficeTask;

/// An experiment file of the reproduction, `experiments/paper/<name>.toml`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Study {
    /// The learning-rate × target-update search for DQN on DoorKey.
    TuneDoorkey,
    /// The same search on OfficeWorld, per task.
    TuneOffice,
    /// OfficeWorld: DQN, RM-DQN and SR-DQN on the paper's two tasks.
    Office,
    /// DoorKey: the three methods on the paper's five settings.
    Doorkey,
    /// DoorKey 8x8: the baselines' other forms (SB3's ε, shaping).
    DoorkeyBaselines,
    /// SR-DQN's exploration and exploitation apart.
    AblationComponents,
    /// ε_f and ε_r.
    AblationEpsilon,
    /// ρ.
    AblationRho,
}

impl Study {
    /// Every study, in the order the reproduction runs them.
    pub const ALL: [Study; 8] = [
        Study::TuneDoorkey,
        Study::TuneOffice,
        Study::Office,
        Study::Doorkey,
        Study::DoorkeyBaselines,
        Study::AblationComponents,
        Study::AblationEpsilon,
        Study::AblationRho,
    ];

    /// The file's stem and the folder of its runs.
    pub fn name(self) -> &'static str {
        match self {
            Study::TuneDoorkey => "tune_doorkey",
            Study::TuneOffice => "tune_office",
            Study::Office => "office",
            Study::Doorkey => "doorkey",
            Study::DoorkeyBaselines => "doorkey_baselines",
            Study::AblationComponents => "ablation_components",
            Study::AblationEpsilon => "ablation_epsilon",
            Study::AblationRho => "ablation_rho",
        }
    }

    /// The study named `name`.
    pub fn from_name(name: &str) -> Option<Study> {
        Study::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// A variant of a study (`[variants.<name>]`): a method, or a form of one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    /// A study without variants names its runs `run`.
    Run,
    /// DQN.
    Dqn,
    /// RM-DQN.
    RmDqn,
    /// SR-DQN.
    Srdqn,
    /// SR-DQN with the shipped variants of the paper's OfficeWorld rules.
    SrdqnShippedRules,
    /// DQN with Stable-Baselines3's per-step ε schedule.
    DqnSb3Eps,
    /// RM-DQN with Stable-Baselines3's per-step ε schedule.
    RmDqnSb3Eps,
    /// RM-DQN with potential-based shaping.
    RmDqnShaping,
    /// RM-DQN over the observation with the task's progress flags (no CRM).
    RmDqnFlags,
    /// SR-DQN's exploration alone.
    Exploration,
    /// SR-DQN's exploitation alone.
    Exploitation,
}

impl Variant {
    /// Every variant.
    pub const ALL: [Variant; 11] = [
        Variant::Run,
        Variant::Dqn,
        Variant::RmDqn,
        Variant::Srdqn,
        Variant::SrdqnShippedRules,
        Variant::DqnSb3Eps,
        Variant::RmDqnSb3Eps,
        Variant::RmDqnShaping,
        Variant::RmDqnFlags,
        Variant::Exploration,
        Variant::Exploitation,
    ];

    /// As the experiment files name it.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Run => "run",
            Variant::Dqn => "dqn",
            Variant::RmDqn => "rm_dqn",
            Variant::Srdqn => "srdqn",
            Variant::SrdqnShippedRules => "srdqn_shipped_rules",
            Variant::DqnSb3Eps => "dqn_sb3_eps",
            Variant::RmDqnSb3Eps => "rm_dqn_sb3_eps",
            Variant::RmDqnShaping => "rm_dqn_shaping",
            Variant::RmDqnFlags => "rm_dqn_flags",
            Variant::Exploration => "exploration",
            Variant::Exploitation => "exploitation",
        }
    }

    /// The variant named `name`.
    pub fn from_name(name: &str) -> Option<Variant> {
        Variant::ALL.into_iter().find(|v| v.name() == name)
    }
}

/// The start of an OfficeWorld task's part in a run id's setting (`env.task=PatrolABC`), also
/// inside a tuning search's settings (`env.task=PatrolABC,agent.learning_rate=0.0005,…`).
pub const TASK_AXIS: &str = "env.task=";

/// The setting of a group: the axis part of its runs' ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    /// A study without axes.
    None,
    /// DoorKey of `size`×`size` with `keys` keys (`setting=8x8_2keys`).
    DoorKey {
        /// The grid's side.
        size: u8,
        /// The keys.
        keys: u8,
    },
    /// An OfficeWorld task (`env.task=PatrolABC`).
    Office(OfficeTask),
    /// The ablation's ε_f and ε_r, in tenths (`epsilon=f0.1_r0.3`).
    Epsilon {
        /// ε_f × 10.
        f_tenths: u8,
        /// ε_r × 10.
        r_tenths: u8,
    },
    /// The ablation's ρ, in hundredths (`advisor.rho=0.99`).
    Rho(u8),
}

impl Setting {
    /// As the run ids write it.
    pub fn id(self) -> String {
        match self {
            Setting::None => String::new(),
            Setting::DoorKey { size, keys } => format!(
                "setting={size}x{size}_{keys}key{}",
                if keys == 1 { "" } else { "s" }
            ),
            Setting::Office(task) => format!("{TASK_AXIS}{}", task.name()),
            Setting::Epsilon { f_tenths, r_tenths } => format!(
                "epsilon=f{}_r{}",
                f64::from(f_tenths) / 10.0,
                f64::from(r_tenths) / 10.0
            ),
            Setting::Rho(hundredths) => format!("advisor.rho={}", f64::from(hundredths) / 100.0),
        }
    }

    /// The value part of the id (`8x8_2keys`, `PatrolABC`).
    pub fn value(self) -> String {
        let id = self.id();
        match id.split_once('=') {
            Some((_, value)) => value.to_string(),
            None => id,
        }
    }

    /// As a figure's title names it.
    pub fn title(self) -> String {
        match self {
            Setting::None => String::new(),
            Setting::DoorKey { size, keys } => format!(
                "DoorKey {size}x{size}, {keys} key{}",
                if keys == 1 { "" } else { "s" }
            ),
            Setting::Office(task) => format!("OfficeWorld {}", task.name()),
            Setting::Epsilon { f_tenths, r_tenths } => format!(
                "ε_f = {}, ε_r = {}",
                f64::from(f_tenths) / 10.0,
                f64::from(r_tenths) / 10.0
            ),
            Setting::Rho(hundredths) => format!("ρ = {}", f64::from(hundredths) / 100.0),
        }
    }
}

/// A group of runs: a study's variant in a setting.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GroupKey {
    /// The study.
    pub study: Study,
    /// The variant.
    pub variant: Variant,
    /// The setting.
    pub setting: Setting,
}

impl GroupKey {
    /// `study`'s `variant` in `setting`.
    pub const fn new(study: Study, variant: Variant, setting: Setting) -> GroupKey {
        GroupKey {
            study,
            variant,
            setting,
        }
    }

    /// `study/variant/setting` (`study/variant` without a setting), as reports name it.
    pub fn path(self) -> String {
        match self.setting {
            Setting::None => format!("{}/{}", self.study.name(), self.variant.name()),
            s => format!("{}/{}/{}", self.study.name(), self.variant.name(), s.id()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_print_as_the_run_ids_write_them() {
        let cases = [
            (
                Setting::DoorKey { size: 8, keys: 1 },
                "setting=8x8_1key",
                "DoorKey 8x8, 1 key",
            ),
            (
                Setting::DoorKey { size: 16, keys: 2 },
                "setting=16x16_2keys",
                "DoorKey 16x16, 2 keys",
            ),
            (
                Setting::Office(OfficeTask::PatrolABC),
                "env.task=PatrolABC",
                "OfficeWorld PatrolABC",
            ),
            (
                Setting::Epsilon {
                    f_tenths: 1,
                    r_tenths: 3,
                },
                "epsilon=f0.1_r0.3",
                "ε_f = 0.1, ε_r = 0.3",
            ),
            (Setting::Rho(99), "advisor.rho=0.99", "ρ = 0.99"),
            (Setting::Rho(50), "advisor.rho=0.5", "ρ = 0.5"),
            (Setting::None, "", ""),
        ];
        for (setting, id, title) in cases {
            assert_eq!(
                (setting.id().as_str(), setting.title().as_str()),
                (id, title)
            );
        }
        assert_eq!(Setting::DoorKey { size: 8, keys: 4 }.value(), "8x8_4keys");
        let key = GroupKey::new(Study::Doorkey, Variant::Srdqn, Setting::Rho(80));
        assert_eq!(key.path(), "doorkey/srdqn/advisor.rho=0.8");
    }

    #[test]
    fn names_read_back() {
        for s in Study::ALL {
            assert_eq!(Study::from_name(s.name()), Some(s));
        }
        for v in Variant::ALL {
            assert_eq!(Variant::from_name(v.name()), Some(v));
        }
        assert_eq!(Study::from_name("nope"), None);
    }
}
