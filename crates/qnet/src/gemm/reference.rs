//! The products as plain loops: the reference every path is tested against.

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
