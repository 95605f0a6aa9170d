//! `srdqn export`: a trained network as a `.safetensors` file, its tensors named as PyTorch's
//! `nn.Sequential` (or Stable-Baselines3's `DQNPolicy`, `--layout sb3`) names them, with the
//! metadata to rebuild the model (`srdqn_run::export`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use srdqn_run::TrainedPolicy;
use srdqn_run::export::Layout;

/// Arguments of `srdqn export`.
#[derive(Args)]
pub struct ExportArgs {
    /// A run folder written by `srdqn train` (its `config.toml` and `model.bin`), or a
    /// checkpoint folder inside it (its `online.bin`).
    run: PathBuf,
    /// The file to write, e.g. `model.safetensors` (replaced if it exists).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Whose `state_dict` names: `torch`, an `nn.Sequential` (`0.weight`, `0.bias`,
    /// `2.weight`, ...; ReLU at the odd indices); `sb3`, Stable-Baselines3's `DQNPolicy` with
    /// `MlpPolicy` (`q_net.q_net.0.weight`, ... and the same for `q_net_target`), refused
    /// for the CNN (SB3's NatureCNN is another network) and for inputs SB3 does not make.
    #[arg(long, value_enum, default_value_t = LayoutArg::Torch)]
    layout: LayoutArg,
}

/// The `--layout` names (`srdqn_run::export::Layout`).
#[derive(Clone, Copy, ValueEnum)]
enum LayoutArg {
    Torch,
    Sb3,
}

/// Runs `srdqn export`.
pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let layout = match args.layout {
        LayoutArg::Torch => Layout::Torch,
        LayoutArg::Sb3 => Layout::Sb3,
    };
    let policy = TrainedPolicy::load(&args.run)?;
    let file = policy.export(layout)?;
    file.write(&args.out)?;
    println!(
        "wrote {}: {} tensors ({} layout), {} parameters of {}",
        args.out.display(),
        file.tensors.len(),
        layout.name(),
        file.num_params(),
        policy.model_path.display()
    );
    println!("model: {}", file.sequential());
    println!(
        "input: {}",
        file.architecture["input"]["rule"].as_str().unwrap_or("")
    );
    Ok(ExitCode::SUCCESS)
}
