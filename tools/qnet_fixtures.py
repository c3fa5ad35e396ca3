#!/usr/bin/env python3
"""Writes the PyTorch reference fixtures that `crates/qnet/tests/` compare the engine against.

Run from the repository root with the reference environment (built by tools/make_venv.sh from
tools/requirements.txt):

    .venv/bin/python tools/qnet_fixtures.py

It writes into crates/qnet/tests/fixtures/:

* tiny_{standard,dueling}_init.safetensors: initial weights of the tiny network
  (`NetSpec::tiny([4, 12, 12], ..)` with 3 actions), from PyTorch's own default initialisation
  and written by `safetensors.torch.save_file(model.state_dict(), ...)`; the tests load them
  with `QNet::load`, which checks reading files that PyTorch wrote.
* tiny_cases.safetensors: 5 DQN updates for every combination of head (standard, dueling),
  target rule (max, double), loss (huber, mse) and optimizer (Adam, RMSprop, centered RMSprop
  with momentum, DeepMind's RMSProp): per step the batch's Q-values, the loss, the gradient
  norm, and after steps 1 and 5 every gradient and every parameter. The target network is
  synced to the online one after step 3. The Double-DQN cases clip gradients at a norm small
  enough to be active. The metadata's `cases` entry lists each case's settings.
* tiny_batches.safetensors: the five minibatches (u8 observations, actions, rewards, dones).
* nature.safetensors: the Nature CNN (4 actions) with weights drawn from the engine's own
  generator (`QNet::new(.., seed=7)`, re-implemented below), Q-values of 3 observations drawn
  from the same generator, and one Adam update (eps 1.5e-4, see NATURE_ADAM): loss, every
  gradient and the parameters after the step (the 1.6M-element `network.7.weight` only at every
  97th element, to keep the file small).

This script also checks the other direction of interchange: it loads a file that the Rust test
suite writes with `QNet::save` (pass `--check-rust-file PATH`) into the PyTorch model with
`load_state_dict(safetensors.torch.load_file(PATH))` and prints its Q-values.
"""

import argparse
import json
import os

import numpy as np
import safetensors
import safetensors.torch
import torch
import torch.nn as nn
import torch.nn.functional as F

assert torch.__version__.startswith("2.9.1"), torch.__version__
assert safetensors.__version__.startswith("0.8."), safetensors.__version__
assert np.__version__.startswith("2."), np.__version__

OUT = os.path.join(os.path.dirname(__file__), "..", "crates", "qnet", "tests", "fixtures")

TINY_INPUT = (4, 12, 12)
TINY_ACTIONS = 3
BATCH = 5
STEPS = 5
SYNC_AFTER = 3
GAMMA = 0.99
CLIP = 0.05


# --- networks --------------------------------------------------------------------------------

def tiny_torso(c):
    return [nn.Conv2d(c, 6, 4, stride=2), nn.ReLU(), nn.Conv2d(6, 8, 3, stride=1), nn.ReLU(), nn.Flatten()]


def tiny_hidden(features):
    return [nn.Linear(features, 16), nn.LayerNorm(16), nn.ReLU()]


def nature_torso(c):
    return [nn.Conv2d(c, 32, 8, stride=4), nn.ReLU(), nn.Conv2d(32, 64, 4, stride=2), nn.ReLU(),
            nn.Conv2d(64, 64, 3, stride=1), nn.ReLU(), nn.Flatten()]


def nature_hidden(features):
    return [nn.Linear(features, 512), nn.ReLU()]


class Standard(nn.Module):
    def __init__(self, torso, hidden, hidden_out, actions):
        super().__init__()
        self.network = nn.Sequential(*torso, *hidden, nn.Linear(hidden_out, actions))

    def forward(self, x):
        return self.network(x / 255.)


class Dueling(nn.Module):
    def __init__(self, torso, hidden_fn, features, hidden_out, actions):
        super().__init__()
        self.torso = nn.Sequential(*torso)
        self.value = nn.Sequential(*hidden_fn(features), nn.Linear(hidden_out, 1))
        self.advantage = nn.Sequential(*hidden_fn(features), nn.Linear(hidden_out, actions))

    def forward(self, x):
        h = self.torso(x / 255.)
        v = self.value(h)
        a = self.advantage(h)
        return v + a - a.mean(dim=1, keepdim=True)


def tiny(head):
    features = 8 * 3 * 3
    if head == "standard":
        return Standard(tiny_torso(4), tiny_hidden(features), 16, TINY_ACTIONS)
    return Dueling(tiny_torso(4), tiny_hidden, features, 16, TINY_ACTIONS)


# --- the engine's generator (qnet::Rng, SplitMix64), vectorised -------------------------------

M64 = np.uint64(0xFFFFFFFFFFFFFFFF)


