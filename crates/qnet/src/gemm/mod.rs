//! Matrix products for the layers, written for the shapes a DQN network produces.
//!
//! Two forms cover every product of the forward and backward passes:
//!
//! * [`gemm`]: `C = A·B` where each row of `B` is contiguous (`B` is read as stored, never
//!   packed) and `A` is read through arbitrary row and column strides (so `A` may be a matrix or
//!   the transpose of one, again without packing). The register tile broadcasts elements of `A`
//!   and multiplies them with vectors of a row of `B`.
//! * [`gemm_nt`]: `C = A·Bᵀ` where rows of both `A` and `B` are contiguous, the form of a linear
//!   layer's forward pass (`X·Wᵀ`); the register tile keeps vector partial dot products and
//!   reduces them once at the end.
//!
//! We do not use the `gemm` crate (or a BLAS): it allocates its packing buffers on every call,
//! and the learner promises no heap allocation per update; the layers also want fused
//! epilogues (bias, ReLU) and operand layouts (transposed views of im2col matrices) that a
//! packing library would copy. Which code runs them is [`crate::kernels`]'s choice: hand-written
//! AVX-512 register tiles, or the generic register tiles of [`tiles`] compiled for AVX2+FMA,
//! for aarch64 (NEON) or for the baseline target. The plain loops of [`reference`] are what
//! every path is tested against.

use crate::kernels::{self, Kernels};

/// What happens to the result after the last partial product is added.
#[derive(Clone, Copy, Debug)]
pub enum Epilogue<'a> {
    /// Store the sum as it is.
    None,
    /// Add `bias[j]` to column `j`.
    Bias(&'a [f32]),
    /// Add `bias[j]` to column `j`, then clamp at zero (a fused ReLU).
    BiasRelu(&'a [f32]),
}

impl Epilogue<'_> {
    fn check(&self, n: usize) {
        match self {
            Epilogue::None => {}
            Epilogue::Bias(b) | Epilogue::BiasRelu(b) => assert!(b.len() >= n, "bias too short"),
        }
    }
}

/// A read-only operand seen through strides: element `(i, k)` is `data[i * rs + k * cs]`.
#[derive(Clone, Copy, Debug)]
pub struct Strided<'a> {
    pub data: &'a [f32],
    pub rs: usize,
    pub cs: usize,
}

impl<'a> Strided<'a> {
    /// A row-major matrix with `ld` elements between rows.
    pub fn rows(data: &'a [f32], ld: usize) -> Self {
        Strided { data, rs: ld, cs: 1 }
    }

    /// The transpose of a row-major matrix with `ld` elements between rows.
    pub fn transposed(data: &'a [f32], ld: usize) -> Self {
        Strided { data, rs: 1, cs: ld }
    }
}

/// Depth of one pass over `k` for a column strip `width` wide: the `depth × width` block of `B`
/// (32 KiB) stays in L1 while every row tile of `A` goes through it.
fn depth_for(width: usize) -> usize {
    (8192 / width.clamp(16, 64)).min(512)
}

/// `C[m×n] (+)= A[m×k] · B[k×n]`, `B` row `p` being `b[p*ldb .. p*ldb+n]`, `C` row `i` being
/// `c[i*ldc .. i*ldc+n]`. With `accumulate` the product is added to `C`, else it replaces it.
/// The epilogue is applied to the final value.
#[allow(clippy::too_many_arguments)]
pub fn gemm(
    m: usize,
    n: usize,
    k: usize,
    a: Strided<'_>,
    b: &[f32],
    ldb: usize,
    c: &mut [f32],
    ldc: usize,
    accumulate: bool,
    epilogue: Epilogue<'_>,
) {
    if m == 0 || n == 0 {
        return;
    }
    assert!(ldc >= n && ldb >= n, "leading dimension shorter than a row");
    assert!(c.len() >= (m - 1) * ldc + n, "C too short");
    epilogue.check(n);
    if k == 0 {
        finish_without_product(m, n, c, ldc, accumulate, epilogue);
        return;
    }
    assert!(b.len() >= (k - 1) * ldb + n, "B too short");
    assert!(a.data.len() > (m - 1) * a.rs + (k - 1) * a.cs, "A too short");
    gemm_on(kernels::active(), m, n, k, a, b, ldb, c, ldc, accumulate, epilogue);
}

