//! Layer kernels on plain row-major `f32` slices.
//!
//! Every function works on a batch of `batch` rows and writes into caller-provided buffers, so
//! nothing here allocates (except [`matmul`]'s thread-local scratch, which grows only when a
//! product needs more than any before on that thread). Layouts:
//!
//! * dense activations: `[batch × features]`, row-major;
//! * images: NHWC, `[batch × height × width × channels]`;
//! * [`linear_forward`] weights: `[out × in]` (PyTorch's `nn.Linear.weight`), bias `[out]`;
//! * [`conv2d_forward`] weights: `[out_c × in_c × k × k]` (PyTorch's `nn.Conv2d.weight`), bias
//!   `[out_c]`; stride 1, no padding, square kernel `k`; im2col through
//!   [`ConvShape::gather_table`].
//!
//! Backward functions *overwrite* (never accumulate into) the parameter gradients they are
//! given, and overwrite the input gradient `dx` when one is requested.

pub use crate::gemm::sgemm as matmul;
use crate::gemm::sgemm;

/// An element-wise loop compiled three times — for the baseline, with AVX2 and with AVX-512F
/// enabled — and run in the widest variant the CPU has (the GEMM's choice). The body is the
/// same code in each, and the compiler auto-vectorises it without contracting a multiply and
/// an add into an FMA, so every variant gives the same bits (tests
/// `vectorised_loops_give_the_portable_bits`); only the width of the vectors differs (the
/// baseline's SSE2 takes four floats an instruction, AVX-512 sixteen). The variants are
/// `portable`, `avx2` and `avx512` in the module named first.
macro_rules! vectorised {
    (
        mod $variants:ident;
        $(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block
    ) => {
        mod $variants {
            #[allow(unused_imports)]
            use super::*;

            #[inline(always)]
            pub(super) fn portable($($arg: $ty),*) $body

            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f")]
            pub(super) fn avx512($($arg: $ty),*) {
                portable($($arg),*)
            }

            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            pub(super) fn avx2($($arg: $ty),*) {
                portable($($arg),*)
            }
        }

        $(#[$meta])*
        $vis fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if crate::gemm::use_avx512() {
                // SAFETY: use_avx512() is true only after AVX-512F was detected at run time.
                return unsafe { $variants::avx512($($arg),*) };
            }
            #[cfg(target_arch = "x86_64")]
            if crate::gemm::use_avx2() {
                // SAFETY: use_avx2() is true only after AVX2 was detected at run time.
                return unsafe { $variants::avx2($($arg),*) };
            }
            $variants::portable($($arg),*)
        }
    };
}

vectorised! {
    mod scale_bytes_variants;
    /// `x[i] = obs[i]·scale`: the network's input from a batch of `u8` observations.
    pub(crate) fn scale_bytes(obs: &[u8], scale: f32, x: &mut [f32]) {
        for (x, &o) in x.iter_mut().zip(obs) {
            *x = o as f32 * scale;
        }
    }
}

vectorised! {
    mod add_bias_variants;
    /// `y[b, o] += bias[o]` for the rows of `y` (`bias.len()` values each), then the ReLU when
    /// `relu` (`(y + bias).max(0)`: the same bits as adding and then [`relu_forward`]).
    fn add_bias(y: &mut [f32], bias: &[f32], relu: bool) {
        let out = bias.len();
        if relu {
            for row in y.chunks_exact_mut(out) {
                for (v, b) in row.iter_mut().zip(bias) {
                    *v = (*v + b).max(0.0);
                }
            }
        } else {
            for row in y.chunks_exact_mut(out) {
                for (v, b) in row.iter_mut().zip(bias) {
                    *v += b;
                }
            }
        }
    }
}

vectorised! {
    mod bias_grad_variants;
    /// `db = Σ_b dy[b, ·]` over the rows of `dy` (`db.len()` values each), summed in row order.
    fn bias_grad(dy: &[f32], db: &mut [f32]) {
        db.fill(0.0);
        for row in dy.chunks_exact(db.len()) {
            for (d, g) in db.iter_mut().zip(row) {
                *d += g;
            }
        }
    }
}

/// Dot product with 16 independent accumulators (lets the compiler vectorise a float sum).
#[inline]
pub(crate) fn dot(a: &[f32], b: &[f32]) -> f32 {
    debug_assert_eq!(a.len(), b.len());
    let mut acc = [0.0f32; 16];
    let ca = a.chunks_exact(16);
    let cb = b.chunks_exact(16);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..16 {
            acc[i] += x[i] * y[i];
        }
    }
    let mut tail = 0.0f32;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    // Pairwise reduction of the lanes.
    for w in [8, 4, 2, 1] {
        for i in 0..w {
            acc[i] += acc[i + w];
        }
    }
    acc[0] + tail
}

