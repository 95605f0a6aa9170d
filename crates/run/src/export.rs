//! A trained network as a `.safetensors` file for PyTorch, Stable-Baselines3 or NumPy
//! (`srdqn export`, Python's `Policy.export` and `Policy.weights`).
//!
//! The tensors and their names come from [`srdqn_nn::export`] (an `nn.Sequential`'s
//! `state_dict`, or SB3's `DQNPolicy`'s; that module says how each layer maps and what a
//! layout refuses). This module adds what the network alone does not know, as the file's
//! `__metadata__` (string values only, as the format requires):
//!
//! * `"format"`: `"pt"` (the Hugging Face convention for PyTorch tensors);
//! * `"srdqn"`: a JSON document ([`WeightsFile::architecture`]) to rebuild the model from:
//!   the layout and name prefix, the `nn.Sequential`'s modules in order (class and sizes),
//!   the activation, whether a dueling head was folded into the last layer, the input (how an
//!   observation becomes the first module's input: raw values times `obs_scale`, an image
//!   permuted to NCHW, or a one-hot vector, with the rule that sets its ones), the
//!   environment, its observation shape and its action names in id order;
//! * `"config_toml"`: the run's `config.toml`, so the file tells how it was trained.

use std::path::Path;

use serde_json::{Value, json};
use srdqn_nn::NetConfig;
pub use srdqn_nn::export::{Layout, Module, Tensor};

use crate::{RunError, TrainedPolicy};

/// Version of the `"srdqn"` metadata document (raised when a field changes meaning).
pub const METADATA_VERSION: u64 = 1;

/// A trained network's tensors with the description of the model they belong to.
#[derive(Debug, Clone)]
pub struct WeightsFile {
    /// The layout the names are in.
    pub layout: Layout,
    /// The modules of the equivalent `nn.Sequential`, in order.
    pub modules: Vec<Module>,
    /// The tensors, `state_dict` names, PyTorch shapes, row-major `f32` values.
    pub tensors: Vec<Tensor>,
    /// The `"srdqn"` metadata document (see the module's documentation).
    pub architecture: Value,
    /// The run's `config.toml`.
    pub config_toml: String,
}

impl TrainedPolicy {
    /// The network as the `state_dict` of its PyTorch equivalent in `layout`, with its
    /// description; [`RunError::Export`] when the layout cannot hold it exactly.
    pub fn export(&self, layout: Layout) -> Result<WeightsFile, RunError> {
        let net = self.network_ref();
        let exported =
            srdqn_nn::export::export(net, layout).map_err(|e| RunError::Export(e.to_string()))?;
        let modules: Vec<Value> = exported.modules.iter().map(module_json).collect();
        let architecture = json!({
            "version": METADATA_VERSION,
            "layout": layout.name(),
            "prefix": match layout {
                Layout::Torch => "",
                Layout::Sb3 => "q_net.q_net.",
            },
            "modules": modules,
            "activation": "ReLU",
            "dueling": net.config().dueling,
            "dueling_folded": exported.dueling_folded,
            "input": input_json(net.config()),
            "n_actions": net.n_actions(),
            "action_names": self.spec.action_names,
            "environment": self.spec.name,
            "obs_shape": self.spec.obs_shape,
            "policy": self.config.agent.policy,
        });
        Ok(WeightsFile {
            layout,
            modules: exported.modules,
            tensors: exported.tensors,
            architecture,
            config_toml: self.config.to_toml()?,
        })
    }
}

impl WeightsFile {
    /// The bytes of the `.safetensors` file.
    pub fn to_bytes(&self) -> Result<Vec<u8>, RunError> {
        let architecture = self.architecture.to_string();
        let metadata = [
            ("format", "pt"),
            ("srdqn", architecture.as_str()),
            ("config_toml", self.config_toml.as_str()),
        ];
        srdqn_nn::export::safetensors(&self.tensors, &metadata)
            .map_err(|e| RunError::Export(e.to_string()))
    }