class SplitMix64:
    def __init__(self, seed):
        self.state = np.uint64(seed)

    def next_u64(self, n):
        with np.errstate(over="ignore"):
            steps = np.arange(1, n + 1, dtype=np.uint64) * np.uint64(0x9E3779B97F4A7C15)
            z = self.state + steps
            self.state = z[-1] if n else self.state
            z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
            z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
            return z ^ (z >> np.uint64(31))

    def unit_f32(self, n):
        return (self.next_u64(n) >> np.uint64(40)).astype(np.float32) * np.float32(1.0 / (1 << 24))

    def uniform(self, low, high, n):
        low, high = np.float32(low), np.float32(high)
        return low + (high - low) * self.unit_f32(n)


def engine_init(model, seed):
    """What `QNet::new(spec, n, seed)` draws: per conv/linear layer, weight then bias, each
    U(-1/sqrt(fan_in), 1/sqrt(fan_in)); layer norms weight 1, bias 0."""
    rng = SplitMix64(seed)
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, (nn.Conv2d, nn.Linear)):
                fan_in = m.weight[0].numel()
                bound = np.float32(1.0) / np.sqrt(np.float32(fan_in))
                w = rng.uniform(-bound, bound, m.weight.numel()).reshape(m.weight.shape)
                b = rng.uniform(-bound, bound, m.bias.numel())
                m.weight.copy_(torch.from_numpy(w))
                m.bias.copy_(torch.from_numpy(b))
            elif isinstance(m, nn.LayerNorm):
                m.weight.fill_(1.0)
                m.bias.fill_(0.0)


# --- optimizers -------------------------------------------------------------------------------

class DeepMindRMSProp(torch.optim.Optimizer):
    """The RMSProp of the Nature DQN: g = d g + (1-d) grad; n = d n + (1-d) grad^2;
    param -= lr grad / sqrt(n - g^2 + min_sq). Written independently of the engine, from the
    paper's description and DeepMind's Lua code."""

    def __init__(self, params, lr=2.5e-4, decay=0.95, min_squared_gradient=0.01):
        super().__init__(params, dict(lr=lr, decay=decay, min_sq=min_squared_gradient))

    @torch.no_grad()
    def step(self):
        for group in self.param_groups:
            lr, d, min_sq = group["lr"], group["decay"], group["min_sq"]
            for p in group["params"]:
                st = self.state[p]
                if not st:
                    st["grad_avg"] = torch.zeros_like(p)
                    st["square_avg"] = torch.zeros_like(p)
                    st["step"] = 0
                st["step"] += 1
                grad = p.grad
                g, n = st["grad_avg"], st["square_avg"]
                g.copy_(d * g + (1 - d) * grad)
                n.copy_(d * n + (1 - d) * (grad * grad))
                p.sub_(lr * grad / torch.sqrt(n - g * g + min_sq))


OPTIMIZERS = {
    "adam": dict(kind="adam", lr=1e-4, beta1=0.9, beta2=0.999, eps=1e-8),
    "rmsprop": dict(kind="rmsprop", lr=1e-4, alpha=0.99, eps=1e-8, momentum=0.0, centered=False),
    "rmsprop_centered_momentum": dict(kind="rmsprop", lr=1e-4, alpha=0.95, eps=0.01, momentum=0.9,
                                      centered=True),
    "deepmind": dict(kind="deepmind_rmsprop", lr=2.5e-4, decay=0.95, min_squared_gradient=0.01),
}


def make_optimizer(params, cfg):
    if cfg["kind"] == "adam":
        return torch.optim.Adam(params, lr=cfg["lr"], betas=(cfg["beta1"], cfg["beta2"]), eps=cfg["eps"],
                                foreach=False)
    if cfg["kind"] == "rmsprop":
        return torch.optim.RMSprop(params, lr=cfg["lr"], alpha=cfg["alpha"], eps=cfg["eps"],
                                   momentum=cfg["momentum"], centered=cfg["centered"], foreach=False)
    return DeepMindRMSProp(params, lr=cfg["lr"], decay=cfg["decay"],
                           min_squared_gradient=cfg["min_squared_gradient"])


# --- one DQN update ---------------------------------------------------------------------------

