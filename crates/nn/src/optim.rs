//! Adam (as `torch.optim.Adam`), gradient-norm clipping and target-network updates.

/// Adam hyperparameters. Defaults are PyTorch's, with SB3 DQN's learning rate 1e-4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamConfig {
    /// Learning rate.
    pub lr: f64,
    /// First-moment decay β₁.
    pub beta1: f64,
    /// Second-moment decay β₂.
    pub beta2: f64,
    /// Denominator ε (added after the bias-corrected square root, as PyTorch).
    pub eps: f64,
}

impl Default for AdamConfig {
    fn default() -> Self {
        AdamConfig {
            lr: 1e-4,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        }
    }
}

/// Adam with the arithmetic of PyTorch's single-tensor CPU path (`torch.optim.Adam` with
/// `amsgrad=False`, `weight_decay=0`, `maximize=False`): moments in `f32`, bias corrections
/// in `f64` then rounded to `f32` as PyTorch's scalar arguments are.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    /// Hyperparameters; `lr` may be changed between steps (schedules).
    pub config: AdamConfig,
    pub(crate) step: u64,
    pub(crate) m: Vec<f32>,
    pub(crate) v: Vec<f32>,
}

impl Adam {
    /// An optimizer for `n_params` parameters, moments zero, step 0.
    pub fn new(n_params: usize, config: AdamConfig) -> Self {
        Adam {
            config,
            step: 0,
            m: vec![0.0; n_params],
            v: vec![0.0; n_params],
        }
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// First moments.
    pub fn exp_avg(&self) -> &[f32] {
        &self.m
    }

    /// Second moments.
    pub fn exp_avg_sq(&self) -> &[f32] {
        &self.v
    }

    /// Number of parameters this optimizer was made for.
    pub fn len(&self) -> usize {
        self.m.len()
    }

    /// True if made for zero parameters.
    pub fn is_empty(&self) -> bool {
        self.m.is_empty()
    }

    /// One Adam step on `params` with `grads`.
    ///
    /// # Panics
    /// If `params` or `grads` do not have [`Adam::len`] values (a programming error: the
    /// optimizer belongs to one network).
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        assert_eq!(params.len(), self.m.len(), "Adam: params length");
        assert_eq!(grads.len(), self.m.len(), "Adam: grads length");
        let k = self.scalars();
        adam_apply(&k, params, grads, &mut self.m, &mut self.v);
    }

    /// One Adam step in which a block of rows is updated lazily: a row of `lazy` whose
    /// `touched` flag is false keeps its parameters and moments as they are (PyTorch's
    /// `SparseAdam`, TensorFlow's `LazyAdam`: an embedding table's rows move only when a
    /// batch uses them); everything outside the block is updated as by [`Adam::step`]. The
    /// bias corrections count every step, as `SparseAdam`'s do.
    ///
    /// # Panics
    /// If the lengths do not match or the block runs past the parameters (programming
    /// errors).
    pub fn step_lazy(&mut self, params: &mut [f32], grads: &[f32], lazy: LazyRows<'_>) {
        assert_eq!(params.len(), self.m.len(), "Adam: params length");
        assert_eq!(grads.len(), self.m.len(), "Adam: grads length");
        let k = self.scalars();
        for r in lazy.stretches(params.len()) {
            adam_apply(
                &k,
                &mut params[r.clone()],
                &grads[r.clone()],
                &mut self.m[r.clone()],
                &mut self.v[r],
            );
        }
    }

    /// Counts the step and returns its scalars.
    fn scalars(&mut self) -> AdamScalars {
        self.step += 1;
        let c = self.config;
        let t = self.step as f64;
        let bias_correction1 = 1.0 - c.beta1.powf(t);
        let bias_correction2 = 1.0 - c.beta2.powf(t);
        AdamScalars {
            step_size: (c.lr / bias_correction1) as f32,
            bc2_sqrt: bias_correction2.sqrt() as f32,
            w1: (1.0 - c.beta1) as f32,
            b2: c.beta2 as f32,
            w2: (1.0 - c.beta2) as f32,
            eps: c.eps as f32,
        }
    }
}

