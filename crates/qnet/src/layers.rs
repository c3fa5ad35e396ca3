//! Forward and backward passes of each layer over a batch held by one thread.
//!
//! Layout: images between layers are NHWC (`[batch, height, width, channels]`), which makes
//! every row of an im2col matrix a few contiguous runs of memory whatever the stride, and makes
//! a convolution's output (`patches × channels`) come straight out of a matrix product. The
//! observation itself stays NCHW `u8` and is unfolded by the first layer. Flat features are
//! `[batch, features]` in PyTorch's order (the flatten layer reorders NHWC into CHW).

use crate::gemm::{gemm, gemm_nt, Epilogue, Strided};
use crate::pool::{Pool, MAX_THREADS};

/// PyTorch's `nn.LayerNorm` default epsilon.
pub const LAYER_NORM_EPS: f32 = 1e-5;

/// Patches unfolded and multiplied per block: a block of im2col rows (at most
/// `PATCH_BLOCK × C·k·k` floats) stays in L2 between being written and being read.
const PATCH_BLOCK: usize = 120;

/// `x / 255.` exactly as PyTorch computes it for a `u8` tensor (an IEEE division in f32).
fn scaled(v: u8) -> f32 {
    f32::from(v) / 255.0
}

/// Whether this CPU has what [`Conv::im2col_u8_avx512`] needs: AVX-512F, BW and VL, and FMA.
#[cfg(target_arch = "x86_64")]
fn u8_runs_available() -> bool {
    static AVAILABLE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AVAILABLE.get_or_init(|| {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("fma")
    })
}

