//! A network's parameters as PyTorch tensors, and the safetensors file format.
//!
//! [`export`] names every parameter tensor as a PyTorch `state_dict` does for an equivalent
//! `nn.Sequential` ([`Layout::Torch`]) or Stable-Baselines3's `DQNPolicy` ([`Layout::Sb3`]),
//! with the shapes and values that module would need to compute the same Q-values, and lists
//! the modules themselves ([`Module`]) so a reader can rebuild it. [`safetensors`] writes
//! such tensors as a `.safetensors` file (Hugging Face's format: `torch`, `numpy` and every
//! other framework's `safetensors` loader reads it).
//!
//! How each part of a [`QNetwork`] maps:
//!
//! * **Linear layers** are `nn.Linear`: weight `[out, in]`, bias `[out]`, as stored. A ReLU
//!   follows every hidden layer, so in an `nn.Sequential` the linear layers sit at the even
//!   indices and the ReLUs at the odd ones (`0.weight`, `2.weight`, …).
//! * **The one-hot input layer** is `nn.Linear` on the one-hot vector ([`crate::OneHot`]
//!   says how an observation selects its inputs): our weight table `[inputs, out]` (a row per
//!   input, `EmbeddingBag`'s layout) is exported transposed, `[out, inputs]`.
//! * **The MiniGrid CNN** is `Conv2d(C, 16, 2)`, `ReLU`, `MaxPool2d(2)`, `Conv2d(16, 32, 2)`,
//!   `ReLU`, `Conv2d(32, 64, 2)`, `ReLU`, `Flatten`, then the linear layers, on an NCHW image
//!   (our NHWC observation permuted: `x.reshape(B, H, W, C).permute(0, 3, 1, 2)`). We flatten
//!   the conv stack's output in (H, W, C) order and `nn.Flatten` in (C, H, W) order, so the
//!   columns of the first linear layer after it are permuted to PyTorch's order (a no-op for
//!   the 7×7 view, whose stack ends at 1×1).
//! * **The dueling head** (`Q = V + A − mean A`, one linear layer of `1 + n` outputs) has no
//!   `nn.Sequential` module, but it is linear in that layer's outputs, so it is folded into
//!   the layer: row `a` of the exported head is `w₀ + w₁₊ₐ − mean_j w₁₊ⱼ` (the same for the
//!   bias), computed in `f64`. The exported network gives the same Q-values up to rounding;
//!   the split into value and advantage is not kept.
//! * **The input scale** (`x as f32 * scale`) is not folded: a Sequential takes
//!   `obs * scale` (the caller's metadata records the scale).
//!
//! [`Layout::Sb3`] refuses what SB3's `DQNPolicy` cannot hold exactly: the MiniGrid CNN (SB3's
//! `CnnPolicy` is NatureCNN: 8×8/4, 4×4/2, 3×3/1 convolutions and a 512-wide linear layer),
//! one-hot groups of more than one entry (SB3 one-hot encodes a `MultiDiscrete` observation
//! entry by entry, exactly our groups of one), and an input scale other than 1 (SB3 feeds a
//! non-image `Box` observation unscaled).

use std::fmt::Write as _;

use crate::NnError;
use crate::network::{Layer, QNetwork};

/// Whose `state_dict` names the exported tensors take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// A PyTorch `nn.Sequential` of the modules [`Exported::modules`] lists: `0.weight`,
    /// `0.bias`, `2.weight`, …
    Torch,
    /// Stable-Baselines3's `DQNPolicy` (`MlpPolicy`): the `nn.Sequential` as its online
    /// network `q_net.q_net.*` and, the same values again, its target network
    /// `q_net_target.q_net.*`, so that `model.policy.load_state_dict` takes the file as it is.
    Sb3,
}

impl Layout {
    /// Every layout, for help texts and error messages.
    pub const ALL: [Layout; 2] = [Layout::Torch, Layout::Sb3];

    /// The layout's name on the command line and in Python (`"torch"`, `"sb3"`).
    pub fn name(self) -> &'static str {
        match self {
            Layout::Torch => "torch",
            Layout::Sb3 => "sb3",
        }
    }

    /// The layout named `name` (as [`Layout::name`] gives it).
    pub fn from_name(name: &str) -> Option<Layout> {
        Layout::ALL.into_iter().find(|l| l.name() == name)
    }
}

