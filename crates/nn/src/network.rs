//! The Q-network: parameters, buffers, forward, backward, train step.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

use crate::NnError;
use crate::config::{Arch, NetConfig};
use crate::layers::{self, ConvShape};
use crate::loss::{self, check_len};
use crate::optim::{self, Adam, LazyRows};

/// One layer of the compiled network. Offsets index the flat parameter vector.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Layer {
    Linear {
        inp: usize,
        out: usize,
        relu: bool,
        w: usize,
        b: usize,
    },
    Conv {
        shape: ConvShape,
        relu: bool,
        w: usize,
        b: usize,
    },
    MaxPool {
        h: usize,
        w: usize,
        c: usize,
    },
    Dueling {
        n: usize,
    },
    /// The first layer on a one-hot observation: `groups` groups of observation entries (a
    /// weight row summed per group), `inputs` one-hot inputs, weight `[inputs × out]` (see
    /// [`layers::one_hot_forward`]).
    OneHot {
        groups: usize,
        inputs: usize,
        out: usize,
        relu: bool,
        w: usize,
        b: usize,
    },
}

impl Layer {
    fn out_len(&self) -> usize {
        match self {
            Layer::Linear { out, .. } | Layer::OneHot { out, .. } => *out,
            Layer::Conv { shape, .. } => shape.out_len(),
            Layer::MaxPool { h, w, c } => (h / 2) * (w / 2) * c,
            Layer::Dueling { n } => *n,
        }
    }
}

/// A parameter tensor of the network: its name, shape and place in the flat parameter vector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamInfo {
    /// PyTorch-like name, e.g. `"linear0.weight"`, `"conv1.bias"`, `"head.weight"`.
    pub name: String,
    /// Shape in PyTorch's layout (`[out, in]`, `[out_c, in_c, k, k]`, `[out]`; a one-hot
    /// layer's weight is `[inputs, out]`, `EmbeddingBag`'s layout).
    pub shape: Vec<usize>,
    /// The fan-in of the layer the tensor belongs to (`in`, `in_c·k·k`, a one-hot layer's
    /// `inputs`), which sets its initial bound.
    pub fan_in: usize,
    /// Offset of the first value in [`QNetwork::params`].
    pub offset: usize,
    /// Number of values.
    pub len: usize,
}

/// A Q-network with all its buffers: parameters, gradients and per-layer activations.
///
/// Parameters live in one flat `f32` vector, tensor after tensor in [`QNetwork::param_info`]
/// order (weight then bias of every layer, PyTorch's layouts), so optimizers, clipping, target
/// updates and serialisation are plain slice operations. Activation buffers grow to the
/// largest batch seen and are then reused: in steady state nothing allocates.
#[derive(Debug, Clone)]
pub struct QNetwork {
    config: NetConfig,
    layers: Vec<Layer>,
    info: Vec<ParamInfo>,
    params: Vec<f32>,
    grads: Vec<f32>,
    /// acts[0] = input, acts[i + 1] = output of layer i (after its ReLU).
    acts: Vec<Vec<f32>>,
    /// dacts[i] = gradient with respect to acts[i] (dacts[0] unused).
    dacts: Vec<Vec<f32>>,
    /// im2col gather tables and scratch per layer (empty for non-conv layers).
    tables: Vec<Vec<u32>>,
    cols: Vec<Vec<f32>>,
    dcols: Vec<Vec<f32>>,
    argmax: Vec<Vec<u32>>,
    /// One-hot input: per group its first input, per entry its largest value and its stride
    /// within the group, and the one-hot indices of the last forward pass (`[batch × groups]`);
    /// all empty without one-hot input.
    one_hot_base: Vec<u32>,
    one_hot_high: Vec<u8>,
    one_hot_stride: Vec<u32>,
    one_hot_idx: Vec<u32>,
    /// The one-hot inputs whose weight rows the last backward pass gave a gradient. The
    /// other rows' gradients are zero, so a backward pass clears only the rows it marked
    /// before, and the optimizer updates only the marked rows ([`Adam::step_lazy`]).
    one_hot_touched: layers::TouchedRows,
    /// Gradient of the loss with respect to the Q-values.
    dq: Vec<f32>,
    /// Rows the buffers currently hold.
    cap: usize,
    /// Rows of the last forward pass.
    batch: usize,
}

