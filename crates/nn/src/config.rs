//! Network configuration.

use crate::NnError;

/// The body of a Q-network.
#[derive(Debug, Clone, PartialEq)]
pub enum Arch {
    /// Fully connected ReLU layers of the given widths on the flat observation
    /// (SB3 `MlpPolicy`; SB3's DQN default is `[64, 64]`).
    Mlp {
        /// Hidden layer widths, in order. May be empty (a linear Q-function).
        hidden: Vec<usize>,
    },
    /// The MiniGrid CNN on an `height × width × channels` image stored as MiniGrid's
    /// `image[i][j][c]` (flat index `(i·width + j)·channels + c`), i.e. NHWC with `H = i`, `W = j`:
    /// conv 2×2 → 16, ReLU, max-pool 2×2, conv 2×2 → 32, ReLU, conv 2×2 → 64, ReLU, flatten
    /// (in H, W, C order), then ReLU linear layers of the `hidden` widths.
    MinigridCnn {
        /// Image height (MiniGrid's first index `i`).
        height: usize,
        /// Image width (MiniGrid's second index `j`).
        width: usize,
        /// Channels (3 for MiniGrid's object, colour, state).
        channels: usize,
        /// Hidden widths of the linear layers after the flatten. May be empty.
        hidden: Vec<usize>,
    },
}

impl Default for Arch {
    fn default() -> Self {
        Arch::Mlp {
            hidden: vec![64, 64],
        }
    }
}

/// A complete Q-network configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct NetConfig {
    /// The body.
    pub arch: Arch,
    /// Length of one flat `u8` observation.
    pub obs_len: usize,
    /// Number of discrete actions (Q-values per observation).
    pub n_actions: usize,
    /// Dueling head: `Q = V + A − mean(A)` from one linear layer of `1 + n_actions` outputs
    /// (row 0 of its weight is the value stream).
    pub dueling: bool,
    /// Each `u8` observation value `x` enters the network as `x as f32 * scale`. SB3 does not
    /// scale flat Box observations for `MlpPolicy` (so 1.0, the default, matches it); SB3's
    /// `CnnPolicy` on a uint8 image divides by 255 (`scale = 1.0 / 255.0`). Not used with
    /// [`NetConfig::one_hot`].
    pub scale: f32,
    /// One-hot input ([`OneHot`]); `None`: the raw values.
    pub one_hot: Option<OneHot>,
}

/// A one-hot encoding of the observation. The entries are taken in groups of `group`
/// consecutive entries; the tuple of a group's values selects one of its `Π (high + 1)`
/// inputs (row-major over the group, the last entry fastest), all the group's others are 0.
/// With `group = 1` each entry is one-hot on its own (entry `e` with value `v` is input
/// `Σ_{d<e} (highs[d] + 1) + v`); with a MiniGrid cell's 3 channels as the group, each cell's
/// (object, colour, state) is one of 198 inputs.
///
/// The first hidden layer is computed as a sum of one weight row per group (PyTorch's
/// `EmbeddingBag(mode="sum")` plus a bias), which equals an `nn.Linear` on the one-hot vector
/// in values and gradients; [`crate::QNetwork::train_step`] moves only the rows a batch used
/// (SparseAdam). MLP only, with at least one hidden layer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OneHot {
    /// The largest value of every observation entry (`obs_len` of them).
    pub highs: Vec<u8>,
    /// Entries per group (1: each entry on its own); divides `obs_len`.
    pub group: usize,
}

/// The most one-hot inputs a network takes (a million rows of weights).
pub const MAX_ONE_HOT_INPUTS: usize = 1 << 20;

impl OneHot {
    /// Inputs of each group, or `None` past [`MAX_ONE_HOT_INPUTS`] (or a group of 0).
    pub fn group_inputs(&self) -> Option<Vec<usize>> {
        if self.group == 0 {
            return None;
        }
        let mut total = 0usize;
        let mut out = Vec::with_capacity(self.highs.len() / self.group);
        for g in self.highs.chunks(self.group) {
            let mut n = 1usize;
            for &h in g {
                n = n
                    .checked_mul(h as usize + 1)
                    .filter(|&n| n <= MAX_ONE_HOT_INPUTS)?;
            }
            total += n;
            if total > MAX_ONE_HOT_INPUTS {
                return None;
            }
            out.push(n);
        }
        Some(out)
    }
}

impl NetConfig {
    /// An MLP with SB3's default hidden widths `[64, 64]`, no dueling, scale 1.
    pub fn mlp(obs_len: usize, n_actions: usize) -> Self {
        NetConfig {
            arch: Arch::default(),
            obs_len,
            n_actions,
            dueling: false,
            scale: 1.0,
            one_hot: None,
        }
    }