    /// Writes the `.safetensors` file to `path` atomically (a temporary file renamed into
    /// place, so no reader sees half a file and a file already there survives a failure).
    pub fn write(&self, path: &Path) -> Result<(), RunError> {
        if path.is_dir() {
            return Err(RunError::Export(format!(
                "{} is a folder; name the file to write, e.g. {}",
                path.display(),
                path.join("model.safetensors").display()
            )));
        }
        crate::folder::write_atomic(path, &self.to_bytes()?)
    }

    /// Number of parameters of the network (the online network's alone in SB3's layout,
    /// which holds it twice).
    pub fn num_params(&self) -> usize {
        let all: usize = self.tensors.iter().map(|t| t.data.len()).sum();
        match self.layout {
            Layout::Torch => all,
            Layout::Sb3 => all / 2,
        }
    }

    /// The equivalent `nn.Sequential` as Python text, e.g.
    /// `nn.Sequential(nn.Linear(147, 64), nn.ReLU(), nn.Linear(64, 7))`.
    pub fn sequential(&self) -> String {
        let modules: Vec<String> = self.modules.iter().map(module_python).collect();
        format!("nn.Sequential({})", modules.join(", "))
    }
}

/// A module as the metadata describes it: its class and constructor arguments.
fn module_json(module: &Module) -> Value {
    let class = module.class();
    match *module {
        Module::Linear {
            in_features,
            out_features,
        } => json!({"class": class, "in_features": in_features, "out_features": out_features}),
        Module::Conv2d {
            in_channels,
            out_channels,
            kernel_size,
        } => json!({
            "class": class,
            "in_channels": in_channels,
            "out_channels": out_channels,
            "kernel_size": kernel_size,
        }),
        Module::MaxPool2d { kernel_size } => json!({"class": class, "kernel_size": kernel_size}),
        Module::ReLU | Module::Flatten => json!({"class": class}),
    }
}

/// A module's PyTorch constructor call.
fn module_python(module: &Module) -> String {
    let class = module.class();
    match *module {
        Module::Linear {
            in_features,
            out_features,
        } => format!("nn.{class}({in_features}, {out_features})"),
        Module::Conv2d {
            in_channels,
            out_channels,
            kernel_size,
        } => format!("nn.{class}({in_channels}, {out_channels}, {kernel_size})"),
        Module::MaxPool2d { kernel_size } => format!("nn.{class}({kernel_size})"),
        Module::ReLU | Module::Flatten => format!("nn.{class}()"),
    }
}

/// How an observation (the flat `u8` vector, row-major over `obs_shape`) becomes the first
/// module's input.
fn input_json(config: &NetConfig) -> Value {
    if let Some(one_hot) = &config.one_hot {
        let per_group = one_hot.group_inputs().unwrap_or_default();
        return json!({
            "encoding": "one_hot",
            "length": per_group.iter().sum::<usize>(),
            "group": one_hot.group,
            "highs": one_hot.highs,
            "rule": "the entries in groups of `group` consecutive ones; group k sets the one \
                     input offset_k + index_k to 1 and every other input is 0, where offset_k \
                     is the number of inputs of the groups before (a group has prod(highs_j + 1) \
                     of them) and index_k numbers the group's values (v_1, ..., v_g) row-major, \
                     the last fastest: index = sum_j v_j * prod_{i > j}(highs_i + 1); with \
                     group 1, entry e of value v is input sum_{d < e}(highs_d + 1) + v (SB3's \
                     one-hot of MultiDiscrete(highs + 1))",
        });
    }
    match &config.arch {
        srdqn_nn::Arch::MinigridCnn {
            height,
            width,
            channels,
            ..
        } => json!({
            "encoding": "image",
            "shape": [channels, height, width],
            "obs_scale": config.scale,
            "rule": "obs.reshape(height, width, channels) (MiniGrid's image[i][j][c]) \
                     transposed to (channels, height, width) (NCHW), as float32, times \
                     obs_scale",
        }),
        srdqn_nn::Arch::Mlp { .. } => json!({
            "encoding": "raw",
            "length": config.obs_len,
            "obs_scale": config.scale,
            "rule": "the observation flattened row-major over obs_shape, as float32, times \
                     obs_scale",
        }),
    }
}