impl QNetwork {
    /// Builds the network for `config` and initialises it as PyTorch does by default, drawing
    /// from a `Pcg64Mcg` seeded with `seed` (same seed → same weights, bit for bit).
    ///
    /// Every weight and bias of a layer with fan-in `f` (`in` for linear, `in_c·k·k` for conv,
    /// the one-hot vector's length for a one-hot layer, as `nn.Linear` on that vector) is
    /// drawn from `U(−1/√f, 1/√f)` — `nn.Linear`/`nn.Conv2d`'s `kaiming_uniform_(a=√5)`
    /// weights and their bias rule — tensor by tensor in [`QNetwork::param_info`] order.
    pub fn new(config: &NetConfig, seed: u64) -> Result<Self, NnError> {
        let mut net = Self::zeroed(config)?;
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        for info in &net.info {
            let bound = 1.0 / (info.fan_in as f32).sqrt();
            for p in &mut net.params[info.offset..info.offset + info.len] {
                let u: f32 = rng.random();
                *p = (2.0 * u - 1.0) * bound;
            }
        }
        Ok(net)
    }

    /// Builds the network with all parameters zero (for loading weights).
    pub fn zeroed(config: &NetConfig) -> Result<Self, NnError> {
        config.validate()?;
        let mut layers = Vec::new();
        let mut info = Vec::new();
        let mut n_params = 0usize;
        let mut add = |name: String, shape: Vec<usize>, fan_in: usize| -> usize {
            let len = shape.iter().product();
            let offset = n_params;
            info.push(ParamInfo {
                name,
                shape,
                fan_in,
                offset,
                len,
            });
            n_params += len;
            offset
        };
        let (mut width, hidden) = match &config.arch {
            Arch::Mlp { hidden } => (config.obs_len, hidden),
            Arch::MinigridCnn {
                height,
                width,
                channels,
                hidden,
            } => {
                let c1 = ConvShape {
                    h: *height,
                    w: *width,
                    cin: *channels,
                    cout: 16,
                    k: 2,
                };
                let (h1, w1) = (c1.ho(), c1.wo());
                let c2 = ConvShape {
                    h: h1 / 2,
                    w: w1 / 2,
                    cin: 16,
                    cout: 32,
                    k: 2,
                };
                let c3 = ConvShape {
                    h: c2.ho(),
                    w: c2.wo(),
                    cin: 32,
                    cout: 64,
                    k: 2,
                };
                for (i, s) in [c1, c2, c3].into_iter().enumerate() {
                    let fan = s.kdim();
                    let w = add(
                        format!("conv{i}.weight"),
                        vec![s.cout, s.cin, s.k, s.k],
                        fan,
                    );
                    let b = add(format!("conv{i}.bias"), vec![s.cout], fan);
                    layers.push(Layer::Conv {
                        shape: s,
                        relu: true,
                        w,
                        b,
                    });
                    if i == 0 {
                        layers.push(Layer::MaxPool {
                            h: h1,
                            w: w1,
                            c: 16,
                        });
                    }
                }
                (c3.out_len(), hidden)
            }
        };
        for (i, &h) in hidden.iter().enumerate() {
            if i == 0 && config.one_hot.is_some() {
                let inputs = config.input_len();
                let w = add("onehot0.weight".into(), vec![inputs, h], inputs);
                let b = add("onehot0.bias".into(), vec![h], inputs);
                layers.push(Layer::OneHot {
                    groups: config.obs_len / config.one_hot.as_ref().map_or(1, |o| o.group),
                    inputs,
                    out: h,
                    relu: true,
                    w,
                    b,
                });
            } else {
                let w = add(format!("linear{i}.weight"), vec![h, width], width);
                let b = add(format!("linear{i}.bias"), vec![h], width);
                layers.push(Layer::Linear {
                    inp: width,
                    out: h,
                    relu: true,
                    w,
                    b,
                });
            }
            width = h;
        }
        let head_out = config.n_actions + usize::from(config.dueling);
        let w = add("head.weight".into(), vec![head_out, width], width);
        let b = add("head.bias".into(), vec![head_out], width);
        layers.push(Layer::Linear {
            inp: width,
            out: head_out,
            relu: false,
            w,
            b,
        });
        if config.dueling {
            layers.push(Layer::Dueling {
                n: config.n_actions,
            });
        }
        let n = layers.len();
        let mut net = QNetwork {
            config: config.clone(),
            layers,
            info,
            params: vec![0.0; n_params],
            grads: vec![0.0; n_params],
            acts: vec![Vec::new(); n + 1],
            dacts: vec![Vec::new(); n + 1],
            tables: Vec::new(),
            cols: vec![Vec::new(); n],
            dcols: vec![Vec::new(); n],
            argmax: vec![Vec::new(); n],
            one_hot_base: Vec::new(),
            one_hot_high: Vec::new(),
            one_hot_stride: Vec::new(),
            one_hot_idx: Vec::new(),
            one_hot_touched: layers::TouchedRows::default(),
            dq: Vec::new(),
            cap: 0,
            batch: 0,
        };
        net.tables = net
            .layers
            .iter()
            .map(|l| match l {
                Layer::Conv { shape, .. } => shape.gather_table(),
                _ => Vec::new(),
            })
            .collect();
        if let Some(one_hot) = &config.one_hot {
            // validate() has checked the sizes.
            let mut base = 0u32;
            let per_group = one_hot.group_inputs().unwrap_or_default();
            for (g, n) in one_hot.highs.chunks(one_hot.group).zip(per_group) {
                net.one_hot_base.push(base);
                base += n as u32;
                let mut stride = vec![1u32; g.len()];
                for j in (0..g.len().saturating_sub(1)).rev() {
                    stride[j] = stride[j + 1] * (g[j + 1] as u32 + 1);
                }
                net.one_hot_stride.extend(stride);
            }
            net.one_hot_high = one_hot.highs.clone();
            net.one_hot_touched = layers::TouchedRows::new(base as usize);
        }
        net.reserve(1);
        Ok(net)
    }

