//! Optimizers with the arithmetic of PyTorch's single-tensor (`foreach=False`) code paths, step
//! by step in the same order, so that parameters track PyTorch's to float rounding.

use std::path::Path;

use crate::safetensors;
use crate::spec::TensorSpec;
use crate::QnetError;

/// Which optimizer and its hyperparameters. Hyperparameters are `f64` because PyTorch takes
/// them as Python floats and derives per-step constants (`1 - beta1`, bias corrections) in
/// double precision before rounding them to the tensors' f32.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OptimizerConfig {
    /// `torch.optim.Adam(params, lr, betas=(beta1, beta2), eps)` (no weight decay, no amsgrad).
    Adam { lr: f64, beta1: f64, beta2: f64, eps: f64 },
    /// `torch.optim.RMSprop(params, lr, alpha, eps, momentum=momentum, centered=centered)`.
    RmsProp { lr: f64, alpha: f64, eps: f64, momentum: f64, centered: bool },
    /// The RMSProp of DeepMind's Nature DQN (Mnih et al. 2015, and its Lua code): running
    /// averages `g` of the gradient and `n` of its square with weight `decay`, and
    /// `θ -= lr · grad / sqrt(n - g² + min_squared_gradient)`.
    DeepMindRmsProp { lr: f64, decay: f64, min_squared_gradient: f64 },
}

impl OptimizerConfig {
    /// Adam with PyTorch's defaults (betas 0.9, 0.999; eps 1e-8).
    pub fn adam(lr: f64) -> Self {
        OptimizerConfig::Adam { lr, beta1: 0.9, beta2: 0.999, eps: 1e-8 }
    }

    /// RMSprop with PyTorch's defaults (alpha 0.99, eps 1e-8, no momentum, not centered).
    pub fn rmsprop(lr: f64) -> Self {
        OptimizerConfig::RmsProp { lr, alpha: 0.99, eps: 1e-8, momentum: 0.0, centered: false }
    }

    /// The Nature paper's settings: lr 2.5e-4, decay 0.95, min squared gradient 0.01.
    pub fn deepmind_nature() -> Self {
        OptimizerConfig::DeepMindRmsProp { lr: 2.5e-4, decay: 0.95, min_squared_gradient: 0.01 }
    }

    fn kind(&self) -> &'static str {
        match self {
            OptimizerConfig::Adam { .. } => "adam",
            OptimizerConfig::RmsProp { .. } => "rmsprop",
            OptimizerConfig::DeepMindRmsProp { .. } => "deepmind_rmsprop",
        }
    }

    /// Names of the per-parameter state buffers, as PyTorch's optimizer state calls them.
    fn buffers(&self) -> &'static [&'static str] {
        match self {
            OptimizerConfig::Adam { .. } => &["exp_avg", "exp_avg_sq"],
            OptimizerConfig::RmsProp { momentum, centered, .. } => {
                match (*momentum > 0.0, *centered) {
                    (false, false) => &["square_avg"],
                    (true, false) => &["square_avg", "momentum_buffer"],
                    (false, true) => &["square_avg", "grad_avg"],
                    (true, true) => &["square_avg", "momentum_buffer", "grad_avg"],
                }
            }
            OptimizerConfig::DeepMindRmsProp { .. } => &["grad_avg", "square_avg"],
        }
    }

    fn describe(&self) -> Vec<(&'static str, String)> {
        match *self {
            OptimizerConfig::Adam { lr, beta1, beta2, eps } => vec![
                ("lr", lr.to_string()),
                ("beta1", beta1.to_string()),
                ("beta2", beta2.to_string()),
                ("eps", eps.to_string()),
            ],
            OptimizerConfig::RmsProp { lr, alpha, eps, momentum, centered } => vec![
                ("lr", lr.to_string()),
                ("alpha", alpha.to_string()),
                ("eps", eps.to_string()),
                ("momentum", momentum.to_string()),
                ("centered", centered.to_string()),
            ],
            OptimizerConfig::DeepMindRmsProp { lr, decay, min_squared_gradient } => vec![
                ("lr", lr.to_string()),
                ("decay", decay.to_string()),
                ("min_squared_gradient", min_squared_gradient.to_string()),
            ],
        }
    }
}

/// Per-step constants, computed once per step in double precision as PyTorch's Python code
/// does before handing them to float kernels.
#[derive(Clone, Copy, Debug)]
pub(crate) enum StepConsts {
    Adam {
        lerp_w: f32,
        beta2: f32,
        one_minus_beta2: f32,
        neg_step_size: f32,
        bc2_sqrt: f32,
        eps: f32,
    },
    RmsProp {
        alpha: f32,
        one_minus_alpha: f32,
        eps: f32,
        momentum: f32,
        centered: bool,
        neg_lr: f32,
    },
    DeepMind {
        decay: f32,
        one_minus_decay: f32,
        min_sq: f32,
        lr: f32,
    },
}

