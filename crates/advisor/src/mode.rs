//! The ablation modes and their names in configuration files.

/// Which of SR-DQN's two mechanisms act (the paper's ablation), or neither: `both`,
/// `exploration`, `exploitation`, `none`, `observe` ([`Mode::ALL`], [`Mode::name`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// SR-Exploration and SR-Exploitation: SR-DQN.
    #[default]
    Both,
    /// SR-Exploration only.
    Exploration,
    /// SR-Exploitation only.
    Exploitation,
    /// Neither: plain DQN (the advisor is not consulted).
    None,
    /// Consulted and logged (advised and followed shares, time) but never acted on: the agent
    /// is plain DQN, step for step, so this measures the symbolic overhead alone and how often
    /// DQN's own choices agree with the rules.
    Observe,
}

impl Mode {
    /// Every mode, in the order configuration errors list them.
    pub const ALL: [Mode; 5] = [
        Mode::Both,
        Mode::Exploration,
        Mode::Exploitation,
        Mode::None,
        Mode::Observe,
    ];

    /// The mode's name in configuration files: `both`, `exploration`, `exploitation`, `none`
    /// or `observe` (the one place these names are written).
    pub const fn name(self) -> &'static str {
        match self {
            Mode::Both => "both",
            Mode::Exploration => "exploration",
            Mode::Exploitation => "exploitation",
            Mode::None => "none",
            Mode::Observe => "observe",
        }
    }

    /// The mode called `name` ([`Mode::name`]).
    pub fn from_name(name: &str) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| m.name() == name)
    }

    pub(crate) fn explores(self) -> bool {
        matches!(self, Mode::Both | Mode::Exploration)
    }

    pub(crate) fn exploits(self) -> bool {
        matches!(self, Mode::Both | Mode::Exploitation)
    }
}

impl serde::Serialize for Mode {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Mode {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Mode, D::Error> {
        const NAMES: [&str; 5] = [
            Mode::ALL[0].name(),
            Mode::ALL[1].name(),
            Mode::ALL[2].name(),
            Mode::ALL[3].name(),
            Mode::ALL[4].name(),
        ];
        let name = String::deserialize(d)?;
        Mode::from_name(&name).ok_or_else(|| serde::de::Error::unknown_variant(&name, &NAMES))
    }
}

/// How SR-Exploitation rescales the Q-values of the advised actions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rescale {
    /// The paper's Eq. 3: Q'(a) = Q(a)·(1 + ε·w_a). Where Q is negative (an untrained
    /// network) a factor above 1 pushes the advised action down, not up.
    #[default]
    Paper,
    /// Shift-invariant: Q'(a) = m + (Q(a) − m)·(1 + ε·w_a) with m = min_a Q(a), so the advised
    /// actions rise relative to the others whatever the sign of Q (not in the paper).
    Shifted,
}

impl Rescale {
    /// Whether this is the paper's rescaling (the default; left out of recorded configs).
    pub fn is_paper(&self) -> bool {
        *self == Rescale::Paper
    }
}
