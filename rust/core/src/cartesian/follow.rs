//! The global branch choice: dynamic programming over a layered graph of IK solutions.
//!
//! (This file is over 600 lines by decision: the search state, its transitions, the
//! merging and the backtracking share the private `State` bundle and its invariants;
//! split apart they would need it public. The unit tests are in `follow/tests.rs`.)
//!
//! Layer `k` holds the valid IK slots of sample `k`. A node is a slot together with
//! a 2π-equivalent of its joint vector inside the limits; an edge joins two nodes of
//! neighbouring layers when every joint step is within the gap's continuity bound
//! (`bound`, per gap and joint, chosen by the caller). Its cost is the weighted joint
//! distance `√Σ (w_j Δq_j)²`. The search minimises, lexicographically, the number of
//! breaks (places where no edge continues the sequence, including the crossing of
//! layers without nodes) and then the total cost.
//!
//! ## States without the 2^6 blow-up
//!
//! A joint whose range exceeds 2π reaches a value in more than one way (a UR5's
//! ±2π joints: two equivalents each, 64 per slot). The search never lists them.
//! Since every bound is below π, the successor of a joint value is the equivalent of
//! the next sample's value nearest to it — one candidate per joint and slot — so a
//! state is a slot with integer 2π offsets `m` carried forward from the start, and
//! states with equal `(slot, m)` merge. The 2π-shifted copies of a whole sequence
//! have the same steps and costs and differ only in the limits, which act on each
//! joint separately: a state therefore stands for the *bundle* of all its shifted
//! copies `value + 2π t` that stayed inside the limits so far, kept as one integer
//! interval `[lo_j, hi_j]` of shifts per joint (a product of intervals, because the
//! limits act per joint). A bundle is exactly the set of states the brute-force
//! enumeration would carry; two bundles with the same key merge when one dominates
//! the other (no more breaks, no higher cost, and a superset of live shifts) and
//! are both kept otherwise, so the search is exact. After the search, each piece of
//! the chosen sequence gets the shift inside its interval that centres it in the
//! joint range (the first piece; or keeps `q_start`'s equivalent) or that makes the
//! jump from the previous piece smallest (later pieces).
//!
//! ## Breaks
//!
//! When no state of layer `k` has an edge into layer `k + 1` (or `k + 1` has no node,
//! or `k` had none), the sequence restarts at layer `k + 1` (the next layer with
//! nodes) from the cheapest state seen last, one break more, in every slot: going
//! as far as possible before restarting, and restarting everywhere, gives the fewest
//! breaks (the interval-covering argument). A break is therefore placed where the
//! last continuous sequence ends.

use crate::error::{Error, Result};
use std::f64::consts::PI;

const TAU: f64 = 2.0 * PI;
const INV_TAU: f64 = 0.5 / PI;
/// Shift bound for joints whose range is unbounded on a side (any value works there;
/// the interval is clamped so that integer arithmetic stays small).
const FREE_SHIFT: i32 = 1 << 20;
/// States kept per layer at most; beyond it the most expensive are dropped (and
/// [`Followed::truncated`] says so). Unreached in practice: a layer holds about one
/// state per slot.
pub const MAX_STATES: usize = 1024;

/// The IK solutions of the M samples: `q` holds M·K·6 joint values (NaN in empty
/// slots), `valid` M·K flags (non-zero: the slot holds a solution).
#[derive(Debug, Clone, Copy)]
pub struct Layers<'a> {
    /// Joint values, M·K·6, radians.
    pub q: &'a [f64],
    /// Slot validity, M·K.
    pub valid: &'a [u8],
    /// Slots per sample K.
    pub k: usize,
}

/// Bounds, limits, weights and the optional start of [`follow`].
#[derive(Debug, Clone, Copy)]
pub struct FollowParams<'a> {
    /// Largest joint step per gap and joint, (M − 1)·6 values in (0, π).
    pub bound: &'a [f64],
    /// Lower joint limits (−∞ allowed).
    pub lower: [f64; 6],
    /// Upper joint limits (+∞ allowed).
    pub upper: [f64; 6],
    /// Per-joint weights of the distance, ≥ 0.
    pub weights: [f64; 6],
    /// Start configuration: the sequence must begin at the node of sample 0 nearest
    /// to it, in its 2π-equivalent.
    pub start: Option<[f64; 6]>,
    /// Largest accepted distance (rad, per joint) of that node from `start`.
    pub start_tolerance: f64,
}

