//! A thread's buffers for a forward and a backward pass, and the passes over the plan.

use crate::layers::{relu_forward, relu_mask, Input};
use crate::pool::{Pool, MAX_THREADS};

use super::plan::{Op, Plan};

/// Per-layer buffers of one thread's forward pass, kept for its backward pass.
#[derive(Clone, Debug, Default)]
struct Slot {
    out: Vec<f32>,
    /// Per-sample mean and 1/std of a layer norm.
    stats: Vec<f32>,
}

/// All buffers one thread needs to run the network forward and backward on up to `cap`
/// samples, allocated once.
#[derive(Clone, Debug)]
pub(crate) struct Tape {
    cap: usize,
    keep: bool,
    torso: Vec<Slot>,
    streams: Vec<Vec<Slot>>,
    /// Q-values of the last forward pass, `[n, n_actions]` (expectations for a distributional
    /// head).
    pub q: Vec<f32>,
    /// A distributional head's logits and probabilities of the last forward pass,
    /// `[n, n_actions, atoms]` (empty for a scalar head).
    pub logits: Vec<f32>,
    pub probs: Vec<f32>,
    scratch: Vec<f32>,
    /// One im2col block per thread of a parallel forward pass (the first is `scratch`'s twin).
    thread_scratch: Vec<Vec<f32>>,
    ga: Vec<f32>,
    gb: Vec<f32>,
    dfeat: Vec<f32>,
}

impl Tape {
    /// `keep`: whether this tape must support backward passes (it then holds gradient buffers;
    /// convolutions unfold their input again on the way back instead of keeping it unfolded).
    /// `threads`: for how many threads of a parallel (acting) forward pass to hold scratch.
    pub fn new(plan: &Plan, cap: usize, keep: bool, threads: usize) -> Tape {
        let mut scratch = 1;
        let mut slots = |ops: &[Op]| -> Vec<Slot> {
            ops.iter()
                .map(|op| {
                    let mut slot = Slot { out: vec![0.0; cap * op.out_len()], ..Slot::default() };
                    match op {
                        Op::Conv(c) => scratch = scratch.max(c.scratch_len()).max(c.col_len(cap)),
                        Op::LayerNorm(_) => slot.stats = vec![0.0; 2 * cap],
                        _ => {}
                    }
                    slot
                })
                .collect()
        };
        let torso = slots(&plan.torso);
        let streams = plan.streams.iter().map(|s| slots(s)).collect();
        let grad_len = if keep { cap * plan.max_len } else { 0 };
        let scratch = scratch.max(grad_len);
        Tape {
            cap,
            keep,
            torso,
            streams,
            q: vec![0.0; cap * plan.n_actions],
            logits: vec![0.0; if plan.atoms > 1 { cap * plan.n_actions * plan.atoms } else { 0 }],
            probs: vec![0.0; if plan.atoms > 1 { cap * plan.n_actions * plan.atoms } else { 0 }],
            thread_scratch: if threads > 1 {
                vec![vec![0.0; scratch]; threads]
            } else {
                Vec::new()
            },
            scratch: vec![0.0; scratch],
            ga: vec![0.0; grad_len],
            gb: vec![0.0; grad_len],
            dfeat: vec![0.0; grad_len],
        }
    }

    pub fn cap(&self) -> usize {
        self.cap
    }
}