def dqn_update(online, target, opt, batch, loss_kind, rule, clip):
    obs, actions, rewards, dones, next_obs = batch
    with torch.no_grad():
        q_next = target(next_obs)
        if rule == "max":
            boot = q_next.max(dim=1).values
        else:
            best = online(next_obs).argmax(dim=1)
            boot = q_next.gather(1, best.unsqueeze(1)).squeeze(1)
        y = rewards + GAMMA * (1 - dones) * boot
    q = online(obs)
    q_sa = q.gather(1, actions.long().unsqueeze(1)).squeeze(1)
    loss = F.huber_loss(q_sa, y) if loss_kind == "huber" else F.mse_loss(q_sa, y)
    opt.zero_grad()
    loss.backward()
    grads = {n: p.grad.detach().clone() for n, p in online.named_parameters()}
    # The gradient norm the fixtures record is computed in float64 from PyTorch's gradients:
    # PyTorch's own float32 norm of 1.7M elements is off by ~1e-5 relative, the engine's (summed
    # in float64) by far less, and what is tested is the gradient, not PyTorch's rounding.
    norm = float(np.sqrt(sum(float((g.double() ** 2).sum()) for g in grads.values())))
    if clip is not None:
        torch.nn.utils.clip_grad_norm_(online.parameters(), clip, foreach=False)
    opt.step()
    return q.detach(), loss.detach(), norm, grads


def random_batches(seed, count, input_shape, actions):
    g = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        obs = g.integers(0, 256, (BATCH, *input_shape), dtype=np.uint8)
        next_obs = g.integers(0, 256, (BATCH, *input_shape), dtype=np.uint8)
        acts = g.integers(0, actions, BATCH).astype(np.int32)
        rewards = g.normal(0.0, 1.0, BATCH).astype(np.float32)
        dones = (g.random(BATCH) < 0.3).astype(np.float32)
        out.append((obs, acts, rewards, dones, next_obs))
    return out


def as_torch(b):
    obs, acts, rewards, dones, next_obs = b
    return (torch.from_numpy(obs), torch.from_numpy(acts), torch.from_numpy(rewards),
            torch.from_numpy(dones), torch.from_numpy(next_obs))


def tiny_cases():
    torch.manual_seed(2024)
    inits = {head: tiny(head) for head in ("standard", "dueling")}
    for head, model in inits.items():
        safetensors.torch.save_file(model.state_dict(), os.path.join(OUT, f"tiny_{head}_init.safetensors"))
    batches = random_batches(11, STEPS, TINY_INPUT, TINY_ACTIONS)
    bt = {}
    for k, (obs, acts, rewards, dones, next_obs) in enumerate(batches):
        bt[f"step{k + 1}.obs"] = torch.from_numpy(obs)
        bt[f"step{k + 1}.next_obs"] = torch.from_numpy(next_obs)
        bt[f"step{k + 1}.actions"] = torch.from_numpy(acts)
        bt[f"step{k + 1}.rewards"] = torch.from_numpy(rewards)
        bt[f"step{k + 1}.dones"] = torch.from_numpy(dones)
    safetensors.torch.save_file(bt, os.path.join(OUT, "tiny_batches.safetensors"),
                                metadata={"gamma": str(GAMMA), "steps": str(STEPS),
                                          "sync_after": str(SYNC_AFTER)})
    tensors, cases = {}, {}
    for head in ("standard", "dueling"):
        for rule in ("max", "double"):
            for loss_kind in ("huber", "mse"):
                for opt_name, cfg in OPTIMIZERS.items():
                    name = f"{head}-{rule}-{loss_kind}-{opt_name}"
                    clip = CLIP if rule == "double" else None
                    cases[name] = dict(head=head, rule=rule, loss=loss_kind, optimizer=cfg, clip=clip)
                    online = tiny(head)
                    online.load_state_dict(inits[head].state_dict())
                    target = tiny(head)
                    target.load_state_dict(inits[head].state_dict())
                    opt = make_optimizer(online.parameters(), cfg)
                    norms = []
                    for k, b in enumerate(batches, start=1):
                        q, loss, norm, grads = dqn_update(online, target, opt, as_torch(b), loss_kind, rule, clip)
                        norms.append(norm)
                        tensors[f"{name}.step{k}.q"] = q
                        tensors[f"{name}.step{k}.loss"] = loss.reshape(1)
                        tensors[f"{name}.step{k}.grad_norm"] = torch.tensor([norm], dtype=torch.float32)
                        if k in (1, STEPS):
                            for n, g in grads.items():
                                tensors[f"{name}.step{k}.grad.{n}"] = g
                            for n, p in online.state_dict().items():
                                tensors[f"{name}.step{k}.param.{n}"] = p.clone()
                        if k == SYNC_AFTER:
                            target.load_state_dict(online.state_dict())
                    if clip is not None:
                        assert min(norms) > clip, f"{name}: clipping inactive, norms {norms}"
    safetensors.torch.save_file(tensors, os.path.join(OUT, "tiny_cases.safetensors"),
                                metadata={"cases": json.dumps(cases)})
    return len(cases)


