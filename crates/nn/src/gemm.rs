//! A small single-threaded SGEMM that allocates nothing in steady state.
//!
//! `matrixmultiply` 0.3 and `gemm` 0.19 both allocate a packing buffer on every call (seen with
//! a counting global allocator: 14 allocations per DQN iteration with matrixmultiply, one per
//! call with gemm), which breaks the crate's "a train step allocates nothing" rule. This
//! kernel's scratch lives in two thread-local vectors that grow to the largest size seen and
//! are then reused: `PACK`, a transposed copy of the operand packed row-major (of `B` when `B`
//! is given transposed; of `A` in the `Cᵀ = B·Aᵀ` case below), and `OUT`, the product `Cᵀ`
//! of that case before it is transposed into `C`. Plain `A·B` and `Aᵀ·B` use no scratch.
//!
//! Method: `C[i, j0..j0+16] = Σ_p A(i, p)·B[p, j0..j0+16]` for `MR` rows at a time, with the
//! `MR × 16` block of `C` held in registers; `A` is read as broadcast scalars through strides,
//! `B` row-major (packed by a transpose when given transposed; for `A·Bᵀ` with fewer rows than
//! columns, the forward pass of a dense layer, `Cᵀ = B·Aᵀ` is computed instead so that the
//! smaller operand is packed). Three variants — AVX-512F and AVX2+FMA intrinsics, and portable
//! code — are chosen once at run time by CPU detection. Within one machine results are
//! deterministic; the FMA variants round differently from the portable one.

#![allow(clippy::needless_range_loop)] // kernels index rows and lanes explicitly

use std::cell::RefCell;
use std::sync::OnceLock;

const NR: usize = 16;

thread_local! {
    static PACK: RefCell<Vec<f32>> = const { RefCell::new(Vec::new()) };
    static OUT: RefCell<Vec<f32>> = const { RefCell::new(Vec::new()) };
}

/// Row-major `[rows × cols]` transpose of `src` into `dst` (`[cols × rows]`).
fn transpose(rows: usize, cols: usize, src: &[f32], dst: &mut [f32]) {
    let (src, dst) = (&src[..rows * cols], &mut dst[..rows * cols]);
    // Also with AVX-512 (whose CPUs all have AVX2; checked anyway): see transpose_avx2.
    #[cfg(target_arch = "x86_64")]
    if isa() != Isa::Base && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 was detected; the slices were cut to rows·cols, which is what
        // transpose_avx2 reads and writes.
        unsafe { transpose_avx2(rows, cols, src, dst) };
        return;
    }
    for (r, srow) in src.chunks_exact(cols).enumerate() {
        for (c, &v) in srow.iter().enumerate() {
            dst[c * rows + r] = v;
        }
    }
}

/// Blocks of 8×8 transposed in registers (unpack, shuffle, lane permute: 24 shuffles per 64
/// values); the columns and rows past the last full block are copied one value at a time.
/// AVX2's gathers, used before, are microcoded on AMD's cores: measured on a 2-core AMD EPYC,
/// `srdqn train` on DoorKey-16x16 ran faster with these blocks (see docs/results.md). Machines
/// with AVX-512 use these blocks too: the 16-lane AVX-512 gathers used there before took a
/// fifth of a DoorKey run's profile on a 2-core Intel Xeon (Ice Lake), these a sixteenth.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn transpose_avx2(rows: usize, cols: usize, src: &[f32], dst: &mut [f32]) {
    use std::arch::x86_64::*;
    assert!(src.len() >= rows * cols && dst.len() >= rows * cols);
    let (full_r, full_c) = (rows / 8 * 8, cols / 8 * 8);
    let (sp, dp) = (src.as_ptr(), dst.as_mut_ptr());
    for r0 in (0..full_r).step_by(8) {
        for c0 in (0..full_c).step_by(8) {
            // SAFETY: the loads read src[(r0 + i)·cols + c0 .. + 8] for i < 8, rows below
            // full_r ≤ rows and columns below full_c ≤ cols, inside src; the stores write
            // dst[(c0 + i)·rows + r0 .. + 8], columns below cols and r0 + 8 ≤ rows, inside dst.
            unsafe {
                let r: [__m256; 8] =
                    std::array::from_fn(|i| _mm256_loadu_ps(sp.add((r0 + i) * cols + c0)));
                // Pairs of rows interleaved: t[2j] = (a0 b0 a1 b1 | a4 b4 a5 b5), t[2j+1] the
                // upper halves, for rows a = 2j, b = 2j + 1.
                let t: [__m256; 8] = std::array::from_fn(|i| {
                    let (a, b) = (r[i / 2 * 2], r[i / 2 * 2 + 1]);
                    if i % 2 == 0 {
                        _mm256_unpacklo_ps(a, b)
                    } else {
                        _mm256_unpackhi_ps(a, b)
                    }
                });
                // Four rows per 128-bit lane: u[q] holds column q (lane 0) and q + 4 (lane 1)
                // of rows 0..4, u[q + 4] the same of rows 4..8.
                let u: [__m256; 8] = std::array::from_fn(|i| {
                    let g = i / 4 * 4; // rows 0..4 come from t[0..4], rows 4..8 from t[4..8]
                    let (x, y) = match i % 4 {
                        0 | 1 => (t[g], t[g + 2]),
                        _ => (t[g + 1], t[g + 3]),
                    };
                    if i % 2 == 0 {
                        _mm256_shuffle_ps::<0x44>(x, y)
                    } else {
                        _mm256_shuffle_ps::<0xEE>(x, y)
                    }
                });
                for q in 0..4 {
                    let lo = _mm256_permute2f128_ps::<0x20>(u[q], u[q + 4]);
                    let hi = _mm256_permute2f128_ps::<0x31>(u[q], u[q + 4]);
                    _mm256_storeu_ps(dp.add((c0 + q) * rows + r0), lo);
                    _mm256_storeu_ps(dp.add((c0 + q + 4) * rows + r0), hi);
                }
            }
        }
        for c in full_c..cols {
            for r in r0..r0 + 8 {
                dst[c * rows + r] = src[r * cols + c];
            }
        }
    }
    for r in full_r..rows {
        for c in 0..cols {
            dst[c * rows + r] = src[r * cols + c];
        }
    }
}