/// What joins two neighbouring samples in the chosen sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Gap {
    /// An edge: every joint step within the bound.
    Continuous = 0,
    /// A break between two samples that both have a chosen node.
    Jump = 1,
    /// One of the samples has no chosen node (no solution inside the limits).
    Hole = 2,
}

/// The chosen sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct Followed {
    /// Joint values, M·6, radians (unwrapped: continuous along each piece); NaN rows
    /// for samples without a node.
    pub q: Vec<f64>,
    /// Chosen slot per sample, −1 where none.
    pub slot: Vec<i64>,
    /// One [`Gap`] per pair of neighbouring samples (M − 1).
    pub gap: Vec<Gap>,
    /// Weighted joint distance per gap (jumps included; NaN across holes).
    pub step: Vec<f64>,
    /// Sum of the finite steps.
    pub cost: f64,
    /// Number of restarts (jumps and hole crossings).
    pub breaks: usize,
    /// Largest number of states held in one layer.
    pub peak_states: usize,
    /// Some layer exceeded [`MAX_STATES`] (the result may then not be optimal).
    pub truncated: bool,
}

#[derive(Debug, Clone, Copy)]
struct State {
    layer: u32,
    slot: u16,
    /// Offsets of the bundle's base values: `value_j = q_j + 2π m_j`.
    m: [i32; 6],
    /// Live shifts `t` per joint: `value + 2π t` stayed inside the limits.
    lo: [i32; 6],
    hi: [i32; 6],
    breaks: u32,
    cost: f64,
    /// Arena index of the predecessor, `u32::MAX` for a start state.
    parent: u32,
    /// The predecessor is across a break (this state starts a piece).
    restart: bool,
}

impl State {
    fn better(&self, other: &State) -> bool {
        (self.breaks, self.cost) < (other.breaks, other.cost)
    }

    fn dominates(&self, other: &State) -> bool {
        self.breaks <= other.breaks
            && self.cost <= other.cost
            && (0..6).all(|j| self.lo[j] <= other.lo[j] && self.hi[j] >= other.hi[j])
    }
}

/// Adding and subtracting 1.5·2^52 rounds an `f64` of magnitude below 2^51 to the
/// nearest integer (ties to even) in the FPU's default mode, without the libm call
/// that `f64::round` becomes on baseline x86-64 (no SSE4.1).
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// Rounds to the nearest integer, as an `f64` (ties to even, like numpy's `round`).
/// Arguments beyond ±2^51 (never offsets of joint values) fall back to `f64::round`.
#[inline]
fn round(x: f64) -> f64 {
    if x.abs() < 2_251_799_813_685_248.0 {
        (x + ROUNDER) - ROUNDER
    } else {
        x.round()
    }
}

#[inline]
fn floor(x: f64) -> f64 {
    let r = round(x);
    if r > x {
        r - 1.0
    } else {
        r
    }
}

#[inline]
fn ceil(x: f64) -> f64 {
    let r = round(x);
    if r < x {
        r + 1.0
    } else {
        r
    }
}

/// The live shifts of a value under one joint's limits: the `t` with
/// `lower ≤ v + 2π t ≤ upper`, clamped to ±[`FREE_SHIFT`] on unbounded sides.
#[inline]
fn shifts(v: f64, lower: f64, upper: f64) -> (i32, i32) {
    let lo = if lower.is_finite() {
        let mut t = ceil((lower - v) * INV_TAU);
        if v + TAU * t < lower {
            t += 1.0;
        }
        if v + TAU * (t - 1.0) >= lower {
            t -= 1.0;
        }
        t.clamp(-(FREE_SHIFT as f64), FREE_SHIFT as f64) as i32
    } else {
        -FREE_SHIFT
    };
    let hi = if upper.is_finite() {
        let mut t = floor((upper - v) * INV_TAU);
        if v + TAU * t > upper {
            t -= 1.0;
        }
        if v + TAU * (t + 1.0) <= upper {
            t += 1.0;
        }
        t.clamp(-(FREE_SHIFT as f64), FREE_SHIFT as f64) as i32
    } else {
        FREE_SHIFT
    };
    (lo, hi)
}

