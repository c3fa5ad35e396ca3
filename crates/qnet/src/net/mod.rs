//! The Q-network: its parameters and what it does with them (act, resample noise, save and
//! load); the compiled layer plan is in [`plan`], the forward and backward passes over it in
//! [`tape`].

use std::path::Path;

use std::sync::Arc;

use crate::layers::Input;
use crate::pool::{Pool, MAX_THREADS};
use crate::rng::Rng;
use crate::safetensors;
use crate::spec::{Head, Layer, NetSpec, Shape, Support, TensorSpec};
use crate::QnetError;

mod plan;
mod tape;

pub(crate) use plan::Plan;
pub(crate) use tape::Tape;

/// A Q-network with its parameters, ready to act.
#[derive(Clone, Debug)]
pub struct QNet {
    spec: NetSpec,
    n_actions: usize,
    tensors: Vec<TensorSpec>,
    /// Per noisy layer (in [`Plan::noisy`] order) the `state_dict` names of its noise buffers,
    /// `weight_epsilon` and `bias_epsilon`.
    noise_names: Vec<[String; 2]>,
    pub(crate) plan: Plan,
    pub(crate) params: Vec<f32>,
    pub(crate) views: Vec<f32>,
    act: Tape,
    /// The noisy layers' effective weights lag behind the parameters (see
    /// [`QNet::params_changed`]); [`QNet::refresh_noisy`] brings them up to date.
    stale: bool,
    /// Threads for acting; `None` acts on the calling thread alone.
    pool: Option<Arc<Pool>>,
}

impl QNet {
    /// A network initialised as PyTorch initialises `nn.Conv2d` and `nn.Linear` (weights and
    /// biases uniform in ±1/√fan_in, which is what `kaiming_uniform_(a=√5)` amounts to) and
    /// `nn.LayerNorm` (weight 1, bias 0), drawn from a generator seeded with `seed`, layer by
    /// layer, weight then bias. A noisy layer draws `weight_mu` then `bias_mu` the same way and
    /// sets `weight_sigma = σ0/√in`, `bias_sigma = σ0/√out` (Kaixhin's `reset_parameters`); its
    /// noise starts at zero (the mean weights) until [`QNet::resample_noise`].
    pub fn new(spec: &NetSpec, n_actions: usize, seed: u64) -> Result<QNet, QnetError> {
        // A bad ATARI_DQN_KERNELS is an error here, before any work.
        crate::kernels::select()?;
        let resolved = spec.resolve(n_actions)?;
        let [c, h, w] = spec.input;
        let plan = Plan::compile(
            &resolved.torso,
            &resolved.streams,
            n_actions,
            spec.distribution,
            c * h * w,
            resolved.features,
        );
        let mut params = vec![0.0; resolved.params];
        let mut rng = Rng::new(seed);
        for p in resolved.torso.iter().chain(resolved.streams.iter().flatten()) {
            let (fan_in, fout) = match (p.layer, p.input, p.output) {
                (
                    Layer::Conv2d { kernel, .. },
                    Shape::Image { c, .. },
                    Shape::Image { c: o, .. },
                ) => (c * kernel * kernel, o),
                (Layer::Linear { out_features }, Shape::Flat(f), _) => (f, out_features),
                (Layer::LayerNorm, Shape::Flat(f), _) => {
                    params[p.weight..p.weight + f].fill(1.0);
                    continue;
                }
                _ => continue,
            };
            let wlen = fan_in * fout;
            let bound = 1.0 / (fan_in as f32).sqrt();
            let weight = &mut params[p.weight..p.weight + wlen];
            weight.iter_mut().for_each(|v| *v = rng.uniform(-bound, bound));
            let bias = &mut params[p.bias..p.bias + fout];
            bias.iter_mut().for_each(|v| *v = rng.uniform(-bound, bound));
            if let (true, Some(sigma0)) = (p.noisy, spec.noisy) {
                // Python computes `std_init / math.sqrt(n)` in double precision.
                let sigma = |n: usize| (f64::from(sigma0) / (n as f64).sqrt()) as f32;
                params[p.weight + wlen..p.weight + 2 * wlen].fill(sigma(fan_in));
                params[p.bias + fout..p.bias + 2 * fout].fill(sigma(fout));
            }
        }
        let mut views = vec![0.0; plan.views];
        plan.refresh_views(&params, &mut views, None);
        let act = Tape::new(&plan, 1, false, 1);
        let noise_names = resolved
            .streams
            .iter()
            .flatten()
            .filter(|p| p.noisy)
            .map(|p| [format!("{}weight_epsilon", p.prefix), format!("{}bias_epsilon", p.prefix)])
            .collect();
        Ok(QNet {
            spec: spec.clone(),
            n_actions,
            tensors: resolved.tensors,
            noise_names,
            plan,
            params,
            views,
            act,
            stale: false,
            pool: None,
        })
    }

