//! Candidates and the solution set: the raw joint vectors of stages 3 and the
//! fallback, and the de-duplicated, evaluated solutions ([`Found`]) with the blob
//! merge of near-singular poses.

use crate::fk;
use crate::frame::Frame;
use crate::ik::general::lanes4;
use crate::ik::general::linalg::{cond2_bound, Lu, Square};
use crate::ik::general::params::{MAX_CANDIDATES, SAME, TWIN_SIGMA};
use crate::ik::polish::{self, normalised_jacobian, pose_error, PerLength};
use crate::ik::solutions::ACCEPT;
use crate::ik::wrap::wrap;
use crate::robot::{Joints, Robot};

/// How a pose was solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// The eigenvalue formulation on the arm itself.
    Direct,
    /// Perturb-and-track (special arm, or singular pencil at this pose).
    Fallback,
}

/// Raw joint-vector candidates.
#[derive(Debug, Clone, Copy)]
pub struct Candidates {
    /// Joint values (radians).
    pub q: [Joints; MAX_CANDIDATES],
    /// Number of entries in `q`.
    pub n: usize,
}

impl Default for Candidates {
    fn default() -> Self {
        Self {
            q: [[0.0; 6]; MAX_CANDIDATES],
            n: 0,
        }
    }
}

impl Candidates {
    /// Appends (ignored when full).
    pub fn push(&mut self, q: Joints) {
        if self.n < MAX_CANDIDATES {
            self.q[self.n] = q;
            self.n += 1;
        }
    }
}

/// The solution set before it is written into slots.
#[derive(Debug, Clone, Copy)]
pub struct Found {
    /// Joint values (wrapped).
    pub q: [Joints; MAX_CANDIDATES],
    /// Residuals (length unit).
    pub r: [f64; MAX_CANDIDATES],
    /// `det J̃` (Jacobian with position rows ÷ L) of each entry.
    pub det: [f64; MAX_CANDIDATES],
    /// Entries whose Jacobian may have σ_min/σ_max below [`TWIN_SIGMA`].
    pub weak: [bool; MAX_CANDIDATES],
    /// Number of entries.
    pub n: usize,
    /// Which path produced them.
    pub path: Path,
    /// Approximations of an unreachable pose (approximate mode).
    pub approx: bool,
}

/// Residual, Jacobian determinant and conditioning of one joint vector (one FK pass).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Eval {
    pub(crate) res: f64,
    pub(crate) det: f64,
    pub(crate) weak: bool,
}

impl Eval {
    pub(crate) fn at(robot: &Robot, target: &Frame, q: &Joints) -> Self {
        let (at, j) = fk::forward_with_jacobian(robot, q);
        let res = polish::error_residual(&pose_error(target, &at), robot.scale());
        Self::from_jacobian(robot, res, j)
    }

    /// From the residual and the (unnormalised) Jacobian at the point.
    pub(crate) fn from_jacobian(robot: &Robot, res: f64, j: nalgebra::Matrix6<f64>) -> Self {
        let a = Self::normalised(robot, &j);
        let lu = Lu::new(a);
        let det = lu.determinant();
        // σ_min/σ_max = 1/κ₂ ≥ 1/√(κ₁ κ∞).
        let weak = 1.0 / cond2_bound(&a, &lu) < TWIN_SIGMA;
        Self { res, det, weak }
    }

    /// `J̃`: the Jacobian with its position rows ÷ L, row-major.
    fn normalised(robot: &Robot, j: &nalgebra::Matrix6<f64>) -> Square<6> {
        let j = normalised_jacobian(j, PerLength::MultiplyBy(1.0 / robot.scale()));
        std::array::from_fn(|i| std::array::from_fn(|k| j[(i, k)]))
    }