/// Checks the shapes and values of the inputs; returns M.
fn validate(layers: &Layers<'_>, p: &FollowParams<'_>) -> Result<usize> {
    let k = layers.k;
    if k == 0 || layers.valid.len() % k != 0 || layers.q.len() != layers.valid.len() * 6 {
        return Err(Error::ShapeMismatch {
            what: "q",
            expected: "q of M·K·6 values and valid of M·K values".into(),
            found: format!(
                "{} and {} values (K = {k})",
                layers.q.len(),
                layers.valid.len()
            ),
        });
    }
    if k > u16::MAX as usize {
        return Err(Error::InvalidArgument {
            param: "q",
            reason: format!("at most {} slots per sample, got {k}", u16::MAX),
        });
    }
    let m = layers.valid.len() / k;
    if m > u32::MAX as usize / 2 {
        return Err(Error::InvalidArgument {
            param: "q",
            reason: format!("too many samples: {m}"),
        });
    }
    if p.bound.len() != 6 * m.saturating_sub(1) {
        return Err(Error::ShapeMismatch {
            what: "bound",
            expected: format!(
                "{} values (shape ({}, 6))",
                6 * m.saturating_sub(1),
                m.saturating_sub(1)
            ),
            found: format!("{} values", p.bound.len()),
        });
    }
    if let Some(i) = p.bound.iter().position(|b| !(*b > 0.0 && *b < PI)) {
        return Err(Error::InvalidArgument {
            param: "bound",
            reason: format!(
                "gap {}, joint {}: {} must be in (0, π)",
                i / 6,
                i % 6 + 1,
                p.bound[i]
            ),
        });
    }
    for j in 0..6 {
        if p.lower[j].is_nan() || p.upper[j].is_nan() || p.lower[j] > p.upper[j] {
            return Err(Error::InvalidArgument {
                param: "limits",
                reason: format!(
                    "joint {}: lower {} and upper {} must satisfy lower ≤ upper",
                    j + 1,
                    p.lower[j],
                    p.upper[j]
                ),
            });
        }
        if !(p.weights[j].is_finite() && p.weights[j] >= 0.0) {
            return Err(Error::InvalidArgument {
                param: "weights",
                reason: format!(
                    "joint {}: weight {} must be finite and ≥ 0",
                    j + 1,
                    p.weights[j]
                ),
            });
        }
    }
    if let Some(s) = p.start {
        if let Some(j) = s.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: "q_start",
                index: j,
            });
        }
    }
    // Finiteness of the valid slots: 0·x is NaN for NaN and ±inf and 0 otherwise, so
    // one sum tells; the slow scan only names the row. Per slot the six products in
    // pairs and a select instead of a filter (no iterator chain per slot).
    let mut probe = 0.0f64;
    for (qs, &v) in layers.q.chunks_exact(6).zip(layers.valid) {
        let z: [f64; 6] = std::array::from_fn(|j| 0.0 * qs[j]);
        let sum = (z[0] + z[1]) + (z[2] + z[3]) + (z[4] + z[5]);
        probe += if v != 0 { sum } else { 0.0 };
    }
    if !probe.is_finite() || probe != 0.0 {
        for (i, (qs, &v)) in layers.q.chunks_exact(6).zip(layers.valid).enumerate() {
            if v != 0 && qs.iter().any(|x| !x.is_finite()) {
                return Err(Error::NonFinite {
                    what: "q (valid slot)",
                    index: i / k,
                });
            }
        }
    }
    Ok(m)
}

/// The search itself, over validated inputs.
struct Search<'a> {
    layers: Layers<'a>,
    p: FollowParams<'a>,
    arena: Vec<State>,
    peak: usize,
    truncated: bool,
}