/// The optimizer's state: one buffer per state name, each as long as the parameter vector.
#[derive(Clone, Debug)]
pub struct Optimizer {
    config: OptimizerConfig,
    step: u64,
    pub(crate) state: Vec<Vec<f32>>,
}

/// PyTorch's `torch.lerp(start, end, weight)` in float, including its switch of formula at
/// weight 0.5 (which changes the rounding).
#[inline(always)]
fn lerp(start: f32, end: f32, weight: f32) -> f32 {
    if weight.abs() < 0.5 {
        start + weight * (end - start)
    } else {
        end - (end - start) * (1.0 - weight)
    }
}

/// A state value below `f32::MIN_POSITIVE` (a subnormal) becomes 0.
///
/// Why: the running averages of a parameter whose gradient stays 0 (a unit that never fires)
/// decay geometrically into the subnormal range, and `exp_avg_sq` (`beta2 = 0.999`) takes
/// some 16,000 steps to cross it. Arithmetic on subnormals takes a slow microcode path on x86,
/// which made long training runs several times slower. Flushing changes no parameter: a
/// subnormal `exp_avg` moves its parameter by less than `1.2e-38 / eps * lr`, under half an
/// ulp of any parameter larger than about 1e-26; a subnormal `exp_avg_sq` adds less than
/// `1.1e-19 / sqrt(1 - beta2^t)` to a denominator of at least `eps`, under half its ulp for
/// `eps >= 1e-10`. (The same holds for the RMSProp averages.) PyTorch keeps the subnormals,
/// so its state buffers can differ in those values, never in the parameters. Selecting
/// instead of branching keeps the loops vectorised.
#[inline(always)]
fn flush(x: f32) -> f32 {
    if x.abs() < f32::MIN_POSITIVE {
        0.0
    } else {
        x
    }
}

impl Optimizer {
    pub fn new(config: OptimizerConfig, params: usize) -> Optimizer {
        let state = config.buffers().iter().map(|_| vec![0.0; params]).collect();
        Optimizer { config, step: 0, state }
    }

    pub fn config(&self) -> OptimizerConfig {
        self.config
    }

    /// Steps taken so far (PyTorch's `state['step']`).
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// A state buffer by its PyTorch name (`exp_avg`, `square_avg`, ...), if this optimizer
    /// has it.
    pub fn buffer(&self, name: &str) -> Option<&[f32]> {
        let i = self.config.buffers().iter().position(|b| *b == name)?;
        Some(&self.state[i])
    }

    /// Advances the step counter and returns the constants of the new step.
    pub(crate) fn begin_step(&mut self) -> StepConsts {
        self.step += 1;
        let step = self.step as f64;
        match self.config {
            OptimizerConfig::Adam { lr, beta1, beta2, eps } => {
                let bc1 = 1.0 - beta1.powf(step);
                let bc2 = 1.0 - beta2.powf(step);
                StepConsts::Adam {
                    lerp_w: (1.0 - beta1) as f32,
                    beta2: beta2 as f32,
                    one_minus_beta2: (1.0 - beta2) as f32,
                    neg_step_size: (-(lr / bc1)) as f32,
                    bc2_sqrt: bc2.sqrt() as f32,
                    eps: eps as f32,
                }
            }
            OptimizerConfig::RmsProp { lr, alpha, eps, momentum, centered } => {
                StepConsts::RmsProp {
                    alpha: alpha as f32,
                    one_minus_alpha: (1.0 - alpha) as f32,
                    eps: eps as f32,
                    momentum: momentum as f32,
                    centered,
                    neg_lr: (-lr) as f32,
                }
            }
            OptimizerConfig::DeepMindRmsProp { lr, decay, min_squared_gradient } => {
                StepConsts::DeepMind {
                    decay: decay as f32,
                    one_minus_decay: (1.0 - decay) as f32,
                    min_sq: min_squared_gradient as f32,
                    lr: lr as f32,
                }
            }
        }
    }

