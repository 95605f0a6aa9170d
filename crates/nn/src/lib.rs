//! Native CPU Q-networks and a compact replay buffer for srdqn's DQN.
//!
//! **What it is for.** The numerical core of DQN, fast on one core and matching PyTorch /
//! Stable-Baselines3: a [`QNetwork`] (an MLP on flat observations or the MiniGrid CNN on the
//! 7×7×3 view, optionally with a dueling head) with batched forward, a single-observation
//! acting path, backward, the Huber TD loss, gradient-norm clipping, [`Adam`] with PyTorch's
//! arithmetic, hard and Polyak target updates, byte serialisation of parameters and optimizer
//! state ([`encode`] / [`decode_into`]), and a [`ReplayBuffer`] that stores each `u8`
//! observation once. A train step allocates nothing in steady state, and the same seed gives
//! the same weights bit for bit.
//!
//! **What it is not for.** It knows nothing of environments, ASP, exploration schedules or the
//! RL loop: those live in other crates and call this one. It is not a general tensor library
//! (only the layers DQN needs), and it runs on one thread (parallelise over seeds instead).
//!
//! **Main types.**
//! * [`NetConfig`] / [`Arch`]: what network to build; [`QNetwork`]: parameters, gradients and
//!   buffers, with [`QNetwork::forward`], [`QNetwork::q_values_one`],
//!   [`QNetwork::train_step`] and the lower-level [`QNetwork::backward`].
//! * [`Adam`] / [`AdamConfig`]; [`clip_grad_norm`] ([`DEFAULT_MAX_GRAD_NORM`] = 10), [`polyak`].
//! * [`td_huber_loss`], [`td_targets`], [`double_td_targets`], [`advice_margin_loss`].
//! * [`ReplayBuffer`] / [`ReplayBatch`] (module [`replay`]).
//! * [`export::export`]: the parameters as PyTorch `state_dict` tensors (an `nn.Sequential`'s
//!   or Stable-Baselines3's names), [`export::safetensors`]: the `.safetensors` file of them.
//! * [`FlushDenormals`]: flush denormals on this thread while the guard lives (a training loop
//!   holds one; [`flush_denormals`] switches it on for good).
//! * Layer kernels on plain row-major slices: module [`layers`] (with [`layers::matmul`], the
//!   crate's allocation-free GEMM; [`kernel_name`] tells which variant runs).
//!
//! # Example
//!
//! ```
//! use rand::SeedableRng;
//! use srdqn_nn::{
//!     Adam, AdamConfig, Discount, NetConfig, QNetwork, ReplayBatch, ReplayBuffer, td_targets,
//! };
//!
//! let _flush = srdqn_nn::FlushDenormals::new(); // restored when `_flush` is dropped
//! let cfg = NetConfig::mlp(147, 7); // SB3 MlpPolicy: 147 → 64 → 64 → 7
//! let mut online = QNetwork::new(&cfg, 0).unwrap();
//! let mut target = online.clone();
//! let mut adam = Adam::new(online.num_params(), AdamConfig::default());
//!
//! let mut buffer = ReplayBuffer::new(147, 1000).unwrap();
//! buffer.start_episode(&[0u8; 147]).unwrap();
//! for t in 0..10u8 {
//!     let action = online.act_greedy(&[t; 147]).unwrap();
//!     buffer.push(action, 1.0, &[t + 1; 147], false, false).unwrap();
//! }
//!
//! let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
//! let mut batch = ReplayBatch::new(4, 147);
//! let mut targets = vec![0.0; 4];
//! buffer.sample(&mut rng, &mut batch).unwrap();
//! let next_q = target.forward(&batch.next_obs).unwrap();
//! td_targets(next_q, 7, &batch.rewards, &batch.terminated, Discount::Fixed(0.99), &mut targets).unwrap();
//! let stats = online
//!     .train_step(&mut adam, &batch.obs, &batch.actions, &targets, Some(srdqn_nn::DEFAULT_MAX_GRAD_NORM))
//!     .unwrap();
//! assert!(stats.loss.is_finite());
//! target.polyak_update(&online, 1.0).unwrap(); // τ = 1: hard copy
//! assert_eq!(target.params(), online.params());
//! ```

mod config;
mod denormal;
mod error;
pub mod export;
mod gemm;
pub mod layers;
mod loss;
mod network;
mod optim;
pub mod replay;
mod serialize;

pub use config::{Arch, MAX_ONE_HOT_INPUTS, NetConfig, OneHot};
pub use denormal::{FlushDenormals, denormals_flushed, flush_denormals, set_flush_denormals};
pub use error::NnError;
pub use gemm::kernel_name;
pub use loss::{
    Discount, advice_margin_loss, argmax, double_td_targets, huber, huber_grad, td_huber_loss,
    td_targets,
};
pub use network::{AdviceMargin, ParamInfo, QNetwork, TrainStats};
pub use optim::{
    Adam, AdamConfig, DEFAULT_MAX_GRAD_NORM, LazyRows, clip_grad_norm, grad_norm, grad_norm_rows,
    polyak,
};
pub use replay::{NO_STATE, ReplayBatch, ReplayBuffer, ReplayError, Transition};
pub use serialize::{decode_into, encode};
