//! A small single-threaded SGEMM that allocates nothing in steady state.
//!
//! `matrixmultiply` 0.3 and `gemm` 0.19 both allocate a packing buffer on every call (measured
//! with the counting allocator of `tests/no_alloc.rs`), which breaks the crate's "a train step
//! allocates nothing" rule. This kernel keeps its only scratch (a transposed copy of `B` when
//! `B` is given transposed) in a thread-local vector that grows to the largest size seen.
//!
//! Method: `C[i, j0..j0+16] = Σ_p A(i, p)·B[p, j0..j0+16]` for `MR` rows at a time, with the
//! `MR × 16` block of `C` held in registers; `A` is read as broadcast scalars through strides,
//! `B` row-major. The same code is compiled three times — AVX-512F, AVX2+FMA and the x86_64
//! baseline — and chosen once at run time by CPU detection. Within one machine results are
//! deterministic; the FMA variants round differently from the baseline one.

use std::cell::RefCell;
use std::sync::OnceLock;

const NR: usize = 16;

thread_local! {
    static PACK: RefCell<Vec<f32>> = const { RefCell::new(Vec::new()) };
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Isa {
    Avx512,
    Avx2Fma,
    Base,
}

fn isa() -> Isa {
    static ISA: OnceLock<Isa> = OnceLock::new();
    *ISA.get_or_init(|| {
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

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn run_avx512(g: &Args, c: &mut [f32]) {
    run::<8, true>(g, c)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2(g: &Args, c: &mut [f32]) {
    run::<4, true>(g, c)
}

fn dispatch(g: &Args, c: &mut [f32]) {
    match isa() {
        // SAFETY: `isa()` returned this variant only after `is_x86_feature_detected!`
        // confirmed the CPU supports every feature the function is compiled with.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { run_avx512(g, c) },
        // SAFETY: as above, AVX2 and FMA were detected at run time.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2Fma => unsafe { run_avx2(g, c) },
        _ => run::<4, false>(g, c),
    }
}

/// `C[m×n] = op(A)·op(B) + beta·C` on row-major contiguous buffers; `trans_a` means `A` is
/// stored as `[k×m]`, `trans_b` that `B` is stored as `[n×k]`. Single-threaded; allocates only
/// when a transposed `B` is larger than any before on this thread.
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
    if trans_b {
        PACK.with(|cell| {
            let mut pack = cell.borrow_mut();
            if pack.len() < k * n {
                pack.resize(k * n, 0.0);
            }
            // B is [n×k]; pack row-major [k×n], in 16×16 tiles.
            for j0 in (0..n).step_by(16) {
                for p0 in (0..k).step_by(16) {
                    for j in j0..(j0 + 16).min(n) {
                        for p in p0..(p0 + 16).min(k) {
                            pack[p * n + j] = b[j * k + p];
                        }
                    }
                }
            }
            let g = Args {
                m,
                k,
                n,
                a,
                rsa,
                csa,
                b: &pack[..k * n],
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
                    for beta in [0.0f32, 1.0] {
                        let mut c = c0.clone();
                        sgemm(m, k, n, &a, ta, &b, tb, beta, &mut c);
                        let want = naive(m, k, n, &a, ta, &b, tb);
                        for i in 0..m * n {
                            let w = want[i] + beta as f64 * c0[i] as f64;
                            assert!(
                                (c[i] as f64 - w).abs() < 1e-5 * (k as f64).sqrt().max(1.0),
                                "{m}x{k}x{n} ta={ta} tb={tb} beta={beta} [{i}]: {} vs {w}",
                                c[i]
                            );
                        }
                    }
                }
            }
        }
    }
}
