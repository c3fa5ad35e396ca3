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

/// [`gemm`] on a given path (whose shapes the caller has checked); a path this CPU lacks is
/// never run: `kernels` only hands out available ones, and the tests ask `available()`.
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
    match path {
        #[cfg(target_arch = "x86_64")]
        Kernels::Avx512 if avx512::available() => {
            // SAFETY: the CPU supports AVX-512F (checked just above), and the asserts of `gemm`
            // prove that every index the tiles touch is inside `a`, `b` and `c`.
            unsafe { avx512::gemm(m, n, k, a, b, ldb, c, ldc, accumulate, epilogue) }
        }
        #[cfg(target_arch = "x86_64")]
        Kernels::Avx2 if Kernels::Avx2.available() => {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above); the code is safe Rust.
            unsafe { tiles::avx2::gemm(m, n, k, a, b, ldb, c, ldc, accumulate, epilogue) }
        }
        #[cfg(target_arch = "aarch64")]
        Kernels::Neon => tiles::neon::gemm(m, n, k, a, b, ldb, c, ldc, accumulate, epilogue),
        _ => tiles::portable::gemm(m, n, k, a, b, ldb, c, ldc, accumulate, epilogue),
    }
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

/// [`gemm_nt`] on a given path (see [`gemm_on`]).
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
    match path {
        #[cfg(target_arch = "x86_64")]
        Kernels::Avx512 if avx512::available() => {
            // SAFETY: AVX-512F is present (checked just above) and the asserts of `gemm_nt`
            // bound every index the tiles touch.
            unsafe { avx512::gemm_nt(m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue) }
        }
        #[cfg(target_arch = "x86_64")]
        Kernels::Avx2 if Kernels::Avx2.available() => {
            // SAFETY: the CPU supports AVX2 and FMA (checked just above); the code is safe Rust.
            unsafe { tiles::avx2::gemm_nt(m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue) }
        }
        #[cfg(target_arch = "aarch64")]
        Kernels::Neon => {
            tiles::neon::gemm_nt(m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue)
        }
        _ => tiles::portable::gemm_nt(m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue),
    }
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

/// The products as plain loops: the reference every path is tested against.
#[cfg(test)]
pub(crate) mod reference {
    use super::{apply_epilogue, Epilogue, Strided};