    /// Applies one step to `params[..]` given gradients `grad` scaled by `scale` (the
    /// gradient-clipping coefficient, 1 when not clipping). `state` are this range's slices of
    /// the state buffers, in [`OptimizerConfig::buffers`] order.
    pub(crate) fn apply(
        consts: StepConsts,
        params: &mut [f32],
        grad: &[f32],
        scale: f32,
        state: &mut [&mut [f32]],
    ) {
        match consts {
            StepConsts::Adam { lerp_w, beta2, one_minus_beta2, neg_step_size, bc2_sqrt, eps } => {
                let [m, v] = state else { unreachable!("Adam has two buffers") };
                for (((p, &g), m), v) in
                    params.iter_mut().zip(grad).zip(m.iter_mut()).zip(v.iter_mut())
                {
                    let g = g * scale;
                    *m = flush(lerp(*m, g, lerp_w));
                    *v = flush(*v * beta2 + one_minus_beta2 * g * g);
                    let denom = v.sqrt() / bc2_sqrt + eps;
                    *p += neg_step_size * (*m / denom);
                }
            }
            StepConsts::RmsProp { alpha, one_minus_alpha, eps, momentum, centered, neg_lr } => {
                let (sq, rest) = state.split_first_mut().expect("square_avg");
                let (mut buf, rest) = match rest.split_first_mut() {
                    Some((b, r)) if momentum > 0.0 => (Some(&mut **b), r),
                    _ => (None, rest),
                };
                let mut gavg = if centered { rest.first_mut().map(|g| &mut **g) } else { None };
                for i in 0..params.len() {
                    let g = grad[i] * scale;
                    sq[i] = flush(sq[i] * alpha + one_minus_alpha * g * g);
                    let mut avg = match gavg.as_mut() {
                        Some(ga) => {
                            ga[i] = flush(lerp(ga[i], g, one_minus_alpha));
                            (sq[i] + -ga[i] * ga[i]).sqrt()
                        }
                        None => sq[i].sqrt(),
                    };
                    avg += eps;
                    match buf.as_mut() {
                        Some(b) => {
                            b[i] = flush(b[i] * momentum + g / avg);
                            params[i] += neg_lr * b[i];
                        }
                        None => params[i] += neg_lr * (g / avg),
                    }
                }
            }
            StepConsts::DeepMind { decay, one_minus_decay, min_sq, lr } => {
                let [ga, sq] = state else { unreachable!("DeepMind RMSProp has two buffers") };
                for (((p, &g), ga), sq) in
                    params.iter_mut().zip(grad).zip(ga.iter_mut()).zip(sq.iter_mut())
                {
                    let g = g * scale;
                    *ga = flush(*ga * decay + one_minus_decay * g);
                    *sq = flush(*sq * decay + one_minus_decay * (g * g));
                    *p -= lr * g / (*sq - *ga * *ga + min_sq).sqrt();
                }
            }
        }
    }

    /// Saves the state buffers under `{buffer}.{parameter name}` (e.g. `exp_avg.network.0.weight`)
    /// with the optimizer kind, its hyperparameters and the step count in the metadata.
    pub fn save(&self, path: &Path, tensors: &[TensorSpec]) -> Result<durable::Digest, QnetError> {
        let names: Vec<Vec<String>> = self
            .config
            .buffers()
            .iter()
            .map(|b| tensors.iter().map(|t| format!("{b}.{}", t.name)).collect())
            .collect();
        let mut list: Vec<(&str, &[usize], &[f32])> = Vec::new();
        for (buf, names) in self.state.iter().zip(&names) {
            for (t, name) in tensors.iter().zip(names) {
                list.push((name.as_str(), t.shape.as_slice(), &buf[t.range()]));
            }
        }
        let mut meta =
            vec![("optimizer", self.config.kind().to_string()), ("step", self.step.to_string())];
        meta.extend(self.config.describe());
        safetensors::write(path, &list, &meta)
    }

    /// Restores state saved by [`Optimizer::save`] for the same optimizer kind and network.
    /// Hyperparameters come from this optimizer's configuration, not from the file, so that a
    /// resumed run may change them.
    pub fn load(&mut self, path: &Path, tensors: &[TensorSpec]) -> Result<(), QnetError> {
        let file = safetensors::File::read(path)?;
        let bad = |message: String| QnetError::OptimizerState { path: path.to_path_buf(), message };
        let kind = file
            .metadata("optimizer")
            .ok_or_else(|| bad("no `optimizer` in the metadata".into()))?;
        if kind != self.config.kind() {
            return Err(bad(format!(
                "the file holds {kind} state, this optimizer is {}",
                self.config.kind()
            )));
        }
        let step: u64 = file
            .metadata("step")
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| bad("no integer `step` in the metadata".into()))?;
        let buffers = self.config.buffers();
        let names: Vec<String> = buffers
            .iter()
            .flat_map(|b| tensors.iter().map(move |t| format!("{b}.{}", t.name)))
            .collect();
        file.expect_only(names.iter().map(String::as_str))?;
        let mut state = self.state.clone();
        for (buf, b) in state.iter_mut().zip(buffers) {
            for t in tensors {
                file.read_f32(&format!("{b}.{}", t.name), &t.shape, &mut buf[t.range()])?;
            }
        }
        self.state = state;
        self.step = step;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lerp_switches_formula_at_one_half_like_torch() {
        assert_eq!(lerp(1.0, 3.0, 0.25), 1.5);
        assert_eq!(lerp(1.0, 3.0, 0.75), 2.5);
    }