    pub fn spec(&self) -> &NetSpec {
        &self.spec
    }

    /// The support of a distributional head, `None` for a scalar one.
    pub fn support(&self) -> Option<Support> {
        self.plan.support
    }

    /// Whether the head has noisy layers ([`NetSpec::noisy`]).
    pub fn is_noisy(&self) -> bool {
        self.plan.noisy().next().is_some()
    }

    /// Draws new noise for every noisy layer from `normal`, which must return standard normal
    /// samples: for each noisy layer in order (the head's linear layers in order; a dueling
    /// head's value stream, then its advantage stream), first `in_features` normals for
    /// `ε_in = f(x)`, then `out_features` for `ε_out`, `f(x) = sgn(x)√|x|` (Kaixhin's
    /// `reset_noise`, layer by layer). The effective weights are rewritten once here, so acting
    /// and updates then run the ordinary linear kernels; nothing is allocated. A network
    /// without noisy layers draws nothing.
    pub fn resample_noise(&mut self, normal: &mut dyn FnMut() -> f32) {
        let QNet { plan, params, views, pool, .. } = self;
        for z in plan.noisy() {
            z.draw(views, normal);
            z.refresh(params, views, pool.as_deref());
        }
        self.stale = false;
    }

    /// Sets every noisy layer's noise to zero, so that the network computes with its mean
    /// weights (what PyTorch's `NoisyLinear` does in `eval()` mode).
    pub fn clear_noise(&mut self) {
        let QNet { plan, params, views, .. } = self;
        for z in plan.noisy() {
            z.clear(params, views);
        }
        self.stale = false;
    }

    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// Bytes of one observation (`C·H·W`).
    pub fn obs_len(&self) -> usize {
        self.plan.obs_len
    }

    /// The parameter tensors in `state_dict` order, with their places in [`QNet::params`]
    /// (the optimizer's view; a noisy network's noise buffers, which [`QNet::save`] also
    /// writes, are not parameters and not listed: see [`NetSpec::noise_buffers`]).
    pub fn tensors(&self) -> &[TensorSpec] {
        &self.tensors
    }

    /// Every parameter, tensor after tensor (see [`QNet::tensors`]).
    pub fn params(&self) -> &[f32] {
        &self.params
    }

    /// One tensor's values by its PyTorch name.
    pub fn tensor(&self, name: &str) -> Option<&[f32]> {
        self.tensors.iter().find(|t| t.name == name).map(|t| &self.params[t.range()])
    }

    /// Replaces every parameter (same order as [`QNet::params`]).
    pub fn set_params(&mut self, values: &[f32]) -> Result<(), QnetError> {
        if values.len() != self.params.len() {
            return Err(QnetError::Argument(format!(
                "set_params got {} values, this network has {} parameters",
                values.len(),
                self.params.len()
            )));
        }
        self.params.copy_from_slice(values);
        self.params_changed();
        Ok(())
    }

    /// Copies `other`'s parameters into this network (a target-network update): a memory copy,
    /// no allocation.
    pub fn copy_from(&mut self, other: &QNet) -> Result<(), QnetError> {
        if self.spec != other.spec || self.n_actions != other.n_actions {
            return Err(QnetError::Argument(
                "copy_from needs two networks of the same description and action count".into(),
            ));
        }
        self.params.copy_from_slice(&other.params);
        self.views.copy_from_slice(&other.views);
        self.stale = other.stale;
        Ok(())
    }

