//! The house rule of `srdqn_run::domain`: the domain registry is the one place that matches on
//! environments. Outside the environments' own crate, their feature maps and pictures, and the
//! domains' files under `crates/run/src/domain/`, no source file names a domain's variant,
//! feature map or shipped machine.

use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            if !path.ends_with("target") && !path.ends_with(".venv") {
                sources(&path, out);
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn only_the_domain_registry_matches_on_environments() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    // Where environments are defined, described or registered.
    let allowed = [
        "env/",
        "advisor/",
        "render/",
        "run/src/domain.rs",
        "run/src/domain/",
        "run/tests/architecture.rs",
    ];
    let forbidden = [
        "EnvName::Doorkey",
        "EnvName::Officeworld",
        "DoorKeyFeatures",
        "OfficeFeatures",
        "machines::DOORKEY",
        "machines::OFFICE",
        "EnvConfig::",
    ];
    let mut files = Vec::new();
    sources(&crates, &mut files);
    assert!(files.len() > 50, "the crates' sources were found");
    let mut found = Vec::new();
    for file in &files {
        let relative = file
            .strip_prefix(&crates)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if allowed.iter().any(|a| relative.starts_with(a)) {
            continue;
        }
        let text = std::fs::read_to_string(file).unwrap();
        for (n, line) in text.lines().enumerate() {
            for word in forbidden {
                if line.contains(word) {
                    found.push(format!("{relative}:{}: {word}", n + 1));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "environments matched outside the registry:\n{}",
        found.join("\n")
    );
}