    #[test]
    fn first_adam_step_moves_each_parameter_by_about_lr() {
        let mut opt = Optimizer::new(OptimizerConfig::adam(0.01), 3);
        let consts = opt.begin_step();
        let mut p = [1.0f32, 1.0, 1.0];
        let [a, b] = &mut opt.state[..] else { unreachable!() };
        Optimizer::apply(consts, &mut p, &[0.5, -2.0, 0.0], 1.0, &mut [a, b]);
        assert!((p[0] - 0.99).abs() < 1e-6 && (p[1] - 1.01).abs() < 1e-6 && p[2] == 1.0, "{p:?}");
    }

    /// Gradients that stop (a dead unit) let the averages decay through the subnormal range:
    /// the state is flushed to 0 there, and the parameters stay bit-identical to the same
    /// arithmetic without flushing.
    #[test]
    fn decaying_averages_are_flushed_without_changing_parameters() {
        let configs = [
            OptimizerConfig::adam(1e-4),
            OptimizerConfig::RmsProp {
                lr: 1e-4,
                alpha: 0.99,
                eps: 1e-8,
                momentum: 0.9,
                centered: true,
            },
            OptimizerConfig::DeepMindRmsProp {
                lr: 2.5e-4,
                decay: 0.95,
                min_squared_gradient: 0.01,
            },
        ];
        for config in configs {
            let mut opt = Optimizer::new(config, 3);
            let mut p = [0.3f32, -0.02, 0.7];
            let mut reference = ReferenceStep::new(config);
            let mut q = p;
            for t in 0..40_000 {
                let g = if t < 3 { [1e-3, -2e-2, 0.5] } else { [0.0; 3] };
                let consts = opt.begin_step();
                let mut bufs: Vec<&mut [f32]> = opt.state.iter_mut().map(|b| &mut b[..]).collect();
                Optimizer::apply(consts, &mut p, &g, 1.0, &mut bufs);
                reference.step(&mut q, &g, t as f64 + 1.0);
            }
            assert_eq!(p.map(f32::to_bits), q.map(f32::to_bits), "{config:?}: parameters");
            for b in &opt.state {
                assert!(b.iter().all(|&x| x == 0.0 || x.is_normal()), "{config:?}: {b:?}");
            }
            assert!(reference.saw_subnormal, "{config:?}: the unflushed run never went subnormal");
        }
    }

    /// The optimizers' arithmetic without flushing, as PyTorch does it.
    struct ReferenceStep {
        config: OptimizerConfig,
        state: [[f32; 3]; 3],
        saw_subnormal: bool,
    }

    impl ReferenceStep {
        fn new(config: OptimizerConfig) -> Self {
            ReferenceStep { config, state: [[0.0; 3]; 3], saw_subnormal: false }
        }

        fn step(&mut self, p: &mut [f32; 3], g: &[f32; 3], t: f64) {
            let [a, b, c] = &mut self.state;
            for i in 0..3 {
                match self.config {
                    OptimizerConfig::Adam { lr, beta1, beta2, eps } => {
                        a[i] = lerp(a[i], g[i], (1.0 - beta1) as f32);
                        b[i] = b[i] * beta2 as f32 + (1.0 - beta2) as f32 * g[i] * g[i];
                        let bc2 = ((1.0 - beta2.powf(t)).sqrt()) as f32;
                        let denom = b[i].sqrt() / bc2 + eps as f32;
                        p[i] += (-(lr / (1.0 - beta1.powf(t)))) as f32 * (a[i] / denom);
                    }
                    OptimizerConfig::RmsProp { lr, alpha, eps, momentum, .. } => {
                        let (alpha, one) = (alpha as f32, (1.0 - alpha) as f32);
                        a[i] = a[i] * alpha + one * g[i] * g[i];
                        c[i] = lerp(c[i], g[i], one);
                        let avg = (a[i] + -c[i] * c[i]).sqrt() + eps as f32;
                        b[i] = b[i] * momentum as f32 + g[i] / avg;
                        p[i] += (-lr) as f32 * b[i];
                    }
                    OptimizerConfig::DeepMindRmsProp { lr, decay, min_squared_gradient } => {
                        let (d, one) = (decay as f32, (1.0 - decay) as f32);
                        a[i] = a[i] * d + one * g[i];
                        b[i] = b[i] * d + one * (g[i] * g[i]);
                        p[i] -= lr as f32 * g[i]
                            / (b[i] - a[i] * a[i] + min_squared_gradient as f32).sqrt();
                    }
                }
            }
            self.saw_subnormal |= self.state.iter().flatten().any(|x| x.is_subnormal());
        }
    }
}