/// One exported tensor: its `state_dict` name, its PyTorch shape and its values, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Tensor {
    /// The `state_dict` key, e.g. `"2.weight"`.
    pub name: String,
    /// The shape (`[out, in]`, `[out_c, in_c, k, k]`, `[out]`).
    pub shape: Vec<usize>,
    /// The values, row-major (C order) over `shape`.
    pub data: Vec<f32>,
}

/// One module of the equivalent `nn.Sequential`, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Module {
    /// `nn.Linear(in_features, out_features)`.
    Linear {
        /// Inputs.
        in_features: usize,
        /// Outputs.
        out_features: usize,
    },
    /// `nn.Conv2d(in_channels, out_channels, kernel_size)` (stride 1, no padding).
    Conv2d {
        /// Input channels.
        in_channels: usize,
        /// Output channels.
        out_channels: usize,
        /// Square kernel side.
        kernel_size: usize,
    },
    /// `nn.ReLU()`.
    ReLU,
    /// `nn.MaxPool2d(kernel_size)` (stride = kernel, floor).
    MaxPool2d {
        /// Square window side.
        kernel_size: usize,
    },
    /// `nn.Flatten()`.
    Flatten,
}

impl Module {
    /// The PyTorch class name (`"Linear"`, `"Conv2d"`, …).
    pub fn class(&self) -> &'static str {
        match self {
            Module::Linear { .. } => "Linear",
            Module::Conv2d { .. } => "Conv2d",
            Module::ReLU => "ReLU",
            Module::MaxPool2d { .. } => "MaxPool2d",
            Module::Flatten => "Flatten",
        }
    }
}

/// A network's parameters in a [`Layout`], with the modules that take them.
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    /// The layout the names are in.
    pub layout: Layout,
    /// The modules of the equivalent `nn.Sequential`, in order (index `i` is module `i`; its
    /// parameters are `{i}.weight` and `{i}.bias`, prefixed by `q_net.q_net.` for SB3).
    pub modules: Vec<Module>,
    /// The tensors, in module order (for SB3, the online network's, then the target's).
    pub tensors: Vec<Tensor>,
    /// Whether a dueling head was folded into the last linear layer.
    pub dueling_folded: bool,
}

