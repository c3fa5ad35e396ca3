//! The replay memory: every 84x84 frame stored once, stacks rebuilt when sampled.
//!
//! **Layout.** Each environment has its own ring (as SB3's buffer keeps a column per
//! environment), holding `buffer_size / num_envs` transitions. A ring stores *planes* (one
//! frame of a stacked observation) in the order its environment produced them, and each
//! transition names the plane that ends its observation and the one that ends its next
//! observation. A plane records how far it is from the first plane of its episode, so a stack
//! is rebuilt by walking back at most `stack - 1` planes and repeating the episode's first
//! plane where the walk would leave the episode: exactly the padding of Gymnasium's
//! `FrameStackObservation` (`padding_type="reset"`) after a reset, and after the pseudo-reset
//! of `EpisodicLifeEnv` (whose first observation fills the whole stack too). A stack never
//! reaches across an episode start.
//!
//! **What is stored per step** is worked out from the data, not assumed: a new observation
//! adds the fewest planes such that the stack rebuilt from the planes equals it byte for byte.
//! With the usual sliding stacks that is one plane per step (plus one per episode start); the
//! report's pipeline max-pools whole stacks, so its observations share no planes and add four.
//! Because sharing is only ever used where the bytes are equal, every rebuilt observation is
//! the one the environment returned.
//!
//! **Capacity.** The plane ring holds `planes_per_step` planes per transition plus 1/32 more
//! for episode starts (lives in Breakout last far longer than 32 steps). When episodes are so
//! short that the planes run out first, the oldest transitions leave early, so memory stays
//! bounded; [`ReplayMemory::len`] tells how many are held. For 1,000,000 transitions of 84x84
//! sliding stacks that is 1.03 x 7.06 GB of planes and 26 MB of per-transition data (7.26 GB
//! resident once filled with 40-step episodes, as `examples/replay_memory.rs` measures; the
//! usual layout of whole stacks, observation and next observation, would take 56 GB, or 28 GB
//! sharing next observations). The rings are allocated zeroed, which the system maps lazily:
//! memory becomes resident as it fills.
//!
//! **Sampling** is uniform over all held transitions, with replacement (as SB3's
//! `ReplayBuffer.sample`), from the memory's own seeded generator, into caller-owned buffers:
//! nothing is allocated per step or per sample.

use std::io::{Read, Write};

use crate::rng::Rng;
use crate::DqnError;

/// The shape of one observation: `stack` planes of `plane_len` bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ObsLayout {
    pub stack: usize,
    pub height: usize,
    pub width: usize,
    /// Planes a step usually adds (1 for sliding stacks, `stack` when observations share no
    /// planes); sizes the plane rings.
    pub planes_per_step: usize,
}

impl ObsLayout {
    pub fn plane_len(&self) -> usize {
        self.height * self.width
    }

    pub fn obs_len(&self) -> usize {
        self.stack * self.plane_len()
    }
}

/// Buffers one sampled minibatch is written into, in the layout `qnet::Batch` reads.
#[derive(Clone, Debug, Default)]
pub struct SampleBuffers {
    pub obs: Vec<u8>,
    pub next_obs: Vec<u8>,
    pub actions: Vec<u32>,
    pub rewards: Vec<f32>,
    pub dones: Vec<f32>,
}

impl SampleBuffers {
    pub fn new(layout: ObsLayout, batch: usize) -> SampleBuffers {
        SampleBuffers {
            obs: vec![0; batch * layout.obs_len()],
            next_obs: vec![0; batch * layout.obs_len()],
            actions: vec![0; batch],
            rewards: vec![0.0; batch],
            dones: vec![0.0; batch],
        }
    }

    pub fn batch(&self) -> qnet::Batch<'_> {
        qnet::Batch {
            obs: &self.obs,
            actions: &self.actions,
            rewards: &self.rewards,
            dones: &self.dones,
            next_obs: &self.next_obs,
        }
    }
}

