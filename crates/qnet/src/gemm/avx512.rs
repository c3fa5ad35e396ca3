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