/// `net`'s parameters as the `state_dict` of its PyTorch equivalent in `layout`; errors
/// ([`NnError::Export`]) on what that layout cannot hold exactly.
pub fn export(net: &QNetwork, layout: Layout) -> Result<Exported, NnError> {
    let config = net.config();
    if layout == Layout::Sb3 {
        let refuse = |why: String| {
            Err(NnError::Export(format!(
                "the sb3 layout cannot hold this network: {why}"
            )))
        };
        if net.layers().iter().any(|l| matches!(l, Layer::Conv { .. })) {
            return refuse(
                "SB3's CnnPolicy is NatureCNN (8×8 stride 4, 4×4 stride 2 and 3×3 convolutions, \
                 then a 512-wide linear layer), which this MiniGrid CNN (2×2 convolutions and a \
                 max-pool) does not map onto; the torch layout exports it as an nn.Sequential"
                    .into(),
            );
        }
        if let Some(o) = &config.one_hot
            && o.group != 1
        {
            return refuse(format!(
                "SB3 one-hot encodes a MultiDiscrete observation entry by entry, but this \
                 network one-hot encodes groups of {} entries (obs_encoding = \"one_hot_cells\"); \
                 the torch layout exports it",
                o.group
            ));
        }
        if config.one_hot.is_none() && config.scale != 1.0 {
            return refuse(format!(
                "SB3's MlpPolicy feeds a (non-image) Box observation unscaled, but this network \
                 scales it by {} (obs_scale); the torch layout exports it",
                config.scale
            ));
        }
    }
    let params = net.params();
    let mut modules = Vec::new();
    let mut tensors = Vec::new();
    let mut dueling_folded = false;
    // The conv stack's output shape (H, W, C) while the flatten is pending.
    let mut flattened: Option<(usize, usize, usize)> = None;
    let layers = net.layers();
    for (i, layer) in layers.iter().enumerate() {
        match *layer {
            Layer::Linear {
                inp,
                out,
                relu,
                w,
                b,
            } => {
                let mut weight = params[w..w + out * inp].to_vec();
                let mut bias = params[b..b + out].to_vec();
                if let Some((h, wd, c)) = flattened.take() {
                    modules.push(Module::Flatten);
                    weight = chw_columns(&weight, inp, h, wd, c);
                }
                let mut out = out;
                if let Some(&Layer::Dueling { n }) = layers.get(i + 1) {
                    (weight, bias) = fold_dueling(n, inp, &weight, &bias);
                    out = n;
                    dueling_folded = true;
                }
                let index = modules.len();
                tensors.push(tensor(index, "weight", vec![out, inp], weight));
                tensors.push(tensor(index, "bias", vec![out], bias));
                modules.push(Module::Linear {
                    in_features: inp,
                    out_features: out,
                });
                if relu {
                    modules.push(Module::ReLU);
                }
            }
            Layer::OneHot {
                inputs,
                out,
                relu,
                w,
                b,
                ..
            } => {
                // Our table is a row per input; nn.Linear's weight is a row per output.
                let table = &params[w..w + inputs * out];
                let mut weight = vec![0.0; out * inputs];
                for (r, row) in table.chunks_exact(out).enumerate() {
                    for (o, &v) in row.iter().enumerate() {
                        weight[o * inputs + r] = v;
                    }
                }
                let index = modules.len();
                tensors.push(tensor(index, "weight", vec![out, inputs], weight));
                tensors.push(tensor(
                    index,
                    "bias",
                    vec![out],
                    params[b..b + out].to_vec(),
                ));
                modules.push(Module::Linear {
                    in_features: inputs,
                    out_features: out,
                });
                if relu {
                    modules.push(Module::ReLU);
                }
            }
            Layer::Conv {
                ref shape,
                relu,
                w,
                b,
            } => {
                let index = modules.len();
                let (weight, bias) = (w..w + shape.cout * shape.kdim(), b..b + shape.cout);
                let dims = vec![shape.cout, shape.cin, shape.k, shape.k];
                tensors.push(tensor(index, "weight", dims, params[weight].to_vec()));
                tensors.push(tensor(
                    index,
                    "bias",
                    vec![shape.cout],
                    params[bias].to_vec(),
                ));
                modules.push(Module::Conv2d {
                    in_channels: shape.cin,
                    out_channels: shape.cout,
                    kernel_size: shape.k,
                });
                if relu {
                    modules.push(Module::ReLU);
                }
                flattened = Some((shape.ho(), shape.wo(), shape.cout));
            }
            Layer::MaxPool { .. } => modules.push(Module::MaxPool2d { kernel_size: 2 }),
            // Folded into the linear layer before it.
            Layer::Dueling { .. } => {}
        }
    }
    if layout == Layout::Sb3 {
        let online = tensors.iter().map(|t| Tensor {
            name: format!("q_net.q_net.{}", t.name),
            ..t.clone()
        });
        let target = tensors.iter().map(|t| Tensor {
            name: format!("q_net_target.q_net.{}", t.name),
            ..t.clone()
        });
        tensors = online.chain(target).collect();
    }
    Ok(Exported {
        layout,
        modules,
        tensors,
        dueling_folded,
    })
}

/// The tensor `{index}.{suffix}` of module `index`.
fn tensor(index: usize, suffix: &str, shape: Vec<usize>, data: Vec<f32>) -> Tensor {
    Tensor {
        name: format!("{index}.{suffix}"),
        shape,
        data,
    }
}

/// A linear weight `[out, inp]` on our flatten of an `h × w × c` image, (H, W, C) order,
/// with its columns put in `nn.Flatten`'s (C, H, W) order: PyTorch's column `c·H·W + y·W + x`
/// is our `(y·W + x)·C + c`.
fn chw_columns(weight: &[f32], inp: usize, h: usize, w: usize, c: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(weight.len());
    for row in weight.chunks_exact(inp) {
        for ch in 0..c {
            for y in 0..h {
                for x in 0..w {
                    out.push(row[(y * w + x) * c + ch]);
                }
            }
        }
    }
    out
}

/// The dueling head `[1 + n, inp]` (row 0 the value stream) folded into one linear layer
/// `[n, inp]`: `Q_a = V + A_a − mean_j A_j` is linear in the head's outputs.
fn fold_dueling(n: usize, inp: usize, w: &[f32], b: &[f32]) -> (Vec<f32>, Vec<f32>) {
    let fold = |row: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let mean = (1..=n).map(row).sum::<f64>() / n as f64;
        (0..n).map(|a| row(0) + row(1 + a) - mean).collect()
    };
    let mut weight = vec![0.0f32; n * inp];
    for col in 0..inp {
        let q = fold(&|r| w[r * inp + col] as f64);
        for (a, v) in q.into_iter().enumerate() {
            weight[a * inp + col] = v as f32;
        }
    }
    let bias = fold(&|r| b[r] as f64)
        .into_iter()
        .map(|v| v as f32)
        .collect();
    (weight, bias)
}