fn grown(v: &mut Vec<f32>, len: usize) -> &mut [f32] {
    if v.len() < len {
        v.resize(len, 0.0);
    }
    &mut v[..len]
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Isa {
    Avx512,
    Avx2Fma,
    Base,
}

/// The kernel variant, detected once per process. The environment variable
/// `SRDQN_NN_KERNEL` (`avx512`, `avx2` or `baseline`) may select a *supported* lower variant, to
/// test those paths on a machine that has more (an unsupported or unknown value is ignored).
fn isa() -> Isa {
    static ISA: OnceLock<Isa> = OnceLock::new();
    *ISA.get_or_init(|| {
        let forced = match std::env::var("SRDQN_NN_KERNEL").as_deref() {
            Ok("avx512") => Some(Isa::Avx512),
            Ok("avx2") => Some(Isa::Avx2Fma),
            Ok("baseline") => Some(Isa::Base),
            _ => None,
        };
        if let Some(isa) = forced.filter(|&i| supported(i)) {
            return isa;
        }
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Isa::Avx2Fma;
            }
        }
        Isa::Base
    })
}

/// True when the AVX-512F kernels are in use (detected once per process).
pub(crate) fn use_avx512() -> bool {
    isa() == Isa::Avx512
}

/// Whether the AVX2 kernels are in use (AVX2 and FMA detected, no AVX-512).
pub(crate) fn use_avx2() -> bool {
    isa() == Isa::Avx2Fma
}

/// Name of the GEMM in use: "avx512f", "avx2+fma" or "baseline" for the built-in kernel,
/// "matrixmultiply" with that feature.
pub fn kernel_name() -> &'static str {
    if cfg!(feature = "matrixmultiply") {
        return "matrixmultiply";
    }
    match isa() {
        Isa::Avx512 => "avx512f",
        Isa::Avx2Fma => "avx2+fma",
        Isa::Base => "baseline",
    }
}

/// Operand views: `A(i, p) = a[i·rsa + p·csa]`; `B` row-major `[k × n]`.
struct Args<'a> {
    m: usize,
    k: usize,
    n: usize,
    a: &'a [f32],
    rsa: usize,
    csa: usize,
    b: &'a [f32],
    beta: f32,
}

#[inline(always)]
fn fmadd<const FMA: bool>(a: f32, b: f32, c: f32) -> f32 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