    /// Acts (in [`QNet::q_values`], [`QNet::greedy_action`], ...) on `threads` threads; 1, the
    /// default, acts on the calling thread only. A network inside a [`crate::Learner`] shares
    /// the learner's threads instead.
    pub fn set_threads(&mut self, threads: usize) -> Result<(), QnetError> {
        if threads == 0 || threads > MAX_THREADS {
            return Err(QnetError::Argument(format!(
                "threads must be 1..={MAX_THREADS}, got {threads}"
            )));
        }
        self.use_pool((threads > 1).then(|| Arc::new(Pool::new(threads))));
        Ok(())
    }

    pub(crate) fn use_pool(&mut self, pool: Option<Arc<Pool>>) {
        let threads = pool.as_ref().map_or(1, |p| p.threads());
        self.act = Tape::new(&self.plan, self.act.cap(), false, threads);
        self.pool = pool;
    }

    fn act_forward(&mut self, obs: &[u8], batch: usize) {
        self.refresh_noisy();
        if batch > self.act.cap() {
            let threads = self.pool.as_ref().map_or(1, |p| p.threads());
            self.act = Tape::new(&self.plan, batch, false, threads);
        }
        let pool = self.pool.as_deref();
        self.act.forward(&self.plan, &self.params, &self.views, obs, batch, false, pool);
    }

    /// Brings the derived views up to date after the parameters changed. The convolution
    /// views are rewritten at once; the effective weights of noisy layers only when next used
    /// ([`QNet::refresh_noisy`]), because after an update Rainbow draws new noise (which
    /// rewrites them anyway) before it uses the network again: this saves one pass over the
    /// noisy weights per update.
    pub(crate) fn params_changed(&mut self) {
        for conv in self.plan.convs() {
            conv.refresh_views(&self.params, &mut self.views);
        }
        self.stale = self.plan.noisy().next().is_some();
    }

    /// Rewrites stale effective weights of noisy layers (see [`QNet::params_changed`]); every
    /// path that reads the views calls this first.
    pub(crate) fn refresh_noisy(&mut self) {
        if self.stale {
            for z in self.plan.noisy() {
                z.refresh(&self.params, &mut self.views, self.pool.as_deref());
            }
            self.stale = false;
        }
    }

    fn check_obs(&self, obs: &[u8], batch: usize) -> Result<(), QnetError> {
        if obs.len() != batch * self.plan.obs_len {
            return Err(QnetError::Argument(format!(
                "{} observation bytes for a batch of {batch}, expected {} ({:?} per observation, \
                 u8 NCHW)",
                obs.len(),
                batch * self.plan.obs_len,
                self.spec.input
            )));
        }
        Ok(())
    }

    /// Q-values of `batch` observations (`[batch, C, H, W]` u8, contiguous) into `out`
    /// (`[batch, n_actions]`). Single-threaded; allocates only when `batch` exceeds every batch
    /// seen before.
    pub fn q_values(&mut self, obs: &[u8], batch: usize, out: &mut [f32]) -> Result<(), QnetError> {
        self.check_obs(obs, batch)?;
        let a = self.n_actions;
        if out.len() != batch * a {
            return Err(QnetError::Argument(format!(
                "q_values output holds {} values, expected batch × actions = {}",
                out.len(),
                batch * a
            )));
        }
        self.act_forward(obs, batch);
        out.copy_from_slice(&self.act.q[..batch * a]);
        Ok(())
    }

    /// The distributional head's probabilities of `batch` observations into `out`
    /// (`[batch, n_actions, atoms]`, each action's atoms summing to 1). An error for a scalar
    /// head.
    pub fn probabilities(
        &mut self,
        obs: &[u8],
        batch: usize,
        out: &mut [f32],
    ) -> Result<(), QnetError> {
        self.check_obs(obs, batch)?;
        if self.plan.support.is_none() {
            return Err(QnetError::Argument(
                "probabilities needs a distributional network (NetSpec::distribution)".into(),
            ));
        }
        let len = batch * self.n_actions * self.plan.atoms;
        if out.len() != len {
            return Err(QnetError::Argument(format!(
                "probabilities output holds {} values, expected batch × actions × atoms = {len}",
                out.len()
            )));
        }
        self.act_forward(obs, batch);
        out.copy_from_slice(&self.act.probs[..len]);
        Ok(())
    }

