//! Huber loss, the DQN TD loss and TD targets.

use crate::NnError;

/// Huber loss with δ = 1 (PyTorch `smooth_l1_loss` with `beta = 1`) of one difference `d`.
#[inline]
pub fn huber(d: f32) -> f32 {
    let a = d.abs();
    if a < 1.0 { 0.5 * d * d } else { a - 0.5 }
}

/// Derivative of [`huber`] with respect to `d` (PyTorch's backward: `d` inside `[-1, 1]`, the
/// sign outside).
#[inline]
pub fn huber_grad(d: f32) -> f32 {
    d.clamp(-1.0, 1.0)
}

/// The DQN TD loss: mean over the batch of `huber(Q(s_b, a_b) − target_b)`, as
/// `F.smooth_l1_loss(current_q, target_q)` in SB3's `DQN.train`.
///
/// `q` is `[batch × n_actions]`. Writes `∂loss/∂q` into `dq` (same shape; zero except at the
/// gathered actions) and returns the loss.
pub fn td_huber_loss(
    q: &[f32],
    n_actions: usize,
    actions: &[usize],
    targets: &[f32],
    dq: &mut [f32],
) -> Result<f32, NnError> {
    let batch = actions.len();
    check_len("targets", batch, targets.len())?;
    check_len("q", batch * n_actions, q.len())?;
    check_len("dq", batch * n_actions, dq.len())?;
    if let Some((row, &action)) = actions.iter().enumerate().find(|(_, a)| **a >= n_actions) {
        return Err(NnError::ActionOutOfRange {
            row,
            action,
            n_actions,
        });
    }
    dq.fill(0.0);
    let inv = 1.0 / batch as f32;
    let mut sum = 0.0f64;
    for (b, (&a, &t)) in actions.iter().zip(targets).enumerate() {
        let d = q[b * n_actions + a] - t;
        sum += huber(d) as f64;
        dq[b * n_actions + a] = huber_grad(d) * inv;
    }
    Ok((sum / batch.max(1) as f64) as f32)
}

/// DQfD's large-margin loss (Hester et al., 2018, Eq. 3) with a set of advised actions in
/// place of the demonstrator's one: for each row `b` whose `advice[b]` is non-zero (bit `a`
/// set: action `a` advised),
/// `J_b = max_a [Q(s_b, a) + margin·(a not advised)] − max_{a advised} Q(s_b, a)`,
/// which is zero once some advised action leads every other by `margin`. Rows without advice
/// contribute nothing. Returns `weight · Σ_b J_b / batch` and *adds* its gradient to `dq`
/// (on top of the TD loss's), so the two losses are one objective.
pub fn advice_margin_loss(
    q: &[f32],
    n_actions: usize,
    advice: &[u8],
    margin: f32,
    weight: f32,
    dq: &mut [f32],
) -> Result<f32, NnError> {
    let batch = advice.len();
    check_len("q", batch * n_actions, q.len())?;
    check_len("dq", batch * n_actions, dq.len())?;
    let scale = weight / batch.max(1) as f32;
    let mut sum = 0.0f64;
    for (b, &mask) in advice.iter().enumerate() {
        if mask == 0 {
            continue;
        }
        let row = &q[b * n_actions..(b + 1) * n_actions];
        let advised = |a: usize| a < 8 && mask & (1 << a) != 0;
        // The best advised action, and the best of all with the others' margin added (first
        // maximal on ties, as `argmax`).
        let (mut best_advised, mut best_any) = (None::<usize>, 0usize);
        let lifted = |a: usize| row[a] + if advised(a) { 0.0 } else { margin };
        for a in 0..n_actions {
            if advised(a) && best_advised.is_none_or(|e| row[a] > row[e]) {
                best_advised = Some(a);
            }
            if lifted(a) > lifted(best_any) {
                best_any = a;
            }
        }
        // Advice naming no action of this network (bits beyond n_actions) teaches nothing.
        let Some(expert) = best_advised else { continue };
        let j = lifted(best_any) - row[expert];
        if j > 0.0 {
            sum += j as f64;
            dq[b * n_actions + best_any] += scale;
            dq[b * n_actions + expert] -= scale;
        }
    }
    Ok((sum * weight as f64 / batch.max(1) as f64) as f32)
}

/// The discount of the bootstrapped term of a TD target: one γ for the batch (one-step
/// returns), or each sample's own (an n-step return of m rewards bootstraps with γ^m).
#[derive(Clone, Copy, Debug)]
pub enum Discount<'a> {
    /// The same γ for every sample.
    Fixed(f32),
    /// One discount per sample.
    PerSample(&'a [f32]),
}

impl Discount<'_> {
    fn check(&self, batch: usize) -> Result<(), NnError> {
        match self {
            Discount::Fixed(_) => Ok(()),
            Discount::PerSample(d) => check_len("discounts", batch, d.len()),
        }
    }

    fn of(&self, b: usize) -> f32 {
        match self {
            Discount::Fixed(g) => *g,
            Discount::PerSample(d) => d[b],
        }
    }
}

/// SB3's DQN target `r + (1 − terminated)·γ·max_a Q_target(s′, a)`, written into `out`.
///
/// `next_q` is `[batch × n_actions]` from the target network on the next observations.
pub fn td_targets(
    next_q: &[f32],
    n_actions: usize,
    rewards: &[f32],
    terminated: &[bool],
    discount: Discount<'_>,
    out: &mut [f32],
) -> Result<(), NnError> {
    let batch = rewards.len();
    check_len("next_q", batch * n_actions, next_q.len())?;
    check_len("terminated", batch, terminated.len())?;
    check_len("out", batch, out.len())?;
    discount.check(batch)?;
    for b in 0..batch {
        let row = &next_q[b * n_actions..(b + 1) * n_actions];
        let max = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        out[b] = target(rewards[b], terminated[b], discount.of(b), max);
    }
    Ok(())
}

/// Double-DQN target `r + (1 − terminated)·γ·Q_target(s′, argmax_a Q_online(s′, a))`
/// (ties: the first maximal action, as `torch.argmax`).
#[allow(clippy::too_many_arguments)]
pub fn double_td_targets(
    next_q_target: &[f32],
    next_q_online: &[f32],
    n_actions: usize,
    rewards: &[f32],
    terminated: &[bool],
    discount: Discount<'_>,
    out: &mut [f32],
) -> Result<(), NnError> {
    let batch = rewards.len();
    check_len("next_q_target", batch * n_actions, next_q_target.len())?;
    check_len("next_q_online", batch * n_actions, next_q_online.len())?;
    check_len("terminated", batch, terminated.len())?;
    check_len("out", batch, out.len())?;
    discount.check(batch)?;
    for b in 0..batch {
        let a = argmax(&next_q_online[b * n_actions..(b + 1) * n_actions]);
        out[b] = target(
            rewards[b],
            terminated[b],
            discount.of(b),
            next_q_target[b * n_actions + a],
        );
    }
    Ok(())
}

/// Index of the largest value; the first one on ties (0 for an empty slice).
pub fn argmax(v: &[f32]) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate().skip(1) {
        if x > v[best] {
            best = i;
        }
    }
    best
}

#[inline]
fn target(r: f32, terminated: bool, gamma: f32, next: f32) -> f32 {
    // SB3: rewards + (1 - dones) * gamma * next_q_values
    let not_done = if terminated { 0.0 } else { 1.0 };
    r + not_done * gamma * next
}

pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), NnError> {
    if expected == got {
        Ok(())
    } else {
        Err(NnError::Length {
            what,
            expected,
            got,
        })
    }
}