/// The bytes of a `.safetensors` file holding `tensors` (dtype `F32`) and the string pairs of
/// `metadata` (its `__metadata__`, which the format allows strings only in).
///
/// The format: an 8-byte little-endian header length `N`, `N` bytes of JSON (per tensor its
/// `dtype`, `shape` and `data_offsets` `[begin, end)` into the data, and `__metadata__`),
/// padded with spaces to a multiple of 8 so the data is aligned, then the tensors' values,
/// little-endian, one after another in the order given. Errors on two tensors of one name or
/// a tensor whose values do not fill its shape.
pub fn safetensors(tensors: &[Tensor], metadata: &[(&str, &str)]) -> Result<Vec<u8>, NnError> {
    let mut header = String::from("{");
    if !metadata.is_empty() {
        header.push_str("\"__metadata__\":{");
        for (i, (k, v)) in metadata.iter().enumerate() {
            if i > 0 {
                header.push(',');
            }
            json_string(&mut header, k);
            header.push(':');
            json_string(&mut header, v);
        }
        header.push('}');
    }
    let mut names = std::collections::BTreeSet::new();
    let mut offset = 0usize;
    for (i, t) in tensors.iter().enumerate() {
        let len: usize = t.shape.iter().product();
        if len != t.data.len() {
            return Err(NnError::Export(format!(
                "tensor {} of shape {:?} has {} values",
                t.name,
                t.shape,
                t.data.len()
            )));
        }
        if t.name == "__metadata__" || !names.insert(t.name.as_str()) {
            return Err(NnError::Export(format!("two tensors named {:?}", t.name)));
        }
        if i > 0 || !metadata.is_empty() {
            header.push(',');
        }
        json_string(&mut header, &t.name);
        let end = offset + 4 * len;
        // Writing to a String cannot fail.
        let _ = write!(
            header,
            ":{{\"dtype\":\"F32\",\"shape\":{:?},\"data_offsets\":[{offset},{end}]}}",
            t.shape
        );
        offset = end;
    }
    header.push('}');
    while !header.len().is_multiple_of(8) {
        header.push(' ');
    }
    let mut out = Vec::with_capacity(8 + header.len() + offset);
    out.extend_from_slice(&(header.len() as u64).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for t in tensors {
        for v in &t.data {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    Ok(out)
}

/// Appends `s` to `out` as a JSON string.
fn json_string(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_strings_escape_quotes_backslashes_and_control_characters() {
        let mut s = String::new();
        json_string(&mut s, "a\"b\\c\nd\u{1}é");
        assert_eq!(s, r#""a\"b\\c\nd\u0001é""#);
    }

    #[test]
    fn a_safetensors_header_is_aligned_and_names_each_tensor_once() {
        let t = |name: &str, shape: Vec<usize>, data: Vec<f32>| Tensor {
            name: name.into(),
            shape,
            data,
        };
        let bytes = safetensors(
            &[
                t("0.weight", vec![2, 1], vec![1.0, 2.0]),
                t("0.bias", vec![2], vec![3.0, 4.0]),
            ],
            &[("format", "pt")],
        )
        .unwrap();
        let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
        assert_eq!(n % 8, 0);
        let header = std::str::from_utf8(&bytes[8..8 + n]).unwrap().trim_end();
        assert_eq!(
            header,
            "{\"__metadata__\":{\"format\":\"pt\"},\
             \"0.weight\":{\"dtype\":\"F32\",\"shape\":[2, 1],\"data_offsets\":[0,8]},\
             \"0.bias\":{\"dtype\":\"F32\",\"shape\":[2],\"data_offsets\":[8,16]}}"
        );
        assert_eq!(&bytes[8 + n + 12..], &4.0f32.to_le_bytes());
        let twice = safetensors(
            &[t("a", vec![1], vec![0.0]), t("a", vec![1], vec![0.0])],
            &[],
        );
        assert!(matches!(twice, Err(NnError::Export(_))));
        let short = safetensors(&[t("a", vec![2], vec![0.0])], &[]);
        assert!(matches!(short, Err(NnError::Export(_))));
    }
}