    #[allow(clippy::too_many_arguments)]
    pub(crate) fn gemm(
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
        for i in 0..m {
            let row = &mut c[i * ldc..i * ldc + n];
            if !accumulate {
                row.fill(0.0);
            }
            for p in 0..k {
                let aip = a.data[i * a.rs + p * a.cs];
                let brow = &b[p * ldb..p * ldb + n];
                row.iter_mut().zip(brow).for_each(|(x, y)| *x += aip * y);
            }
            apply_epilogue(row, epilogue);
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub(crate) fn gemm_nt(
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
        for i in 0..m {
            let arow = &a[i * lda..i * lda + k];
            let row = &mut c[i * ldc..i * ldc + n];
            for (j, x) in row.iter_mut().enumerate() {
                let brow = &b[j * ldb..j * ldb + k];
                let dot: f32 = arow.iter().zip(brow).map(|(p, q)| p * q).sum();
                *x = if accumulate { *x + dot } else { dot };
            }
            apply_epilogue(row, epilogue);
        }
    }
}

/// The register tiles of every path but `avx512`, in plain Rust: fixed-size accumulator arrays
/// that the compiler keeps in vector registers (checked by the benchmarks: see BENCHMARKS.md).
/// Each path instantiates them with its own tile sizes and compiles them for its target
/// features; `F` says whether `f32::mul_add` is one instruction there (AVX2+FMA, and aarch64,
/// where NEON and FMA are baseline) or must be a multiply and an add (baseline x86-64, where
/// `mul_add` would be a call into libm).
///
/// The only `unsafe` is in the innermost loop of the `A·B` tile, which reads through indices
/// bounded by slices checked once per tile (each block says why it is in bounds).
pub(crate) mod tiles {
    use super::{relu, Epilogue, Strided};

    #[inline(always)]
    fn madd<const F: bool>(a: f32, b: f32, c: f32) -> f32 {
        if F {
            a.mul_add(b, c)
        } else {
            a * b + c
        }
    }

    /// One result with what the epilogue asks: `old` is the element of `C` it goes to, `v` its
    /// column within the tile.
    #[inline(always)]
    fn finish(x: f32, old: f32, v: usize, accumulate: bool, bias: Option<(&[f32], bool)>) -> f32 {
        let mut x = if accumulate { old + x } else { x };
        if let Some((b, with_relu)) = bias {
            x += b[v];
            if with_relu {
                x = relu(x);
            }
        }
        x
    }

    /// Adds what the epilogue asks to one row of results and stores it.
    #[inline(always)]
    fn store(acc: &[f32], dst: &mut [f32], accumulate: bool, bias: Option<(&[f32], bool)>) {
        for (v, (d, &x)) in dst.iter_mut().zip(acc).enumerate() {
            let mut x = if accumulate { *d + x } else { x };
            if let Some((b, with_relu)) = bias {
                x += b[v];
                if with_relu {
                    x = relu(x);
                }
            }
            *d = x;
        }
    }

    /// The bias of columns `j..` and whether a ReLU follows, on the last depth pass only.
    fn fin(epilogue: Epilogue<'_>, last: bool, j: usize) -> Option<(&[f32], bool)> {
        match (epilogue, last) {
            (_, false) | (Epilogue::None, true) => None,
            (Epilogue::Bias(b), true) => Some((&b[j..], false)),
            (Epilogue::BiasRelu(b), true) => Some((&b[j..], true)),
        }
    }

    /// One `MR × NC` tile of `A·B` over `kc` depth steps: broadcast an element of each row of
    /// `A`, multiply it with `NC` consecutive elements of a row of `B`. `a_at[r]` indexes row
    /// `r`'s first element (rows past `rows` repeat the last real one and are not stored);
    /// `b` starts at the tile's first column; a tile narrower than `NC` (`width`) reads `B`
    /// through a zero-padded copy.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn tile<const MR: usize, const NC: usize, const F: bool, const FULL: bool>(
        kc: usize,
        a: &[f32],
        a_at: &[usize; MR],
        csa: usize,
        b: &[f32],
        ldb: usize,
        width: usize,
        c: &mut [f32],
        ldc: usize,
        rows: usize,
        accumulate: bool,
        bias: Option<(&[f32], bool)>,
    ) {
        let mut acc = [[0f32; NC]; MR];
        // Bounds are checked here, once per tile: a check in the loop below is a way out of
        // it, which keeps LLVM from holding the accumulators in registers (measured: every
        // multiply-add then stored its accumulator to the stack; the avx2 path ran at half
        // speed).
        let rows_of_a: [&[f32]; MR] =
            std::array::from_fn(|r| &a[a_at[r]..a_at[r] + (kc - 1) * csa + 1]);
        let b = &b[..(kc - 1) * ldb + width];
        let mut padded = [0f32; NC];
        for p in 0..kc {
            let at = p * ldb;
            // FULL is known at compile time: the tiles of full width have no branch here.
            let bv: &[f32; NC] = if FULL {
                // SAFETY: FULL means width == NC, and `b` holds (kc-1)*ldb + NC elements, so
                // `at + NC <= b.len()` for every p < kc; an f32 array has f32's alignment.
                unsafe { &*(b.as_ptr().add(at) as *const [f32; NC]) }
            } else {
                padded[..width].copy_from_slice(&b[at..at + width]);
                &padded
            };
            for r in 0..MR {
                // SAFETY: rows_of_a[r] holds (kc-1)*csa + 1 elements and p < kc.
                let x = unsafe { *rows_of_a[r].get_unchecked(p * csa) };
                for v in 0..NC {
                    acc[r][v] = madd::<F>(x, bv[v], acc[r][v]);
                }
            }
        }
        // A copy, read by run-time indices: read that way, `acc` itself would have to live in
        // memory, and every multiply-add above would store to it (measured: the avx2 path ran
        // at half speed). `black_box` is the identity; it only keeps the compiler from folding
        // the copy back into `acc`.
        let out = std::hint::black_box(acc);
        for (r, row) in out.iter().enumerate().take(rows) {
            let dst = &mut c[r * ldc..r * ldc + width];
            for (v, (d, &x)) in dst.iter_mut().zip(row).enumerate() {
                *d = finish(x, *d, v, accumulate, bias);
            }
        }
    }

    /// Depth of one pass of [`gemm`]: a strip of `B` (512 × 16 floats, 32 KiB) stays in L1
    /// (measured on the Nature CNN's blocks of 120 patches: 256 and 1024 were slower).
    const TILE_DEPTH: usize = 512;
    /// Bytes of `B` per depth pass below which [`gemm`] keeps the whole block in cache (L2).
    const B_IN_CACHE: usize = 256 << 10;

    /// [`super::gemm`] with `MR × NC` tiles (the caller has checked the shapes).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn gemm<const MR: usize, const NC: usize, const F: bool>(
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
        let depth = TILE_DEPTH;
        let mut p0 = 0;
        while p0 < k {
            let kc = depth.min(k - p0);
            let last = p0 + kc == k;
            let acc = accumulate || p0 > 0;
            // A function, not a closure: a closure would not be compiled with the target
            // features of the path (and `mul_add` would become a call into libm).
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn at<const MR: usize, const NC: usize, const F: bool>(
                (i, j): (usize, usize),
                (m, n, kc, p0, last): (usize, usize, usize, usize, bool),
                a: Strided<'_>,
                b: &[f32],
                ldb: usize,
                c: &mut [f32],
                ldc: usize,
                acc: bool,
                epilogue: Epilogue<'_>,
            ) {
                let (rows, width) = ((m - i).min(MR), (n - j).min(NC));
                let bias = fin(epilogue, last, j);
                let mut a_at = [0usize; MR];
                for (r, at) in a_at.iter_mut().enumerate() {
                    *at = (i + r.min(rows - 1)) * a.rs + p0 * a.cs;
                }
                let (bj, cij) = (&b[p0 * ldb + j..], &mut c[i * ldc + j..]);
                if width == NC {
                    tile::<MR, NC, F, true>(
                        kc, a.data, &a_at, a.cs, bj, ldb, width, cij, ldc, rows, acc, bias,
                    );
                } else {
                    tile::<MR, NC, F, false>(
                        kc, a.data, &a_at, a.cs, bj, ldb, width, cij, ldc, rows, acc, bias,
                    );
                }
            }
            let shape = (m, n, kc, p0, last);
            if kc * n * 4 <= B_IN_CACHE {
                // The pass's block of `B` stays in cache: each tile of rows of `A` is read once
                // and used for every column strip (the convolutions' forward pass, whose
                // unfolded input is megabytes).
                for i in (0..m).step_by(MR) {
                    for j in (0..n).step_by(NC) {
                        at::<MR, NC, F>((i, j), shape, a, b, ldb, c, ldc, acc, epilogue);
                    }
                }
            } else {
                // A strip of `B` (kc × NC) stays in L1 while the rows of `A` go through it.
                for j in (0..n).step_by(NC) {
                    for i in (0..m).step_by(MR) {
                        at::<MR, NC, F>((i, j), shape, a, b, ldb, c, ldc, acc, epilogue);
                    }
                }
            }
            p0 += kc;
        }
    }