    /// Q-values of `batch` observations given as `f32` on the `u8` scale (`[batch, C, H, W]`,
    /// values 0 to 255, as the PyTorch module takes a float tensor and divides it by 255):
    /// images that are not whole bytes, such as the perturbed observations of a saliency map
    /// ([`crate::saliency`]). Otherwise as [`QNet::q_values`].
    pub fn q_values_f32(
        &mut self,
        obs: &[f32],
        batch: usize,
        out: &mut [f32],
    ) -> Result<(), QnetError> {
        if obs.len() != batch * self.plan.obs_len {
            return Err(QnetError::Argument(format!(
                "{} observation values for a batch of {batch}, expected {} ({:?} per observation, \
                 f32 NCHW)",
                obs.len(),
                batch * self.plan.obs_len,
                self.spec.input
            )));
        }
        let a = self.n_actions;
        if out.len() != batch * a {
            return Err(QnetError::Argument(format!(
                "q_values_f32 output holds {} values, expected batch × actions = {}",
                out.len(),
                batch * a
            )));
        }
        self.refresh_noisy();
        if batch > self.act.cap() {
            let threads = self.pool.as_ref().map_or(1, |p| p.threads());
            self.act = Tape::new(&self.plan, batch, false, threads);
        }
        let pool = self.pool.as_deref();
        self.act.forward_input(
            &self.plan,
            &self.params,
            &self.views,
            Input::Obs(obs),
            batch,
            false,
            pool,
        );
        out.copy_from_slice(&self.act.q[..batch * a]);
        Ok(())
    }

    /// The action with the largest Q-value for one observation (`[C, H, W]` u8); ties go to the
    /// lowest index and a NaN counts as largest, as with `torch.argmax`.
    pub fn greedy_action(&mut self, obs: &[u8]) -> Result<usize, QnetError> {
        self.check_obs(obs, 1)?;
        self.act_forward(obs, 1);
        Ok(argmax(&self.act.q[..self.n_actions]))
    }

    /// Greedy actions for `batch` observations into `actions` (`batch` entries).
    pub fn greedy_actions(
        &mut self,
        obs: &[u8],
        batch: usize,
        actions: &mut [usize],
    ) -> Result<(), QnetError> {
        self.check_obs(obs, batch)?;
        if actions.len() != batch {
            return Err(QnetError::Argument(format!(
                "greedy_actions output holds {} entries for a batch of {batch}",
                actions.len()
            )));
        }
        self.act_forward(obs, batch);
        let a = self.n_actions;
        for (b, out) in actions.iter_mut().enumerate() {
            *out = argmax(&self.act.q[b * a..(b + 1) * a]);
        }
        Ok(())
    }

    /// Writes the weights as safetensors, F32, under their PyTorch names and layouts, so that
    /// `model.load_state_dict(safetensors.torch.load_file(path))` loads them.
    ///
    /// A noisy network also writes each noisy layer's current noise as Kaixhin's `NoisyLinear`
    /// holds it, `weight_epsilon = ε_out ⊗ ε_in` and `bias_epsilon = ε_out`: that module
    /// registers them as persistent buffers, so its `load_state_dict(.., strict=True)` needs
    /// them, and a reloaded network then computes exactly what the saved one did.
    pub fn save(&self, path: &Path) -> Result<durable::Digest, QnetError> {
        let mut tensors: Vec<(&str, &[usize], &[f32])> = self
            .tensors
            .iter()
            .map(|t| (t.name.as_str(), t.shape.as_slice(), &self.params[t.range()]))
            .collect();
        // Per noisy layer: `weight_epsilon`'s shape and values, `bias_epsilon`'s shape.
        type Noise = ([usize; 2], Vec<f32>, [usize; 1]);
        let noise: Vec<Noise> = self
            .plan
            .noisy()
            .map(|z| {
                let (e_in, e_out) = z.noise(&self.views);
                let outer = e_out.iter().flat_map(|&o| e_in.iter().map(move |&i| o * i)).collect();
                ([e_out.len(), e_in.len()], outer, [e_out.len()])
            })
            .collect();
        for ((z, [wn, bn]), (wshape, outer, bshape)) in
            self.plan.noisy().zip(&self.noise_names).zip(&noise)
        {
            tensors.push((wn.as_str(), wshape.as_slice(), outer.as_slice()));
            tensors.push((bn.as_str(), bshape.as_slice(), z.noise(&self.views).1));
        }
        safetensors::write(path, &tensors, &[])
    }

