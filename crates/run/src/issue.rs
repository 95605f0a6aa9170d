//! What is wrong with a configuration or experiment file, and where: the source, the line and
//! column when the text is known, and the dotted key at fault, as data (Python's
//! `ConfigError.key`, a front end's own hints) as well as in the message.

use std::fmt;

/// The tables of a run's configuration and of an experiment file: a key naming one of these
/// is a whole section, printed `[agent.extensions]` rather than `[agent] extensions`.
const TABLES: [&str; 10] = [
    "env",
    "agent",
    "agent.extensions",
    "advisor",
    "reward_machine",
    "eval",
    "budget",
    "tensorboard",
    "axes",
    "variants",
];

/// A configuration error: what is wrong ([`ConfigIssue::message`]), the key it is about and
/// where it was written, each where known.
///
/// Printed as a compiler prints, `file:line:column: [section] key: message`, the parts that
/// are not known left out.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct ConfigIssue {
    /// The source: a file's path, `<config>` for text, "override `k=v`" for an override.
    pub source: Option<String>,
    /// The 1-based line in the source.
    pub line: Option<usize>,
    /// The 1-based column in the source (in characters).
    pub column: Option<usize>,
    /// The dotted key at fault: `env.size`, `agent.extensions.n_step`, `reward_machine` for
    /// a whole section; quoted parts as written (`axes."agent.gamma"`).
    pub key: Option<String>,
    /// What is wrong, as a fact.
    pub message: String,
}

impl ConfigIssue {
    /// An issue with no key or place yet.
    pub fn new(message: impl Into<String>) -> ConfigIssue {
        ConfigIssue {
            source: None,
            line: None,
            column: None,
            key: None,
            message: message.into(),
        }
    }

    /// An issue about the dotted `key`.
    pub fn at_key(key: impl Into<String>, message: impl Into<String>) -> ConfigIssue {
        ConfigIssue {
            key: Some(key.into()),
            ..ConfigIssue::new(message)
        }
    }

    /// This issue, read from `source` (kept when it already names one: the innermost source
    /// is the one at fault).
    pub fn in_source(mut self, source: impl Into<String>) -> ConfigIssue {
        if self.source.is_none() {
            self.source = Some(source.into());
        }
        self
    }

    /// This issue with its key under `prefix` (`env` + `size` → `env.size`); a keyless issue
    /// becomes one about `prefix` itself.
    pub fn under(mut self, prefix: &str) -> ConfigIssue {
        self.key = Some(match self.key.take() {
            Some(key) => format!("{prefix}.{key}"),
            None => prefix.to_string(),
        });
        self
    }

    /// toml's error on `text` (when it is the error's input) read from `source`: the line and
    /// column of its span, and the key written there.
    pub fn from_toml(error: &toml::de::Error, source: &str, text: Option<&str>) -> ConfigIssue {
        let mut issue = ConfigIssue::new(error.message().trim_end()).in_source(source);
        if let (Some(text), Some(span)) = (text, error.span())
            && span.start <= text.len()
            && text.is_char_boundary(span.start)
        {
            let before = &text[..span.start];
            let line_start = before.rfind('\n').map_or(0, |i| i + 1);
            issue.line = Some(before.matches('\n').count() + 1);
            issue.column = Some(before[line_start..].chars().count() + 1);
            issue.key = key_at(text, span.start);
        } else {
            // Without a place, toml names the key on the message's last line: "in `a.b`".
            let shown = error.to_string();
            issue.key = shown
                .trim_end()
                .lines()
                .last()
                .and_then(|l| l.strip_prefix("in `"))
                .and_then(|l| l.strip_suffix('`'))
                .map(str::to_string);
        }
        issue
    }

    /// The key as printed: `[section] key`, `[section]`, or a top-level `key`.
    pub fn key_text(&self) -> Option<String> {
        let key = self.key.as_deref()?;
        if TABLES.contains(&key) {
            return Some(format!("[{key}]"));
        }
        Some(match last_dot(key) {
            Some(dot) => format!("[{}] {}", &key[..dot], &key[dot + 1..]),
            None => key.to_string(),
        })
    }
}

impl fmt::Display for ConfigIssue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(source) = &self.source {
            f.write_str(source)?;
            if let Some(line) = self.line {
                write!(f, ":{line}")?;
                if let Some(column) = self.column {
                    write!(f, ":{column}")?;
                }
            }
            f.write_str(": ")?;
        }
        if let Some(key) = self.key_text() {
            write!(f, "{key}: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for ConfigIssue {}

/// The last `.` of a dotted key outside quotes.
fn last_dot(key: &str) -> Option<usize> {
    let mut quoted = false;
    let mut last = None;
    for (i, c) in key.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '.' if !quoted => last = Some(i),
            _ => {}
        }
    }
    last
}