/// Dense layer: `y[b, o] = bias[o] + Σ_i x[b, i]·w[o, i]`.
///
/// One row (`batch == 1`) uses plain dot-product loops, larger batches one GEMM.
pub fn linear_forward(
    batch: usize,
    inp: usize,
    out: usize,
    x: &[f32],
    w: &[f32],
    bias: &[f32],
    y: &mut [f32],
) {
    linear_forward_relu(batch, inp, out, x, w, bias, y, false);
}

/// [`linear_forward`], then [`relu_forward`] on `y` when `relu` (the bias and the ReLU in one
/// pass over `y`, with the same bits).
#[allow(clippy::too_many_arguments)]
pub(crate) fn linear_forward_relu(
    batch: usize,
    inp: usize,
    out: usize,
    x: &[f32],
    w: &[f32],
    bias: &[f32],
    y: &mut [f32],
    relu: bool,
) {
    let (x, w, bias, y) = (
        &x[..batch * inp],
        &w[..out * inp],
        &bias[..out],
        &mut y[..batch * out],
    );
    if batch == 1 {
        crate::gemm::gemv(out, inp, w, x, bias, y);
        if relu {
            relu_forward(y);
        }
        return;
    }
    sgemm(batch, inp, out, x, false, w, true, 0.0, y);
    add_bias(y, bias, relu);
}

/// Gradients of [`linear_forward`]: `dw = dyᵀ·x`, `db = Σ_b dy`, and `dx = dy·w` when `dx` is
/// given.
#[allow(clippy::too_many_arguments)]
pub fn linear_backward(
    batch: usize,
    inp: usize,
    out: usize,
    x: &[f32],
    w: &[f32],
    dy: &[f32],
    dw: &mut [f32],
    db: &mut [f32],
    dx: Option<&mut [f32]>,
) {
    let dy = &dy[..batch * out];
    sgemm(out, batch, inp, dy, true, x, false, 0.0, dw);
    bias_grad(dy, &mut db[..out]);
    if let Some(dx) = dx {
        sgemm(batch, out, inp, dy, false, w, false, 0.0, dx);
    }
}

/// Output columns a one-hot kernel keeps in registers at once (8 AVX2 vectors).
const ONE_HOT_BLOCK: usize = 64;

/// Observation entries a one-hot kernel takes through the whole batch at once: for MiniGrid,
/// 16 entries own about 110 weight rows (28 KB at 64 columns), an L1's worth.
const ONE_HOT_GROUP: usize = 16;

