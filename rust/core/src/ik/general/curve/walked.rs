//! The record of the curves walked for one pose ([`Walked`]), so that each curve
//! is walked once ([`walk`](super::walk)).

use super::{settle, OnCurve, ALONG, DENSE, ON_WALKED, STEP, WALKED};
use crate::frame::Frame;
use crate::ik::general::found::within;
use crate::ik::wrap::wrap;
use crate::robot::{Joints, Robot};
use nalgebra::Vector6;

/// The points (and tangents) of the curves walked so far, for [`walk`]: the start
/// and every third point of each walk, up to [`WALKED`] (every start's rule,
/// [`Walked::on_tangent`]), and every point of each, up to [`DENSE`] (a valley
/// start's, [`Walked::on_curve`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct Walked {
    pub(super) q: Vec<Joints>,
    pub(super) n: Vec<Vector6<f64>>,
    pub(super) dense_q: Vec<Joints>,
    pub(super) dense_n: Vec<Vector6<f64>>,
}

impl Walked {
    /// Records `p`, the `k`-th step of a walk (`None`: its start).
    pub(super) fn push(&mut self, p: &OnCurve, k: Option<usize>) {
        if self.q.len() < WALKED && k.is_none_or(|k| k % 3 == 2) {
            self.q.push(p.q);
            self.n.push(p.n);
        }
        if self.dense_q.len() < DENSE {
            self.dense_q.push(p.q);
            self.dense_n.push(p.n);
        }
    }

    /// True when `q` lies within [`ON_WALKED`] of the tangent line at a recorded
    /// point within 2·[`STEP`] of it (max over joints).
    pub(super) fn on_tangent(&self, q: &Joints) -> bool {
        (0..self.q.len()).any(|k| {
            within(&self.q[k], q, 2.0 * STEP) && {
                let d = Vector6::from_fn(|i, _| wrap(q[i] - self.q[k][i]));
                let n = &self.n[k];
                (d - n * n.dot(&d)).norm() <= ON_WALKED
            }
        })
    }

    /// True when the corrected start `p` lies on a walked curve: within
    /// [`ON_WALKED`] of the curve itself, corrected from the nearest of its points
    /// (every point recorded, within one [`STEP`], 2-norm) moved along its tangent
    /// to `p`. Where the curve bends, its tangent line leaves it by κt²/2 ≫
    /// [`ON_WALKED`] a step away, and [`Walked::on_tangent`] alone let a start on a
    /// walked valley walk it again: 5–10 walks of the same valleys per pose of the
    /// calibrated IRB 2400 next to its shoulder continuum. The corrected point lies
    /// on the curve to [`ALONG`]; the elbow partner of `p` is 1e-4…1e-3 rad off it.
    pub(super) fn on_curve(&self, robot: &Robot, target: &Frame, p: &OnCurve) -> bool {
        let mut nearest: Option<(f64, usize)> = None;
        for (k, x) in self.dense_q.iter().enumerate() {
            let d = Vector6::from_fn(|i, _| wrap(p.q[i] - x[i]));
            let dist = d.norm();
            if dist <= STEP && nearest.is_none_or(|(b, _)| dist < b) {
                nearest = Some((dist, k));
            }
        }
        let Some((_, k)) = nearest else {
            return false;
        };
        let (x, n) = (&self.dense_q[k], &self.dense_n[k]);
        let d = Vector6::from_fn(|i, _| wrap(p.q[i] - x[i]));
        let t = n.dot(&d);
        let q: Joints = std::array::from_fn(|i| x[i] + t * n[i]);
        settle(robot, target, q, Some(p), ALONG, f64::INFINITY).is_some_and(|c| {
            let e = Vector6::from_fn(|i, _| wrap(p.q[i] - c.q[i]));
            (e - c.n * c.n.dot(&e)).norm() <= ON_WALKED
        })
    }

    /// True when `q` is within half a [`STEP`] (max over joints) of one of the
    /// densely recorded points `from..to`.
    pub(super) fn reaches(&self, q: &Joints, from: usize, to: usize) -> bool {
        self.dense_q
            .get(from..to.min(self.dense_q.len()))
            .is_some_and(|s| s.iter().any(|x| within(x, q, 0.5 * STEP)))
    }
}