/// A block of rows of the parameter vector for [`Adam::step_lazy`].
#[derive(Debug, Clone, Copy)]
pub struct LazyRows<'a> {
    /// Where the block starts in the parameters.
    pub offset: usize,
    /// Values per row.
    pub row_len: usize,
    /// Rows in the block.
    pub table_rows: usize,
    /// The rows this step's gradient touched, ascending, each once (the others' gradients
    /// are zero).
    pub rows: &'a [u32],
}

/// The update on one stretch of parameters, with the best instructions this CPU has.
fn adam_apply(k: &AdamScalars, params: &mut [f32], grads: &[f32], m: &mut [f32], v: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if crate::gemm::use_avx512() {
        // SAFETY: use_avx512() is true only after AVX-512F was detected at run time.
        unsafe { adam_avx512(k, params, grads, m, v) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if crate::gemm::use_avx2() {
        // SAFETY: use_avx2() is true only after AVX2 was detected at run time.
        unsafe { adam_avx2(k, params, grads, m, v) };
        return;
    }
    adam_loop(k, params, grads, m, v);
}

struct AdamScalars {
    step_size: f32,
    bc2_sqrt: f32,
    w1: f32,
    b2: f32,
    w2: f32,
    eps: f32,
}

/// The element-wise update; compiled for the baseline, with AVX2 and with AVX-512F enabled
/// (auto-vectorised; the arithmetic and its order are the same, no FMA contraction, so all
/// three give the same bits).
///
/// Once `1 − β₂ᵗ` rounds its square root to 1 in `f32` (β₂ = 0.999: from step 16,628 on, all
/// but the first percent of a run's gradient steps), the division by it is left out: `x / 1`
/// is `x` for every `f32`, NaN included, so the bits are the same, and the loop runs one
/// division a value fewer (it is bound by the divider: a square root and two divisions a
/// value before).
#[inline(always)]
fn adam_loop(k: &AdamScalars, params: &mut [f32], grads: &[f32], m: &mut [f32], v: &mut [f32]) {
    if k.bc2_sqrt == 1.0 {
        adam_loop_with::<true>(k, params, grads, m, v)
    } else {
        adam_loop_with::<false>(k, params, grads, m, v)
    }
}

/// [`adam_loop`] with `UNIT_BC2` = whether `bc2_sqrt` is 1.
#[inline(always)]
fn adam_loop_with<const UNIT_BC2: bool>(
    k: &AdamScalars,
    params: &mut [f32],
    grads: &[f32],
    m: &mut [f32],
    v: &mut [f32],
) {
    let small = k.w1.abs() < 0.5;
    for (((p, &g), m), v) in params
        .iter_mut()
        .zip(grads)
        .zip(m.iter_mut())
        .zip(v.iter_mut())
    {
        // exp_avg.lerp_(grad, 1 - beta1)
        *m = if small {
            *m + k.w1 * (g - *m)
        } else {
            g - (g - *m) * (1.0 - k.w1)
        };
        // exp_avg_sq.mul_(beta2).addcmul_(grad, grad, value=1 - beta2)
        *v = *v * k.b2 + k.w2 * g * g;
        // denom = (exp_avg_sq.sqrt() / bias_correction2_sqrt).add_(eps)
        let root = v.sqrt();
        let denom = if UNIT_BC2 { root } else { root / k.bc2_sqrt } + k.eps;
        // param.addcdiv_(exp_avg, denom, value=-step_size)
        *p += -k.step_size * *m / denom;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn adam_avx2(k: &AdamScalars, params: &mut [f32], grads: &[f32], m: &mut [f32], v: &mut [f32]) {
    adam_loop(k, params, grads, m, v)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn adam_avx512(k: &AdamScalars, params: &mut [f32], grads: &[f32], m: &mut [f32], v: &mut [f32]) {
    adam_loop(k, params, grads, m, v)
}

/// SB3 DQN's default `max_grad_norm`.
pub const DEFAULT_MAX_GRAD_NORM: f32 = 10.0;

/// L2 norm of all gradients (16 `f32` partial sums of squares, combined in `f64`).
pub fn grad_norm(grads: &[f32]) -> f32 {
    let mut sums = SquareSums::new(grads.len());
    sums.add(grads, 0..grads.len());
    sums.norm()
}

/// [`grad_norm`] when the gradients of the block's rows that `lazy` does not list are zero: it
/// reads the listed rows and the dense stretches around the block only, and returns the same bits,
/// since every value meets the same partial sum in the same order and the skipped zeros add
/// nothing. A one-hot table holds most of a network's gradients and a batch uses few of its
/// rows, so this is what keeps clipping cheap.
pub fn grad_norm_rows(grads: &[f32], lazy: LazyRows<'_>) -> f32 {
    let mut sums = SquareSums::new(grads.len());
    for r in lazy.stretches(grads.len()) {
        sums.add(grads, r);
    }
    sums.norm()
}

impl LazyRows<'_> {
    /// The stretches of a parameter vector of `len` values to visit, in increasing order: the
    /// dense stretch before the block, the listed rows, the dense stretch after.
    fn stretches(self, len: usize) -> impl Iterator<Item = std::ops::Range<usize>> {
        let (start, row_len) = (self.offset, self.row_len);
        let end = start + self.table_rows * row_len;
        assert!(end <= len, "lazy rows past the parameters");
        let table_rows = self.table_rows;
        debug_assert!(
            self.rows.windows(2).all(|w| w[0] < w[1]),
            "lazy rows out of order"
        );
        let rows = (self.rows.iter()).map(move |&r| {
            assert!((r as usize) < table_rows, "lazy row past the block");
            let at = start + r as usize * row_len;
            at..at + row_len
        });
        std::iter::once(0..start)
            .chain(rows)
            .chain(std::iter::once(end..len))
    }
}

/// The partial sums of [`grad_norm`]: the value at index `i` goes to lane `i % 16` unless it is
/// one of the last `len % 16`, which are summed in `f64`.
struct SquareSums {
    acc: [f32; 16],
    tail: f64,
    main_end: usize,
}

impl SquareSums {
    fn new(len: usize) -> Self {
        SquareSums {
            acc: [0.0; 16],
            tail: 0.0,
            main_end: len - len % 16,
        }
    }

    /// Adds the squares of `grads[range]`; ranges must come in increasing order.
    fn add(&mut self, grads: &[f32], range: std::ops::Range<usize>) {
        let split = range.end.min(self.main_end).max(range.start);
        let mut i = range.start;
        while i < split && !i.is_multiple_of(16) {
            self.acc[i % 16] += grads[i] * grads[i];
            i += 1;
        }
        let whole = i + (split - i) / 16 * 16;
        for c in grads[i..whole].chunks_exact(16) {
            for (a, &g) in self.acc.iter_mut().zip(c) {
                *a += g * g;
            }
        }
        for (lane, &g) in (whole % 16..).zip(&grads[whole..split]) {
            self.acc[lane] += g * g;
        }
        for &g in &grads[split..range.end] {
            self.tail += (g as f64) * (g as f64);
        }
    }

    fn norm(&self) -> f32 {
        let total: f64 = self.acc.iter().map(|&x| x as f64).sum::<f64>() + self.tail;
        total.sqrt() as f32
    }
}

/// `torch.nn.utils.clip_grad_norm_` over all gradients: if the total L2 norm exceeds
/// `max_norm`, scales every gradient by `max_norm / (norm + 1e-6)`. Returns the norm before
/// clipping.
pub fn clip_grad_norm(grads: &mut [f32], max_norm: f32) -> f32 {
    let norm = grad_norm(grads);
    scale_to_max_norm(grads, None, norm, max_norm);
    norm
}

/// The scaling step of [`clip_grad_norm`] for an already computed `norm`.
/// With `lazy`, on its stretches only ([`grad_norm_rows`]; the other gradients are zero).
pub(crate) fn scale_to_max_norm(
    grads: &mut [f32],
    lazy: Option<LazyRows<'_>>,
    norm: f32,
    max_norm: f32,
) {
    let coef = max_norm / (norm + 1e-6);
    if coef < 1.0 {
        let scale = |gs: &mut [f32]| gs.iter_mut().for_each(|g| *g *= coef);
        match lazy {
            Some(lazy) => {
                for r in lazy.stretches(grads.len()) {
                    scale(&mut grads[r]);
                }
            }
            None => scale(grads),
        }
    }
}

/// SB3's `polyak_update`: `target = target·(1 − τ) + τ·source`, element-wise.
pub fn polyak(target: &mut [f32], source: &[f32], tau: f32) {
    assert_eq!(target.len(), source.len(), "polyak: length");
    let keep = 1.0 - tau;
    for (t, &s) in target.iter_mut().zip(source) {
        *t = *t * keep + tau * s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parameters, gradients and moments with the values an update may meet: ordinary ones of
    /// every sign and size, zeros, denormals, infinities and NaN.
    fn values(n: usize, seed: u32) -> Vec<f32> {
        let special = [
            0.0,
            -0.0,
            1e-40,
            -1e-40,
            f32::MIN_POSITIVE,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MAX,
            1.0,
        ];
        let mut s = seed;
        (0..n)
            .map(|i| {
                s = s.wrapping_mul(1664525).wrapping_add(1013904223);
                if i % 13 == 0 {
                    special[(s >> 8) as usize % special.len()]
                } else {
                    let mant = (s >> 8) as f32 / (1u32 << 24) as f32 - 0.5;
                    mant * 10f32.powi((s % 17) as i32 - 12)
                }
            })
            .collect()
    }

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// An update of parameters, first and second moments.
    type Update<'a> = &'a dyn Fn(&mut [f32], &mut [f32], &mut [f32]);

    /// Leaving out the division by a unit `bc2_sqrt` changes no bit, in any kernel variant.
    #[test]
    fn the_unit_bias_correction_path_gives_the_same_bits() {
        for w1 in [0.1f32, 0.7] {
            let k = AdamScalars {
                step_size: 1e-4,
                bc2_sqrt: 1.0,
                w1,
                b2: 0.999,
                w2: 0.001,
                eps: 1e-8,
            };
            // 1000 values: whole vectors and a tail.
            let n = 1000;
            let (p0, g) = (values(n, 1), values(n, 2));
            let m0 = values(n, 3);
            let v0: Vec<f32> = values(n, 4).iter().map(|x| x.abs()).collect();
            let run = |f: Update| {
                let (mut p, mut m, mut v): (Vec<f32>, Vec<f32>, Vec<f32>) =
                    (p0.clone(), m0.clone(), v0.clone());
                f(&mut p, &mut m, &mut v);
                (bits(&p), bits(&m), bits(&v))
            };
            let general = run(&|p, m, v| adam_loop_with::<false>(&k, p, &g, m, v));
            assert_eq!(
                run(&|p, m, v| adam_loop_with::<true>(&k, p, &g, m, v)),
                general
            );
            assert_eq!(run(&|p, m, v| adam_apply(&k, p, &g, m, v)), general);
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 was detected just above.
                let avx2 = run(&|p, m, v| unsafe { adam_avx2(&k, p, &g, m, v) });
                assert_eq!(avx2, general);
            }
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: AVX-512F was detected just above.
                let avx512 = run(&|p, m, v| unsafe { adam_avx512(&k, p, &g, m, v) });
                assert_eq!(avx512, general);
            }
        }
    }
}
