//! The compiled layer plan: each layer of the description placed in the parameter vector,
//! with the ReLUs fused into the layers before them.

use crate::layers::{Conv, Flatten, LayerNorm, Linear, Noisy};
use crate::pool::Pool;
use crate::spec::{Layer, Placed, Shape, Support};

/// One step of the compiled plan. A ReLU directly after a convolution or linear layer is fused
/// into that layer (its output is clamped in the product's epilogue, and its backward masks
/// the incoming gradient), so a standalone `Relu` only remains after other layers.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Op {
    Conv(Conv),
    Linear(Linear),
    /// A noisy linear layer, reading its effective weights from the views.
    Noisy(Noisy),
    LayerNorm(LayerNorm),
    Relu {
        len: usize,
    },
    Flatten(Flatten),
}

impl Op {
    pub(crate) fn out_len(&self) -> usize {
        match self {
            Op::Conv(c) => c.out_len(),
            Op::Linear(l) => l.fout,
            Op::Noisy(z) => z.lin.fout,
            Op::LayerNorm(n) => n.f,
            Op::Relu { len } => *len,
            Op::Flatten(f) => f.len(),
        }
    }

    fn has_params(&self) -> bool {
        matches!(self, Op::Conv(_) | Op::Linear(_) | Op::Noisy(_) | Op::LayerNorm(_))
    }
}

/// The network as a sequence of fused operations: the torso, then one stream (standard head)
/// or two (dueling: value, then advantage).
#[derive(Clone, Debug)]
pub(crate) struct Plan {
    pub torso: Vec<Op>,
    pub streams: Vec<Vec<Op>>,
    pub n_actions: usize,
    /// Atoms per action (1: a scalar head).
    pub atoms: usize,
    pub support: Option<Support>,
    pub obs_len: usize,
    pub views: usize,
    /// Whether any torso op has parameters (if not, the head needs no feature gradient).
    pub(crate) torso_has_params: bool,
    /// The largest per-sample activation, for the gradient buffers.
    pub(crate) max_len: usize,
}

impl Plan {
    pub(crate) fn compile(
        torso: &[Placed],
        streams: &[Vec<Placed>],
        n_actions: usize,
        support: Option<Support>,
        obs_len: usize,
        features: usize,
    ) -> Plan {
        let mut views = 0;
        let mut first = true;
        let mut compile_seq = |layers: &[Placed], views: &mut usize| {
            let mut ops = Vec::new();
            let mut i = 0;
            while i < layers.len() {
                let p = &layers[i];
                let fuse_relu = matches!(p.layer, Layer::Conv2d { .. } | Layer::Linear { .. })
                    && layers.get(i + 1).map(|n| n.layer) == Some(Layer::Relu);
                let op = match (p.layer, p.input, p.output) {
                    (
                        Layer::Conv2d { kernel, stride, .. },
                        Shape::Image { c, h, w },
                        Shape::Image { c: cout, h: oh, w: ow },
                    ) => {
                        let conv = Conv {
                            cin: c,
                            h,
                            w,
                            cout,
                            k: kernel,
                            s: stride,
                            oh,
                            ow,
                            relu: fuse_relu,
                            from_u8: first,
                            weight: p.weight,
                            bias: p.bias,
                            views: *views,
                        };
                        *views += conv.views_len();
                        Op::Conv(conv)
                    }
                    (Layer::Linear { out_features }, Shape::Flat(fin), _) => {
                        let lin = Linear {
                            fin,
                            fout: out_features,
                            relu: fuse_relu,
                            weight: p.weight,
                            bias: p.bias,
                        };
                        if p.noisy {
                            let z = Noisy { lin, views: *views };
                            *views += z.views_len();
                            Op::Noisy(z)
                        } else {
                            Op::Linear(lin)
                        }
                    }
                    (Layer::LayerNorm, Shape::Flat(f), _) => {
                        Op::LayerNorm(LayerNorm { f, weight: p.weight, bias: p.bias })
                    }
                    (Layer::Flatten, Shape::Image { c, h, w }, _) => {
                        Op::Flatten(Flatten { c, h, w })
                    }
                    (Layer::Relu, input, _) => Op::Relu {
                        len: match input {
                            Shape::Image { c, h, w } => c * h * w,
                            Shape::Flat(f) => f,
                        },
                    },
                    (layer, input, _) => unreachable!("spec validation let {layer:?} on {input:?}"),
                };
                first = false;
                ops.push(op);
                i += if fuse_relu { 2 } else { 1 };
            }
            ops
        };
        let torso_ops = compile_seq(torso, &mut views);
        let stream_ops: Vec<Vec<Op>> = streams.iter().map(|s| compile_seq(s, &mut views)).collect();
        let atoms = support.map_or(1, |s| s.atoms);
        let max_len = torso_ops
            .iter()
            .chain(stream_ops.iter().flatten())
            .map(Op::out_len)
            .chain([features, n_actions * atoms])
            .max()
            .unwrap_or(1);
        Plan {
            torso_has_params: torso_ops.iter().any(Op::has_params),
            torso: torso_ops,
            streams: stream_ops,
            n_actions,
            atoms,
            support,
            obs_len,
            views,
            max_len,
        }
    }

    pub(crate) fn dueling(&self) -> bool {
        self.streams.len() == 2
    }

    pub(crate) fn convs(&self) -> impl Iterator<Item = &Conv> {
        self.torso.iter().chain(self.streams.iter().flatten()).filter_map(|op| match op {
            Op::Conv(c) => Some(c),
            _ => None,
        })
    }

    /// The noisy layers, in the order their noise is drawn: the streams' layers in order
    /// (a dueling head's value stream first).
    pub fn noisy(&self) -> impl Iterator<Item = &Noisy> {
        self.streams.iter().flatten().filter_map(|op| match op {
            Op::Noisy(z) => Some(z),
            _ => None,
        })
    }

    /// Rewrites the derived views from the parameters: convolution weight layouts and the
    /// effective weights of noisy layers (with their current noise; on `pool`'s threads).
    pub fn refresh_views(&self, params: &[f32], views: &mut [f32], pool: Option<&Pool>) {
        for conv in self.convs() {
            conv.refresh_views(params, views);
        }
        for z in self.noisy() {
            z.refresh(params, views, pool);
        }
    }
}