    /// Reads weights written by [`QNet::save`] or by
    /// `safetensors.torch.save_file(model.state_dict(), path)`. Every parameter of this network
    /// must be present with its exact shape and dtype F32, and no other tensor may be there
    /// except the noise buffers of noisy layers (`weight_epsilon`, `bias_epsilon`). Those are
    /// optional, layer by layer: present, they set the layer's noise (`weight_epsilon` must be
    /// the outer product `bias_epsilon ⊗ ε_in` of factorised noise); absent, the noise is zero.
    pub fn load(&mut self, path: &Path) -> Result<(), QnetError> {
        let file = safetensors::File::read(path)?;
        let noise_names = self.noise_names.iter().flatten().map(String::as_str);
        file.expect_only(self.tensors.iter().map(|t| t.name.as_str()).chain(noise_names))?;
        let mut params = vec![0.0; self.params.len()];
        for t in &self.tensors {
            file.read_f32(&t.name, &t.shape, &mut params[t.range()])?;
        }
        let mut noise = Vec::new();
        for (z, [wn, bn]) in self.plan.noisy().zip(&self.noise_names) {
            let (fin, fout) = (z.lin.fin, z.lin.fout);
            let mut e_in = vec![0.0; fin];
            let mut e_out = vec![0.0; fout];
            if file.contains(wn) || file.contains(bn) {
                let mut outer = vec![0.0; fin * fout];
                file.read_f32(wn, &[fout, fin], &mut outer)?;
                file.read_f32(bn, &[fout], &mut e_out)?;
                e_in = factor_noise(&outer, &e_out).ok_or_else(|| QnetError::Format {
                    path: path.to_path_buf(),
                    message: format!(
                        "`{wn}` is not the outer product of `{bn}` and one vector (factorised \
                         noise)"
                    ),
                })?;
            }
            noise.push((e_in, e_out));
        }
        self.params = params;
        for (z, (e_in, e_out)) in self.plan.noisy().zip(&noise) {
            z.set_noise(&self.params, &mut self.views, e_in, e_out);
        }
        self.params_changed();
        Ok(())
    }

    /// A network of description `spec` with the weights of the file at `path`.
    pub fn from_file(spec: &NetSpec, n_actions: usize, path: &Path) -> Result<QNet, QnetError> {
        let mut net = QNet::new(spec, n_actions, 0)?;
        net.load(path)?;
        Ok(net)
    }

    /// The head kind of this network.
    pub fn head(&self) -> Head {
        self.spec.head
    }
}

/// The `ε_in` with `outer[o, i] == e_out[o] * ε_in[i]` exactly (as f32 products) for every
/// element, if there is one: each element is the quotient by the largest `|e_out|`, or one of
/// its float neighbours (the product rounded, so the quotient may be off by an ulp or two).
fn factor_noise(outer: &[f32], e_out: &[f32]) -> Option<Vec<f32>> {
    let fin = outer.len() / e_out.len().max(1);
    let pivot = (0..e_out.len()).max_by(|&a, &b| e_out[a].abs().total_cmp(&e_out[b].abs()))?;
    let d = e_out[pivot];
    let mut e_in = vec![0.0f32; fin];
    for (i, e) in e_in.iter_mut().enumerate() {
        let column_is =
            |c: f32| e_out.iter().enumerate().all(|(o, &eo)| eo * c == outer[o * fin + i]);
        let q = if d == 0.0 { 0.0 } else { outer[pivot * fin + i] / d };
        let (mut up, mut down) = (q, q);
        let mut found = None;
        for _ in 0..4 {
            if column_is(up) {
                found = Some(up);
                break;
            }
            if column_is(down) {
                found = Some(down);
                break;
            }
            up = up.next_up();
            down = down.next_down();
        }
        *e = found?;
    }
    Some(e_in)
}

/// Index of the largest value: first on ties, NaN counts as largest (as `torch.argmax`).
pub fn argmax(values: &[f32]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        let b = values[best];
        if !b.is_nan() && (v > b || v.is_nan()) {
            best = i;
        }
    }
    best
}