#[inline(always)]
fn block<const MR: usize, const FMA: bool>(g: &Args, i0: usize, rows: usize, c: &mut [f32]) {
    let (k, n) = (g.k, g.n);
    // Row offsets into A; rows past `rows` repeat the first one and are not stored.
    let mut ro = [0usize; MR];
    for (r, o) in ro.iter_mut().enumerate() {
        *o = if r < rows {
            (i0 + r) * g.rsa
        } else {
            i0 * g.rsa
        };
    }
    let mut j0 = 0;
    while j0 < n {
        let w = NR.min(n - j0);
        let mut acc = [[0.0f32; NR]; MR];
        if w == NR {
            for p in 0..k {
                let brow: &[f32; NR] = g.b[p * n + j0..p * n + j0 + NR].try_into().unwrap();
                let pc = p * g.csa;
                for r in 0..MR {
                    let s = g.a[ro[r] + pc];
                    for l in 0..NR {
                        acc[r][l] = fmadd::<FMA>(s, brow[l], acc[r][l]);
                    }
                }
            }
        } else {
            for p in 0..k {
                let brow = &g.b[p * n + j0..p * n + j0 + w];
                let pc = p * g.csa;
                for r in 0..MR {
                    let s = g.a[ro[r] + pc];
                    for l in 0..w {
                        acc[r][l] = fmadd::<FMA>(s, brow[l], acc[r][l]);
                    }
                }
            }
        }
        for r in 0..rows {
            let crow = &mut c[(i0 + r) * n + j0..(i0 + r) * n + j0 + w];
            if g.beta == 0.0 {
                crow.copy_from_slice(&acc[r][..w]);
            } else {
                for (cv, &av) in crow.iter_mut().zip(&acc[r][..w]) {
                    *cv = g.beta * *cv + av;
                }
            }
        }
        j0 += NR;
    }
}

#[inline(always)]
fn run<const MR: usize, const FMA: bool>(g: &Args, c: &mut [f32]) {
    let mut i0 = 0;
    while i0 + MR <= g.m {
        block::<MR, FMA>(g, i0, MR, c);
        i0 += MR;
    }
    if i0 < g.m {
        block::<MR, FMA>(g, i0, g.m - i0, c);
    }
}

/// Checks the bounds every kernel relies on: all `A(i, p)` for `i < m`, `p < k`, and all of
/// `B[k × n]` and `C[m × n]`, lie in their slices.
fn check_bounds(g: &Args, c: &[f32]) {
    assert!(g.m > 0 && g.k > 0 && g.n > 0);
    assert!((g.m - 1) * g.rsa + (g.k - 1) * g.csa < g.a.len());
    assert!(g.k * g.n <= g.b.len() && g.m * g.n <= c.len());
}