    /// The sum of `L` lanes, pairwise (the order a vector reduction takes).
    #[inline(always)]
    fn hsum<const L: usize>(v: &[f32; L]) -> f32 {
        let mut v = *v;
        let mut w = L;
        while w > 1 {
            let h = w / 2;
            for l in 0..h {
                v[l] += v[l + h];
            }
            if w % 2 == 1 {
                v[0] += v[w - 1];
            }
            w = h;
        }
        v[0]
    }

    /// One `RA × RB` tile of `A·Bᵀ`: `L`-lane partial dot products along `k`, reduced at the
    /// end, the last `k % L` elements added one by one.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn nt_tile<const RA: usize, const RB: usize, const L: usize, const F: bool>(
        k: usize,
        a: &[f32],
        a_at: &[usize; RA],
        b: &[f32],
        b_at: &[usize; RB],
        c: &mut [f32],
        ldc: usize,
        rows: usize,
        cols: usize,
        accumulate: bool,
        bias: Option<(&[f32], bool)>,
    ) {
        let mut acc = [[[0f32; L]; RB]; RA];
        let full = k / L * L;
        // Checked once here (see `tile`): the rows of `A` and `B` this tile reads.
        let rows_of_a: [&[f32]; RA] = std::array::from_fn(|r| &a[a_at[r]..a_at[r] + k]);
        let rows_of_b: [&[f32]; RB] = std::array::from_fn(|q| &b[b_at[q]..b_at[q] + k]);
        let mut p = 0;
        while p < full {
            // SAFETY: every row slice holds k elements and p + L <= full <= k; an f32 array
            // has f32's alignment.
            let bv: [&[f32; L]; RB] = std::array::from_fn(|q| unsafe {
                &*(rows_of_b[q].as_ptr().add(p) as *const [f32; L])
            });
            for r in 0..RA {
                // SAFETY: as above.
                let x = unsafe { &*(rows_of_a[r].as_ptr().add(p) as *const [f32; L]) };
                for q in 0..RB {
                    for l in 0..L {
                        acc[r][q][l] = madd::<F>(x[l], bv[q][l], acc[r][q][l]);
                    }
                }
            }
            p += L;
        }
        let mut tail = [[0f32; RB]; RA];
        for p in full..k {
            for r in 0..RA {
                for q in 0..RB {
                    tail[r][q] = madd::<F>(rows_of_a[r][p], rows_of_b[q][p], tail[r][q]);
                }
            }
        }
        // As in `tile`: the run-time-indexed reads below go to a copy (`black_box` is the
        // identity; it only keeps the compiler from folding the copy back into `acc`).
        let (out, tail) = std::hint::black_box((acc, tail));
        for r in 0..rows {
            let mut sums = [0f32; RB];
            for q in 0..RB {
                sums[q] = hsum(&out[r][q]) + tail[r][q];
            }
            store(&sums[..cols], &mut c[r * ldc..r * ldc + cols], accumulate, bias);
        }
    }

    /// [`super::gemm_nt`] with `RA × RB` tiles of `L` lanes (the caller has checked the shapes).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn gemm_nt<const RA: usize, const RB: usize, const L: usize, const F: bool>(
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
        // Whole rows at once, as the AVX-512 path does (measured: passes of 256 or 512 deep
        // were slower on the linear layer of the Nature CNN).
        let mut j = 0;
        while j < n {
            let cols = (n - j).min(RB);
            let mut b_at = [0usize; RB];
            for (q, at) in b_at.iter_mut().enumerate() {
                *at = (j + q.min(cols - 1)) * ldb;
            }
            let bias = fin(epilogue, true, j);
            let mut i = 0;
            while i < m {
                let rows = (m - i).min(RA);
                let mut a_at = [0usize; RA];
                for (r, at) in a_at.iter_mut().enumerate() {
                    *at = (i + r.min(rows - 1)) * lda;
                }
                nt_tile::<RA, RB, L, F>(
                    k,
                    a,
                    &a_at,
                    b,
                    &b_at,
                    &mut c[i * ldc + j..],
                    ldc,
                    rows,
                    cols,
                    accumulate,
                    bias,
                );
                i += RA;
            }
            j += RB;
        }
    }

    /// The `avx2` path: the tiles compiled for AVX2 and FMA. 6 × 16 for `A·B` (12 accumulator
    /// registers of 8 lanes), 3 × 3 of 8 lanes for `A·Bᵀ`, 1 × 6 for a single row.
    #[cfg(target_arch = "x86_64")]
    pub(crate) mod avx2 {
        use super::super::{Epilogue, Strided};

        /// # Safety
        /// The CPU must support AVX2 and FMA (the only requirement: the code is safe Rust).
        #[target_feature(enable = "avx2,fma")]
        #[allow(clippy::too_many_arguments)]
        pub(crate) unsafe fn gemm(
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
            super::gemm::<6, 16, true>(m, n, k, a, b, ldb, c, ldc, accumulate, epilogue);
        }

        /// # Safety
        /// The CPU must support AVX2 and FMA.
        #[target_feature(enable = "avx2,fma")]
        #[allow(clippy::too_many_arguments)]
        pub(crate) unsafe fn gemm_nt(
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
            if m < 4 {
                super::gemm_nt::<1, 6, 8, true>(
                    m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue,
                );
            } else {
                super::gemm_nt::<3, 3, 8, true>(
                    m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue,
                );
            }
        }
    }

    /// The `neon` path (aarch64, where NEON and FMA are baseline): 32 registers of 4 lanes, so
    /// 6 × 16 tiles (24 accumulators) and 4 × 6 for `A·Bᵀ`.
    #[allow(clippy::too_many_arguments, dead_code)]
    pub(crate) mod neon {
        use super::super::{Epilogue, Strided};

        pub(crate) fn gemm(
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
            super::gemm::<6, 16, true>(m, n, k, a, b, ldb, c, ldc, accumulate, epilogue);
        }

        pub(crate) fn gemm_nt(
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
            if m < 4 {
                super::gemm_nt::<1, 8, 4, true>(
                    m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue,
                );
            } else {
                super::gemm_nt::<4, 6, 4, true>(
                    m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue,
                );
            }
        }
    }

    /// The `portable` path at the baseline target (SSE2's 16 registers of 4 lanes on x86-64):
    /// 4 × 8 tiles and 4 × 3 of 4 lanes, multiply and add apart.
    #[allow(clippy::too_many_arguments)]
    pub(crate) mod portable {
        use super::super::{Epilogue, Strided};

        pub(crate) fn gemm(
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
            super::gemm::<4, 8, false>(m, n, k, a, b, ldb, c, ldc, accumulate, epilogue);
        }

        pub(crate) fn gemm_nt(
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
            if m < 4 {
                super::gemm_nt::<1, 8, 4, false>(
                    m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue,
                );
            } else {
                super::gemm_nt::<4, 3, 4, false>(
                    m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue,
                );
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    //! AVX-512 register tiles. Every function here is `unsafe` for two reasons that the callers
    //! discharge: the CPU must support AVX-512F, and the operands must be large enough for the
    //! shapes given, which `super::gemm` and `super::gemm_nt` assert before calling. Inside,
    //! every pointer is derived from those slices with offsets bounded by the asserted sizes:
    //! rows beyond `m` are never read (their offsets are clamped to the last valid row) and
    //! columns beyond `n` are masked out of every load and store, and masked-off lanes of an
    //! AVX-512 masked load or store never touch memory.

    use super::{depth_for, Epilogue, Strided};
    use std::arch::x86_64::*;
    use std::sync::OnceLock;

    pub(super) fn available() -> bool {
        static AVAILABLE: OnceLock<bool> = OnceLock::new();
        *AVAILABLE.get_or_init(|| {
            std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512bw")
        })
    }

    #[derive(Clone, Copy)]
    enum Fin {
        None,
        Bias(*const f32),
        BiasRelu(*const f32),
    }

    fn fin(epilogue: Epilogue<'_>, last_pass: bool) -> Fin {
        match (epilogue, last_pass) {
            (_, false) | (Epilogue::None, true) => Fin::None,
            (Epilogue::Bias(b), true) => Fin::Bias(b.as_ptr()),
            (Epilogue::BiasRelu(b), true) => Fin::BiasRelu(b.as_ptr()),
        }
    }

    fn mask_for(cols_left: usize) -> __mmask16 {
        if cols_left >= 16 {
            0xFFFF
        } else {
            ((1u32 << cols_left) - 1) as __mmask16
        }
    }

    /// Adds the epilogue and stores `NV` vectors of one output row. `col` is the column of the
    /// first vector (for the bias).
    #[inline(always)]
    unsafe fn store_row<const NV: usize>(
        acc: &[__m512; NV],
        dst: *mut f32,
        masks: &[__mmask16; NV],
        accumulate: bool,
        fin: Fin,
        col: usize,
    ) {
        for v in 0..NV {
            let p = dst.add(16 * v);
            let mut x = acc[v];
            if accumulate {
                x = _mm512_add_ps(_mm512_maskz_loadu_ps(masks[v], p), x);
            }
            match fin {
                Fin::None => {}
                Fin::Bias(b) => {
                    x = _mm512_add_ps(x, _mm512_maskz_loadu_ps(masks[v], b.add(col + 16 * v)));
                }
                Fin::BiasRelu(b) => {
                    x = _mm512_add_ps(x, _mm512_maskz_loadu_ps(masks[v], b.add(col + 16 * v)));
                    // MAXPS returns its second operand when either is NaN: NaN survives.
                    x = _mm512_max_ps(_mm512_setzero_ps(), x);
                }
            }
            _mm512_mask_storeu_ps(p, masks[v], x);
        }
    }

    /// One `MR × 16·NV` tile of `C`: `kc` steps of broadcast-`A` times row-of-`B`.
    /// `a_rows[r]` is the offset of row `r`'s first element (clamped to a valid row when the
    /// tile overhangs `m`), `rows` how many rows are real.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn tile<const MR: usize, const NV: usize>(
        kc: usize,
        a: *const f32,
        a_rows: &[usize; MR],
        csa: usize,
        b: *const f32,
        ldb: usize,
        masks: &[__mmask16; NV],
        c: *mut f32,
        ldc: usize,
        rows: usize,
        accumulate: bool,
        fin: Fin,
        col: usize,
    ) {
        let mut acc = [[_mm512_setzero_ps(); NV]; MR];
        let mut ap: [*const f32; MR] = [a; MR];
        for r in 0..MR {
            ap[r] = a.add(a_rows[r]);
        }
        let mut bp = b;
        for _ in 0..kc {
            let mut bv = [_mm512_setzero_ps(); NV];
            for v in 0..NV {
                bv[v] = _mm512_maskz_loadu_ps(masks[v], bp.add(16 * v));
            }
            for r in 0..MR {
                let x = _mm512_set1_ps(*ap[r]);
                for v in 0..NV {
                    acc[r][v] = _mm512_fmadd_ps(x, bv[v], acc[r][v]);
                }
                ap[r] = ap[r].add(csa);
            }
            bp = bp.add(ldb);
        }
        for (r, row) in acc.iter().enumerate().take(rows) {
            store_row::<NV>(row, c.add(r * ldc), masks, accumulate, fin, col);
        }
    }

    /// Runs one column strip of width `16·NV` (or less, masked) over all rows of `A` for one
    /// depth pass.
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn strip<const MR: usize, const NV: usize>(
        m: usize,
        width: usize,
        kc: usize,
        a: *const f32,
        rsa: usize,
        csa: usize,
        b: *const f32,
        ldb: usize,
        c: *mut f32,
        ldc: usize,
        accumulate: bool,
        fin: Fin,
        col: usize,
    ) {
        let mut masks = [0 as __mmask16; NV];
        for (v, mask) in masks.iter_mut().enumerate() {
            *mask = mask_for(width.saturating_sub(16 * v));
        }
        let mut i = 0;
        while i < m {
            let rows = (m - i).min(MR);
            let mut a_rows = [0usize; MR];
            for (r, off) in a_rows.iter_mut().enumerate() {
                *off = (i + r.min(rows - 1)) * rsa;
            }
            tile::<MR, NV>(
                kc,
                a,
                &a_rows,
                csa,
                b,
                ldb,
                &masks,
                c.add(i * ldc),
                ldc,
                rows,
                accumulate,
                fin,
                col,
            );
            i += MR;
        }
    }

    /// # Safety
    /// AVX-512F must be available, and `a`, `b`, `c` must hold every element addressed by the
    /// shape (asserted by `super::gemm`).
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn gemm(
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
        let cp = c.as_mut_ptr();
        let depth = depth_for(n);
        let mut p0 = 0;
        while p0 < k {
            let kc = depth.min(k - p0);
            let last = p0 + kc == k;
            let acc = accumulate || p0 > 0;
            let f = fin(epilogue, last);
            let ap = a.data.as_ptr().add(p0 * a.cs);
            let bp = b.as_ptr().add(p0 * ldb);
            let mut j = 0;
            while j < n {
                let width = (n - j).min(64);
                let bj = bp.add(j);
                let cj = cp.add(j);
                match width.div_ceil(16) {
                    4 => strip::<6, 4>(m, width, kc, ap, a.rs, a.cs, bj, ldb, cj, ldc, acc, f, j),
                    3 => strip::<8, 3>(m, width, kc, ap, a.rs, a.cs, bj, ldb, cj, ldc, acc, f, j),
                    2 => strip::<12, 2>(m, width, kc, ap, a.rs, a.cs, bj, ldb, cj, ldc, acc, f, j),
                    _ => strip::<12, 1>(m, width, kc, ap, a.rs, a.cs, bj, ldb, cj, ldc, acc, f, j),
                }
                j += width;
            }
            p0 += kc;
        }
    }

    #[inline(always)]
    unsafe fn hsum(x: __m512) -> f32 {
        _mm512_reduce_add_ps(x)
    }

    /// One `RA × RB` tile of `A·Bᵀ`: vector partial sums along `k`, reduced at the end.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn nt_tile<const RA: usize, const RB: usize>(
        k: usize,
        a: *const f32,
        a_rows: &[usize; RA],
        b: *const f32,
        b_rows: &[usize; RB],
        c: *mut f32,
        ldc: usize,
        rows: usize,
        cols: usize,
        accumulate: bool,
        fin: Fin,
        col: usize,
    ) {
        let mut acc = [[_mm512_setzero_ps(); RB]; RA];
        let mut p = 0;
        while p < k {
            let mask = mask_for(k - p);
            let mut bv = [_mm512_setzero_ps(); RB];
            for q in 0..RB {
                bv[q] = _mm512_maskz_loadu_ps(mask, b.add(b_rows[q] + p));
            }
            for r in 0..RA {
                let x = _mm512_maskz_loadu_ps(mask, a.add(a_rows[r] + p));
                for q in 0..RB {
                    acc[r][q] = _mm512_fmadd_ps(x, bv[q], acc[r][q]);
                }
            }
            p += 16;
        }
        for (r, sums) in acc.iter().enumerate().take(rows) {
            let dst = c.add(r * ldc);
            for (q, &sum) in sums.iter().enumerate().take(cols) {
                let mut x = hsum(sum);
                if accumulate {
                    x += *dst.add(q);
                }
                match fin {
                    Fin::None => {}
                    Fin::Bias(bias) => x += *bias.add(col + q),
                    Fin::BiasRelu(bias) => x = super::relu(x + *bias.add(col + q)),
                }
                *dst.add(q) = x;
            }
        }
    }

    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    unsafe fn nt_run<const RA: usize, const RB: usize>(
        m: usize,
        n: usize,
        k: usize,
        a: *const f32,
        lda: usize,
        b: *const f32,
        ldb: usize,
        c: *mut f32,
        ldc: usize,
        accumulate: bool,
        fin: Fin,
    ) {
        let mut j = 0;
        while j < n {
            let cols = (n - j).min(RB);
            let mut b_rows = [0usize; RB];
            for (q, off) in b_rows.iter_mut().enumerate() {
                *off = (j + q.min(cols - 1)) * ldb;
            }
            let mut i = 0;
            while i < m {
                let rows = (m - i).min(RA);
                let mut a_rows = [0usize; RA];
                for (r, off) in a_rows.iter_mut().enumerate() {
                    *off = (i + r.min(rows - 1)) * lda;
                }
                nt_tile::<RA, RB>(
                    k,
                    a,
                    &a_rows,
                    b,
                    &b_rows,
                    c.add(i * ldc + j),
                    ldc,
                    rows,
                    cols,
                    accumulate,
                    fin,
                    j,
                );
                i += RA;
            }
            j += RB;
        }
    }

    /// # Safety
    /// AVX-512F must be available, and `a`, `b`, `c` must hold every element addressed by the
    /// shape (asserted by `super::gemm_nt`).
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn gemm_nt(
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
        let f = fin(epilogue, true);
        let (ap, bp, cp) = (a.as_ptr(), b.as_ptr(), c.as_mut_ptr());
        if m < 4 {
            nt_run::<1, 8>(m, n, k, ap, lda, bp, ldb, cp, ldc, accumulate, f);
        } else {
            nt_run::<4, 6>(m, n, k, ap, lda, bp, ldb, cp, ldc, accumulate, f);
        }
    }
}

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