/// One-hot first layer as a sum of weight rows: `y[b, o] = bias[o] + Σ_e w[idx[b, e], o]`,
/// `idx` holding for each of the `entries` observation entries of a row the index of its 1 in
/// the one-hot vector, `w` laid out `[inputs × out]` (a row per one-hot input). Equal to
/// [`linear_forward`] on the one-hot vector with the transposed weight. The sums run in entry
/// order from the bias in every code path, so the result is the same bit for bit on every
/// machine.
pub fn one_hot_forward(
    batch: usize,
    entries: usize,
    out: usize,
    idx: &[u32],
    w: &[f32],
    bias: &[f32],
    y: &mut [f32],
) {
    let (idx, bias, y) = (&idx[..batch * entries], &bias[..out], &mut y[..batch * out]);
    #[cfg(target_arch = "x86_64")]
    if crate::gemm::use_avx2() {
        // SAFETY: use_avx2() is true only after AVX2 was detected at run time.
        unsafe { one_hot_forward_avx2(entries, out, idx, w, bias, y) };
        return;
    }
    one_hot_forward_loop(entries, out, idx, w, bias, y);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn one_hot_forward_avx2(
    entries: usize,
    out: usize,
    idx: &[u32],
    w: &[f32],
    bias: &[f32],
    y: &mut [f32],
) {
    one_hot_forward_loop(entries, out, idx, w, bias, y)
}

/// The traversal both one-hot kernels share: entries in groups of [`ONE_HOT_GROUP`], each
/// group over all `rows` of the batch, each row's columns in blocks of [`ONE_HOT_BLOCK`] and a
/// narrower tail, calling `block(row, the row's indices of the group, first column, width)`.
/// A group's weight rows (the rows of its entries' values) so stay in L1 while the whole batch
/// uses them, instead of each row fetching all of its weight rows from L2 or beyond; and every
/// output column sees the entries in order.
#[inline(always)]
fn one_hot_walk(
    entries: usize,
    out: usize,
    idx: &[u32],
    mut block: impl FnMut(usize, &[u32], usize, usize),
) {
    let mut e0 = 0;
    while e0 < entries {
        let e1 = (e0 + ONE_HOT_GROUP).min(entries);
        for (row, idx) in idx.chunks_exact(entries).enumerate() {
            let mut c0 = 0;
            while c0 < out {
                let width = (out - c0).min(ONE_HOT_BLOCK);
                block(row, &idx[e0..e1], c0, width);
                c0 += width;
            }
        }
        e0 = e1;
    }
}

#[inline(always)]
fn one_hot_forward_loop(
    entries: usize,
    out: usize,
    idx: &[u32],
    w: &[f32],
    bias: &[f32],
    y: &mut [f32],
) {
    for row in y.chunks_exact_mut(out) {
        row.copy_from_slice(bias);
    }
    one_hot_walk(entries, out, idx, |row, idx, c0, width| {
        let acc = &mut y[row * out + c0..row * out + c0 + width];
        if let Ok(acc) = <&mut [f32; ONE_HOT_BLOCK]>::try_from(&mut *acc) {
            // A fixed-size accumulator the compiler keeps in registers.
            let mut sum = *acc;
            for &i in idx {
                let at = i as usize * out + c0;
                let wr: &[f32; ONE_HOT_BLOCK] =
                    w[at..at + ONE_HOT_BLOCK].try_into().expect("block");
                for j in 0..ONE_HOT_BLOCK {
                    sum[j] += wr[j];
                }
            }
            *acc = sum;
        } else {
            for &i in idx {
                let at = i as usize * out + c0;
                for (v, wv) in acc.iter_mut().zip(&w[at..at + width]) {
                    *v += wv;
                }
            }
        }
    });
}

/// The rows of a one-hot weight table that a backward pass gave a gradient, in ascending
/// order, so that clearing, clipping and the optimizer visit those rows only
/// ([`one_hot_backward`], [`crate::LazyRows`]). Holds room for every row: marking never
/// allocates.
#[derive(Debug, Clone, Default)]
pub struct TouchedRows {
    flags: Vec<bool>,
    rows: Vec<u32>,
}

impl TouchedRows {
    /// None of a table of `rows` rows touched.
    pub fn new(rows: usize) -> Self {
        TouchedRows {
            flags: vec![false; rows],
            rows: Vec::with_capacity(rows),
        }
    }

    /// Rows in the table.
    pub fn table_rows(&self) -> usize {
        self.flags.len()
    }

    /// The touched rows, ascending, each once.
    pub fn rows(&self) -> &[u32] {
        &self.rows
    }

    /// Zeroes the touched rows of `dw` (rows of `out`) and forgets them.
    fn clear(&mut self, dw: &mut [f32], out: usize) {
        for &r in &self.rows {
            let r = r as usize;
            dw[r * out..(r + 1) * out].fill(0.0);
            self.flags[r] = false;
        }
        self.rows.clear();
    }

    /// Marks the rows `idx` names.
    fn mark(&mut self, idx: &[u32]) {
        for &i in idx {
            let flag = &mut self.flags[i as usize];
            if !*flag {
                *flag = true;
                self.rows.push(i);
            }
        }
        self.rows.sort_unstable();
    }
}

/// Gradients of [`one_hot_forward`]: `dw[i, o] = Σ_{(b, e): idx[b, e] = i} dy[b, o]` (every
/// other row of `dw` zero) and `db = Σ_b dy`, summed in row order. There is no input gradient.
///
/// `touched` holds the rows of `dw` that may be non-zero: on entry, those of the last call
/// (every other row must be zero), which are cleared; on return, the rows this batch used.
/// So only used rows are ever written, and an optimizer may skip the others.
#[allow(clippy::too_many_arguments)]
pub fn one_hot_backward(
    batch: usize,
    entries: usize,
    out: usize,
    idx: &[u32],
    dy: &[f32],
    dw: &mut [f32],
    db: &mut [f32],
    touched: &mut TouchedRows,
) {
    let (idx, dy, db) = (&idx[..batch * entries], &dy[..batch * out], &mut db[..out]);
    touched.clear(dw, out);
    touched.mark(idx);
    #[cfg(target_arch = "x86_64")]
    if crate::gemm::use_avx2() {
        // SAFETY: use_avx2() is true only after AVX2 was detected at run time.
        unsafe { one_hot_backward_avx2(entries, out, idx, dy, dw, db) };
        return;
    }
    one_hot_backward_loop(entries, out, idx, dy, dw, db);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn one_hot_backward_avx2(
    entries: usize,
    out: usize,
    idx: &[u32],
    dy: &[f32],
    dw: &mut [f32],
    db: &mut [f32],
) {
    one_hot_backward_loop(entries, out, idx, dy, dw, db)
}

#[inline(always)]
fn one_hot_backward_loop(
    entries: usize,
    out: usize,
    idx: &[u32],
    dy: &[f32],
    dw: &mut [f32],
    db: &mut [f32],
) {
    db.fill(0.0);
    for row in dy.chunks_exact(out) {
        for (d, g) in db.iter_mut().zip(row) {
            *d += g;
        }
    }
    // Each gradient row (one value of one entry) sums the batch's rows in order.
    one_hot_walk(entries, out, idx, |row, idx, c0, width| {
        let g = &dy[row * out + c0..row * out + c0 + width];
        if let Ok(g) = <[f32; ONE_HOT_BLOCK]>::try_from(g) {
            // The row's gradient block stays in registers across the group.
            for &i in idx {
                let at = i as usize * out + c0;
                let d: &mut [f32; ONE_HOT_BLOCK] =
                    (&mut dw[at..at + ONE_HOT_BLOCK]).try_into().expect("block");
                for j in 0..ONE_HOT_BLOCK {
                    d[j] += g[j];
                }
            }
        } else {
            for &i in idx {
                let at = i as usize * out + c0;
                for (d, gv) in dw[at..at + width].iter_mut().zip(g) {
                    *d += gv;
                }
            }
        }
    });
}

vectorised! {
    mod relu_forward_variants;
    /// ReLU in place.
    pub fn relu_forward(y: &mut [f32]) {
        for v in y {
            *v = v.max(0.0);
        }
    }
}

vectorised! {
    mod relu_backward_variants;
    /// ReLU backward in place: `dy[i] = 0` where the ReLU *output* `y[i]` is not positive.
    pub fn relu_backward(y: &[f32], dy: &mut [f32]) {
        // Written as a select, not a conditional store, so that it compiles to a vector
        // compare and mask (the branchy form was 8% of a DoorKey run's profile). Same result:
        // `y` is a ReLU output, never NaN, so `v > 0` is exactly `!(v <= 0)`.
        for (g, &v) in dy.iter_mut().zip(y) {
            *g = if v > 0.0 { *g } else { 0.0 };
        }
    }
}

/// Shape of a stride-1, unpadded, square-kernel 2-D convolution on NHWC images.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConvShape {
    /// Input height.
    pub h: usize,
    /// Input width.
    pub w: usize,
    /// Input channels.
    pub cin: usize,
    /// Output channels.
    pub cout: usize,
    /// Kernel size.
    pub k: usize,
}

impl ConvShape {
    /// Output height.
    pub fn ho(&self) -> usize {
        self.h + 1 - self.k
    }
    /// Output width.
    pub fn wo(&self) -> usize {
        self.w + 1 - self.k
    }
    /// Columns of the im2col matrix (`cin·k·k`, PyTorch's weight order).
    pub fn kdim(&self) -> usize {
        self.cin * self.k * self.k
    }
    /// Length of the im2col scratch buffer for `batch` images.
    pub fn cols_len(&self, batch: usize) -> usize {
        batch * self.ho() * self.wo() * self.kdim()
    }
    /// Values in one input image.
    pub fn in_len(&self) -> usize {
        self.h * self.w * self.cin
    }
    /// Values in one output image.
    pub fn out_len(&self) -> usize {
        self.ho() * self.wo() * self.cout
    }
}

impl ConvShape {
    /// The im2col gather table of one image: entry `r·kdim + (ci·k + dy)·k + dx` is the input
    /// offset `((oy + dy)·w + ox + dx)·cin + ci` of output pixel `r = oy·wo + ox`. Built once
    /// per layer and passed to [`conv2d_forward`] / [`conv2d_backward`].
    pub fn gather_table(&self) -> Vec<u32> {
        let (k, kd) = (self.k, self.kdim());
        let mut t = vec![0u32; self.ho() * self.wo() * kd];
        for oy in 0..self.ho() {
            for ox in 0..self.wo() {
                let row = &mut t[(oy * self.wo() + ox) * kd..][..kd];
                for ci in 0..self.cin {
                    for dy in 0..k {
                        for dx in 0..k {
                            row[(ci * k + dy) * k + dx] =
                                (((oy + dy) * self.w + ox + dx) * self.cin + ci) as u32;
                        }
                    }
                }
            }
        }
        t
    }
}

/// im2col through the gather table: row `(b, y, x)`, column `(ci, dy, dx)`.
fn im2col(s: &ConvShape, table: &[u32], batch: usize, x: &[f32], cols: &mut [f32]) {
    let per = s.ho() * s.wo() * s.kdim();
    let table = &table[..per];
    for b in 0..batch {
        let img = &x[b * s.in_len()..(b + 1) * s.in_len()];
        for (c, &i) in cols[b * per..(b + 1) * per].iter_mut().zip(table) {
            *c = img[i as usize];
        }
    }
}

/// 2-D convolution (cross-correlation, as PyTorch), NHWC in and out. `table` is
/// [`ConvShape::gather_table`]; `cols` is scratch of [`ConvShape::cols_len`] values that
/// [`conv2d_backward`] needs unchanged.
#[allow(clippy::too_many_arguments)]
pub fn conv2d_forward(
    s: &ConvShape,
    table: &[u32],
    batch: usize,
    x: &[f32],
    w: &[f32],
    bias: &[f32],
    cols: &mut [f32],
    y: &mut [f32],
) {
    assert_eq!(table.len(), s.ho() * s.wo() * s.kdim(), "gather table");
    im2col(s, table, batch, x, cols);
    let m = batch * s.ho() * s.wo();
    let y = &mut y[..m * s.cout];
    for row in y.chunks_exact_mut(s.cout) {
        row.copy_from_slice(&bias[..s.cout]);
    }
    sgemm(m, s.kdim(), s.cout, cols, false, w, true, 1.0, y);
}

/// Gradients of [`conv2d_forward`] given the same `cols`. When `dx` is given, `dcols` (scratch
/// of [`ConvShape::cols_len`]) receives `dy·w` and `dx` the scattered input gradient.
#[allow(clippy::too_many_arguments)]
pub fn conv2d_backward(
    s: &ConvShape,
    table: &[u32],
    batch: usize,
    cols: &[f32],
    w: &[f32],
    dy: &[f32],
    dw: &mut [f32],
    db: &mut [f32],
    dx: Option<(&mut [f32], &mut [f32])>,
) {
    let m = batch * s.ho() * s.wo();
    let kd = s.kdim();
    let dy = &dy[..m * s.cout];
    sgemm(s.cout, m, kd, dy, true, cols, false, 0.0, dw);
    let db = &mut db[..s.cout];
    db.fill(0.0);
    for row in dy.chunks_exact(s.cout) {
        for (d, g) in db.iter_mut().zip(row) {
            *d += g;
        }
    }
    if let Some((dcols, dx)) = dx {
        sgemm(m, s.cout, kd, dy, false, w, false, 0.0, dcols);
        let dx = &mut dx[..batch * s.in_len()];
        dx.fill(0.0);
        let per = s.ho() * s.wo() * kd;
        let table = &table[..per];
        for b in 0..batch {
            let img = &mut dx[b * s.in_len()..(b + 1) * s.in_len()];
            for (&g, &i) in dcols[b * per..(b + 1) * per].iter().zip(table) {
                img[i as usize] += g;
            }
        }
    }
}

/// 2×2 max-pool with stride 2 (PyTorch `MaxPool2d(2)`: odd trailing rows/columns dropped) on
/// NHWC `[batch × h × w × c]`. `argmax[i]` receives the input index (within the batch) of each
/// output's maximum; ties keep the first in (dy, dx) scan order, as PyTorch.
pub fn maxpool2_forward(
    batch: usize,
    h: usize,
    w: usize,
    c: usize,
    x: &[f32],
    y: &mut [f32],
    argmax: &mut [u32],
) {
    let (ho, wo) = (h / 2, w / 2);
    for b in 0..batch {
        for oy in 0..ho {
            for ox in 0..wo {
                let o = ((b * ho + oy) * wo + ox) * c;
                let i00 = ((b * h + 2 * oy) * w + 2 * ox) * c;
                let starts = [i00, i00 + c, i00 + w * c, i00 + w * c + c];
                let (yo, ao) = (&mut y[o..o + c], &mut argmax[o..o + c]);
                yo.copy_from_slice(&x[i00..i00 + c]);
                for (a, ch) in ao.iter_mut().zip(i00 as u32..) {
                    *a = ch;
                }
                // Scan order (0,0), (0,1), (1,0), (1,1); a later value wins only if greater
                // (or NaN), as PyTorch.
                for &st in &starts[1..] {
                    let src = &x[st..st + c];
                    for ((best, a), (&v, ch)) in yo
                        .iter_mut()
                        .zip(ao.iter_mut())
                        .zip(src.iter().zip(st as u32..))
                    {
                        if v > *best || v.is_nan() {
                            *best = v;
                            *a = ch;
                        }
                    }
                }
            }
        }
    }
}

/// Backward of [`maxpool2_forward`]: `dx` (`[batch × h × w × c]`, overwritten) gets each `dy`
/// at its `argmax`.
pub fn maxpool2_backward(dy: &[f32], argmax: &[u32], dx: &mut [f32]) {
    dx.fill(0.0);
    for (g, &i) in dy.iter().zip(argmax) {
        dx[i as usize] += g;
    }
}

/// Dueling combination: `h` is `[batch × (1 + n)]` (column 0 the value `V`, columns 1.. the
/// advantages `A`), `q[b, a] = V[b] + A[b, a] − mean_a A[b, ·]`.
pub fn dueling_forward(batch: usize, n: usize, h: &[f32], q: &mut [f32]) {
    for b in 0..batch {
        let row = &h[b * (n + 1)..(b + 1) * (n + 1)];
        let mean = row[1..].iter().sum::<f32>() / n as f32;
        for a in 0..n {
            q[b * n + a] = (row[0] + row[1 + a]) - mean;
        }
    }
}

/// Backward of [`dueling_forward`]: `dh[b, 0] = Σ_a dq[b, a]`,
/// `dh[b, 1 + a] = dq[b, a] − mean_a dq[b, ·]`.
pub fn dueling_backward(batch: usize, n: usize, dq: &[f32], dh: &mut [f32]) {
    for b in 0..batch {
        let g = &dq[b * n..(b + 1) * n];
        let sum: f32 = g.iter().sum();
        let mean = sum / n as f32;
        let out = &mut dh[b * (n + 1)..(b + 1) * (n + 1)];
        out[0] = sum;
        for a in 0..n {
            out[1 + a] = g[a] - mean;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values of every kind an element-wise loop may meet.
    fn values(n: usize, seed: u32) -> Vec<f32> {
        let special = [
            0.0,
            -0.0,
            1e-40,
            -1e-40,
            f32::INFINITY,
            -f32::INFINITY,
            1.0,
            -1.0,
        ];
        let mut s = seed;
        (0..n)
            .map(|i| {
                s = s.wrapping_mul(1664525).wrapping_add(1013904223);
                if i % 7 == 0 {
                    special[(s >> 8) as usize % special.len()]
                } else {
                    ((s >> 8) as f32 / (1u32 << 24) as f32 - 0.5) * 10f32.powi((s % 9) as i32 - 4)
                }
            })
            .collect()
    }

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// Every vectorised loop gives the portable loop's bits in each variant the CPU runs, on
    /// widths with and without a vector remainder.
    #[test]
    fn vectorised_loops_give_the_portable_bits() {
        type Variant = (&'static str, bool);
        #[cfg(target_arch = "x86_64")]
        let variants: [Variant; 2] = [
            ("avx2", std::arch::is_x86_feature_detected!("avx2")),
            ("avx512", std::arch::is_x86_feature_detected!("avx512f")),
        ];
        #[cfg(not(target_arch = "x86_64"))]
        let variants: [Variant; 0] = [];
        for (isa, _) in variants.into_iter().filter(|v| v.1) {
            for (rows, cols) in [(1, 1), (3, 5), (32, 64), (32, 7), (2, 147), (5, 33)] {
                let n = rows * cols;
                let (a, b) = (values(n, 1), values(cols, 2));
                let bytes: Vec<u8> = (0..n).map(|i| (i * 37 % 256) as u8).collect();
                // Runs a variant of a loop that writes `out` (starting from `a`).
                let check = |what: &str, run: &dyn Fn(&str, &mut [f32])| {
                    let (mut fast, mut portable) = (a.clone(), a.clone());
                    run(isa, &mut fast);
                    run("portable", &mut portable);
                    assert_eq!(bits(&fast), bits(&portable), "{what} {isa} {rows}x{cols}");
                };
                macro_rules! call {
                    ($module:ident, $variant:expr, $($arg:expr),*) => {
                        match $variant {
                            "portable" => $module::portable($($arg),*),
                            // SAFETY: this variant's features were detected above.
                            #[cfg(target_arch = "x86_64")]
                            "avx2" => unsafe { $module::avx2($($arg),*) },
                            // SAFETY: as above.
                            #[cfg(target_arch = "x86_64")]
                            _ => unsafe { $module::avx512($($arg),*) },
                            #[cfg(not(target_arch = "x86_64"))]
                            _ => unreachable!(),
                        }
                    };
                }
                check("scale_bytes", &|v, out| {
                    call!(scale_bytes_variants, v, &bytes, 0.1, out)
                });
                for relu in [false, true] {
                    check("add_bias", &|v, out| {
                        call!(add_bias_variants, v, out, &b, relu)
                    });
                }
                check("bias_grad", &|v, out| {
                    call!(bias_grad_variants, v, &a, &mut out[..cols])
                });
                check("relu_forward", &|v, out| {
                    call!(relu_forward_variants, v, out)
                });
                let y: Vec<f32> = b.iter().cycle().take(n).map(|x| x.max(0.0)).collect();
                check("relu_backward", &|v, out| {
                    call!(relu_backward_variants, v, &y, out)
                });
            }
        }
    }

    /// The bias and the ReLU in one pass give the bits of the two passes.
    #[test]
    fn the_fused_bias_and_relu_equal_the_two_passes() {
        let (rows, cols) = (9, 21);
        let (y0, b) = (values(rows * cols, 3), values(cols, 4));
        let mut fused = y0.clone();
        add_bias(&mut fused, &b, true);
        let mut apart = y0;
        add_bias(&mut apart, &b, false);
        relu_forward(&mut apart);
        assert_eq!(bits(&fused), bits(&apart));
    }
}