/// One environment's planes and transitions.
#[derive(Clone, Debug)]
struct Ring {
    /// `plane_cap` planes; plane with absolute index `a` lives at `a % plane_cap`.
    planes: Vec<u8>,
    /// Per plane: distance to the first plane of its episode, saturated at 255.
    offs: Vec<u8>,
    /// Planes pushed so far (the next plane's absolute index).
    pushed: u64,
    /// The plane ending the current observation; `None` before the first episode starts.
    cur: Option<u64>,
    obs_at: Vec<u64>,
    next_at: Vec<u64>,
    actions: Vec<u8>,
    rewards: Vec<f32>,
    dones: Vec<u8>,
    /// Slot of the oldest transition, and how many are held.
    head: usize,
    len: usize,
}

/// The replay memory of `num_envs` environments (see the module docs).
#[derive(Clone, Debug)]
pub struct ReplayMemory {
    layout: ObsLayout,
    per_env: usize,
    plane_cap: usize,
    rings: Vec<Ring>,
    rng: Rng,
}

impl ReplayMemory {
    /// A memory of `capacity` transitions over `num_envs` environments, sampling with `rng`.
    pub fn new(
        layout: ObsLayout,
        capacity: usize,
        num_envs: usize,
        rng: Rng,
    ) -> Result<ReplayMemory, DqnError> {
        if layout.stack == 0 || layout.stack > 255 || layout.plane_len() == 0 {
            return Err(DqnError::Replay(format!("unsupported observation layout {layout:?}")));
        }
        if num_envs == 0 || capacity < num_envs {
            return Err(DqnError::Replay(format!(
                "{capacity} transitions cannot be shared by {num_envs} environments"
            )));
        }
        if layout.planes_per_step == 0 || layout.planes_per_step > layout.stack {
            return Err(DqnError::Replay(format!(
                "planes_per_step must be in 1..={}, got {}",
                layout.stack, layout.planes_per_step
            )));
        }
        let (per_env, plane_cap) = sizes(layout, capacity, num_envs);
        let plane_len = layout.plane_len();
        let mut rings = Vec::with_capacity(num_envs);
        for _ in 0..num_envs {
            rings.push(Ring {
                planes: zeroed(plane_cap * plane_len)?,
                offs: zeroed(plane_cap)?,
                pushed: 0,
                cur: None,
                obs_at: vec![0; per_env],
                next_at: vec![0; per_env],
                actions: vec![0; per_env],
                rewards: vec![0.0; per_env],
                dones: vec![0; per_env],
                head: 0,
                len: 0,
            });
        }
        Ok(ReplayMemory { layout, per_env, plane_cap, rings, rng })
    }

    pub fn layout(&self) -> ObsLayout {
        self.layout
    }

    /// Bytes a memory of this shape takes once full (it starts near zero and grows as it fills).
    pub fn bytes_when_full(layout: ObsLayout, capacity: usize, num_envs: usize) -> u64 {
        let (per_env, plane_cap) = sizes(layout, capacity, num_envs.max(1));
        let per_transition = 8 + 8 + 1 + 4 + 1;
        num_envs as u64
            * (plane_cap as u64 * (layout.plane_len() as u64 + 1) + per_env as u64 * per_transition)
    }

