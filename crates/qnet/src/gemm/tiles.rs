//! The register tiles of every path but `avx512`, in plain Rust: fixed-size accumulator arrays
//! that the compiler keeps in vector registers (checked by the benchmarks: see BENCHMARKS.md).
//! Each path instantiates them with its own tile sizes and compiles them for its target
//! features; `F` says whether `f32::mul_add` is one instruction there (AVX2+FMA, and aarch64,
//! where NEON and FMA are baseline) or must be a multiply and an add (baseline x86-64, where
//! `mul_add` would be a call into libm).
//!
//! The only `unsafe` is in the innermost loop of the `A·B` tile, which reads through indices
//! bounded by slices checked once per tile (each block says why it is in bounds).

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
        let bv: [&[f32; L]; RB] =
            std::array::from_fn(|q| unsafe { &*(rows_of_b[q].as_ptr().add(p) as *const [f32; L]) });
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

/// One path's two entry points, `gemm` and `gemm_nt`: the tiles above at the path's sizes
/// (`A·B` tiles `MR × NC`; `A·Bᵀ` tiles `RA × RB` of `L` lanes, and a one-row tile for fewer
/// than 4 rows), compiled for its target features. With `features`, the entry points are
/// `unsafe`: the caller must have checked that the CPU has them (the code itself is safe Rust).
/// A new path is one invocation here, its [`crate::kernels::Kernels`] variant and its arm in
/// `gemm::on_path!`.
macro_rules! path {
    (
        $(#[$doc:meta])* $name:ident $(, features = $features:literal)?:
        gemm <$mr:literal, $nc:literal>,
        gemm_nt <$ra:literal, $rb:literal> and <1, $rb1:literal>, lanes $l:literal, fma $f:literal
    ) => {
        $(#[$doc])*
        #[allow(clippy::too_many_arguments, dead_code)]
        pub(crate) mod $name {
            use super::super::{Epilogue, Strided};

            path!(@fn $($features)?; gemm(
                m: usize, n: usize, k: usize, a: Strided<'_>, b: &[f32], ldb: usize,
                c: &mut [f32], ldc: usize, accumulate: bool, epilogue: Epilogue<'_>,
            ) {
                super::gemm::<$mr, $nc, $f>(m, n, k, a, b, ldb, c, ldc, accumulate, epilogue);
            });

            path!(@fn $($features)?; gemm_nt(
                m: usize, n: usize, k: usize, a: &[f32], lda: usize, b: &[f32], ldb: usize,
                c: &mut [f32], ldc: usize, accumulate: bool, epilogue: Epilogue<'_>,
            ) {
                if m < 4 {
                    super::gemm_nt::<1, $rb1, $l, $f>(
                        m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue,
                    );
                } else {
                    super::gemm_nt::<$ra, $rb, $l, $f>(
                        m, n, k, a, lda, b, ldb, c, ldc, accumulate, epilogue,
                    );
                }
            });
        }
    };
    (@fn; $name:ident($($args:tt)*) $body:block) => {
        pub(crate) fn $name($($args)*) $body
    };
    (@fn $features:literal; $name:ident($($args:tt)*) $body:block) => {
        /// # Safety
        /// The CPU must support the path's target features (the only requirement).
        #[target_feature(enable = $features)]
        pub(crate) unsafe fn $name($($args)*) $body
    };
}

path!(
    #[cfg(target_arch = "x86_64")]
    /// The `avx2` path: the tiles compiled for AVX2 and FMA. 6 × 16 for `A·B` (12 accumulator
    /// registers of 8 lanes), 3 × 3 of 8 lanes for `A·Bᵀ`, 1 × 6 for a single row.
    avx2, features = "avx2,fma": gemm<6, 16>, gemm_nt<3, 3> and <1, 6>, lanes 8, fma true
);

path!(
    /// The `neon` path (aarch64, where NEON and FMA are baseline): 32 registers of 4 lanes, so
    /// 6 × 16 tiles (24 accumulators) and 4 × 6 for `A·Bᵀ`.
    neon: gemm<6, 16>, gemm_nt<4, 6> and <1, 8>, lanes 4, fma true
);

path!(
    /// The `portable` path at the baseline target (SSE2's 16 registers of 4 lanes on x86-64):
    /// 4 × 8 tiles and 4 × 3 of 4 lanes, multiply and add apart.
    portable: gemm<4, 8>, gemm_nt<4, 3> and <1, 8>, lanes 4, fma false
);