    /// The MiniGrid CNN on the 7×7×3 view with hidden widths `[64, 64]` after the conv stack
    /// (SB3 DQN's default `net_arch` for a non-NatureCNN extractor), no dueling, scale 1.
    pub fn minigrid_cnn(n_actions: usize) -> Self {
        NetConfig {
            arch: Arch::MinigridCnn {
                height: 7,
                width: 7,
                channels: 3,
                hidden: vec![64, 64],
            },
            obs_len: 7 * 7 * 3,
            n_actions,
            dueling: false,
            scale: 1.0,
            one_hot: None,
        }
    }

    /// Replaces the hidden widths (of the MLP, or of the linear layers after the CNN).
    pub fn with_hidden(mut self, widths: Vec<usize>) -> Self {
        match &mut self.arch {
            Arch::Mlp { hidden } | Arch::MinigridCnn { hidden, .. } => *hidden = widths,
        }
        self
    }

    /// Turns the dueling head on or off.
    pub fn with_dueling(mut self, dueling: bool) -> Self {
        self.dueling = dueling;
        self
    }

    /// Feeds the observation one-hot entry by entry, entry `e` taking values `0..=highs[e]`
    /// ([`OneHot`] with groups of 1).
    pub fn with_one_hot(self, highs: Vec<u8>) -> Self {
        self.with_one_hot_groups(highs, 1)
    }

    /// Feeds the observation one-hot by groups of `group` consecutive entries ([`OneHot`]).
    pub fn with_one_hot_groups(mut self, highs: Vec<u8>, group: usize) -> Self {
        self.one_hot = Some(OneHot { highs, group });
        self
    }

    /// Number of inputs of the first layer: `obs_len`, or the one-hot vector's length (0 if
    /// the one-hot encoding is not valid).
    pub fn input_len(&self) -> usize {
        match &self.one_hot {
            Some(o) => o.group_inputs().map_or(0, |g| g.iter().sum()),
            None => self.obs_len,
        }
    }

    /// Sets the input scale factor.
    pub fn with_scale(mut self, scale: f32) -> Self {
        self.scale = scale;
        self
    }

    pub(crate) fn validate(&self) -> Result<(), NnError> {
        let bad = |s: String| Err(NnError::InvalidConfig(s));
        if self.obs_len == 0 {
            return bad("obs_len must be positive".into());
        }
        if self.n_actions == 0 {
            return bad("n_actions must be positive".into());
        }
        if !self.scale.is_finite() {
            return bad(format!("scale must be finite, got {}", self.scale));
        }
        let hidden = match &self.arch {
            Arch::Mlp { hidden } => hidden,
            Arch::MinigridCnn {
                height,
                width,
                channels,
                hidden,
            } => {
                if height * width * channels != self.obs_len {
                    return bad(format!(
                        "CNN image {height}×{width}×{channels} has {} values but obs_len is {}",
                        height * width * channels,
                        self.obs_len
                    ));
                }
                if *channels == 0 {
                    return bad("CNN channels must be positive".into());
                }
                // conv 2 → pool 2 → conv 2 → conv 2 must leave at least 1×1.
                let after = |n: usize| {
                    n.checked_sub(1)
                        .map(|n| n / 2)
                        .and_then(|n| n.checked_sub(2))
                };
                match (after(*height), after(*width)) {
                    (Some(h), Some(w)) if h >= 1 && w >= 1 => {}
                    _ => {
                        return bad(format!(
                            "CNN image {height}×{width} is too small (needs at least 7×7)"
                        ));
                    }
                }
                hidden
            }
        };
        if let Some(i) = hidden.iter().position(|&h| h == 0) {
            return bad(format!("hidden width {i} is zero"));
        }
        if let Some(one_hot) = &self.one_hot {
            if !matches!(self.arch, Arch::Mlp { .. }) {
                return bad("one-hot input is for the MLP only".into());
            }
            if hidden.is_empty() {
                return bad("one-hot input needs at least one hidden layer".into());
            }
            if one_hot.highs.len() != self.obs_len {
                return bad(format!(
                    "one-hot input gives the largest value of {} entries but obs_len is {}",
                    one_hot.highs.len(),
                    self.obs_len
                ));
            }
            if one_hot.group == 0 || !self.obs_len.is_multiple_of(one_hot.group) {
                return bad(format!(
                    "one-hot groups of {} entries do not divide obs_len {}",
                    one_hot.group, self.obs_len
                ));
            }
            if one_hot.group_inputs().is_none() {
                return bad(format!(
                    "one-hot groups of {} entries make more than {MAX_ONE_HOT_INPUTS} inputs",
                    one_hot.group
                ));
            }
        }
        Ok(())
    }
}
