//! The mode bias: what learned rules may say.
//!
//! ```toml
//! # Heads: the actions the rules derive (do(action): one head per action name), or
//! # high-level actions turned into do/1 by the action map.
//! heads = ["pickup(obj)", "open(obj)", "goto(obj)"]
//! action_map = "../rules/doorkey/action_map.lp"
//! # Body predicates, with argument types: a shared variable joins arguments of one type.
//! body = ["key(obj)", "door(obj)", "locked(obj)", "samecolor(obj,obj)", "carrying(obj)",
//!         "notcarrying", "front(obj)", "unlocked"]
//!
//! [constants]          # a type listed here takes these constants, never a variable
//! action = ["left", "right", "forward", "pickup", "toggle"]   # default: the traces' actions
//!
//! [search]             # the defaults
//! negation = true      # `not p(X)` literals (their variables bound by the rest)
//! max_body = 4         # body literals per rule
//! max_vars = 3         # variables per rule
//! min_precision = 0.7  # of a rule, to be accepted
//! min_coverage = 0.01  # of the positive examples, new ones, to be accepted
//! penalty = 0.002      # per body literal, from a rule's score (description length)
//! max_rules = 16
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

/// A bias that cannot be used, with where.
#[derive(Debug, thiserror::Error)]
pub enum BiasError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A key is wrong: the file, line and column when known, and the key.
    #[error("{file}{at}: {key}: {message}")]
    Key {
        /// The file.
        file: String,
        /// `:line:column`, or nothing.
        at: String,
        /// The key (`heads[1]`, `search.max_body`).
        key: String,
        /// What is wrong.
        message: String,
    },
}

/// A predicate with its argument types: `samecolor(obj,obj)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mode {
    /// The predicate.
    pub pred: String,
    /// The type of each argument.
    pub types: Vec<String>,
}

impl Mode {
    /// `p(t1,t2)` or `p`.
    pub fn parse(text: &str) -> Result<Mode, String> {
        let text = text.trim();
        let (pred, types) = match text.split_once('(') {
            None => (text, Vec::new()),
            Some((p, rest)) => {
                let inner = rest
                    .strip_suffix(')')
                    .ok_or_else(|| format!("{text:?} is not p(type, ...)"))?;
                (
                    p.trim(),
                    inner.split(',').map(|t| t.trim().to_string()).collect(),
                )
            }
        };
        let name_ok = |s: &str| {
            let mut c = s.chars();
            matches!(c.next(), Some(x) if x.is_ascii_lowercase())
                && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
        };
        if !name_ok(pred) {
            return Err(format!("{pred:?} is not a predicate name"));
        }
        if let Some(t) = types.iter().find(|t| !name_ok(t)) {
            return Err(format!("{t:?} is not a type name (lowercase)"));
        }
        Ok(Mode {
            pred: pred.to_string(),
            types,
        })
    }
}

/// How the search goes and what it accepts.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Search {
    /// `not` literals allowed.
    pub negation: bool,
    /// Body literals per rule.
    pub max_body: usize,
    /// Variables per rule.
    pub max_vars: usize,
    /// A rule's least precision to be accepted.
    pub min_precision: f64,
    /// A rule's least coverage of the positive examples not yet covered, as a fraction.
    pub min_coverage: f64,
    /// Subtracted from a rule's precision per body literal, when rules are compared.
    pub penalty: f64,
    /// Rules at most.
    pub max_rules: usize,
}

impl Default for Search {
    fn default() -> Self {
        Search {
            negation: true,
            max_body: 4,
            max_vars: 3,
            min_precision: 0.7,
            min_coverage: 0.01,
            penalty: 0.002,
            max_rules: 16,
        }
    }
}

/// The bias file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    heads: Vec<String>,
    body: Vec<String>,
    #[serde(default)]
    action_map: Option<PathBuf>,
    #[serde(default)]
    constants: BTreeMap<String, Vec<String>>,
    #[serde(default)]
    search: Search,
}

/// A mode bias, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Bias {
    /// The head predicates.
    pub heads: Vec<Mode>,
    /// The body predicates.
    pub body: Vec<Mode>,
    /// The action map's file (resolved against the bias file's folder), when the heads are not
    /// `do/1`.
    pub action_map: Option<PathBuf>,
    /// Constants by type.
    pub constants: BTreeMap<String, Vec<String>>,
    /// The search's settings.
    pub search: Search,
}

impl Bias {
    /// Reads and checks `path`.
    pub fn load(path: &Path) -> Result<Bias, BiasError> {
        let text = std::fs::read_to_string(path).map_err(|source| BiasError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut bias = Bias::parse(&text, &path.display().to_string())?;
        if let Some(map) = &bias.action_map {
            bias.action_map = Some(path.parent().unwrap_or(Path::new(".")).join(map));
        }
        Ok(bias)
    }

    /// Checks a bias's text (`name` names it in errors).
    pub fn parse(text: &str, name: &str) -> Result<Bias, BiasError> {
        let key_error = |key: &str, message: String| BiasError::Key {
            file: name.to_string(),
            at: String::new(),
            key: key.to_string(),
            message,
        };
        let file: File = toml::from_str(text).map_err(|e| {
            let at = e
                .span()
                .map(|s| {
                    let before = &text[..s.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                    format!(":{line}:{col}")
                })
                .unwrap_or_default();
            BiasError::Key {
                file: name.to_string(),
                at,
                key: "bias".into(),
                message: e.message().trim_end().to_string(),
            }
        })?;
        let modes = |key: &str, items: &[String]| -> Result<Vec<Mode>, BiasError> {
            items
                .iter()
                .enumerate()
                .map(|(i, m)| Mode::parse(m).map_err(|e| key_error(&format!("{key}[{i}]"), e)))
                .collect()
        };
        let heads = modes("heads", &file.heads)?;
        let body = modes("body", &file.body)?;
        if heads.is_empty() {
            return Err(key_error(
                "heads",
                "name at least one head predicate".into(),
            ));
        }
        if body.is_empty() {
            return Err(key_error("body", "name at least one body predicate".into()));
        }
        let only_do = heads.iter().all(|h| h.pred == "do" && h.types.len() == 1);
        if !only_do && file.action_map.is_none() {
            return Err(key_error(
                "action_map",
                "heads other than do/1 need the action map that turns them into do/1".into(),
            ));
        }
        let s = &file.search;
        if s.max_body == 0 || s.max_vars == 0 || s.max_rules == 0 {
            return Err(key_error(
                "search",
                "max_body, max_vars and max_rules must be at least 1".into(),
            ));
        }
        for (key, v) in [
            ("search.min_precision", s.min_precision),
            ("search.min_coverage", s.min_coverage),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(key_error(key, format!("{v} is not in [0, 1]")));
            }
        }
        if s.penalty.is_nan() || s.penalty < 0.0 {
            return Err(key_error(
                "search.penalty",
                format!("{} is not ≥ 0", s.penalty),
            ));
        }
        Ok(Bias {
            heads,
            body,
            action_map: file.action_map,
            constants: file.constants,
            search: file.search,
        })
    }

    /// The constants of `ty`, if it takes constants.
    pub fn constants_of(&self, ty: &str) -> Option<&[String]> {
        self.constants.get(ty).map(Vec::as_slice)
    }
}