    /// [`Eval::from_jacobian`]'s determinant and flag (bit-identical) of four points
    /// at once, with the LU factors of their `J̃` for a Newton step.
    pub(crate) fn four(robot: &Robot, at: &[(Frame, nalgebra::Matrix6<f64>); 4]) -> lanes4::Eval4 {
        let js = at.each_ref().map(|(_, j)| Self::normalised(robot, j));
        let a =
            std::array::from_fn(|i| std::array::from_fn(|k| std::array::from_fn(|g| js[g][i][k])));
        lanes4::evaluate4(&a, TWIN_SIGMA)
    }
}

impl Found {
    pub(crate) fn empty(path: Path) -> Self {
        Self {
            q: [[0.0; 6]; MAX_CANDIDATES],
            r: [0.0; MAX_CANDIDATES],
            det: [0.0; MAX_CANDIDATES],
            weak: [false; MAX_CANDIDATES],
            n: 0,
            path,
            approx: false,
        }
    }

    fn set(&mut self, k: usize, q: Joints, e: &Eval) {
        self.q[k] = q;
        self.r[k] = e.res;
        self.det[k] = e.det;
        self.weak[k] = e.weak;
    }

    /// Inserts unless a solution within [`SAME`] exists (then keeps the better one).
    pub(crate) fn insert(&mut self, q: Joints, e: &Eval) {
        for k in 0..self.n {
            if within(&self.q[k], &q, SAME) {
                if e.res < self.r[k] {
                    self.set(k, q, e);
                }
                return;
            }
        }
        if self.n < MAX_CANDIDATES {
            self.set(self.n, q, e);
            self.n += 1;
        }
    }

    fn remove(&mut self, k: usize) {
        for j in k..self.n - 1 {
            self.q[j] = self.q[j + 1];
            self.r[j] = self.r[j + 1];
            self.det[j] = self.det[j + 1];
            self.weak[j] = self.weak[j + 1];
        }
        self.n -= 1;
    }

    /// Near a singular pose `{q : residual < 1e-10 L}` is a small blob, not a point:
    /// two solutions closer than 1e-3 rad whose segment stays below the acceptance
    /// residual (at 1/4, 1/2, 3/4) are one solution.
    pub(crate) fn merge_blobs(&mut self, robot: &Robot, target: &Frame) {
        let tol = ACCEPT * robot.scale();
        let mut i = 0;
        while i < self.n {
            let mut j = i + 1;
            while j < self.n {
                if within(&self.q[i], &self.q[j], 1e-3)
                    && same_solution(robot, target, &self.q[i], &self.q[j], tol)
                {
                    if self.r[j] < self.r[i] {
                        self.q[i] = self.q[j];
                        self.r[i] = self.r[j];
                        self.det[i] = self.det[j];
                        self.weak[i] = self.weak[j];
                    }
                    self.remove(j);
                } else {
                    j += 1;
                }
            }
            i += 1;
        }
    }
}

/// True when the residual stays below `tol` at 1/4, 1/2, 3/4 of the segment a → b
/// (differences taken modulo 2π): the test of "the same solution" near singular poses.
pub fn same_solution(robot: &Robot, target: &Frame, a: &Joints, b: &Joints, tol: f64) -> bool {
    [0.25, 0.5, 0.75].iter().all(|&t| {
        let q: Joints = std::array::from_fn(|i| a[i] + t * wrap(b[i] - a[i]));
        polish::residual(robot, target, &q) < tol
    })
}

/// `joint_distance(a, b) < tol`, stopping at the first joint that is `tol` or more
/// apart (a NaN difference counts as near, as `joint_distance`'s max ignores it).
#[inline]
pub(crate) fn within(a: &Joints, b: &Joints, tol: f64) -> bool {
    for (x, y) in a.iter().zip(b) {
        if wrap(x - y).abs() >= tol {
            return false;
        }
    }
    true
}

/// Largest joint difference modulo 2π.
pub fn joint_distance(a: &Joints, b: &Joints) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| wrap(x - y).abs())
        .fold(0.0, f64::max)
}