/// The dotted key written at byte `offset` of TOML `text`: the table header above it joined
/// with the key of the line (or of the nearest line above with a `=`, for a value that spans
/// lines); the header itself when `offset` is on one. A reading of the text's shape, enough for
/// the flat files srdqn reads; `None` when nothing key-like is there.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let header_of = |line: &str| -> Option<String> {
        let line = line.trim();
        let inner = line.strip_prefix('[')?;
        let inner = inner.strip_prefix('[').unwrap_or(inner);
        let end = inner.find(']')?;
        Some(inner[..end].trim().to_string())
    };
    let key_of = |line: &str| -> Option<String> {
        let line = line.trim_start();
        if line.starts_with('#') || line.starts_with('[') {
            return None;
        }
        let (key, _) = line.split_once('=')?;
        let key = key.trim();
        (!key.is_empty()).then(|| key.to_string())
    };
    let this_line = text[line_start..].lines().next().unwrap_or("");
    if let Some(header) = header_of(this_line) {
        return Some(header);
    }
    let mut key = None;
    let mut header = None;
    for line in text[..line_start].lines().rev() {
        if let Some(h) = header_of(line) {
            header = Some(h);
            break;
        }
        if key.is_none() {
            key = key_of(line);
        }
    }
    let key = key_of(this_line).or(key)?;
    Some(match header {
        Some(h) if !h.is_empty() => format!("{h}.{key}"),
        _ => key,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prints_source_place_key_and_message() {
        let mut issue = ConfigIssue::at_key("agent.extensions.n_step", "must be in 1..=100");
        assert_eq!(
            issue.to_string(),
            "[agent.extensions] n_step: must be in 1..=100"
        );
        issue = issue.in_source("a.toml");
        issue.line = Some(7);
        issue.column = Some(10);
        assert_eq!(
            issue.to_string(),
            "a.toml:7:10: [agent.extensions] n_step: must be in 1..=100"
        );
        assert_eq!(
            ConfigIssue::at_key("reward_machine", "no advisor").to_string(),
            "[reward_machine]: no advisor"
        );
        assert_eq!(
            ConfigIssue::at_key("checkpoint_secs", "not ≥ 0").to_string(),
            "checkpoint_secs: not ≥ 0"
        );
        assert_eq!(
            ConfigIssue::at_key(r#"axes."agent.gamma""#, "no values").to_string(),
            r#"[axes] "agent.gamma": no values"#
        );
        assert_eq!(
            ConfigIssue::new("plain").in_source("x").to_string(),
            "x: plain"
        );
    }

    #[test]
    fn the_innermost_source_and_the_prefix_hold() {
        let issue = ConfigIssue::at_key("size", "too big")
            .under("env")
            .in_source("inner.toml")
            .in_source("outer.toml");
        assert_eq!(issue.key.as_deref(), Some("env.size"));
        assert_eq!(issue.source.as_deref(), Some("inner.toml"));
        assert_eq!(
            ConfigIssue::new("x").under("env").key.as_deref(),
            Some("env")
        );
    }

    #[test]
    fn a_toml_error_gets_its_line_column_and_key() {
        use serde::Deserialize;
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct Agent {
            learning_rate: Option<f64>,
            net_arch: Option<Vec<u32>>,
        }
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct File {
            seed: Option<u64>,
            agent: Agent,
        }
        let cases = [
            (
                "seed = 1\n[agent]\nlerning_rate = 0.1\n",
                3,
                1,
                "agent.lerning_rate",
            ),
            ("seed = \"x\"\n[agent]\n", 1, 8, "seed"),
            (
                "[agent]\nnet_arch = [\n  64,\n  \"y\",\n]\n",
                4,
                3,
                "agent.net_arch",
            ),
        ];
        for (text, line, column, key) in cases {
            let error = toml::from_str::<File>(text).unwrap_err();
            let issue = ConfigIssue::from_toml(&error, "f.toml", Some(text));
            assert_eq!(issue.line, Some(line), "{text}: {issue}");
            assert_eq!(issue.column, Some(column), "{text}: {issue}");
            assert_eq!(issue.key.as_deref(), Some(key), "{text}: {issue}");
            assert!(
                issue
                    .to_string()
                    .starts_with(&format!("f.toml:{line}:{column}: "))
            );
        }
        // From a merged table there is no place, but toml still names the key.
        let mut table = toml::Table::new();
        table.insert("seed".into(), toml::Value::Array(vec![]));
        table.insert("agent".into(), toml::Value::Table(toml::Table::new()));
        let error = File::deserialize(table).unwrap_err();
        let issue = ConfigIssue::from_toml(&error, "t", None);
        assert_eq!(
            (issue.line, issue.key.as_deref()),
            (None, Some("seed")),
            "{issue}"
        );
        assert!(
            issue.to_string().starts_with("t: seed: invalid type"),
            "{issue}"
        );
    }
}