/// `MR` rows × `NV` 16-lane vectors of `C` starting at column `j0`; `w ≤ 16·NV` columns are
/// real (the rest masked).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn tile_avx512<const MR: usize, const NV: usize>(
    g: &Args,
    ro: &[usize; MR],
    i0: usize,
    rows: usize,
    j0: usize,
    w: usize,
    c: &mut [f32],
) {
    use std::arch::x86_64::*;
    let (k, n) = (g.k, g.n);
    let (ap, bp, cp) = (g.a.as_ptr(), g.b.as_ptr(), c.as_mut_ptr());
    let mut mask = [0 as __mmask16; NV];
    for (v, m) in mask.iter_mut().enumerate() {
        let lanes = w.saturating_sub(16 * v).min(16);
        *m = if lanes == 16 { !0 } else { (1u16 << lanes) - 1 };
    }
    let mut acc = [[_mm512_setzero_ps(); NV]; MR];
    for p in 0..k {
        let mut bv = [_mm512_setzero_ps(); NV];
        for v in 0..NV {
            // SAFETY: check_bounds (called by dispatch_isa) guarantees p·n + j0 + w ≤ k·n ≤
            // b.len(); only the first `w` lanes are read (masked), and `wrapping_add` keeps
            // the address of a fully masked vector past the end from being UB.
            bv[v] = unsafe { _mm512_maskz_loadu_ps(mask[v], bp.wrapping_add(p * n + j0 + 16 * v)) };
        }
        let pc = p * g.csa;
        for r in 0..MR {
            // SAFETY: ro[r] + p·csa ≤ (m−1)·rsa + (k−1)·csa < a.len() (check_bounds; rows
            // past `rows` reread row i0, also in bounds).
            let s = _mm512_set1_ps(unsafe { *ap.add(ro[r] + pc) });
            for v in 0..NV {
                acc[r][v] = _mm512_fmadd_ps(s, bv[v], acc[r][v]);
            }
        }
    }
    for r in 0..rows {
        for v in 0..NV {
            // SAFETY: (i0 + r)·n + j0 + w ≤ m·n ≤ c.len() (check_bounds); masked to the real
            // lanes; `wrapping_add` as above.
            unsafe {
                let dst = cp.wrapping_add((i0 + r) * n + j0 + 16 * v);
                let val = if g.beta == 0.0 {
                    acc[r][v]
                } else {
                    let old = _mm512_maskz_loadu_ps(mask[v], dst);
                    _mm512_fmadd_ps(_mm512_set1_ps(g.beta), old, acc[r][v])
                };
                _mm512_mask_storeu_ps(dst, mask[v], val);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn block_avx512<const MR: usize>(g: &Args, i0: usize, rows: usize, c: &mut [f32]) {
    let mut ro = [0usize; MR];
    for (r, o) in ro.iter_mut().enumerate() {
        *o = if r < rows {
            (i0 + r) * g.rsa
        } else {
            i0 * g.rsa
        };
    }
    let n = g.n;
    let mut j0 = 0;
    while j0 < n {
        let w = n - j0;
        if w > 16 {
            tile_avx512::<MR, 2>(g, &ro, i0, rows, j0, w.min(32), c);
            j0 += 32;
        } else {
            tile_avx512::<MR, 1>(g, &ro, i0, rows, j0, w, c);
            j0 += 16;
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn run_avx512(g: &Args, c: &mut [f32]) {
    const MR: usize = 8;
    let mut i0 = 0;
    while i0 < g.m {
        let rows = MR.min(g.m - i0);
        block_avx512::<MR>(g, i0, rows, c);
        i0 += MR;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn block_avx2<const MR: usize>(g: &Args, i0: usize, rows: usize, c: &mut [f32]) {
    use std::arch::x86_64::*;
    let (k, n) = (g.k, g.n);
    let mut ro = [0usize; MR];
    for (r, o) in ro.iter_mut().enumerate() {
        *o = if r < rows {
            (i0 + r) * g.rsa
        } else {
            i0 * g.rsa
        };
    }
    let (ap, bp, cp) = (g.a.as_ptr(), g.b.as_ptr(), c.as_mut_ptr());
    let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    let mut j0 = 0;
    while j0 < n {
        let w = NR.min(n - j0);
        let m0 = _mm256_cmpgt_epi32(_mm256_set1_epi32(w.min(8) as i32), lane);
        let m1 = _mm256_cmpgt_epi32(_mm256_set1_epi32(w.saturating_sub(8) as i32), lane);
        let mut acc = [[_mm256_setzero_ps(); 2]; MR];
        // Full tiles load `B` plainly: the masks would take two of the 16 registers, and the
        // 6-row block needs 15 (measured: the masked loop spilled).
        if w == NR {
            for p in 0..k {
                // SAFETY: j0 + 16 ≤ n, so the 16 floats at p·n + j0 lie in b (check_bounds).
                let (b0, b1) = unsafe {
                    let q = bp.add(p * n + j0);
                    (_mm256_loadu_ps(q), _mm256_loadu_ps(q.add(8)))
                };
                let pc = p * g.csa;
                for r in 0..MR {
                    // SAFETY: as below.
                    let s = _mm256_set1_ps(unsafe { *ap.add(ro[r] + pc) });
                    acc[r][0] = _mm256_fmadd_ps(s, b0, acc[r][0]);
                    acc[r][1] = _mm256_fmadd_ps(s, b1, acc[r][1]);
                }
            }
        } else {
            for p in 0..k {
                // SAFETY: as in block_avx512; masked lanes are not accessed.
                // `wrapping_add`: the second half may start past the end when w ≤ 8 (then
                // fully masked, so nothing is read).
                let (b0, b1) = unsafe {
                    let q = bp.add(p * n + j0);
                    (
                        _mm256_maskload_ps(q, m0),
                        _mm256_maskload_ps(q.wrapping_add(8), m1),
                    )
                };
                let pc = p * g.csa;
                for r in 0..MR {
                    // SAFETY: ro[r] + p·csa ≤ (m−1)·rsa + (k−1)·csa < a.len() (check_bounds;
                    // rows past `rows` reread row i0, also in bounds).
                    let s = _mm256_set1_ps(unsafe { *ap.add(ro[r] + pc) });
                    acc[r][0] = _mm256_fmadd_ps(s, b0, acc[r][0]);
                    acc[r][1] = _mm256_fmadd_ps(s, b1, acc[r][1]);
                }
            }
        }
        // A half of the tile with all 8 lanes in `C` is stored plainly: a masked store is
        // microcoded on AMD's cores (measured: a fifth of this kernel's time). A half with no
        // lane in `C` is skipped.
        for r in 0..rows {
            for (h, mh) in [(0usize, m0), (1, m1)] {
                let lanes = w.saturating_sub(8 * h).min(8);
                if lanes == 0 {
                    continue;
                }
                // SAFETY: (i0 + r)·n + j0 + 8h + lanes ≤ m·n ≤ c.len(); a plain access
                // (lanes == 8) touches exactly those 8 floats, a masked one only `lanes`.
                unsafe {
                    let d = cp.add((i0 + r) * n + j0 + 8 * h);
                    let old = |d| {
                        if lanes == 8 {
                            _mm256_loadu_ps(d)
                        } else {
                            _mm256_maskload_ps(d, mh)
                        }
                    };
                    let v = if g.beta == 0.0 {
                        acc[r][h]
                    } else {
                        _mm256_fmadd_ps(_mm256_set1_ps(g.beta), old(d), acc[r][h])
                    };
                    if lanes == 8 {
                        _mm256_storeu_ps(d, v);
                    } else {
                        _mm256_maskstore_ps(d, mh, v);
                    }
                }
            }
        }
        j0 += NR;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2(g: &Args, c: &mut [f32]) {
    // Six rows × two vectors: 12 accumulators, 2 loads of `B` and 6 broadcasts of `A` per
    // step of `p` fill 15 of the 16 ymm registers, and 12 independent FMA chains cover the
    // FMA latency twice over (4 rows, 8 chains, did not). The remainder, up to 5 rows, goes
    // to a 4-row or 6-row block so that no more than one row is computed for nothing.
    // Each element of `C` sums over `p` in the same order whatever the block, so the bits do
    // not depend on it.
    let mut i0 = 0;
    while i0 + 6 <= g.m {
        block_avx2::<6>(g, i0, 6, c);
        i0 += 6;
    }
    match g.m - i0 {
        0 => {}
        rows @ 1..=4 => block_avx2::<4>(g, i0, rows, c),
        rows => block_avx2::<6>(g, i0, rows, c),
    }
}

fn dispatch(g: &Args, c: &mut [f32]) {
    dispatch_isa(isa(), g, c)
}

fn supported(isa: Isa) -> bool {
    match isa {
        Isa::Base => true,
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2Fma => {
            std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
        }
        #[cfg(not(target_arch = "x86_64"))]
        _ => false,
    }
}

fn dispatch_isa(isa: Isa, g: &Args, c: &mut [f32]) {
    check_bounds(g, c);
    assert!(supported(isa), "{isa:?} is not supported by this CPU");
    match isa {
        // SAFETY: the assert above confirmed with `is_x86_feature_detected!` that the CPU
        // supports the features the function is compiled with; check_bounds above established
        // the bounds it relies on.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { run_avx512(g, c) },
        // SAFETY: as above, AVX2 and FMA were detected at run time.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2Fma => unsafe { run_avx2(g, c) },
        _ => run::<4, false>(g, c),
    }
}

/// `y[o] = bias[o] + Σ_i w[o, i]·x[i]` for `w` row-major `[out × inp]` (the one-row fast
/// path used for acting: no packing, four dot products at a time).
pub(crate) fn gemv(out: usize, inp: usize, w: &[f32], x: &[f32], bias: &[f32], y: &mut [f32]) {
    let (w, x, bias, y) = (&w[..out * inp], &x[..inp], &bias[..out], &mut y[..out]);
    #[cfg(target_arch = "x86_64")]
    if !cfg!(feature = "matrixmultiply") && isa() == Isa::Avx512 {
        // SAFETY: isa() detected AVX-512F; the slices were cut to the lengths gemv_avx512
        // reads and writes.
        unsafe { gemv_avx512(out, inp, w, x, bias, y) };
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if !cfg!(feature = "matrixmultiply") && isa() == Isa::Avx2Fma {
        // SAFETY: isa() detected AVX2; the slices were cut to the lengths gemv_avx2 reads
        // and writes.
        unsafe { gemv_avx2(out, inp, w, x, bias, y) };
        return;
    }
    gemv_portable(inp, w, x, bias, y);
}

fn gemv_portable(inp: usize, w: &[f32], x: &[f32], bias: &[f32], y: &mut [f32]) {
    for (o, yo) in y.iter_mut().enumerate() {
        *yo = bias[o] + crate::layers::dot(&w[o * inp..(o + 1) * inp], x);
    }
}

/// [`gemv_portable`] bit for bit, four rows at a time: the 16 lanes of
/// [`crate::layers::dot`] are two ymm accumulators, each product rounded before it is added
/// (no FMA), the tail summed in order and the lanes reduced in the same pairs. The portable
/// code compiles to SSE2 for the baseline target (two floats per load); measured on a 2-core
/// AMD EPYC, this kernel made `srdqn train` faster with identical `model.bin` (see
/// docs/results.md).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn gemv_avx2(out: usize, inp: usize, w: &[f32], x: &[f32], bias: &[f32], y: &mut [f32]) {
    use std::arch::x86_64::*;
    assert!(w.len() >= out * inp && x.len() >= inp && bias.len() >= out && y.len() >= out);
    const R: usize = 4;
    let full = inp / 16 * 16;
    let (wp, xp) = (w.as_ptr(), x.as_ptr());
    let mut o = 0;
    while o < out {
        let rows = R.min(out - o);
        // Rows past `rows` reread row `o` (in bounds) and are discarded.
        let row: [usize; R] = std::array::from_fn(|r| if r < rows { o + r } else { o });
        let mut acc = [[_mm256_setzero_ps(); 2]; R];
        for i in (0..full).step_by(16) {
            // SAFETY: i + 16 ≤ full ≤ inp ≤ x.len().
            let (x0, x1) = unsafe { (_mm256_loadu_ps(xp.add(i)), _mm256_loadu_ps(xp.add(i + 8))) };
            for r in 0..R {
                // SAFETY: row[r]·inp + i + 16 ≤ out·inp ≤ w.len().
                let (w0, w1) = unsafe {
                    let q = wp.add(row[r] * inp + i);
                    (_mm256_loadu_ps(q), _mm256_loadu_ps(q.add(8)))
                };
                acc[r][0] = _mm256_add_ps(acc[r][0], _mm256_mul_ps(w0, x0));
                acc[r][1] = _mm256_add_ps(acc[r][1], _mm256_mul_ps(w1, x1));
            }
        }
        for r in 0..rows {
            let wr = &w[row[r] * inp..(row[r] + 1) * inp];
            let mut tail = 0.0f32;
            for (a, b) in wr[full..].iter().zip(&x[full..]) {
                tail += a * b;
            }
            // dot's reduction: lanes i += i + 8, then + 4, + 2, + 1.
            let v8 = _mm256_add_ps(acc[r][0], acc[r][1]);
            let v4 = _mm_add_ps(_mm256_castps256_ps128(v8), _mm256_extractf128_ps::<1>(v8));
            let v2 = _mm_add_ps(v4, _mm_movehl_ps(v4, v4));
            let v1 = _mm_add_ss(v2, _mm_shuffle_ps::<1>(v2, v2));
            y[o + r] = bias[o + r] + (_mm_cvtss_f32(v1) + tail);
        }
        o += R;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn gemv_avx512(out: usize, inp: usize, w: &[f32], x: &[f32], bias: &[f32], y: &mut [f32]) {
    use std::arch::x86_64::*;
    assert!(w.len() >= out * inp && x.len() >= inp && bias.len() >= out && y.len() >= out);
    let (wp, xp) = (w.as_ptr(), x.as_ptr());
    let mut o = 0;
    while o < out {
        let rows = 4.min(out - o);
        let mut acc = [_mm512_setzero_ps(); 4];
        let mut i = 0;
        while i < inp {
            let width = 16.min(inp - i);
            let mask: __mmask16 = if width == 16 { !0 } else { (1u16 << width) - 1 };
            // SAFETY: i + width ≤ inp ≤ x.len(); masked lanes are not read.
            let xv = unsafe { _mm512_maskz_loadu_ps(mask, xp.add(i)) };
            for r in 0..4 {
                // Rows past `rows` reread row `o` (in bounds) and are discarded.
                let row = if r < rows { o + r } else { o };
                // SAFETY: row·inp + i + width ≤ out·inp ≤ w.len().
                let wv = unsafe { _mm512_maskz_loadu_ps(mask, wp.add(row * inp + i)) };
                acc[r] = _mm512_fmadd_ps(wv, xv, acc[r]);
            }
            i += 16;
        }
        for r in 0..rows {
            y[o + r] = bias[o + r] + _mm512_reduce_add_ps(acc[r]);
        }
        o += 4;
    }
}

/// `C[m×n] = op(A)·op(B) + beta·C` on row-major contiguous buffers; `trans_a` means `A` is
/// stored as `[k×m]`, `trans_b` that `B` is stored as `[n×k]`. Single-threaded; with `trans_b`
/// it allocates only when its scratch (see the module doc: `k·n` floats, or `k·m` and `n·m`
/// for `A·Bᵀ` with `m < n`) is larger than any before on this thread; without, never.
///
/// With the `matrixmultiply` feature this calls `matrixmultiply::sgemm` instead (for
/// benchmark comparison; that crate allocates a packing buffer on every call).
///
/// # Panics
/// If a slice is shorter than its matrix.
#[allow(clippy::too_many_arguments)]
pub fn sgemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    trans_a: bool,
    b: &[f32],
    trans_b: bool,
    beta: f32,
    c: &mut [f32],
) {
    assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n);
    if m == 0 || n == 0 {
        return;
    }
    let (rsa, csa) = if trans_a { (1, m) } else { (k, 1) };
    let c = &mut c[..m * n];
    #[cfg(feature = "matrixmultiply")]
    {
        let (rsb, csb) = if trans_b { (1, k) } else { (n, 1) };
        // SAFETY: the assert above guarantees that every element addressed through these
        // strides lies in the slices, `c` is a unique borrow so it aliases neither `a` nor `b`,
        // and the strides fit in isize because the slices exist.
        unsafe {
            matrixmultiply::sgemm(
                m,
                k,
                n,
                1.0,
                a.as_ptr(),
                rsa as isize,
                csa as isize,
                b.as_ptr(),
                rsb as isize,
                csb as isize,
                beta,
                c.as_mut_ptr(),
                n as isize,
                1,
            );
        }
        #[allow(clippy::needless_return)]
        return;
    }
    #[allow(unreachable_code)]
    if trans_b && !trans_a && m < n {
        // C = A·Bᵀ with fewer rows than columns (a dense layer's forward pass: m = batch):
        // compute Cᵀ = B·Aᵀ, which packs the smaller Aᵀ instead of Bᵀ, then transpose back.
        PACK.with(|pc| {
            OUT.with(|oc| {
                let mut pack = pc.borrow_mut();
                let mut out = oc.borrow_mut();
                let at = grown(&mut pack, k * m);
                transpose(m, k, a, at);
                let ct = grown(&mut out, n * m);
                let g = Args {
                    m: n,
                    k,
                    n: m,
                    a: b,
                    rsa: k,
                    csa: 1,
                    b: at,
                    beta: 0.0,
                };
                dispatch(&g, ct);
                if beta == 0.0 {
                    transpose(n, m, ct, c);
                } else {
                    for i in 0..m {
                        let row = &mut c[i * n..(i + 1) * n];
                        for (j, cv) in row.iter_mut().enumerate() {
                            *cv = beta * *cv + ct[j * m + i];
                        }
                    }
                }
            })
        });
    } else if trans_b {
        PACK.with(|cell| {
            let mut pack = cell.borrow_mut();
            let bt = grown(&mut pack, k * n);
            // B is [n×k]; pack it row-major [k×n].
            transpose(n, k, b, bt);
            let g = Args {
                m,
                k,
                n,
                a,
                rsa,
                csa,
                b: bt,
                beta,
            };
            dispatch(&g, c);
        });
    } else {
        let g = Args {
            m,
            k,
            n,
            a,
            rsa,
            csa,
            b: &b[..k * n],
            beta,
        };
        dispatch(&g, c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(m: usize, k: usize, n: usize, a: &[f32], ta: bool, b: &[f32], tb: bool) -> Vec<f64> {
        let mut c = vec![0.0f64; m * n];
        for i in 0..m {
            for j in 0..n {
                for p in 0..k {
                    let av = if ta { a[p * m + i] } else { a[i * k + p] };
                    let bv = if tb { b[j * k + p] } else { b[p * n + j] };
                    c[i * n + j] += av as f64 * bv as f64;
                }
            }
        }
        c
    }

    #[test]
    fn transpose_is_a_transpose() {
        for (rows, cols) in [(1, 1), (32, 147), (17, 3), (5, 40)] {
            let src: Vec<f32> = (0..rows * cols).map(|i| i as f32).collect();
            let mut dst = vec![0.0; rows * cols];
            transpose(rows, cols, &src, &mut dst);
            for r in 0..rows {
                for c in 0..cols {
                    assert_eq!(dst[c * rows + r], src[r * cols + c]);
                }
            }
        }
    }

    #[test]
    fn transpose_handles_every_block_remainder() {
        for rows in 1..=19 {
            for cols in [1, 7, 8, 9, 16, 23, 64, 147] {
                let src: Vec<f32> = (0..rows * cols).map(|i| i as f32 + 0.5).collect();
                let mut dst = vec![-1.0; rows * cols];
                transpose(rows, cols, &src, &mut dst);
                for r in 0..rows {
                    for c in 0..cols {
                        assert_eq!(dst[c * rows + r], src[r * cols + c], "{rows}x{cols}");
                    }
                }
            }
        }
    }

    /// The AVX2 gemv gives the portable dot-product loops' bits (acting must not depend on
    /// which kernel a machine with AVX2 picks).
    #[test]
    fn gemv_avx2_equals_the_portable_loops_bit_for_bit() {
        if !supported(Isa::Avx2Fma) {
            return;
        }
        let mut seed = 3u32;
        let mut next = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        for out in 1..=9 {
            for inp in [1, 5, 15, 16, 17, 32, 64, 147] {
                let w: Vec<f32> = (0..out * inp).map(|_| next()).collect();
                let x: Vec<f32> = (0..inp).map(|_| next() * 3.0).collect();
                let bias: Vec<f32> = (0..out).map(|_| next()).collect();
                let (mut fast, mut portable) = (vec![0.0; out], vec![0.0; out]);
                // SAFETY: AVX2 is supported (checked above); the slices have the lengths.
                unsafe { gemv_avx2(out, inp, &w, &x, &bias, &mut fast) };
                gemv_portable(inp, &w, &x, &bias, &mut portable);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast), bits(&portable), "{out}x{inp}");
            }
        }
    }

    #[test]
    fn gemv_matches_dot_loops() {
        for (out, inp) in [(1, 1), (7, 64), (5, 147), (9, 17)] {
            let w: Vec<f32> = (0..out * inp)
                .map(|i| ((i * 37 % 101) as f32 - 50.0) / 50.0)
                .collect();
            let x: Vec<f32> = (0..inp)
                .map(|i| ((i * 13 % 7) as f32 - 3.0) / 3.0)
                .collect();
            let bias: Vec<f32> = (0..out).map(|o| o as f32 * 0.1).collect();
            let mut y = vec![0.0; out];
            gemv(out, inp, &w, &x, &bias, &mut y);
            for o in 0..out {
                let want: f64 = bias[o] as f64
                    + (0..inp)
                        .map(|i| w[o * inp + i] as f64 * x[i] as f64)
                        .sum::<f64>();
                assert!(
                    (y[o] as f64 - want).abs() < 1e-5 * (inp as f64).sqrt(),
                    "{out}x{inp}[{o}]"
                );
            }
        }
    }

    /// The AVX2 kernel is the portable kernel with fused multiply-adds, bit for bit, whatever
    /// its row blocking: every element sums over `p` in the same order.
    #[test]
    fn avx2_equals_the_portable_fma_kernel_bit_for_bit() {
        if !supported(Isa::Avx2Fma) {
            return;
        }
        let mut seed = 7u32;
        let mut next = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        for m in 1..=14 {
            for &(k, n) in &[(1, 1), (147, 64), (64, 147), (32, 5), (5, 33)] {
                let a: Vec<f32> = (0..m * k).map(|_| next()).collect();
                let b: Vec<f32> = (0..k * n).map(|_| next()).collect();
                let c0: Vec<f32> = (0..m * n).map(|_| next()).collect();
                for beta in [0.0, 1.0] {
                    let g = Args {
                        m,
                        k,
                        n,
                        a: &a,
                        rsa: k,
                        csa: 1,
                        b: &b,
                        beta,
                    };
                    let (mut avx2, mut portable) = (c0.clone(), c0.clone());
                    dispatch_isa(Isa::Avx2Fma, &g, &mut avx2);
                    run::<4, true>(&g, &mut portable);
                    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&avx2), bits(&portable), "{m}x{k}x{n} beta={beta}");
                }
            }
        }
    }

    #[test]
    fn matches_naive_for_all_transposes_and_odd_sizes() {
        let mut seed = 1u32;
        let mut next = || {
            seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        for &(m, k, n) in &[
            (1, 1, 1),
            (3, 5, 7),
            (9, 17, 33),
            (32, 147, 64),
            (13, 2, 16),
            (8, 64, 15),
        ] {
            for ta in [false, true] {
                for tb in [false, true] {
                    let a: Vec<f32> = (0..m * k).map(|_| next()).collect();
                    let b: Vec<f32> = (0..k * n).map(|_| next()).collect();
                    let c0: Vec<f32> = (0..m * n).map(|_| next()).collect();
                    for (isa, beta) in [Isa::Base, Isa::Avx2Fma, Isa::Avx512]
                        .into_iter()
                        .filter(|&i| supported(i))
                        .flat_map(|i| [(i, 0.0f32), (i, 1.0)])
                    {
                        let mut c = c0.clone();
                        let bt: Vec<f32> = if tb {
                            (0..k * n).map(|x| b[(x % n) * k + x / n]).collect()
                        } else {
                            b.clone()
                        };
                        let (rsa, csa) = if ta { (1, m) } else { (k, 1) };
                        let g = Args {
                            m,
                            k,
                            n,
                            a: &a,
                            rsa,
                            csa,
                            b: &bt,
                            beta,
                        };
                        dispatch_isa(isa, &g, &mut c);
                        let mut c2 = c0.clone();
                        sgemm(m, k, n, &a, ta, &b, tb, beta, &mut c2);
                        if isa == super::isa() {
                            assert_eq!(c, c2, "sgemm uses the detected kernel");
                        }
                        let want = naive(m, k, n, &a, ta, &b, tb);
                        for i in 0..m * n {
                            let w = want[i] + beta as f64 * c0[i] as f64;
                            assert!(
                                (c[i] as f64 - w).abs() < 1e-5 * (k as f64).sqrt().max(1.0),
                                "{isa:?} {m}x{k}x{n} ta={ta} tb={tb} beta={beta} [{i}]: {} vs {w}",
                                c[i]
                            );
                        }
                    }
                }
            }
        }
    }
}