fn f32s(x: Input<'_>) -> &[f32] {
    match x {
        Input::F32(v) => v,
        Input::U8(_) | Input::Obs(_) => {
            unreachable!("only Conv2d and Flatten read the observation")
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn forward_op(
    op: &Op,
    x: Input<'_>,
    slot: &mut Slot,
    n: usize,
    params: &[f32],
    views: &[f32],
    scratch: &mut [f32],
) {
    match op {
        Op::Conv(c) => c.forward(params, views, x, n, &mut slot.out, scratch),
        Op::Linear(l) => l.forward(params, f32s(x), n, &mut slot.out),
        Op::Noisy(z) => z.effective().forward(views, f32s(x), n, &mut slot.out),
        Op::LayerNorm(ln) => ln.forward(params, f32s(x), n, &mut slot.out, &mut slot.stats),
        Op::Relu { len } => relu_forward(&f32s(x)[..n * len], &mut slot.out[..n * len]),
        Op::Flatten(f) => f.forward(x, n, &mut slot.out),
    }
}

#[allow(clippy::too_many_arguments)]
fn forward_ops(
    ops: &[Op],
    slots: &mut [Slot],
    input: Input<'_>,
    n: usize,
    params: &[f32],
    views: &[f32],
    scratch: &mut [f32],
) {
    for (i, op) in ops.iter().enumerate() {
        let (done, rest) = slots.split_at_mut(i);
        let x = match done.last() {
            Some(prev) => Input::F32(&prev.out),
            None => input,
        };
        forward_op(op, x, &mut rest[0], n, params, views, scratch);
    }
}

/// The forward pass of acting, spread over the pool's threads: a convolution's output rows and
/// a linear layer's outputs (its features for a single sample, its samples otherwise) are
/// divided between the threads; the small layers run on the calling thread. For one sample
/// this is what pays: the first linear layer's 6 MB of weights are streamed from memory at
/// the bandwidth of two cores instead of one.
#[allow(clippy::too_many_arguments)]
fn forward_ops_parallel(
    ops: &[Op],
    slots: &mut [Slot],
    input: Input<'_>,
    n: usize,
    params: &[f32],
    views: &[f32],
    scratches: &mut [Vec<f32>],
    pool: &Pool,
) {
    let t = pool.threads();
    for (i, op) in ops.iter().enumerate() {
        let (done, rest) = slots.split_at_mut(i);
        let x = match done.last() {
            Some(prev) => Input::F32(&prev.out),
            None => input,
        };
        let slot = &mut rest[0];
        match op {
            Op::Conv(c) => {
                let total = n * c.patches();
                let per = total.div_ceil(t);
                let mut outs = slot.out[..total * c.cout].chunks_mut(per * c.cout);
                let mut cols = scratches.iter_mut();
                let mut tasks: [(usize, &mut [f32], &mut [f32]); MAX_THREADS] =
                    std::array::from_fn(|k| {
                        let col = cols.next().map(|v| &mut v[..]).unwrap_or_default();
                        (k * per, outs.next().unwrap_or_default(), col)
                    });
                pool.for_each_mut(&mut tasks[..t], |_, (first, out, col)| {
                    let rows = out.len() / c.cout;
                    if rows > 0 {
                        c.forward_rows(params, views, x, *first, rows, out, col);
                    }
                });
            }
            Op::Linear(_) | Op::Noisy(_) => {
                let (l, params) = match op {
                    Op::Noisy(z) => (z.effective(), views),
                    Op::Linear(l) => (*l, params),
                    _ => unreachable!(),
                };
                let l = &l;
                let xs = f32s(x);
                // One sample: split the output features; several: split the samples.
                let (per, unit) = if n == 1 {
                    (l.fout.div_ceil(t).div_ceil(16) * 16, 1)
                } else {
                    (n.div_ceil(t), l.fout)
                };
                let mut outs = slot.out[..n * l.fout].chunks_mut(per * unit);
                let mut tasks: [(usize, &mut [f32]); MAX_THREADS] =
                    std::array::from_fn(|k| (k * per, outs.next().unwrap_or_default()));
                pool.for_each_mut(&mut tasks[..t], |_, (first, out)| {
                    if out.is_empty() {
                    } else if n == 1 {
                        l.forward_features(params, xs, *first, out);
                    } else {
                        let rows = out.len() / l.fout;
                        l.forward(params, &xs[*first * l.fin..(*first + rows) * l.fin], rows, out);
                    }
                });
            }
            op => forward_op(op, x, slot, n, params, views, &mut scratches[0]),
        }
    }
}

/// Backward through `ops`: `ga` holds the gradient of the last op's output on entry; the
/// gradient of the sequence's input goes to `dinput` (added when `add_input`) if `want_input`.
#[allow(clippy::too_many_arguments)]
fn backward_ops(
    ops: &[Op],
    slots: &mut [Slot],
    input: Input<'_>,
    n: usize,
    params: &[f32],
    views: &[f32],
    grad: &mut [f32],
    scratch: &mut [f32],
    ga: &mut Vec<f32>,
    gb: &mut Vec<f32>,
    dinput: &mut [f32],
    add_input: bool,
    want_input: bool,
) {
    for i in (0..ops.len()).rev() {
        let (done, rest) = slots.split_at_mut(i);
        let x = match done.last() {
            Some(prev) => Input::F32(&prev.out),
            None => input,
        };
        let slot = &rest[0];
        let first = i == 0;
        let needs_dx = !first || want_input;
        let dx: &mut [f32] = if first { &mut dinput[..] } else { &mut gb[..] };
        let add = first && add_input;
        let xf = || f32s(x);
        match &ops[i] {
            Op::Conv(c) => {
                assert!(!add, "a convolution is never the first op of a head stream");
                let dxo = if needs_dx { Some(&mut dx[..]) } else { None };
                c.backward(views, n, x, &slot.out, ga, dxo, grad, scratch);
            }
            Op::Linear(l) => {
                let dxo = if needs_dx { Some((&mut dx[..], add)) } else { None };
                l.backward(params, n, xf(), &slot.out, ga, dxo, grad);
            }
            Op::Noisy(z) => {
                let dxo = if needs_dx { Some((&mut dx[..], add)) } else { None };
                z.backward(views, n, xf(), &slot.out, ga, dxo, grad);
            }
            Op::LayerNorm(ln) => {
                let len = n * ln.f;
                if needs_dx && !add {
                    ln.backward(params, n, xf(), &slot.stats, ga, &mut dx[..len], grad);
                } else {
                    ln.backward(params, n, xf(), &slot.stats, ga, &mut scratch[..len], grad);
                    if needs_dx {
                        dx[..len].iter_mut().zip(&scratch[..len]).for_each(|(d, s)| *d += s);
                    }
                }
            }
            Op::Relu { len } => {
                if needs_dx {
                    let len = n * len;
                    let (dy, y) = (&ga[..len], &slot.out[..len]);
                    if add {
                        for ((d, &g), &v) in dx[..len].iter_mut().zip(dy).zip(y) {
                            if v > 0.0 {
                                *d += g;
                            }
                        }
                    } else {
                        dx[..len].copy_from_slice(dy);
                        relu_mask(y, &mut dx[..len]);
                    }
                }
            }
            Op::Flatten(f) => {
                if needs_dx {
                    assert!(!add, "a flatten is never the first op of a head stream");
                    f.backward(n, ga, dx);
                }
            }
        }
        if !first {
            std::mem::swap(ga, gb);
        }
    }
}

impl Tape {
    /// Runs the network on `n ≤ cap` observations; Q-values land in `self.q`. With `keep` the
    /// tape holds what `backward` needs.
    #[allow(clippy::too_many_arguments)]
    pub fn forward(
        &mut self,
        plan: &Plan,
        params: &[f32],
        views: &[f32],
        obs: &[u8],
        n: usize,
        keep: bool,
        pool: Option<&Pool>,
    ) {
        self.forward_input(plan, params, views, Input::U8(obs), n, keep, pool);
    }

    /// [`Tape::forward`] on an observation of either kind (`u8`, or `f32` on the `u8` scale).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn forward_input(
        &mut self,
        plan: &Plan,
        params: &[f32],
        views: &[f32],
        obs: Input<'_>,
        n: usize,
        keep: bool,
        pool: Option<&Pool>,
    ) {
        assert!(n <= self.cap && (self.keep || !keep), "tape too small for this pass");
        let Tape { torso, streams, scratch, thread_scratch, q, logits, probs, .. } = self;
        let parallel =
            pool.filter(|p| p.threads() > 1 && !keep && thread_scratch.len() >= p.threads());
        let mut run = |ops: &[Op], slots: &mut [Slot], x: Input<'_>| match parallel {
            Some(pool) => {
                forward_ops_parallel(ops, slots, x, n, params, views, thread_scratch, pool)
            }
            None => forward_ops(ops, slots, x, n, params, views, scratch),
        };
        run(&plan.torso, torso, obs);
        let feats = &torso.last().expect("the torso ends with Flatten").out;
        for (ops, slots) in plan.streams.iter().zip(streams.iter_mut()) {
            run(ops, slots, Input::F32(feats));
        }
        let a = plan.n_actions;
        if let Some(support) = plan.support {
            let k = support.atoms;
            let ak = a * k;
            let logits = &mut logits[..n * ak];
            if plan.dueling() {
                // Kaixhin's `v + a - a.mean(1, keepdim=True)` per atom.
                let (v, adv) = (&streams[0].last().unwrap().out, &streams[1].last().unwrap().out);
                for b in 0..n {
                    let rows = &adv[b * ak..(b + 1) * ak];
                    let vb = &v[b * k..(b + 1) * k];
                    for j in 0..k {
                        let mut sum = 0.0f32;
                        for act in 0..a {
                            sum += rows[act * k + j];
                        }
                        let mean = sum / a as f32;
                        for act in 0..a {
                            logits[b * ak + act * k + j] = vb[j] + rows[act * k + j] - mean;
                        }
                    }
                }
            } else {
                logits.copy_from_slice(&streams[0].last().unwrap().out[..n * ak]);
            }
            for (row, (p, qa)) in
                logits.chunks_exact(k).zip(probs.chunks_exact_mut(k).zip(q[..n * a].iter_mut()))
            {
                crate::td::softmax(row, p);
                *qa = crate::td::expectation(&support, p);
            }
        } else if plan.dueling() {
            let (v, adv) = (&streams[0].last().unwrap().out, &streams[1].last().unwrap().out);
            for b in 0..n {
                let row = &adv[b * a..(b + 1) * a];
                let mean = row.iter().sum::<f32>() / a as f32;
                for (qa, &x) in q[b * a..(b + 1) * a].iter_mut().zip(row) {
                    *qa = v[b] + x - mean;
                }
            }
        } else {
            q[..n * a].copy_from_slice(&streams[0].last().unwrap().out[..n * a]);
        }
    }

    /// Backpropagates `dq = ∂loss/∂Q` (`[n, n_actions]`; for a distributional head the gradient
    /// of the combined logits, `[n, n_actions, atoms]`) through the last `forward(.., keep)` and
    /// writes every parameter's gradient into `grad`.
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &mut self,
        plan: &Plan,
        params: &[f32],
        views: &[f32],
        obs: &[u8],
        n: usize,
        dq: &[f32],
        grad: &mut [f32],
    ) {
        assert!(self.keep && n <= self.cap, "tape was not built for backward passes");
        let a = plan.n_actions;
        let Tape { torso, streams, scratch, ga, gb, dfeat, .. } = self;
        let feats = &torso.last().expect("the torso ends with Flatten").out;
        let k = plan.atoms;
        for (s, (ops, slots)) in plan.streams.iter().zip(streams.iter_mut()).enumerate() {
            // Gradient at this stream's output.
            if plan.dueling() && k > 1 {
                // Per atom: the value gets the sum over actions, each advantage its own
                // gradient less the mean over actions.
                let ak = a * k;
                for b in 0..n {
                    let rows = &dq[b * ak..(b + 1) * ak];
                    for j in 0..k {
                        let mut sum = 0.0f32;
                        for act in 0..a {
                            sum += rows[act * k + j];
                        }
                        if s == 0 {
                            ga[b * k + j] = sum;
                        } else {
                            let mean = sum / a as f32;
                            for act in 0..a {
                                ga[b * ak + act * k + j] = rows[act * k + j] - mean;
                            }
                        }
                    }
                }
            } else if plan.dueling() {
                for b in 0..n {
                    let row = &dq[b * a..(b + 1) * a];
                    let sum: f32 = row.iter().sum();
                    if s == 0 {
                        ga[b] = sum;
                    } else {
                        let mean = sum / a as f32;
                        for (g, &d) in ga[b * a..(b + 1) * a].iter_mut().zip(row) {
                            *g = d - mean;
                        }
                    }
                }
            } else {
                ga[..n * a * k].copy_from_slice(&dq[..n * a * k]);
            }
            backward_ops(
                ops,
                slots,
                Input::F32(feats),
                n,
                params,
                views,
                grad,
                scratch,
                ga,
                gb,
                dfeat,
                s > 0,
                plan.torso_has_params,
            );
        }
        if plan.torso_has_params {
            std::mem::swap(ga, dfeat);
            let mut unused = [];
            backward_ops(
                &plan.torso,
                torso,
                Input::U8(obs),
                n,
                params,
                views,
                grad,
                scratch,
                ga,
                gb,
                &mut unused,
                false,
                false,
            );
        }
    }
}