    /// The configuration the network was built from.
    pub fn config(&self) -> &NetConfig {
        &self.config
    }

    /// Number of actions (Q-values per observation).
    pub fn n_actions(&self) -> usize {
        self.config.n_actions
    }

    /// Length of one observation.
    pub fn obs_len(&self) -> usize {
        self.config.obs_len
    }

    /// Total number of parameters.
    pub fn num_params(&self) -> usize {
        self.params.len()
    }

    /// The compiled layers, in order (for [`crate::export`]).
    pub(crate) fn layers(&self) -> &[Layer] {
        &self.layers
    }

    /// The parameter tensors, in the order they are laid out in [`QNetwork::params`].
    pub fn param_info(&self) -> &[ParamInfo] {
        &self.info
    }

    /// All parameters, flat.
    pub fn params(&self) -> &[f32] {
        &self.params
    }

    /// All parameters, flat and mutable.
    pub fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }

    /// Gradients of the last [`QNetwork::backward`] (same layout as the parameters).
    pub fn grads(&self) -> &[f32] {
        &self.grads
    }

    /// Gradients, mutable (for clipping by hand).
    pub fn grads_mut(&mut self) -> &mut [f32] {
        &mut self.grads
    }

    /// Parameters and gradients at once (for an optimizer step).
    pub fn params_and_grads(&mut self) -> (&mut [f32], &[f32]) {
        (&mut self.params, &self.grads)
    }

    /// A fingerprint of the layer structure (FNV-1a over the layer shapes); two networks with
    /// the same fingerprint have interchangeable parameter vectors.
    pub fn fingerprint(&self) -> u64 {
        let mut h = crate::serialize::Fnv::new();
        for l in &self.layers {
            let words: [u64; 6] = match l {
                Layer::Linear { inp, out, relu, .. } => {
                    [1, *inp as u64, *out as u64, *relu as u64, 0, 0]
                }
                Layer::Conv { shape, relu, .. } => [
                    2,
                    shape.h as u64,
                    shape.w as u64,
                    shape.cin as u64,
                    shape.cout as u64,
                    (shape.k as u64) << 1 | *relu as u64,
                ],
                Layer::MaxPool { h, w, c } => [3, *h as u64, *w as u64, *c as u64, 0, 0],
                Layer::Dueling { n } => [4, *n as u64, 0, 0, 0, 0],
                Layer::OneHot {
                    groups,
                    inputs,
                    out,
                    relu,
                    ..
                } => [
                    5,
                    *groups as u64,
                    *inputs as u64,
                    *out as u64,
                    *relu as u64,
                    0,
                ],
            };
            for w in words {
                h.write(&w.to_le_bytes());
            }
        }
        // Which entry takes how many values decides what each one-hot weight row means.
        h.write(&self.one_hot_high);
        // ...and how they are grouped (groups of 1 add nothing, as before there were groups).
        let group = self.config.one_hot.as_ref().map_or(1, |o| o.group);
        if group != 1 {
            h.write(&(group as u64).to_le_bytes());
        }
        h.finish()
    }

    /// Makes the buffers hold at least `batch` rows now (they otherwise grow on first use).
    pub fn reserve(&mut self, batch: usize) {
        if batch <= self.cap {
            return;
        }
        self.cap = batch;
        if self.config.one_hot.is_some() {
            self.one_hot_idx.resize(batch * self.one_hot_base.len(), 0);
        } else {
            self.acts[0].resize(batch * self.config.obs_len, 0.0);
        }
        self.dacts[0].clear();
        for (i, l) in self.layers.iter().enumerate() {
            let out = batch * l.out_len();
            self.acts[i + 1].resize(out, 0.0);
            self.dacts[i + 1].resize(out, 0.0);
            // The first layer needs no input gradient.
            if i > 0 {
                let inp = self.acts[i].len();
                self.dacts[i].resize(inp, 0.0);
            }
            match l {
                Layer::Conv { shape, .. } => {
                    self.cols[i].resize(shape.cols_len(batch), 0.0);
                    if i > 0 {
                        self.dcols[i].resize(shape.cols_len(batch), 0.0);
                    }
                }
                Layer::MaxPool { .. } => self.argmax[i].resize(out, 0),
                _ => {}
            }
        }
        self.dq.resize(batch * self.config.n_actions, 0.0);
    }

    /// Q-values `[batch × n_actions]` for a batch of observations (`obs.len()` a multiple of
    /// [`QNetwork::obs_len`], row-major). The result stays valid until the next call.
    pub fn forward(&mut self, obs: &[u8]) -> Result<&[f32], NnError> {
        let batch = self.batch_of(obs.len())?;
        self.reserve(batch);
        if self.config.one_hot.is_some() {
            self.one_hot_indices(obs)?;
        } else {
            layers::scale_bytes(obs, self.config.scale, &mut self.acts[0]);
        }
        self.run_forward(batch);
        Ok(self.q())
    }

    /// Writes the one-hot index of every group of `obs` (rows of `obs_len`).
    fn one_hot_indices(&mut self, obs: &[u8]) -> Result<(), NnError> {
        let groups = self.one_hot_base.len();
        // The group sizes the observations have, with the size known to the compiler so the
        // inner loop unrolls. (In `perf` profiles of the two-view DoorKey learner,
        // `QNetwork::forward`, mostly this loop, took 10% of the time before, 8.5% after.)
        match self.config.obs_len / groups {
            1 => self.one_hot_indices_of::<1>(obs),
            3 => self.one_hot_indices_of::<3>(obs),
            _ => self.one_hot_indices_of::<0>(obs),
        }
    }

    /// [`QNetwork::one_hot_indices`] for groups of `G` entries (0: any size).
    fn one_hot_indices_of<const G: usize>(&mut self, obs: &[u8]) -> Result<(), NnError> {
        let entries = self.config.obs_len;
        let groups = self.one_hot_base.len();
        let group = if G == 0 { entries / groups } else { G };
        let rows = self.one_hot_idx.chunks_exact_mut(groups);
        for (row, (idx, values)) in rows.zip(obs.chunks_exact(entries)).enumerate() {
            let per_group = values
                .chunks_exact(group)
                .zip(self.one_hot_high.chunks_exact(group))
                .zip(self.one_hot_stride.chunks_exact(group));
            for (g, ((i, &base), ((values, highs), strides))) in idx
                .iter_mut()
                .zip(&self.one_hot_base)
                .zip(per_group)
                .enumerate()
            {
                let mut at = base;
                let mut over = false;
                for j in 0..group {
                    over |= values[j] > highs[j];
                    at += values[j] as u32 * strides[j];
                }
                if over {
                    let j = (0..group).find(|&j| values[j] > highs[j]).unwrap_or(0);
                    return Err(NnError::InputOutOfRange {
                        row,
                        entry: g * group + j,
                        value: values[j],
                        high: highs[j],
                    });
                }
                *i = at;
            }
        }
        Ok(())
    }

    /// As [`QNetwork::forward`] on inputs that are already `f32` (the scale is not applied).
    /// Not for a one-hot network, whose inputs are the `u8` values.
    pub fn forward_f32(&mut self, x: &[f32]) -> Result<&[f32], NnError> {
        if self.config.one_hot.is_some() {
            return Err(NnError::InvalidConfig(
                "a one-hot network takes u8 observations, not f32 inputs".into(),
            ));
        }
        let batch = self.batch_of(x.len())?;
        self.reserve(batch);
        self.acts[0][..x.len()].copy_from_slice(x);
        self.run_forward(batch);
        Ok(self.q())
    }

    /// Q-values of one observation (the acting fast path: dense layers compute dot products
    /// directly on the weight rows, four at a time with AVX-512 or AVX2, without packing).
    pub fn q_values_one(&mut self, obs: &[u8]) -> Result<&[f32], NnError> {
        check_len("obs", self.config.obs_len, obs.len())?;
        self.forward(obs)
    }

    /// The greedy action for one observation (first maximal Q-value on ties).
    pub fn act_greedy(&mut self, obs: &[u8]) -> Result<usize, NnError> {
        Ok(loss::argmax(self.q_values_one(obs)?))
    }

    /// Q-values of the last forward pass.
    pub fn q(&self) -> &[f32] {
        let n = self.layers.len();
        &self.acts[n][..self.batch * self.config.n_actions]
    }

    fn batch_of(&self, len: usize) -> Result<usize, NnError> {
        let ol = self.config.obs_len;
        if len == 0 || !len.is_multiple_of(ol) {
            return Err(NnError::Length {
                what: "observations (a positive multiple of obs_len)",
                expected: ol * (len / ol).max(1),
                got: len,
            });
        }
        Ok(len / ol)
    }

    fn run_forward(&mut self, batch: usize) {
        self.batch = batch;
        for (i, l) in self.layers.iter().enumerate() {
            let (before, after) = self.acts.split_at_mut(i + 1);
            let x = &before[i];
            let y = &mut after[0];
            match *l {
                Layer::Linear {
                    inp,
                    out,
                    relu,
                    w,
                    b,
                } => {
                    layers::linear_forward_relu(
                        batch,
                        inp,
                        out,
                        x,
                        &self.params[w..w + out * inp],
                        &self.params[b..b + out],
                        y,
                        relu,
                    );
                }
                Layer::Conv {
                    ref shape,
                    relu,
                    w,
                    b,
                } => {
                    layers::conv2d_forward(
                        shape,
                        &self.tables[i],
                        batch,
                        x,
                        &self.params[w..w + shape.cout * shape.kdim()],
                        &self.params[b..b + shape.cout],
                        &mut self.cols[i],
                        y,
                    );
                    if relu {
                        layers::relu_forward(&mut y[..batch * shape.out_len()]);
                    }
                }
                Layer::MaxPool { h, w, c } => {
                    layers::maxpool2_forward(batch, h, w, c, x, y, &mut self.argmax[i]);
                }
                Layer::Dueling { n } => layers::dueling_forward(batch, n, x, y),
                Layer::OneHot {
                    groups,
                    inputs,
                    out,
                    relu,
                    w,
                    b,
                } => {
                    layers::one_hot_forward(
                        batch,
                        groups,
                        out,
                        &self.one_hot_idx,
                        &self.params[w..w + inputs * out],
                        &self.params[b..b + out],
                        y,
                    );
                    if relu {
                        layers::relu_forward(&mut y[..batch * out]);
                    }
                }
            }
        }
    }

    /// Backpropagates `dq = ∂loss/∂Q` (`[batch × n_actions]` for the batch of the last
    /// forward pass) and *overwrites* [`QNetwork::grads`].
    pub fn backward(&mut self, dq: &[f32]) -> Result<(), NnError> {
        let n = self.layers.len();
        check_len("dq", self.batch * self.config.n_actions, dq.len())?;
        self.dacts[n][..dq.len()].copy_from_slice(dq);
        self.run_backward();
        Ok(())
    }

    fn run_backward(&mut self) {
        let batch = self.batch;
        for i in (0..self.layers.len()).rev() {
            let (dbefore, dafter) = self.dacts.split_at_mut(i + 1);
            let dy = &mut dafter[0];
            let dx = if i > 0 {
                Some(&mut dbefore[i][..])
            } else {
                None
            };
            let x = &self.acts[i];
            let y = &self.acts[i + 1];
            match self.layers[i] {
                Layer::Linear {
                    inp,
                    out,
                    relu,
                    w,
                    b,
                } => {
                    if relu {
                        layers::relu_backward(&y[..batch * out], &mut dy[..batch * out]);
                    }
                    let (gw, gb) = self.grads[w..].split_at_mut(b - w);
                    layers::linear_backward(
                        batch,
                        inp,
                        out,
                        x,
                        &self.params[w..w + out * inp],
                        dy,
                        gw,
                        gb,
                        dx,
                    );
                }
                Layer::Conv {
                    ref shape,
                    relu,
                    w,
                    b,
                } => {
                    let ol = batch * shape.out_len();
                    if relu {
                        layers::relu_backward(&y[..ol], &mut dy[..ol]);
                    }
                    let (gw, gb) = self.grads[w..].split_at_mut(b - w);
                    let dxc = dx.map(|dx| (&mut self.dcols[i][..], dx));
                    layers::conv2d_backward(
                        shape,
                        &self.tables[i],
                        batch,
                        &self.cols[i],
                        &self.params[w..w + shape.cout * shape.kdim()],
                        dy,
                        gw,
                        gb,
                        dxc,
                    );
                }
                Layer::MaxPool { h, w, c } => {
                    if let Some(dx) = dx {
                        let ol = batch * (h / 2) * (w / 2) * c;
                        layers::maxpool2_backward(
                            &dy[..ol],
                            &self.argmax[i][..ol],
                            &mut dx[..batch * h * w * c],
                        );
                    }
                }
                Layer::Dueling { n } => {
                    if let Some(dx) = dx {
                        layers::dueling_backward(batch, n, dy, dx);
                    }
                }
                Layer::OneHot {
                    groups,
                    out,
                    relu,
                    w,
                    b,
                    ..
                } => {
                    if relu {
                        layers::relu_backward(&y[..batch * out], &mut dy[..batch * out]);
                    }
                    let (gw, gb) = self.grads[w..].split_at_mut(b - w);
                    layers::one_hot_backward(
                        batch,
                        groups,
                        out,
                        &self.one_hot_idx,
                        dy,
                        gw,
                        gb,
                        &mut self.one_hot_touched,
                    );
                }
            }
        }
    }

    /// One DQN gradient step, as SB3's `DQN.train` inner loop: forward on `obs`, Huber TD loss
    /// of `Q(s, a)` against `targets`, backward, gradient clipping to `max_grad_norm` (if
    /// given) and an Adam step. Allocates nothing once the buffers hold the batch.
    pub fn train_step(
        &mut self,
        opt: &mut Adam,
        obs: &[u8],
        actions: &[usize],
        targets: &[f32],
        max_grad_norm: Option<f32>,
    ) -> Result<TrainStats, NnError> {
        self.train_step_advised(opt, obs, actions, targets, None, max_grad_norm)
    }

    /// As [`QNetwork::train_step`], with DQfD's margin loss on the advised actions added to
    /// the TD loss when `margin` is given ([`crate::advice_margin_loss`]).
    pub fn train_step_advised(
        &mut self,
        opt: &mut Adam,
        obs: &[u8],
        actions: &[usize],
        targets: &[f32],
        margin: Option<AdviceMargin<'_>>,
        max_grad_norm: Option<f32>,
    ) -> Result<TrainStats, NnError> {
        let batch = self.batch_of(obs.len())?;
        check_len("actions", batch, actions.len())?;
        check_len("targets", batch, targets.len())?;
        if opt.len() != self.params.len() {
            return Err(NnError::Length {
                what: "optimizer parameters",
                expected: self.params.len(),
                got: opt.len(),
            });
        }
        self.forward(obs)?;
        let stats = self.loss_backward_advised(actions, targets, margin)?;
        // The one-hot rows are an embedding table: clipping and Adam visit the rows the
        // batch used (the others' gradients are zero).
        let lazy = lazy_rows(&self.layers, &self.one_hot_touched);
        if let Some(max) = max_grad_norm {
            optim::scale_to_max_norm(&mut self.grads, lazy, stats.grad_norm, max);
        }
        match lazy {
            Some(lazy) => opt.step_lazy(&mut self.params, &self.grads, lazy),
            None => opt.step(&mut self.params, &self.grads),
        }
        Ok(stats)
    }

    /// Huber TD loss on the last forward pass and its backward pass (gradients overwritten);
    /// returns the loss and the gradient norm (nothing is clipped).
    pub fn loss_backward(
        &mut self,
        actions: &[usize],
        targets: &[f32],
    ) -> Result<TrainStats, NnError> {
        self.loss_backward_advised(actions, targets, None)
    }

    /// As [`QNetwork::loss_backward`], with the advice margin loss added when given.
    pub fn loss_backward_advised(
        &mut self,
        actions: &[usize],
        targets: &[f32],
        margin: Option<AdviceMargin<'_>>,
    ) -> Result<TrainStats, NnError> {
        let n = self.layers.len();
        let len = self.batch * self.config.n_actions;
        let loss = loss::td_huber_loss(
            &self.acts[n][..len],
            self.config.n_actions,
            actions,
            targets,
            &mut self.dq[..len],
        )?;
        let margin_loss = match margin {
            Some(m) => loss::advice_margin_loss(
                &self.acts[n][..len],
                self.config.n_actions,
                m.advice,
                m.margin,
                m.weight,
                &mut self.dq[..len],
            )?,
            None => 0.0,
        };
        self.dacts[n][..len].copy_from_slice(&self.dq[..len]);
        self.run_backward();
        Ok(TrainStats {
            loss,
            margin_loss,
            grad_norm: match lazy_rows(&self.layers, &self.one_hot_touched) {
                Some(lazy) => optim::grad_norm_rows(&self.grads, lazy),
                None => optim::grad_norm(&self.grads),
            },
        })
    }

    /// Gradient-norm clipping of the current gradients (`clip_grad_norm_`); returns the norm
    /// before clipping.
    pub fn clip_grad_norm(&mut self, max_norm: f32) -> f32 {
        optim::clip_grad_norm(&mut self.grads, max_norm)
    }

    /// Hard target update: copies `source`'s parameters (same architecture).
    pub fn copy_params_from(&mut self, source: &QNetwork) -> Result<(), NnError> {
        self.check_same(source)?;
        self.params.copy_from_slice(&source.params);
        Ok(())
    }

    /// Polyak target update `θ ← (1 − τ)·θ + τ·θ_source` (SB3's `polyak_update`).
    pub fn polyak_update(&mut self, source: &QNetwork, tau: f32) -> Result<(), NnError> {
        self.check_same(source)?;
        optim::polyak(&mut self.params, &source.params, tau);
        Ok(())
    }

    /// Sets all parameters from a flat slice in [`QNetwork::param_info`] order.
    pub fn set_params(&mut self, values: &[f32]) -> Result<(), NnError> {
        check_len("params", self.params.len(), values.len())?;
        self.params.copy_from_slice(values);
        Ok(())
    }

    fn check_same(&self, other: &QNetwork) -> Result<(), NnError> {
        if self.fingerprint() != other.fingerprint() {
            return Err(NnError::InvalidConfig(
                "networks have different architectures".into(),
            ));
        }
        Ok(())
    }
}

/// The one-hot table's rows and which of them the last backward pass wrote (`touched`), if
/// the network starts with a one-hot layer.
fn lazy_rows<'a>(layers: &[Layer], touched: &'a layers::TouchedRows) -> Option<LazyRows<'a>> {
    match layers.first() {
        Some(&Layer::OneHot { w, out, .. }) => Some(LazyRows {
            offset: w,
            row_len: out,
            table_rows: touched.table_rows(),
            rows: touched.rows(),
        }),
        _ => None,
    }
}

/// DQfD's margin loss on advised actions, for [`QNetwork::train_step_advised`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdviceMargin<'a> {
    /// Per row of the batch, the advised actions as bits (0: no advice, no loss).
    pub advice: &'a [u8],
    /// How far an advised action must lead every other (DQfD: 0.8).
    pub margin: f32,
    /// The loss's weight beside the TD loss (DQfD's λ₂: 1).
    pub weight: f32,
}

/// What one gradient step reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainStats {
    /// The Huber TD loss (mean over the batch) before the step.
    pub loss: f32,
    /// The advice margin loss (weighted, mean over the batch) before the step; 0 without it.
    pub margin_loss: f32,
    /// Total gradient L2 norm before clipping.
    pub grad_norm: f32,
}
