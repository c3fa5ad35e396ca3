//! The temporal-difference target and loss of a DQN update: what [`crate::Learner::update`]
//! computes between its forward passes, per sample, in the order PyTorch's reference
//! computes it (see `tools/qnet_fixtures.py`).
//!
//! For a transition `(s, a, r, s', done)`:
//! 1. the bootstrap value of `s'` ([`bootstrap`]): `max_a' Q_target(s', a')` (Mnih et al.
//!    2015), or with Double DQN `Q_target(s', argmax_a' Q_online(s', a'))` (van Hasselt et al.
//!    2016);
//! 2. the target ([`target`]): `y = r + γ (1 - done) · bootstrap`, held constant (no gradient
//!    flows through it);
//! 3. the loss of `Q(s, a)` against `y` and its slope ([`loss_and_slope`]): Huber with δ = 1
//!    (`F.smooth_l1_loss`) or squared error (`F.mse_loss`), averaged over the batch. Only
//!    `Q(s, a)` of the action taken gets a gradient.

use crate::argmax;

/// The regression loss between `Q(s, a)` and its target, averaged over the batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loss {
    /// `F.smooth_l1_loss` / `F.huber_loss` with delta 1 (the loss of the Nature DQN).
    Huber,
    /// `F.mse_loss`.
    Mse,
}

/// How the bootstrap value of the next state is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetRule {
    /// `y = r + γ(1 - done) · max_a Q_target(s', a)` (Mnih et al. 2015).
    Max,
    /// Double DQN (van Hasselt et al. 2016):
    /// `y = r + γ(1 - done) · Q_target(s', argmax_a Q_online(s', a))`.
    Double,
}

/// The bootstrap value of one next state from the target network's Q-values of it
/// (`q_target_next`) and, for Double DQN, the online network's (`q_online_next`, unused by
/// [`TargetRule::Max`]). A NaN wins the max, as `torch.max` propagates it.
#[inline]
pub fn bootstrap(rule: TargetRule, q_target_next: &[f32], q_online_next: &[f32]) -> f32 {
    match rule {
        TargetRule::Max => q_target_next.iter().copied().fold(f32::NEG_INFINITY, |m, v| {
            if v > m || v.is_nan() {
                v
            } else {
                m
            }
        }),
        TargetRule::Double => q_target_next[argmax(q_online_next)],
    }
}

/// The TD target `y = r + γ (1 - done) · bootstrap`; `done` is 1.0 where the episode ended at
/// the transition (no bootstrap), else 0.0.
#[inline]
pub fn target(reward: f32, done: f32, gamma: f32, bootstrap: f32) -> f32 {
    reward + gamma * (1.0 - done) * bootstrap
}

/// One sample's loss term and the derivative of the batch loss with respect to its `Q(s, a)`,
/// where `norm` is `1 / batch size` (the mean's factor, which the loss term leaves out).
#[inline]
pub fn loss_and_slope(loss: Loss, q: f32, y: f32, norm: f32) -> (f32, f32) {
    let d = q - y;
    match loss {
        Loss::Huber if d.abs() < 1.0 => (0.5 * d * d, norm * d),
        Loss::Huber => (d.abs() - 0.5, norm * d.signum()),
        Loss::Mse => (d * d, 2.0 * norm * d),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_bootstrap_by_the_rule_and_stop_at_episode_ends() {
        let q_target = [1.0, 5.0, 2.0];
        let q_online = [3.0, 0.0, 4.0];
        assert_eq!(bootstrap(TargetRule::Max, &q_target, &q_online), 5.0);
        assert_eq!(bootstrap(TargetRule::Double, &q_target, &q_online), 2.0);
        assert!(bootstrap(TargetRule::Max, &[1.0, f32::NAN, 9.0], &[]).is_nan());
        assert_eq!(target(1.0, 0.0, 0.5, 4.0), 3.0);
        assert_eq!(target(1.0, 1.0, 0.5, 4.0), 1.0);
    }

    #[test]
    fn huber_is_quadratic_inside_one_and_linear_outside() {
        assert_eq!(loss_and_slope(Loss::Huber, 0.5, 0.0, 0.25), (0.125, 0.125));
        assert_eq!(loss_and_slope(Loss::Huber, -3.0, 0.0, 0.25), (2.5, -0.25));
        assert_eq!(loss_and_slope(Loss::Mse, 3.0, 1.0, 0.5), (4.0, 2.0));
    }
}