/// Input of a layer: the raw observation for the first layer, features after that.
#[derive(Clone, Copy)]
pub(crate) enum Input<'a> {
    U8(&'a [u8]),
    /// An observation as `f32` on the `u8` scale (0 to 255, NCHW), scaled by `/ 255` as the
    /// PyTorch module scales a float tensor: the perturbed images of a saliency map are not
    /// whole bytes.
    Obs(&'a [f32]),
    F32(&'a [f32]),
}

/// Copies the `k x k` patches of one observation (NCHW) into an im2col row in PyTorch's
/// (c, ky, kx) order, scaling each value with `scale`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn unfold_obs<T: Copy>(
    conv: &Conv,
    image: &[T],
    oy: usize,
    ox: usize,
    row: &mut [f32],
    scale: impl Fn(T) -> f32,
) {
    let (k, s) = (conv.k, conv.s);
    for c in 0..conv.cin {
        for ky in 0..k {
            let src = (c * conv.h + oy * s + ky) * conv.w + ox * s;
            let dst = &mut row[(c * k + ky) * k..(c * k + ky + 1) * k];
            for (d, &v) in dst.iter_mut().zip(&image[src..src + k]) {
                *d = scale(v);
            }
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Conv {
    pub cin: usize,
    pub h: usize,
    pub w: usize,
    pub cout: usize,
    pub k: usize,
    pub s: usize,
    pub oh: usize,
    pub ow: usize,
    pub relu: bool,
    /// Reads the NCHW u8 observation (im2col columns in PyTorch's (c, ky, kx) order) instead
    /// of NHWC features (columns in (ky, kx, c) order).
    pub from_u8: bool,
    pub weight: usize,
    pub bias: usize,
    /// Offset in the net's derived views of `Wt[k·k·cin, cout]` (the weight as the right-hand
    /// operand of the forward product, columns in im2col order) followed by
    /// `Wp[cout, k·k·cin]` (the weight with its columns in im2col order, for the input gradient).
    pub views: usize,
}

impl Conv {
    pub fn kc(&self) -> usize {
        self.cin * self.k * self.k
    }
    pub fn patches(&self) -> usize {
        self.oh * self.ow
    }
    pub fn in_len(&self) -> usize {
        self.cin * self.h * self.w
    }
    /// Patch `p` of a batch's im2col matrix: its image, output row and output column.
    fn patch(&self, p: usize) -> (usize, usize, usize) {
        let (b, q) = (p / self.patches(), p % self.patches());
        (b, q / self.ow, q % self.ow)
    }
    pub fn out_len(&self) -> usize {
        self.cout * self.oh * self.ow
    }
    pub fn views_len(&self) -> usize {
        2 * self.kc() * self.cout
    }

    /// Calls `f(col, torch)` for every column `col` of an im2col row, with `torch` the index
    /// of the same (channel, ky, kx) in a PyTorch weight row `[cin, ky, kx]`. Loops, not
    /// divisions: this runs over every convolution weight twice per update.
    fn for_each_column(&self, mut f: impl FnMut(usize, usize)) {
        let (k, cin) = (self.k, self.cin);
        if self.from_u8 {
            (0..self.kc()).for_each(|c| f(c, c));
            return;
        }
        let mut col = 0;
        for ky in 0..k {
            for kx in 0..k {
                for c in 0..cin {
                    f(col, (c * k + ky) * k + kx);
                    col += 1;
                }
            }
        }
    }

    /// Rewrites the derived weight views from the PyTorch-layout parameters.
    pub fn refresh_views(&self, params: &[f32], views: &mut [f32]) {
        let kc = self.kc();
        let w = &params[self.weight..self.weight + kc * self.cout];
        let (wt, rest) =
            views[self.views..self.views + 2 * kc * self.cout].split_at_mut(kc * self.cout);
        // Two passes, each writing its view sequentially.
        for o in 0..self.cout {
            let (dst, src) = (&mut rest[o * kc..(o + 1) * kc], &w[o * kc..(o + 1) * kc]);
            self.for_each_column(|col, t| dst[col] = src[t]);
        }
        for (col, row) in wt.chunks_exact_mut(self.cout).enumerate() {
            let src = &rest[col..];
            for (o, v) in row.iter_mut().enumerate() {
                *v = src[o * kc];
            }
        }
    }

    /// Unfolds patches `p0..p0+rows` (over the whole batch) into `col`, compiled for the
    /// kernel path's instructions: the u8-to-f32 conversion of the first layer is then done 16
    /// (AVX-512) or 8 (AVX2) lanes at a time instead of the 4 of baseline x86-64 (measured: a
    /// third of a batch-1 action's non-matrix time).
    fn im2col(&self, input: Input<'_>, p0: usize, rows: usize, col: &mut [f32]) {
        #[cfg(target_arch = "x86_64")]
        {
            use crate::kernels::Kernels;
            #[target_feature(enable = "avx512f,avx512bw")]
            fn wide(conv: &Conv, input: Input<'_>, p0: usize, rows: usize, col: &mut [f32]) {
                match input {
                    Input::U8(x) if conv.k <= 8 && u8_runs_available() => {
                        // SAFETY: the CPU has AVX-512F, BW and VL and FMA (checked just above).
                        unsafe { conv.im2col_u8_avx512(x, p0, rows, col) }
                    }
                    _ => conv.im2col_portable(input, p0, rows, col),
                }
            }
            #[target_feature(enable = "avx2,fma")]
            fn avx2(conv: &Conv, input: Input<'_>, p0: usize, rows: usize, col: &mut [f32]) {
                conv.im2col_portable(input, p0, rows, col);
            }
            match crate::kernels::active() {
                Kernels::Avx512 if Kernels::Avx512.available() => {
                    // SAFETY: `wide` only needs AVX-512F/BW, which the CPU has (checked above).
                    unsafe { wide(self, input, p0, rows, col) };
                    return;
                }
                Kernels::Avx2 if Kernels::Avx2.available() => {
                    // SAFETY: `avx2` only needs AVX2 and FMA, which the CPU has (checked above).
                    unsafe { avx2(self, input, p0, rows, col) };
                    return;
                }
                _ => {}
            }
        }
        self.im2col_portable(input, p0, rows, col);
    }

    /// [`Conv::im2col`] of `u8` observations for kernels at most 8 pixels wide: each run of
    /// `k` pixels is a masked load of its `k` bytes, widened to 8 `f32` lanes and divided by
    /// 255, then a masked store of `k` lanes. The division is a multiplication by the nearest
    /// `f32` to 1/255 corrected by one fused multiply-add of the remainder, which gives the
    /// correctly rounded quotient, the very bits of [`scaled`]'s IEEE division, for each of
    /// the 256 byte values (a test checks all of them): a division instruction per run would
    /// cost as much as the scalar loop. On `der`'s first layer, whose unfold was a sixth of a
    /// training step as a scalar loop, see BENCHMARKS.md.
    ///
    /// # Safety
    /// The CPU must support AVX-512F, BW and VL and FMA ([`u8_runs_available`]); `self.k <= 8`.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,fma")]
    unsafe fn im2col_u8_avx512(&self, x: &[u8], p0: usize, rows: usize, col: &mut [f32]) {
        use std::arch::x86_64::*;
        let (kc, k, s) = (self.kc(), self.k, self.s);
        debug_assert!(k <= 8);
        let bytes: __mmask16 = (1u16 << k) - 1;
        let lanes: __mmask8 = ((1u16 << k) - 1) as u8;
        let (reciprocal, divisor) = (_mm256_set1_ps(1.0 / 255.0), _mm256_set1_ps(255.0));
        for (r, row) in col.chunks_exact_mut(kc).take(rows).enumerate() {
            let (b, oy, ox) = self.patch(p0 + r);
            let image = &x[b * self.in_len()..(b + 1) * self.in_len()];
            let mut runs = row.chunks_exact_mut(k);
            for c in 0..self.cin {
                let first = (c * self.h + oy * s) * self.w + ox * s;
                for ky in 0..k {
                    let start = first + ky * self.w;
                    let src = &image[start..start + k];
                    let dst = runs.next().expect("a row holds cin * k runs of k");
                    // SAFETY: `src` and `dst` are slices of `k` elements (bounds checked just
                    // above), and the masks enable exactly lanes `0..k`: a masked-off lane of a
                    // masked load or store never touches memory, so nothing outside the two
                    // slices is read or written. The CPU has the instructions (the caller's
                    // contract).
                    unsafe {
                        let v = _mm_maskz_loadu_epi8(bytes, src.as_ptr().cast());
                        let v = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(v));
                        let q0 = _mm256_mul_ps(v, reciprocal);
                        let remainder = _mm256_fnmadd_ps(q0, divisor, v);
                        let quotient = _mm256_fmadd_ps(remainder, reciprocal, q0);
                        _mm256_mask_storeu_ps(dst.as_mut_ptr(), lanes, quotient);
                    }
                }
            }
        }
    }

    #[inline(always)]
    fn im2col_portable(&self, input: Input<'_>, p0: usize, rows: usize, col: &mut [f32]) {
        let (kc, k, s) = (self.kc(), self.k, self.s);
        for (r, row) in col.chunks_exact_mut(kc).take(rows).enumerate() {
            let (b, oy, ox) = self.patch(p0 + r);
            match input {
                Input::U8(x) => {
                    let image = &x[b * self.in_len()..(b + 1) * self.in_len()];
                    unfold_obs(self, image, oy, ox, row, scaled);
                }
                Input::Obs(x) => {
                    let image = &x[b * self.in_len()..(b + 1) * self.in_len()];
                    unfold_obs(self, image, oy, ox, row, |v: f32| v / 255.0);
                }
                Input::F32(x) => {
                    let image = &x[b * self.in_len()..(b + 1) * self.in_len()];
                    let run = k * self.cin;
                    for ky in 0..k {
                        let src = ((oy * s + ky) * self.w + ox * s) * self.cin;
                        row[ky * run..(ky + 1) * run].copy_from_slice(&image[src..src + run]);
                    }
                }
            }
        }
    }

    /// Adds patches `p0..p0+rows` of an im2col-shaped gradient back onto the NHWC input
    /// gradient (the adjoint of `im2col`).
    fn col2im(&self, dcol: &[f32], p0: usize, rows: usize, dx: &mut [f32]) {
        let (kc, k, s) = (self.kc(), self.k, self.s);
        let run = k * self.cin;
        for (r, row) in dcol.chunks_exact(kc).take(rows).enumerate() {
            let (b, oy, ox) = self.patch(p0 + r);
            let image = &mut dx[b * self.in_len()..(b + 1) * self.in_len()];
            for ky in 0..k {
                let dst = ((oy * s + ky) * self.w + ox * s) * self.cin;
                let src = &row[ky * run..(ky + 1) * run];
                image[dst..dst + run].iter_mut().zip(src).for_each(|(d, v)| *d += v);
            }
        }
    }

    /// `out[n, oh, ow, cout]`. `col` holds one block of the im2col matrix at a time: the
    /// backward pass unfolds the input again rather than keeping the whole matrix (tens of MB
    /// written to and read back from memory, which cost more than unfolding twice in cache).
    #[allow(clippy::too_many_arguments)]
    pub fn forward(
        &self,
        params: &[f32],
        views: &[f32],
        input: Input<'_>,
        n: usize,
        out: &mut [f32],
        col: &mut [f32],
    ) {
        self.forward_rows(params, views, input, 0, n * self.patches(), out, col);
    }

    /// Output rows (patches over the whole batch) `first..first + rows` into `out`, which holds
    /// just those rows: the part of a forward pass one thread takes.
    #[allow(clippy::too_many_arguments)]
    pub fn forward_rows(
        &self,
        params: &[f32],
        views: &[f32],
        input: Input<'_>,
        first: usize,
        rows: usize,
        out: &mut [f32],
        col: &mut [f32],
    ) {
        let (kc, cout) = (self.kc(), self.cout);
        let wt = &views[self.views..self.views + kc * cout];
        let bias = &params[self.bias..self.bias + cout];
        let epilogue = if self.relu { Epilogue::BiasRelu(bias) } else { Epilogue::Bias(bias) };
        let mut done = 0;
        while done < rows {
            let block_rows = PATCH_BLOCK.min(rows - done);
            let p0 = first + done;
            let block = &mut col[..block_rows * kc];
            self.im2col(input, p0, block_rows, block);
            gemm(
                block_rows,
                cout,
                kc,
                Strided::rows(block, kc),
                wt,
                cout,
                &mut out[done * cout..(done + block_rows) * cout],
                cout,
                false,
                epilogue,
            );
            done += block_rows;
        }
    }

    /// Gradients of the weight and bias (written, not added, into `grad`) and, when `dx` is
    /// given, of the input. `dy` is the gradient of the output; with a fused ReLU it is masked
    /// in place first. `input` is the forward pass's input, unfolded again block by block.
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &self,
        views: &[f32],
        n: usize,
        input: Input<'_>,
        out: &[f32],
        dy: &mut [f32],
        dx: Option<&mut [f32]>,
        grad: &mut [f32],
        scratch: &mut [f32],
    ) {
        let (kc, cout) = (self.kc(), self.cout);
        let total = n * self.patches();
        let dy = &mut dy[..total * cout];
        if self.relu {
            relu_mask(&out[..total * cout], dy);
        }
        // dWᵀ[kc, cout] = colᵀ · dy, rows in im2col column order, summed over blocks of patches
        // unfolded into cache. (This orientation keeps the narrow `dy` rows as the vector
        // operand, which stays in L1.)
        let (dwt, block) = scratch.split_at_mut(kc * cout);
        let mut p0 = 0;
        while p0 < total {
            let rows = PATCH_BLOCK.min(total - p0);
            let col = &mut block[..rows * kc];
            self.im2col(input, p0, rows, col);
            gemm(
                kc,
                cout,
                rows,
                Strided::transposed(col, kc),
                &dy[p0 * cout..(p0 + rows) * cout],
                cout,
                dwt,
                cout,
                p0 > 0,
                Epilogue::None,
            );
            p0 += rows;
        }
        let gw = &mut grad[self.weight..self.weight + cout * kc];
        self.for_each_column(|c, t| {
            for o in 0..cout {
                gw[o * kc + t] = dwt[c * cout + o];
            }
        });
        column_sums(dy, cout, &mut grad[self.bias..self.bias + cout]);
        if let Some(dx) = dx {
            let dx = &mut dx[..n * self.in_len()];
            dx.fill(0.0);
            let wp = &views[self.views + kc * cout..self.views + 2 * kc * cout];
            let mut p0 = 0;
            while p0 < total {
                let rows = PATCH_BLOCK.min(total - p0);
                let dcol = &mut block[..rows * kc];
                gemm(
                    rows,
                    kc,
                    cout,
                    Strided::rows(&dy[p0 * cout..], cout),
                    wp,
                    kc,
                    dcol,
                    kc,
                    false,
                    Epilogue::None,
                );
                self.col2im(dcol, p0, rows, dx);
                p0 += rows;
            }
        }
    }

    /// Floats of scratch the backward pass needs (`dWᵀ` and one block of patches).
    pub fn scratch_len(&self) -> usize {
        self.kc() * (self.cout + PATCH_BLOCK)
    }

    /// Floats of `col` a forward pass over `n` images needs: one block of patches.
    pub fn col_len(&self, n: usize) -> usize {
        PATCH_BLOCK.min(n * self.patches()) * self.kc()
    }
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Linear {
    pub fin: usize,
    pub fout: usize,
    pub relu: bool,
    pub weight: usize,
    pub bias: usize,
}

impl Linear {
    pub fn forward(&self, params: &[f32], x: &[f32], n: usize, out: &mut [f32]) {
        let w = &params[self.weight..self.weight + self.fin * self.fout];
        let bias = &params[self.bias..self.bias + self.fout];
        let epilogue = if self.relu { Epilogue::BiasRelu(bias) } else { Epilogue::Bias(bias) };
        gemm_nt(n, self.fout, self.fin, x, self.fin, w, self.fin, out, self.fout, false, epilogue);
    }

    /// Output features `first..first + out.len()` of a single sample: the part of a batch-1
    /// forward pass one thread takes (each thread then streams only its rows of the weight).
    pub fn forward_features(&self, params: &[f32], x: &[f32], first: usize, out: &mut [f32]) {
        let cols = out.len();
        let w = &params[self.weight + first * self.fin..self.weight + (first + cols) * self.fin];
        let bias = &params[self.bias + first..self.bias + first + cols];
        let epilogue = if self.relu { Epilogue::BiasRelu(bias) } else { Epilogue::Bias(bias) };
        gemm_nt(1, cols, self.fin, x, self.fin, w, self.fin, out, cols, false, epilogue);
    }

    /// Writes the weight and bias gradients into `grad`; writes (or, with `add_dx`, adds) the
    /// input gradient into `dx` when given.
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &self,
        params: &[f32],
        n: usize,
        x: &[f32],
        out: &[f32],
        dy: &mut [f32],
        dx: Option<(&mut [f32], bool)>,
        grad: &mut [f32],
    ) {
        let w = &params[self.weight..self.weight + self.fin * self.fout];
        self.backward_with(w, n, x, out, dy, dx, grad);
    }

    /// [`Linear::backward`] with the weight the forward pass used given as `w` (`[fout, fin]`):
    /// a noisy layer's effective weight, which is not a parameter. Gradients still go to the
    /// offsets `weight` and `bias` of `grad`.
    #[allow(clippy::too_many_arguments)]
    pub fn backward_with(
        &self,
        w: &[f32],
        n: usize,
        x: &[f32],
        out: &[f32],
        dy: &mut [f32],
        dx: Option<(&mut [f32], bool)>,
        grad: &mut [f32],
    ) {
        let (fin, fout) = (self.fin, self.fout);
        let dy = &mut dy[..n * fout];
        if self.relu {
            relu_mask(&out[..n * fout], dy);
        }
        let gw = &mut grad[self.weight..self.weight + fin * fout];
        gemm(fout, fin, n, Strided::transposed(dy, fout), x, fin, gw, fin, false, Epilogue::None);
        column_sums(dy, fout, &mut grad[self.bias..self.bias + fout]);
        if let Some((dx, add)) = dx {
            gemm(n, fin, fout, Strided::rows(dy, fout), w, fin, dx, fin, add, Epilogue::None);
        }
    }
}

/// `f(x) = sgn(x)·√|x|`, the factorised-noise transform of Fortunato et al. (2018), as Kaixhin's
/// `x.sign().mul_(x.abs().sqrt_())` computes it (f(0) = 0).
#[inline]
pub(crate) fn scale_noise(x: f32) -> f32 {
    let s = if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    };
    s * x.abs().sqrt()
}

/// A factorised-Gaussian noisy linear layer (Fortunato et al. 2018, Kaixhin's `NoisyLinear`):
/// `W = W_mu + W_sigma ∘ (ε_out ⊗ ε_in)`, `b = b_mu + b_sigma ∘ ε_out`.
///
/// Parameters (`lin.weight`: `weight_mu [fout, fin]` then `weight_sigma`; `lin.bias`: `bias_mu
/// [fout]` then `bias_sigma`) live in the parameter vector; the effective weight and bias and the
/// two noise vectors live in the network's derived views at `views`: `W [fout, fin]`,
/// `b [fout]`, `ε_in [fin]`, `ε_out [fout]`. Materialising `W` once per change of parameters or
/// noise lets the forward and backward passes run the ordinary linear kernels (and rounds
/// `mu + sigma·ε` exactly as PyTorch does on every forward).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Noisy {
    pub lin: Linear,
    pub views: usize,
}