impl<'a> Search<'a> {
    fn node(&self, layer: usize, slot: usize) -> Option<&'a [f64]> {
        let k = self.layers.k;
        if self.layers.valid[layer * k + slot] == 0 {
            return None;
        }
        let at = (layer * k + slot) * 6;
        Some(&self.layers.q[at..at + 6])
    }

    fn values(&self, s: &State) -> [f64; 6] {
        let q = self
            .node(s.layer as usize, s.slot as usize)
            .unwrap_or(&[0.0; 6]);
        std::array::from_fn(|j| q[j] + TAU * s.m[j] as f64)
    }

    fn distance(&self, a: &[f64; 6], b: &[f64; 6]) -> f64 {
        (0..6)
            .map(|j| (self.p.weights[j] * (a[j] - b[j])).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// Adds `s` to the current layer (which starts at arena index `from`), merging by
    /// key and keeping only non-dominated bundles.
    fn push(&mut self, from: usize, s: State) {
        let layer = &mut self.arena[from..];
        let mut i = 0;
        let mut n = layer.len();
        while i < n {
            let o = &layer[i];
            if o.slot == s.slot && o.m == s.m {
                if o.dominates(&s) {
                    return;
                }
                if s.dominates(o) {
                    layer.swap(i, n - 1);
                    n -= 1;
                    continue;
                }
            }
            i += 1;
        }
        let removed = layer.len() - n;
        self.arena.truncate(self.arena.len() - removed);
        if self.arena.len() - from >= MAX_STATES {
            self.truncated = true;
            // Replace the worst state if the new one is better.
            let layer = &mut self.arena[from..];
            let Some((w, worst)) = layer.iter().enumerate().max_by(|a, b| {
                (a.1.breaks, a.1.cost)
                    .partial_cmp(&(b.1.breaks, b.1.cost))
                    .unwrap_or(std::cmp::Ordering::Equal)
            }) else {
                return;
            };
            if s.better(worst) {
                layer[w] = s;
            }
            return;
        }
        self.arena.push(s);
    }

    /// States of every valid slot of `layer` with their full live shifts (the start,
    /// or a restart after a break from `parent`).
    fn fresh(&mut self, layer: usize, parent: Option<usize>) {
        let from = self.arena.len();
        let (breaks, cost, pv) = match parent {
            Some(i) => {
                let s = self.arena[i];
                (s.breaks + 1, s.cost, Some(self.values(&s)))
            }
            None => (0, 0.0, None),
        };
        for slot in 0..self.layers.k {
            let Some(q) = self.node(layer, slot) else {
                continue;
            };
            let mut st = State {
                layer: layer as u32,
                slot: slot as u16,
                m: [0; 6],
                lo: [0; 6],
                hi: [0; 6],
                breaks,
                cost,
                parent: parent.map_or(u32::MAX, |i| i as u32),
                restart: parent.is_some(),
            };
            let mut alive = true;
            for j in 0..6 {
                let (lo, hi) = shifts(q[j], self.p.lower[j], self.p.upper[j]);
                // Joints without limits on either side keep their canonical value.
                let (lo, hi) = if lo == -FREE_SHIFT && hi == FREE_SHIFT {
                    (0, 0)
                } else {
                    (lo, hi)
                };
                if lo > hi {
                    alive = false;
                    break;
                }
                st.lo[j] = lo;
                st.hi[j] = hi;
            }
            if !alive {
                continue;
            }
            if let Some(pv) = &pv {
                // Jump cost: to the live equivalent nearest the previous values.
                let v: [f64; 6] = std::array::from_fn(|j| {
                    let t = round((pv[j] - q[j]) / TAU).clamp(st.lo[j] as f64, st.hi[j] as f64);
                    q[j] + TAU * t
                });
                st.cost += self.distance(&v, pv);
            }
            self.push(from, st);
        }
    }

    /// The start state from `q_start`: the node of layer 0 nearest to it.
    fn start_at(&mut self, start: &[f64; 6]) -> Result<()> {
        let mut best: Option<(f64, State)> = None;
        for slot in 0..self.layers.k {
            let Some(q) = self.node(0, slot) else {
                continue;
            };
            let mut st = State {
                layer: 0,
                slot: slot as u16,
                m: [0; 6],
                lo: [0; 6],
                hi: [0; 6],
                breaks: 0,
                cost: 0.0,
                parent: u32::MAX,
                restart: false,
            };
            let mut worst = 0.0f64;
            for j in 0..6 {
                let m = round((start[j] - q[j]) / TAU);
                st.m[j] = m as i32;
                worst = worst.max((q[j] + TAU * m - start[j]).abs());
            }
            if best.as_ref().is_none_or(|(w, _)| worst < *w) {
                best = Some((worst, st));
            }
        }
        match best {
            Some((w, st)) if w <= self.p.start_tolerance => {
                let v = self.values(&st);
                for j in 0..6 {
                    let (lo, hi) = shifts(v[j], self.p.lower[j], self.p.upper[j]);
                    if !(lo <= 0 && 0 <= hi) {
                        return Err(Error::InvalidArgument {
                            param: "q_start",
                            reason: format!(
                                "joint {} = {} is outside its limits [{}, {}]",
                                j + 1,
                                start[j],
                                self.p.lower[j],
                                self.p.upper[j]
                            ),
                        });
                    }
                }
                self.arena.push(st);
                Ok(())
            }
            Some((w, _)) => Err(Error::InvalidArgument {
                param: "q_start",
                reason: format!(
                    "no IK solution of the first sample within {} rad of it (nearest: {w:.3e} rad)",
                    self.p.start_tolerance
                ),
            }),
            None => Err(Error::InvalidArgument {
                param: "q_start",
                reason: "the first sample has no IK solution".into(),
            }),
        }
    }

    /// Continuous successors of the states `prev` (arena range) into `layer`.
    fn advance(&mut self, prev: std::ops::Range<usize>, layer: usize) {
        let from = self.arena.len();
        let b = &self.p.bound[(layer - 1) * 6..layer * 6];
        let bound: [f64; 6] = std::array::from_fn(|j| b[j]);
        // The layer's slots, sliced once (`node` per slot re-derives the offsets).
        let k = self.layers.k;
        let qs = &self.layers.q[layer * k * 6..(layer + 1) * k * 6];
        let valid = &self.layers.valid[layer * k..(layer + 1) * k];
        for i in prev {
            let s = self.arena[i];
            let v = self.values(&s);
            for (slot, (q, &flag)) in qs.chunks_exact(6).zip(valid).enumerate() {
                if flag == 0 {
                    continue;
                }
                // Joint steps first (most candidates fail on the first joint).
                let mut m = [0.0; 6];
                let mut w = [0.0; 6];
                let mut ok = true;
                for j in 0..6 {
                    m[j] = round((v[j] - q[j]) * INV_TAU);
                    w[j] = q[j] + TAU * m[j];
                    if (w[j] - v[j]).abs() > bound[j] {
                        ok = false;
                        break;
                    }
                }
                if !ok {
                    continue;
                }
                let mut next = s;
                next.layer = layer as u32;
                next.slot = slot as u16;
                next.parent = i as u32;
                next.restart = false;
                let mut d2 = 0.0;
                for j in 0..6 {
                    // Fast path: every live shift keeps the new value inside the limits.
                    let (lo_v, hi_v) = (w[j] + TAU * s.lo[j] as f64, w[j] + TAU * s.hi[j] as f64);
                    if !(lo_v >= self.p.lower[j] && hi_v <= self.p.upper[j]) {
                        let (lo, hi) = shifts(w[j], self.p.lower[j], self.p.upper[j]);
                        next.lo[j] = s.lo[j].max(lo);
                        next.hi[j] = s.hi[j].min(hi);
                        if next.lo[j] > next.hi[j] {
                            ok = false;
                            break;
                        }
                    }
                    next.m[j] = m[j] as i32;
                    d2 += (self.p.weights[j] * (w[j] - v[j])).powi(2);
                }
                if ok {
                    next.cost = s.cost + d2.sqrt();
                    self.push(from, next);
                }
            }
        }
    }

    fn best_in(&self, range: std::ops::Range<usize>) -> Option<usize> {
        range.reduce(|a, b| {
            if self.arena[b].better(&self.arena[a]) {
                b
            } else {
                a
            }
        })
    }
}

/// Chooses the sequence of IK solutions along the samples: fewest breaks, then least
/// weighted joint distance (see the module docs).
///
/// ```
/// use sixr_core::cartesian::{follow, FollowParams, Gap, Layers};
/// // Three samples, two slots each (joints 1 and 2 shown). The nearest first step
/// // (slot 0, 0.10 rad) leads away from where the path goes; the global choice
/// // takes slot 1 (0.12 rad) and then 0.01 rad, 0.13 in all (greedy: 0.264).
/// let q = [
///     0.0, 0.0, 0., 0., 0., 0., /**/ 0.0, 0.0, 0., 0., 0., 0.,
///     0.10, 0.0, 0., 0., 0., 0., /**/ 0.0, 0.12, 0., 0., 0., 0.,
///     0.38, 0.0, 0., 0., 0., 0., /**/ 0.0, 0.13, 0., 0., 0., 0.,
/// ];
/// let inf = f64::INFINITY;
/// let out = follow(
///     Layers { q: &q, valid: &[1; 6], k: 2 },
///     FollowParams {
///         bound: &[0.3; 12],
///         lower: [-inf; 6],
///         upper: [inf; 6],
///         weights: [1.0; 6],
///         start: Some([0.0; 6]),
///         start_tolerance: 1e-6,
///     },
/// )
/// .unwrap();
/// assert_eq!(out.slot[1], 1);
/// assert!((out.cost - 0.13).abs() < 1e-12 && out.gap == [Gap::Continuous; 2]);
/// ```
pub fn follow(layers: Layers<'_>, p: FollowParams<'_>) -> Result<Followed> {
    let m = validate(&layers, &p)?;
    let mut out = Followed {
        q: vec![f64::NAN; 6 * m],
        slot: vec![-1; m],
        gap: vec![Gap::Hole; m.saturating_sub(1)],
        step: vec![f64::NAN; m.saturating_sub(1)],
        cost: 0.0,
        breaks: 0,
        peak_states: 0,
        truncated: false,
    };
    if m == 0 {
        return Ok(out);
    }
    let mut search = Search {
        layers,
        p,
        arena: Vec::with_capacity(m * 2),
        peak: 0,
        truncated: false,
    };
    // `last`: arena range of the most recent layer that has states.
    let mut last: Option<std::ops::Range<usize>> = None;
    for layer in 0..m {
        let from = search.arena.len();
        match &last {
            None => {
                if layer == 0 {
                    if let Some(start) = p.start {
                        search.start_at(&start)?;
                    } else {
                        search.fresh(0, None);
                    }
                } else if p.start.is_none() {
                    search.fresh(layer, None);
                }
            }
            Some(prev) => {
                if prev.end == from && search.arena[prev.start].layer as usize + 1 == layer {
                    search.advance(prev.clone(), layer);
                }
                if search.arena.len() == from {
                    let best = search.best_in(prev.clone());
                    if let Some(b) = best {
                        search.fresh(layer, Some(b));
                    }
                }
            }
        }
        let to = search.arena.len();
        search.peak = search.peak.max(to - from);
        if to > from {
            last = Some(from..to);
        }
    }
    let Some(final_range) = last else {
        return Ok(out);
    };
    let Some(end) = search.best_in(final_range) else {
        return Ok(out);
    };
    // Backtrack: collect the chain of states, end first.
    let mut chain = Vec::new();
    let mut i = end;
    loop {
        chain.push(i);
        let s = &search.arena[i];
        if s.parent == u32::MAX || chain.len() > m {
            break;
        }
        i = s.parent as usize;
    }
    chain.reverse();
    // Split into pieces at restarts; choose each piece's shifts.
    let mut prev_last: Option<[f64; 6]> = None;
    let mut a = 0;
    while a < chain.len() {
        let mut b = a + 1;
        while b < chain.len() && !search.arena[chain[b]].restart {
            b += 1;
        }
        let piece = &chain[a..b];
        let last_state = search.arena[piece[piece.len() - 1]];
        let vals: Vec<[f64; 6]> = piece
            .iter()
            .map(|&i| search.values(&search.arena[i]))
            .collect();
        let mut t = [0i32; 6];
        for j in 0..6 {
            let (lo, hi) = (last_state.lo[j], last_state.hi[j]);
            let ideal = match prev_last {
                // Later pieces: the smallest jump from where the previous one ended.
                Some(pl) => (pl[j] - vals[0][j]) / TAU,
                None => {
                    let (mn, mx) = vals
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                            (a.min(v[j]), b.max(v[j]))
                        });
                    let centre = if p.lower[j].is_finite() && p.upper[j].is_finite() {
                        0.5 * (p.lower[j] + p.upper[j])
                    } else {
                        0.0
                    };
                    (centre - 0.5 * (mn + mx)) / TAU
                }
            };
            t[j] = (round(ideal) as i64).clamp(lo as i64, hi as i64) as i32;
        }
        for (&i, v) in piece.iter().zip(&vals) {
            let s = &search.arena[i];
            let l = s.layer as usize;
            for j in 0..6 {
                out.q[6 * l + j] = v[j] + TAU * t[j] as f64;
            }
            out.slot[l] = s.slot as i64;
        }
        let lv = vals[vals.len() - 1];
        prev_last = Some(std::array::from_fn(|j| lv[j] + TAU * t[j] as f64));
        a = b;
    }
    // Gaps and steps.
    for g in 0..m - 1 {
        let (x, y) = (out.slot[g], out.slot[g + 1]);
        if x < 0 || y < 0 {
            continue;
        }
        let qa: [f64; 6] = std::array::from_fn(|j| out.q[6 * g + j]);
        let qb: [f64; 6] = std::array::from_fn(|j| out.q[6 * g + 6 + j]);
        out.step[g] = search.distance(&qa, &qb);
        out.gap[g] = Gap::Jump;
    }
    for w in chain.windows(2) {
        let s = &search.arena[w[1]];
        if !s.restart {
            out.gap[s.layer as usize - 1] = Gap::Continuous;
        }
    }
    let end_state = &search.arena[end];
    out.breaks = end_state.breaks as usize;
    out.cost = out.step.iter().filter(|x| x.is_finite()).sum();
    out.peak_states = search.peak;
    out.truncated = search.truncated;
    Ok(out)
}

#[cfg(test)]
mod tests;