NATURE_SEED = 7
NATURE_OBS_SEED = 8
NATURE_BATCH = 3
NATURE_STRIDE = 97
# Adam's first step moves every parameter by about lr * g / (|g| + eps): with PyTorch's default
# eps 1e-8 a gradient element that is zero up to float rounding moves by ±lr depending on the
# sign of its rounding error, so two correct implementations that sum in different orders
# disagree there by 2 lr. Among the Nature CNN's 1.7M parameters some always are such elements.
# Dopamine's Adam epsilon for Atari (1.5e-4) keeps those elements' steps proportional to their
# (tiny) gradients and so the comparison meaningful; the tiny-network cases use the default eps.
NATURE_ADAM = dict(lr=1e-4, eps=1.5e-4)


def nature():
    model = Standard(nature_torso(4), nature_hidden(3136), 512, 4)
    engine_init(model, NATURE_SEED)
    target = Standard(nature_torso(4), nature_hidden(3136), 512, 4)
    target.load_state_dict(model.state_dict())
    rng = SplitMix64(NATURE_OBS_SEED)
    n = NATURE_BATCH * 4 * 84 * 84
    obs = (rng.next_u64(n) & np.uint64(0xFF)).astype(np.uint8).reshape(NATURE_BATCH, 4, 84, 84)
    next_obs = (rng.next_u64(n) & np.uint64(0xFF)).astype(np.uint8).reshape(NATURE_BATCH, 4, 84, 84)
    actions = np.array([0, 3, 1], dtype=np.int32)
    rewards = np.array([1.0, 0.0, -1.0], dtype=np.float32)
    dones = np.array([0.0, 1.0, 0.0], dtype=np.float32)
    out = {"obs": torch.from_numpy(obs), "next_obs": torch.from_numpy(next_obs),
           "actions": torch.from_numpy(actions), "rewards": torch.from_numpy(rewards),
           "dones": torch.from_numpy(dones)}
    init = {k: v.clone() for k, v in model.state_dict().items()}
    opt = torch.optim.Adam(model.parameters(), lr=NATURE_ADAM["lr"], eps=NATURE_ADAM["eps"], foreach=False)
    batch = (torch.from_numpy(obs), torch.from_numpy(actions), torch.from_numpy(rewards),
             torch.from_numpy(dones), torch.from_numpy(next_obs))
    q, loss, norm, grads = dqn_update(model, target, opt, batch, "huber", "max", None)
    out["q"] = q
    out["loss"] = loss.reshape(1)
    out["grad_norm"] = torch.tensor([norm], dtype=torch.float32)
    for name, g in grads.items():
        out[f"grad.{name}"] = g.flatten()[::NATURE_STRIDE].clone() if name == "network.7.weight" else g
    for name, p in model.state_dict().items():
        flat = p.flatten()
        out[f"param.{name}"] = flat[::NATURE_STRIDE].clone() if name == "network.7.weight" else p.clone()
    # A sanity check of the generator port: the first weights must be what qnet draws.
    out["init_head.network.0.weight"] = init["network.0.weight"].flatten()[:8].clone()
    safetensors.torch.save_file(out, os.path.join(OUT, "nature.safetensors"),
                                metadata={"seed": str(NATURE_SEED), "obs_seed": str(NATURE_OBS_SEED),
                                          "stride": str(NATURE_STRIDE), "gamma": str(GAMMA),
                                          "lr": str(NATURE_ADAM["lr"]), "eps": str(NATURE_ADAM["eps"])})


def check_rust_file(path):
    """Loads a file written by `QNet::save` into the PyTorch model and prints its Q-values."""
    sd = safetensors.torch.load_file(path)
    head = "dueling" if any(k.startswith("torso.") for k in sd) else "standard"
    nature_like = sd[("network" if head == "standard" else "torso") + ".0.weight"].shape[0] == 32
    if nature_like:
        model = (Standard(nature_torso(4), nature_hidden(3136), 512, sd["network.9.bias"].shape[0])
                 if head == "standard" else None)
    else:
        model = tiny(head)
    model.load_state_dict(sd, strict=True)
    shapes = {k: (str(v.dtype), tuple(v.shape)) for k, v in sd.items()}
    rng = SplitMix64(99)
    c, h, w = (4, 84, 84) if nature_like else TINY_INPUT
    obs = (rng.next_u64(2 * c * h * w) & np.uint64(0xFF)).astype(np.uint8).reshape(2, c, h, w)
    with torch.no_grad():
        q = model(torch.from_numpy(obs))
    print(json.dumps({"file": path, "head": head, "tensors": shapes, "q": q.tolist()}))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--check-rust-file", help="load a QNet::save file into PyTorch and print Q-values")
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.check_rust_file:
        check_rust_file(args.check_rust_file)
        return
    os.makedirs(OUT, exist_ok=True)
    n = tiny_cases()
    nature()
    sizes = {f: os.path.getsize(os.path.join(OUT, f)) for f in sorted(os.listdir(OUT))}
    print(json.dumps({"tiny_cases": n, "bytes": sizes, "total_bytes": sum(sizes.values())}))


if __name__ == "__main__":
    main()