impl Noisy {
    pub fn views_len(&self) -> usize {
        let (fin, fout) = (self.lin.fin, self.lin.fout);
        fin * fout + 2 * fout + fin
    }

    /// The layer as an ordinary linear layer over the effective weights in the views.
    pub fn effective(&self) -> Linear {
        Linear { weight: self.views, bias: self.views + self.lin.fin * self.lin.fout, ..self.lin }
    }

    fn eps_range(&self) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        let (fin, fout) = (self.lin.fin, self.lin.fout);
        let e_in = self.views + fin * fout + fout;
        (e_in..e_in + fin, e_in + fin..e_in + fin + fout)
    }

    /// `(ε_in, ε_out)`.
    pub fn noise<'a>(&self, views: &'a [f32]) -> (&'a [f32], &'a [f32]) {
        let (i, o) = self.eps_range();
        (&views[i], &views[o])
    }

    /// Draws `ε_in = f(n_1..n_fin)` then `ε_out = f(n_fin+1..)` (Kaixhin's order); the caller
    /// then rewrites the effective weights ([`Noisy::refresh`]).
    pub fn draw(&self, views: &mut [f32], normal: &mut dyn FnMut() -> f32) {
        let (i, o) = self.eps_range();
        views[i].iter_mut().for_each(|e| *e = scale_noise(normal()));
        views[o].iter_mut().for_each(|e| *e = scale_noise(normal()));
    }

    /// Sets the noise to given vectors (already transformed) and rewrites the effective weights.
    pub fn set_noise(&self, params: &[f32], views: &mut [f32], e_in: &[f32], e_out: &[f32]) {
        let (i, o) = self.eps_range();
        views[i].copy_from_slice(e_in);
        views[o].copy_from_slice(e_out);
        self.refresh(params, views, None);
    }

    /// Zero noise: the effective weights become the means.
    pub fn clear(&self, params: &[f32], views: &mut [f32]) {
        let (i, o) = self.eps_range();
        views[i].fill(0.0);
        views[o].fill(0.0);
        self.refresh(params, views, None);
    }

    /// `W = mu + sigma ∘ (ε_out[o]·ε_in[i])`, `b = mu + sigma ∘ ε_out`, rounded as PyTorch's
    /// `weight_mu + weight_sigma * epsilon_out.ger(epsilon_in)`. With a pool, the output rows
    /// are divided between its threads: this streams three weight-sized arrays through memory
    /// (measured: about a tenth of a Rainbow update on the Nature torso when single-threaded).
    pub fn refresh(&self, params: &[f32], views: &mut [f32], pool: Option<&Pool>) {
        let (fin, fout) = (self.lin.fin, self.lin.fout);
        let wlen = fin * fout;
        let (w, rest) = views[self.views..self.views + self.views_len()].split_at_mut(wlen);
        let (b, rest) = rest.split_at_mut(fout);
        let (e_in, e_out) = rest.split_at(fin);
        match pool {
            Some(pool) if pool.threads() > 1 && wlen >= 1 << 16 => {
                let t = pool.threads();
                let per = fout.div_ceil(t);
                let mut ws = w.chunks_mut(per * fin);
                let mut bs = b.chunks_mut(per);
                let mut tasks: [(usize, &mut [f32], &mut [f32]); MAX_THREADS] =
                    std::array::from_fn(|k| {
                        (k * per, ws.next().unwrap_or_default(), bs.next().unwrap_or_default())
                    });
                pool.for_each_mut(&mut tasks[..t], |_, (o0, w, b)| {
                    self.refresh_rows(params, *o0, w, b, e_in, e_out)
                });
            }
            _ => self.refresh_rows(params, 0, w, b, e_in, e_out),
        }
    }

    /// [`Noisy::refresh`] of output rows `o0..o0 + b.len()` (`w` holds just those rows).
    fn refresh_rows(
        &self,
        params: &[f32],
        o0: usize,
        w: &mut [f32],
        b: &mut [f32],
        e_in: &[f32],
        e_out: &[f32],
    ) {
        let (fin, fout) = (self.lin.fin, self.lin.fout);
        let wlen = fin * fout;
        let (mu, sigma) = params[self.lin.weight..self.lin.weight + 2 * wlen].split_at(wlen);
        let (bmu, bsigma) = params[self.lin.bias..self.lin.bias + 2 * fout].split_at(fout);
        for (r, bv) in b.iter_mut().enumerate() {
            let o = o0 + r;
            let eo = e_out[o];
            let row = o * fin..(o + 1) * fin;
            for (((wv, &m), &s), &ei) in w[r * fin..(r + 1) * fin]
                .iter_mut()
                .zip(&mu[row.clone()])
                .zip(&sigma[row])
                .zip(e_in)
            {
                *wv = m + s * (eo * ei);
            }
            *bv = bmu[o] + bsigma[o] * eo;
        }
    }

    /// Backward: `d mu = dW`, `d sigma = dW ∘ ε` (biases likewise); the input gradient uses
    /// the effective weight.
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &self,
        views: &[f32],
        n: usize,
        x: &[f32],
        out: &[f32],
        dy: &mut [f32],
        dx: Option<(&mut [f32], bool)>,
        grad: &mut [f32],
    ) {
        let (fin, fout) = (self.lin.fin, self.lin.fout);
        let wlen = fin * fout;
        let w = &views[self.views..self.views + wlen];
        self.lin.backward_with(w, n, x, out, dy, dx, grad);
        let (e_in, e_out) = self.noise(views);
        let (gmu, gsigma) = grad[self.lin.weight..self.lin.weight + 2 * wlen].split_at_mut(wlen);
        for (o, &eo) in e_out.iter().enumerate() {
            let row = o * fin..(o + 1) * fin;
            for ((gs, &gm), &ei) in gsigma[row.clone()].iter_mut().zip(&gmu[row]).zip(e_in) {
                *gs = gm * (eo * ei);
            }
        }
        let (gbmu, gbsigma) = grad[self.lin.bias..self.lin.bias + 2 * fout].split_at_mut(fout);
        for ((gs, &gm), &eo) in gbsigma.iter_mut().zip(gbmu.iter()).zip(e_out) {
            *gs = gm * eo;
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct LayerNorm {
    pub f: usize,
    pub weight: usize,
    pub bias: usize,
}

impl LayerNorm {
    /// `stats` receives each sample's mean and 1/std for the backward pass.
    pub fn forward(&self, params: &[f32], x: &[f32], n: usize, out: &mut [f32], stats: &mut [f32]) {
        let f = self.f;
        let gamma = &params[self.weight..self.weight + f];
        let beta = &params[self.bias..self.bias + f];
        for b in 0..n {
            let xs = &x[b * f..(b + 1) * f];
            let mean = xs.iter().map(|&v| f64::from(v)).sum::<f64>() / f as f64;
            let var = xs.iter().map(|&v| (f64::from(v) - mean).powi(2)).sum::<f64>() / f as f64;
            let (mean, rstd) =
                (mean as f32, (1.0 / (var + f64::from(LAYER_NORM_EPS)).sqrt()) as f32);
            stats[2 * b] = mean;
            stats[2 * b + 1] = rstd;
            let ys = &mut out[b * f..(b + 1) * f];
            for (((y, &v), &g), &bt) in ys.iter_mut().zip(xs).zip(gamma).zip(beta) {
                *y = (v - mean) * rstd * g + bt;
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &self,
        params: &[f32],
        n: usize,
        x: &[f32],
        stats: &[f32],
        dy: &[f32],
        dx: &mut [f32],
        grad: &mut [f32],
    ) {
        let f = self.f;
        let gamma = &params[self.weight..self.weight + f];
        debug_assert_eq!(self.bias, self.weight + f, "bias is stored right after the weight");
        let (gw, gb) = grad[self.weight..self.weight + 2 * f].split_at_mut(f);
        gw.fill(0.0);
        gb.fill(0.0);
        for b in 0..n {
            let (mean, rstd) = (stats[2 * b], stats[2 * b + 1]);
            let xs = &x[b * f..(b + 1) * f];
            let dys = &dy[b * f..(b + 1) * f];
            let mut sum_g = 0.0f64;
            let mut sum_gx = 0.0f64;
            for i in 0..f {
                let xhat = (xs[i] - mean) * rstd;
                let g = dys[i] * gamma[i];
                gw[i] += dys[i] * xhat;
                gb[i] += dys[i];
                sum_g += f64::from(g);
                sum_gx += f64::from(g * xhat);
            }
            let (mean_g, mean_gx) = ((sum_g / f as f64) as f32, (sum_gx / f as f64) as f32);
            let dxs = &mut dx[b * f..(b + 1) * f];
            for i in 0..f {
                let xhat = (xs[i] - mean) * rstd;
                dxs[i] = rstd * (dys[i] * gamma[i] - mean_g - xhat * mean_gx);
            }
        }
    }
}

/// NHWC image (or the u8 NCHW observation) to flat CHW features.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Flatten {
    pub c: usize,
    pub h: usize,
    pub w: usize,
}

impl Flatten {
    pub fn len(&self) -> usize {
        self.c * self.h * self.w
    }

    pub fn forward(&self, input: Input<'_>, n: usize, out: &mut [f32]) {
        let (len, hw) = (self.len(), self.h * self.w);
        match input {
            Input::U8(x) => {
                for (o, &v) in out[..n * len].iter_mut().zip(&x[..n * len]) {
                    *o = scaled(v);
                }
            }
            Input::Obs(x) => {
                for (o, &v) in out[..n * len].iter_mut().zip(&x[..n * len]) {
                    *o = v / 255.0;
                }
            }
            Input::F32(x) => {
                for b in 0..n {
                    let (src, dst) = (&x[b * len..(b + 1) * len], &mut out[b * len..(b + 1) * len]);
                    for (i, pixel) in src.chunks_exact(self.c).enumerate() {
                        for (c, &v) in pixel.iter().enumerate() {
                            dst[c * hw + i] = v;
                        }
                    }
                }
            }
        }
    }

    pub fn backward(&self, n: usize, dy: &[f32], dx: &mut [f32]) {
        let (len, hw) = (self.len(), self.h * self.w);
        for b in 0..n {
            let (src, dst) = (&dy[b * len..(b + 1) * len], &mut dx[b * len..(b + 1) * len]);
            for (i, pixel) in dst.chunks_exact_mut(self.c).enumerate() {
                for (c, v) in pixel.iter_mut().enumerate() {
                    *v = src[c * hw + i];
                }
            }
        }
    }
}

pub(crate) fn relu_forward(x: &[f32], out: &mut [f32]) {
    out.iter_mut().zip(x).for_each(|(o, &v)| *o = crate::gemm::relu(v));
}

/// Zeroes the gradient where the ReLU output was zero (`y > 0` exactly where its input was).
pub(crate) fn relu_mask(y: &[f32], dy: &mut [f32]) {
    dy.iter_mut().zip(y).for_each(|(d, &v)| {
        if v <= 0.0 {
            *d = 0.0
        }
    });
}

/// `out[j] = Σ_i m[i, j]` for a row-major matrix with `cols` columns.
fn column_sums(m: &[f32], cols: usize, out: &mut [f32]) {
    out.fill(0.0);
    for row in m.chunks_exact(cols) {
        out.iter_mut().zip(row).for_each(|(o, &v)| *o += v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX-512 unfold of `u8` observations writes the very bits of the scalar one, for
    /// the first layers of every network built here (DER's 5x5 stride 5, Nature's 8x8 stride
    /// 4) and odd shapes, across image boundaries inside a block of rows.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx512_unfold_of_bytes_is_the_scalar_one() {
        if !u8_runs_available() {
            eprintln!("skipped: this CPU lacks one of AVX-512F, BW, VL and FMA");
            return;
        }
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        for (cin, h, w, k, s) in
            [(4, 84, 84, 5, 5), (4, 84, 84, 8, 4), (2, 20, 10, 3, 1), (3, 9, 11, 7, 2)]
        {
            let (oh, ow) = ((h - k) / s + 1, (w - k) / s + 1);
            let conv = Conv {
                cin,
                h,
                w,
                cout: 1,
                k,
                s,
                oh,
                ow,
                relu: false,
                from_u8: true,
                weight: 0,
                bias: 0,
                views: 0,
            };
            let batch = 3;
            let obs: Vec<u8> = (0..batch * conv.in_len())
                .map(|_| {
                    seed ^= seed << 13;
                    seed ^= seed >> 7;
                    seed ^= seed << 17;
                    (seed >> 56) as u8
                })
                .collect();
            // Every byte value first, so that each quotient is checked against the division.
            let mut obs = obs;
            for (i, v) in obs.iter_mut().take(256).enumerate() {
                *v = i as u8;
            }
            let total = batch * conv.patches();
            for (p0, rows) in [(0, total), (conv.patches() - 2, 5), (total - 1, 1)] {
                let mut fast = vec![f32::NAN; rows * conv.kc()];
                let mut slow = vec![f32::NAN; rows * conv.kc()];
                // SAFETY: the CPU has AVX-512F, BW and VL (checked above) and k <= 8.
                unsafe { conv.im2col_u8_avx512(&obs, p0, rows, &mut fast) };
                conv.im2col_portable(Input::U8(&obs), p0, rows, &mut slow);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&fast),
                    bits(&slow),
                    "{cin}x{h}x{w}, {k}x{k} stride {s}, rows {p0}+{rows}"
                );
            }
        }
    }
}