    /// Transitions held, all environments together.
    pub fn len(&self) -> usize {
        self.rings.iter().map(|r| r.len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Transitions environment `env` holds.
    pub fn len_of(&self, env: usize) -> usize {
        self.rings[env].len
    }

    /// Transitions each environment can hold.
    pub fn capacity_per_env(&self) -> usize {
        self.per_env
    }

    /// Planes environment `env` has stored since it was created.
    pub fn planes_pushed(&self, env: usize) -> u64 {
        self.rings[env].pushed
    }

    pub fn rng(&self) -> &Rng {
        &self.rng
    }

    /// Starts an episode of environment `env` whose first observation is `obs`. Also used to
    /// continue from an observation mid-episode (a resume without the saved memory): the
    /// leading planes equal to the first are stored once, the rest as they are.
    pub fn begin(&mut self, env: usize, obs: &[u8]) -> Result<(), DqnError> {
        self.check_obs(obs)?;
        let (stack, plane_len, cap) = (self.layout.stack, self.layout.plane_len(), self.plane_cap);
        let plane = |j: usize| &obs[j * plane_len..(j + 1) * plane_len];
        let mut k = 0;
        while k + 1 < stack && plane(k + 1) == plane(0) {
            k += 1;
        }
        let ring = &mut self.rings[env];
        for (n, j) in (k..stack).enumerate() {
            ring.push_plane(cap, plane_len, stack, plane(j), n.min(255) as u8);
        }
        ring.cur = Some(ring.pushed - 1);
        Ok(())
    }

    /// Stores the transition from environment `env`'s current observation: the action taken,
    /// the reward, whether bootstrapping ends here, and the next observation (the episode's
    /// last one when it ended at this step). The next observation becomes the current one.
    pub fn push(
        &mut self,
        env: usize,
        action: usize,
        reward: f32,
        done: bool,
        next_obs: &[u8],
    ) -> Result<(), DqnError> {
        self.check_obs(next_obs)?;
        let action = u8::try_from(action)
            .map_err(|_| DqnError::Replay(format!("action {action} does not fit in a byte")))?;
        let (stack, plane_len, cap, per_env) =
            (self.layout.stack, self.layout.plane_len(), self.plane_cap, self.per_env);
        let ring = &mut self.rings[env];
        let cur = ring.cur.ok_or_else(|| {
            DqnError::Replay(format!("environment {env} stored a step before its episode began"))
        })?;
        // The fewest new planes m such that the next stack's first planes are the current
        // stack's last ones.
        let new_plane = |j: usize| &next_obs[j * plane_len..(j + 1) * plane_len];
        let m = (1..stack)
            .find(|&m| {
                (0..stack - m)
                    .all(|j| ring.plane_at(cap, plane_len, stack, cur, j + m) == new_plane(j))
            })
            .unwrap_or(stack);
        let base = ring.offs[(cur % cap as u64) as usize];
        if ring.len == per_env {
            ring.pop();
        }
        for (n, j) in (stack - m..stack).enumerate() {
            let off = (base as usize + 1 + n).min(255) as u8;
            ring.push_plane(cap, plane_len, stack, new_plane(j), off);
        }
        let next = ring.pushed - 1;
        let slot = (ring.head + ring.len) % per_env;
        ring.obs_at[slot] = cur;
        ring.next_at[slot] = next;
        ring.actions[slot] = action;
        ring.rewards[slot] = reward;
        ring.dones[slot] = u8::from(done);
        ring.len += 1;
        ring.cur = Some(next);
        Ok(())
    }

    /// Draws `batch` transitions uniformly (with replacement) into `out`.
    pub fn sample(&mut self, batch: usize, out: &mut SampleBuffers) -> Result<(), DqnError> {
        let total = self.len() as u64;
        if total == 0 {
            return Err(DqnError::Replay("cannot sample from an empty memory".into()));
        }
        let obs_len = self.layout.obs_len();
        if out.actions.len() < batch || out.obs.len() < batch * obs_len {
            *out = SampleBuffers::new(self.layout, batch);
        }
        for b in 0..batch {
            let mut k = self.rng.below(total) as usize;
            let mut env = 0;
            while k >= self.rings[env].len {
                k -= self.rings[env].len;
                env += 1;
            }
            self.read(env, k, b, out);
        }
        Ok(())
    }

    /// Transition `k` (0 = oldest) of environment `env` into row `row` of `out`.
    pub fn read(&self, env: usize, k: usize, row: usize, out: &mut SampleBuffers) {
        let (stack, plane_len, cap) = (self.layout.stack, self.layout.plane_len(), self.plane_cap);
        let ring = &self.rings[env];
        assert!(k < ring.len, "transition {k} of {} held", ring.len);
        let slot = (ring.head + k) % self.per_env;
        let obs_len = self.layout.obs_len();
        for (at, dst) in
            [(ring.obs_at[slot], &mut out.obs), (ring.next_at[slot], &mut out.next_obs)]
        {
            let dst = &mut dst[row * obs_len..(row + 1) * obs_len];
            for (j, d) in dst.chunks_exact_mut(plane_len).enumerate() {
                d.copy_from_slice(ring.plane_at(cap, plane_len, stack, at, j));
            }
        }
        out.actions[row] = u32::from(ring.actions[slot]);
        out.rewards[row] = ring.rewards[slot];
        out.dones[row] = f32::from(ring.dones[slot]);
    }

    fn check_obs(&self, obs: &[u8]) -> Result<(), DqnError> {
        if obs.len() != self.layout.obs_len() {
            return Err(DqnError::Replay(format!(
                "observation of {} bytes, the memory stores {} ({:?})",
                obs.len(),
                self.layout.obs_len(),
                self.layout
            )));
        }
        Ok(())
    }

    /// Writes the whole memory (planes, transitions, positions, generator).
    pub fn save(&self, out: &mut dyn Write) -> std::io::Result<()> {
        let l = self.layout;
        out.write_all(MAGIC)?;
        for v in [
            l.stack,
            l.height,
            l.width,
            l.planes_per_step,
            self.per_env,
            self.plane_cap,
            self.rings.len(),
        ] {
            out.write_all(&(v as u64).to_le_bytes())?;
        }
        out.write_all(serde_json::to_string(&self.rng).expect("plain data").as_bytes())?;
        out.write_all(b"\n")?;
        let plane_len = l.plane_len();
        for r in &self.rings {
            for v in [r.pushed, r.cur.unwrap_or(u64::MAX), r.head as u64, r.len as u64] {
                out.write_all(&v.to_le_bytes())?;
            }
            let used = (r.pushed as usize).min(self.plane_cap);
            out.write_all(&r.planes[..used * plane_len])?;
            out.write_all(&r.offs[..used])?;
            for v in r.obs_at.iter().chain(&r.next_at) {
                out.write_all(&v.to_le_bytes())?;
            }
            out.write_all(&r.actions)?;
            for v in &r.rewards {
                out.write_all(&v.to_le_bytes())?;
            }
            out.write_all(&r.dones)?;
        }
        Ok(())
    }

    /// Reads what [`ReplayMemory::save`] wrote into this memory, which must have the same layout,
    /// capacity and number of environments. Nothing changes on error.
    pub fn load(&mut self, input: &mut dyn Read) -> Result<(), String> {
        let io = |e: std::io::Error| format!("cannot read: {e}");
        let mut magic = [0u8; MAGIC.len()];
        input.read_exact(&mut magic).map_err(io)?;
        if &magic != MAGIC {
            return Err("not a replay memory file".into());
        }
        let u64s = |n: usize, input: &mut dyn Read| -> Result<Vec<u64>, String> {
            let mut buf = vec![0u8; 8 * n];
            input.read_exact(&mut buf).map_err(io)?;
            Ok(buf.chunks_exact(8).map(|c| u64::from_le_bytes(c.try_into().expect("8"))).collect())
        };
        let head = u64s(7, input)?;
        let l = self.layout;
        let want = [
            l.stack,
            l.height,
            l.width,
            l.planes_per_step,
            self.per_env,
            self.plane_cap,
            self.rings.len(),
        ];
        if head.iter().zip(want).any(|(&a, b)| a != b as u64) {
            let show = |v: &mut dyn Iterator<Item = u64>| {
                let v: Vec<u64> = v.collect();
                format!(
                    "{}x{}x{} stacks of {} new planes, {} transitions and {} planes per \
                     environment, {} environments",
                    v[0], v[1], v[2], v[3], v[4], v[5], v[6]
                )
            };
            return Err(format!(
                "was saved for {}; this memory holds {} (buffer_size and num_envs must not \
                 change on resume)",
                show(&mut head.iter().copied()),
                show(&mut want.iter().map(|&w| w as u64))
            ));
        }
        let mut line = Vec::new();
        let mut byte = [0u8; 1];
        loop {
            input.read_exact(&mut byte).map_err(io)?;
            if byte[0] == b'\n' {
                break;
            }
            line.push(byte[0]);
        }
        let rng: Rng =
            serde_json::from_slice(&line).map_err(|e| format!("bad generator state: {e}"))?;
        let mut rings = Vec::with_capacity(self.rings.len());
        let plane_len = l.plane_len();
        for old in &self.rings {
            let v = u64s(4, input)?;
            let mut r = Ring {
                planes: vec![0; old.planes.len()],
                offs: vec![0; old.offs.len()],
                pushed: v[0],
                cur: (v[1] != u64::MAX).then_some(v[1]),
                obs_at: Vec::new(),
                next_at: Vec::new(),
                actions: vec![0; self.per_env],
                rewards: vec![0.0; self.per_env],
                dones: vec![0; self.per_env],
                head: v[2] as usize,
                len: v[3] as usize,
            };
            if r.head >= self.per_env || r.len > self.per_env {
                return Err(format!("ring position {}+{} outside {}", r.head, r.len, self.per_env));
            }
            let used = (r.pushed as usize).min(self.plane_cap);
            input.read_exact(&mut r.planes[..used * plane_len]).map_err(io)?;
            input.read_exact(&mut r.offs[..used]).map_err(io)?;
            let at = u64s(2 * self.per_env, input)?;
            r.obs_at = at[..self.per_env].to_vec();
            r.next_at = at[self.per_env..].to_vec();
            input.read_exact(&mut r.actions).map_err(io)?;
            let mut buf = vec![0u8; 4 * self.per_env];
            input.read_exact(&mut buf).map_err(io)?;
            for (x, c) in r.rewards.iter_mut().zip(buf.chunks_exact(4)) {
                *x = f32::from_le_bytes(c.try_into().expect("4"));
            }
            input.read_exact(&mut r.dones).map_err(io)?;
            rings.push(r);
        }
        self.rings = rings;
        self.rng = rng;
        Ok(())
    }
}

const MAGIC: &[u8; 12] = b"DQNREPLAY 1\n";

/// `n` zero bytes, or an error when the system refuses them. The allocation is zeroed by the
/// system (fresh pages), so it becomes resident only as it is written: a memory sized for a
/// million transitions costs nothing until it fills.
fn zeroed(n: usize) -> Result<Vec<u8>, DqnError> {
    if n == 0 {
        return Ok(Vec::new());
    }
    let layout = std::alloc::Layout::array::<u8>(n)
        .map_err(|_| DqnError::Replay(format!("{n} bytes is too large a replay memory")))?;
    // SAFETY: `layout` has a non-zero size (checked above). A non-null result points to `n`
    // initialised (zero) bytes allocated by the global allocator with the alignment of `u8`
    // and size `n`, exactly what `Vec::<u8>::from_raw_parts(ptr, n, n)` requires; the Vec then
    // owns the allocation and frees it with the same layout.
    unsafe {
        let ptr = std::alloc::alloc_zeroed(layout);
        if ptr.is_null() {
            return Err(DqnError::Replay(format!(
                "cannot allocate {:.2} GB (lower buffer_size)",
                n as f64 / 1e9
            )));
        }
        Ok(Vec::from_raw_parts(ptr, n, n))
    }
}

/// Transitions per environment and planes per ring.
fn sizes(layout: ObsLayout, capacity: usize, num_envs: usize) -> (usize, usize) {
    let per_env = capacity / num_envs;
    (per_env, per_env * layout.planes_per_step + per_env / 32 + 2 * layout.stack + 2)
}

impl Ring {
    /// Plane `j` (0 = oldest) of the stack ending at absolute plane `at`.
    #[inline]
    fn plane_at(&self, cap: usize, plane_len: usize, stack: usize, at: u64, j: usize) -> &[u8] {
        let off = u64::from(self.offs[(at % cap as u64) as usize]);
        let back = ((stack - 1 - j) as u64).min(off);
        let i = ((at - back) % cap as u64) as usize;
        &self.planes[i * plane_len..(i + 1) * plane_len]
    }

    /// Appends a plane, first dropping the transitions whose observation needs the plane it
    /// overwrites. (Next observations end later than observations, so the observation's oldest
    /// plane is the transition's oldest; and it grows with the transition's age, so checking the
    /// oldest transitions in turn is enough.)
    fn push_plane(&mut self, cap: usize, plane_len: usize, stack: usize, plane: &[u8], off: u8) {
        let at = self.pushed;
        if at >= cap as u64 {
            let lost = at - cap as u64;
            while self.len > 0 {
                let first = self.obs_at[self.head];
                let off = u64::from(self.offs[(first % cap as u64) as usize]);
                if first - off.min(stack as u64 - 1) > lost {
                    break;
                }
                self.pop();
            }
        }
        let i = (at % cap as u64) as usize;
        self.planes[i * plane_len..(i + 1) * plane_len].copy_from_slice(plane);
        self.offs[i] = off;
        self.pushed += 1;
    }

    fn pop(&mut self) {
        self.head = (self.head + 1) % self.obs_at.len();
        self.len -= 1;
    }
}