/// Runs `$call` (`gemm(...)` or `gemm_nt(...)`, whose shapes the caller has checked) on the
/// path `$path`: the one place that lists the paths. A path this CPU lacks is never run:
/// `kernels` only hands out available ones, and the tests ask `available()`.
macro_rules! on_path {
    ($path:expr, $f:ident($($arg:expr),* $(,)?)) => {
        match $path {
            #[cfg(target_arch = "x86_64")]
            Kernels::Avx512 if avx512::available() => {
                // SAFETY: the CPU supports AVX-512F and BW (checked just above), and the
                // asserts of `gemm` and `gemm_nt` prove that every index the tiles touch is
                // inside the operands.
                unsafe { avx512::$f($($arg),*) }
            }
            #[cfg(target_arch = "x86_64")]
            Kernels::Avx2 if Kernels::Avx2.available() => {
                // SAFETY: the CPU supports AVX2 and FMA (checked just above); the code is safe
                // Rust.
                unsafe { tiles::avx2::$f($($arg),*) }
            }
            #[cfg(target_arch = "aarch64")]
            Kernels::Neon => tiles::neon::$f($($arg),*),
            _ => tiles::portable::$f($($arg),*),
        }
    };
}

/// [`gemm`] on a given path (see [`on_path!`]).
#[allow(clippy::too_many_arguments)]
fn gemm_on(
    path: Kernels,
    m: usize,
    n: usize,
    k: usize,
    a: Strided<'_>,
    b: &[f32],
    ldb: usize,
    c: &mut [f32],
    ldc: usize,
    accumulate: bool,
    epilogue: Epilogue<'_>,
) {
    on_path!(path, gemm(m, n, k, a, b, ldb, c, ldc, accumulate, epilogue))
}

/// `C[m×n] (+)= A[m×k] · B[n×k]ᵀ` with row `i` of `A` at `a[i*lda..]`, row `j` of `B` at
/// `b[j*ldb..]` and row `i` of `C` at `c[i*ldc..]`.
#[allow(clippy::too_many_arguments)]
pub fn gemm_nt(
    m: usize,
    n: usize,
    k: usize,
    a: &[f32],
    lda: usize,
    b: &[f32],
    ldb: usize,
    c: &mut [f32],
    ldc: usize,
    accumulate: bool,
    epilogue: Epilogue<'_>,
) {
    if m == 0 || n == 0 {
        return;
    }
    assert!(ldc >= n, "leading dimension shorter than a row");
    assert!(c.len() >= (m - 1) * ldc + n, "C too short");
    epilogue.check(n);
    if k == 0 {
        finish_without_product(m, n, c, ldc, accumulate, epilogue);
        return;
    }
    assert!(lda >= k && ldb >= k, "leading dimension shorter than a row");
    assert!(a.len() >= (m - 1) * lda + k, "A too short");
    assert!(b.len() >= (n - 1) * ldb + k, "B too short");
    gemm_nt_on(kernels::active(), m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue);
}

/// [`gemm_nt`] on a given path (see [`on_path!`]).
#[allow(clippy::too_many_arguments)]
fn gemm_nt_on(
    path: Kernels,
    m: usize,
    n: usize,
    k: usize,
    a: &[f32],
    lda: usize,
    b: &[f32],
    ldb: usize,
    c: &mut [f32],
    ldc: usize,
    accumulate: bool,
    epilogue: Epilogue<'_>,
) {
    on_path!(path, gemm_nt(m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue))
}

/// Whether this CPU runs the AVX-512 paths (AVX-512F and BW).
pub(crate) fn avx512_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        avx512::available()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn finish_without_product(
    m: usize,
    n: usize,
    c: &mut [f32],
    ldc: usize,
    accumulate: bool,
    epilogue: Epilogue<'_>,
) {
    for row in c.chunks_mut(ldc).take(m) {
        let row = &mut row[..n];
        if !accumulate {
            row.fill(0.0);
        }
        apply_epilogue(row, epilogue);
    }
}

/// `max(v, 0)` that keeps a NaN, as `torch.relu` does, so that a diverging network still shows
/// up as a non-finite loss instead of being silently clamped.
pub(crate) fn relu(v: f32) -> f32 {
    if v < 0.0 {
        0.0
    } else {
        v
    }
}

