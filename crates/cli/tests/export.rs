//! `srdqn export`: a tiny trained run written as safetensors, read back by a parser of the
//! format written here, its MLP forward pass recomputed in plain f32 from the tensors and
//! compared with the network's own Q-values; SB3's names; errors.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use rand::{RngExt, SeedableRng};
use serde_json::Value;
use srdqn_run::TrainedPolicy;

/// Runs `srdqn` with `args`.
fn srdqn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_srdqn"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh folder `srdqn-export-NAME-PID` with a tiny DoorKey-5x5 run in `run/` (its final
/// checkpoint kept), trained with the extra `sets`: (the folder, the run).
fn tiny_run(name: &str, sets: &[&str]) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("srdqn-export-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let run = dir.join("run");
    let mut args = vec![
        "train",
        "--set",
        "budget.total_timesteps=600",
        "--set",
        "agent.learning_starts=200",
        "--set",
        "eval.eval_freq=600",
        "--set",
        "env.max_steps=6",
        "--set",
        "keep_final=\"full\"",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    args.extend(["--out", run.to_str().unwrap(), "--quiet"]);
    let o = srdqn(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    (dir, run)
}

/// A safetensors file read back: its `__metadata__` and its tensors (shape, values).
struct Safetensors {
    metadata: BTreeMap<String, String>,
    tensors: BTreeMap<String, (Vec<usize>, Vec<f32>)>,
}

/// Reads the format from its definition: an 8-byte little-endian header length, the JSON
/// header, then the data, each tensor at its `data_offsets` (which must tile the data).
fn read_safetensors(path: &Path) -> Safetensors {
    let bytes = std::fs::read(path).unwrap();
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    assert_eq!(n % 8, 0, "the data starts aligned");
    let header: BTreeMap<String, Value> = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
    let data = &bytes[8 + n..];
    let mut metadata = BTreeMap::new();
    let mut tensors = BTreeMap::new();
    let mut spans = Vec::new();
    for (name, entry) in header {
        if name == "__metadata__" {
            for (k, v) in entry.as_object().unwrap() {
                metadata.insert(k.clone(), v.as_str().unwrap().to_string());
            }
            continue;
        }
        assert_eq!(entry["dtype"], "F32", "{name}");
        let shape: Vec<usize> = serde_json::from_value(entry["shape"].clone()).unwrap();
        let [begin, end]: [usize; 2] =
            serde_json::from_value(entry["data_offsets"].clone()).unwrap();
        assert_eq!(end - begin, 4 * shape.iter().product::<usize>(), "{name}");
        let values = data[begin..end]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        spans.push((begin, end));
        tensors.insert(name, (shape, values));
    }
    spans.sort();
    let mut at = 0;
    for (begin, end) in spans {
        assert_eq!(begin, at, "no gap or overlap in the data");
        at = end;
    }
    assert_eq!(at, data.len(), "the data ends with the last tensor");
    Safetensors { metadata, tensors }
}

/// The MLP as an `nn.Sequential` of Linear (even indices) and ReLU (odd ones), in f32.
fn sequential_mlp(file: &Safetensors, prefix: &str, obs: &[u8], scale: f32) -> Vec<f32> {
    let mut x: Vec<f32> = obs.iter().map(|&v| v as f32 * scale).collect();
    let mut index = 0;
    while let Some((shape, w)) = file.tensors.get(&format!("{prefix}{index}.weight")) {
        let (_, b) = &file.tensors[&format!("{prefix}{index}.bias")];
        let (out, inp) = (shape[0], shape[1]);
        assert_eq!(x.len(), inp, "{prefix}{index}.weight");
        x = (0..out)
            .map(|o| b[o] + (0..inp).map(|i| w[o * inp + i] * x[i]).sum::<f32>())
            .collect();
        index += 2;
        if file
            .tensors
            .contains_key(&format!("{prefix}{index}.weight"))
        {
            x.iter_mut().for_each(|v| *v = v.max(0.0));
        }
    }
    x
}

/// Observations the run's environment gives: resets and random steps.
fn env_observations(policy: &TrainedPolicy, n: usize) -> Vec<Vec<u8>> {
    let mut env = srdqn_run::build_env(&policy.config).unwrap();
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
    let mut obs = vec![0u8; env.spec().obs_len()];
    let mut out = Vec::new();
    env.reset(Some(11), &mut obs);
    while out.len() < n {
        out.push(obs.clone());
        let (_, terminated, truncated) =
            env.step(rng.random_range(0..env.spec().num_actions()), &mut obs);
        if terminated || truncated {
            env.reset(Some(rng.random()), &mut obs);
        }
    }
    out
}

fn assert_close(exported: &[f32], network: &[f32], what: &str) {
    assert_eq!(exported.len(), network.len(), "{what}");
    for (e, q) in exported.iter().zip(network) {
        assert!(
            (e - q).abs() <= 1e-5,
            "{what}: exported {exported:?}, network {network:?}"
        );
    }
}

#[test]
fn an_exported_run_and_checkpoint_compute_their_networks_q_values() {
    let (dir, run) = tiny_run("mlp", &[]);
    for folder in [run.clone(), run.join("checkpoint")] {
        let policy = TrainedPolicy::load(&folder).unwrap();
        let mut net = policy.network();
        let file = dir.join("model.safetensors");
        let o = srdqn(&[
            "export",
            folder.to_str().unwrap(),
            "--out",
            file.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let printed = String::from_utf8_lossy(&o.stdout);
        let n = policy.spec.num_actions();
        let sequential = format!(
            "nn.Sequential(nn.Linear(147, 64), nn.ReLU(), nn.Linear(64, 64), nn.ReLU(), \
             nn.Linear(64, {n}))"
        );
        assert!(printed.contains(&sequential), "{printed}");
        let st = read_safetensors(&file);
        let names: Vec<&str> = st.tensors.keys().map(String::as_str).collect();
        assert_eq!(
            names,
            [
                "0.bias", "0.weight", "2.bias", "2.weight", "4.bias", "4.weight"
            ]
        );
        assert_eq!(st.tensors["0.weight"].0, [64, 147]);
        assert_eq!(st.metadata["format"], "pt");
        let meta: Value = serde_json::from_str(&st.metadata["srdqn"]).unwrap();
        assert_eq!(meta["layout"], "torch");
        assert_eq!(meta["input"]["encoding"], "raw");
        let names: Vec<String> = serde_json::from_value(meta["action_names"].clone()).unwrap();
        assert_eq!(names, policy.spec.action_names);
        let classes: Vec<&str> = meta["modules"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["class"].as_str().unwrap())
            .collect();
        assert_eq!(classes, ["Linear", "ReLU", "Linear", "ReLU", "Linear"]);
        assert_eq!(st.metadata["config_toml"], policy.config.to_toml().unwrap());
        let scale = meta["input"]["obs_scale"].as_f64().unwrap() as f32;
        for obs in env_observations(&policy, 40) {
            let q = net.q_values_one(&obs).unwrap();
            assert_close(
                &sequential_mlp(&st, "", &obs, scale),
                q,
                &folder.display().to_string(),
            );
        }

        // SB3's DQNPolicy: the same network as q_net and as q_net_target.
        let o = srdqn(&[
            "export",
            folder.to_str().unwrap(),
            "--out",
            file.to_str().unwrap(),
            "--layout",
            "sb3",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let sb3 = read_safetensors(&file);
        assert_eq!(sb3.tensors.len(), 12);
        let obs = &env_observations(&policy, 1)[0];
        let q = net.q_values_one(obs).unwrap().to_vec();
        for prefix in ["q_net.q_net.", "q_net_target.q_net."] {
            assert_close(&sequential_mlp(&sb3, prefix, obs, 1.0), &q, prefix);
        }
    }
    assert!(!dir.join("model.tmp").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_errors_name_the_fault_and_write_nothing() {
    let (dir, run) = tiny_run("errors", &["agent.policy=\"CnnPolicy\""]);
    let run_arg = run.to_str().unwrap();
    let out = dir.join("model.safetensors");
    let out_arg = out.to_str().unwrap();
    let fails = |args: &[&str], expected: &str| {
        let o = srdqn(args);
        assert_eq!(o.status.code(), Some(65), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).starts_with("error: "), "{}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    };
    let missing = dir.join("no-such-run");
    fails(
        &["export", missing.to_str().unwrap(), "--out", out_arg],
        "holds no trained model",
    );
    // A folder that is not a run.
    fails(
        &["export", dir.to_str().unwrap(), "--out", out_arg],
        "holds no trained model",
    );
    fails(
        &["export", run_arg, "--out", out_arg, "--layout", "sb3"],
        "NatureCNN",
    );
    let unwritable = dir.join("no-such-folder/model.safetensors");
    fails(
        &["export", run_arg, "--out", unwritable.to_str().unwrap()],
        "cannot write",
    );
    fails(
        &["export", run_arg, "--out", dir.to_str().unwrap()],
        "is a folder",
    );
    let o = srdqn(&["export", run_arg, "--out", out_arg, "--layout", "keras"]);
    assert_eq!(o.status.code(), Some(2), "clap refuses an unknown layout");
    assert!(
        stderr(&o).contains("torch") && stderr(&o).contains("sb3"),
        "{}",
        stderr(&o)
    );

    // The CNN exports for PyTorch: Conv2d, ReLU, MaxPool2d, ..., Flatten, then the linear layers.
    let o = srdqn(&["export", run_arg, "--out", out_arg]);
    assert!(o.status.success(), "{}", stderr(&o));
    let st = read_safetensors(&out);
    let meta: Value = serde_json::from_str(&st.metadata["srdqn"]).unwrap();
    assert_eq!(meta["input"]["encoding"], "image");
    assert_eq!(meta["input"]["shape"], serde_json::json!([3, 7, 7]));
    assert_eq!(st.tensors["0.weight"].0, [16, 3, 2, 2]);
    assert_eq!(st.tensors["8.weight"].0, [64, 64]);
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