fn apply_epilogue(row: &mut [f32], epilogue: Epilogue<'_>) {
    match epilogue {
        Epilogue::None => {}
        Epilogue::Bias(bias) => row.iter_mut().zip(bias).for_each(|(x, b)| *x += b),
        Epilogue::BiasRelu(bias) => row.iter_mut().zip(bias).for_each(|(x, b)| *x = relu(*x + b)),
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512;
#[cfg(test)]
pub(crate) mod reference;
pub(crate) mod tiles;

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f32 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 40) as f32 / (1u64 << 24) as f32) - 0.5
    }

    fn vec(len: usize, seed: &mut u64) -> Vec<f32> {
        (0..len).map(|_| lcg(seed)).collect()
    }

    fn close(x: &[f32], y: &[f32], what: &str) {
        for (i, (p, q)) in x.iter().zip(y).enumerate() {
            assert!((p - q).abs() <= 1e-4 * (1.0 + q.abs()), "{what}: [{i}] {p} vs {q}");
        }
    }

    #[test]
    fn gemm_matches_reference_on_odd_shapes_and_both_operand_layouts() {
        let mut seed = 7;
        for &(m, n, k) in &[(1, 1, 1), (7, 5, 3), (13, 33, 17), (6, 64, 300), (25, 70, 513)] {
            for transposed in [false, true] {
                for accumulate in [false, true] {
                    let a = vec(m * k, &mut seed);
                    let b = vec(k * (n + 3), &mut seed);
                    let bias = vec(n, &mut seed);
                    let a_view = if transposed {
                        // Store A transposed (k×m) and read it through strides.
                        let mut t = vec![0.0; m * k];
                        for i in 0..m {
                            for p in 0..k {
                                t[p * m + i] = a[i * k + p];
                            }
                        }
                        t
                    } else {
                        a.clone()
                    };
                    let strided = |d| {
                        if transposed {
                            Strided::transposed(d, m)
                        } else {
                            Strided::rows(d, k)
                        }
                    };
                    let init = vec(m * (n + 1), &mut seed);
                    let mut slow = init.clone();
                    let ep = Epilogue::BiasRelu(&bias);
                    for path in Kernels::available_paths() {
                        let mut fast = init.clone();
                        let (a, ld) = (strided(&a_view), n + 1);
                        gemm_on(path, m, n, k, a, &b, n + 3, &mut fast, ld, accumulate, ep);
                        let what = format!("{path} gemm {m}x{n}x{k} t={transposed} +={accumulate}");
                        reference::gemm(m, n, k, a, &b, n + 3, &mut slow, ld, accumulate, ep);
                        close(&fast, &slow, &what);
                        slow.clone_from(&init);
                    }
                    let mut fast = init.clone();
                    gemm(m, n, k, strided(&a_view), &b, n + 3, &mut fast, n + 1, accumulate, ep);
                    reference::gemm(
                        m,
                        n,
                        k,
                        strided(&a_view),
                        &b,
                        n + 3,
                        &mut slow,
                        n + 1,
                        accumulate,
                        ep,
                    );
                    close(&fast, &slow, &format!("gemm {m}x{n}x{k} t={transposed}"));
                }
            }
        }
    }

    /// The `neon` path's tile sizes cannot run as NEON here, but the same source with the same
    /// constants runs on x86-64 too (its `mul_add` through libm, slowly): what aarch64 builds
    /// compute follows from this test.
    #[test]
    fn the_neon_tiles_compute_the_same_products_here() {
        let mut seed = 13;
        for &(m, n, k) in &[(1, 1, 1), (7, 5, 3), (13, 33, 17), (6, 48, 600), (25, 70, 40)] {
            let (a, b, bias) = (vec(m * k, &mut seed), vec(k * n, &mut seed), vec(n, &mut seed));
            let init = vec(m * n, &mut seed);
            let (mut fast, mut slow) = (init.clone(), init.clone());
            let ep = Epilogue::BiasRelu(&bias);
            let a_rows = Strided::rows(&a, k);
            tiles::neon::gemm(m, n, k, a_rows, &b, n, &mut fast, n, true, ep);
            reference::gemm(m, n, k, a_rows, &b, n, &mut slow, n, true, ep);
            close(&fast, &slow, &format!("neon gemm {m}x{n}x{k}"));
            let bt = vec(n * k, &mut seed);
            let (mut fast, mut slow) = (init.clone(), init.clone());
            tiles::neon::gemm_nt(m, n, k, &a, k, &bt, k, &mut fast, n, false, ep);
            reference::gemm_nt(m, n, k, &a, k, &bt, k, &mut slow, n, false, ep);
            close(&fast, &slow, &format!("neon gemm_nt {m}x{n}x{k}"));
        }
    }

    #[test]
    fn gemm_nt_matches_reference_on_odd_shapes() {
        let mut seed = 11;
        for &(m, n, k) in &[(1, 1, 1), (1, 9, 37), (3, 8, 16), (5, 7, 33), (9, 13, 100)] {
            for accumulate in [false, true] {
                let a = vec(m * (k + 2), &mut seed);
                let b = vec(n * (k + 1), &mut seed);
                let bias = vec(n, &mut seed);
                let init = vec(m * n, &mut seed);
                let mut slow = init.clone();
                for ep in [Epilogue::None, Epilogue::Bias(&bias), Epilogue::BiasRelu(&bias)] {
                    slow.clone_from(&init);
                    reference::gemm_nt(m, n, k, &a, k + 2, &b, k + 1, &mut slow, n, accumulate, ep);
                    for path in Kernels::available_paths() {
                        let mut fast = init.clone();
                        gemm_nt_on(
                            path,
                            m,
                            n,
                            k,
                            &a,
                            k + 2,
                            &b,
                            k + 1,
                            &mut fast,
                            n,
                            accumulate,
                            ep,
                        );
                        close(&fast, &slow, &format!("{path} gemm_nt {m}x{n}x{k} +={accumulate}"));
                    }
                }
            }
        }
    }
}
