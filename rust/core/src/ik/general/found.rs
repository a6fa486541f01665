//! Candidates and the solution set: the raw joint vectors of stages 3 and the
//! fallback, and the de-duplicated, evaluated solutions ([`Found`]) with the blob
//! merge of near-singular poses.

use crate::fk;
use crate::frame::Frame;
use crate::ik::general::lanes4;
use crate::ik::general::linalg::{cond2_bound, Lu, Square};
use crate::ik::general::params::{
    decomp_iters, BLOB, MAX_CANDIDATES, RESIDUAL_FLOOR, SAME, SVD_EPS, TWIN_SIGMA,
};
use crate::ik::polish::{self, normalised_jacobian, pose_error, PerLength};
use crate::ik::solutions::ACCEPT;
use crate::ik::wrap::wrap;
use crate::robot::{Joints, Robot};
use std::f64::consts::PI;

/// Wrapped joint values within this (rad) of ±π are written as π (see [`snap_pi`]).
const AT_PI: f64 = 8.0 * f64::EPSILON;

/// `x` (wrapped to (−π, π]) with the values within [`AT_PI`] of ±π replaced by π
/// exactly: the pose determines such a joint only to its rounding, and −π + 2e-16 has
/// no 2π-equivalent inside limits that end at ±π other than itself (π + 2e-16 is
/// outside), so `ik_nearest` from a reference at π (the seed's wrist at θ5 = π, limits
/// ±π) jumped by 2π. π's equivalents π and −π (= π − 2π exactly) are both inside.
fn snap_pi(x: f64) -> f64 {
    if PI - x.abs() <= AT_PI {
        PI
    } else {
        x
    }
}

/// How a pose was solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// The eigenvalue formulation on the arm itself.
    Direct,
    /// Perturb-and-track (special arm, or singular pencil at this pose).
    Fallback,
    /// A nearly special arm's certified route: snapped seeds and the pencil roots
    /// they do not account for.
    Near,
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
    /// A lower bound of `σ_min(J̃)` of each entry: the value (SVD) where `weak`, else
    /// [`TWIN_SIGMA`] (`σ_min ≥ TWIN_SIGMA·σ_max`, and `σ_max ≥ 1` since every column
    /// of `J̃` has a unit rotation part).
    pub smin: [f64; MAX_CANDIDATES],
    /// For an entry numerically on a continuum (`π·σ_min(J̃) ≤ ACCEPT`), moved to the
    /// point of it nearest the reference (see
    /// [`Prepared::solve_set_with`](super::Prepared::solve_set_with)): the joints its
    /// null vectors move (bit j for joint j + 1); 0 for every other entry.
    pub free: [u8; MAX_CANDIDATES],
    /// The residual (length) that evaluating an exact root by FK can show at this
    /// target: [`RESIDUAL_FLOOR`]·(L + |p|), `p` the target's position (the FK of a
    /// far base or tool rounds the position at ε·|p|); set by the stage that fills
    /// the set, 0 (then RESIDUAL_FLOOR·L) otherwise.
    pub floor: f64,
    /// The acceptance of the target ([`acceptance`](crate::ik::solutions::acceptance)):
    /// entries with a residual above it are approximations. Set with `floor`; 0
    /// (then `ACCEPT·L`) otherwise.
    pub accept: f64,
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
    /// A lower bound of `σ_min(J̃)` (see [`Found::smin`]).
    pub(crate) smin: f64,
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
        Self {
            res,
            det,
            weak,
            smin: TWIN_SIGMA,
        }
        .with_smin(robot, &j)
    }

    /// Sets [`Eval::smin`] from the (unnormalised) Jacobian `j` at the point: its
    /// smallest singular value where the point is weak (a 6×6 SVD, only there), else
    /// the bound [`TWIN_SIGMA`].
    pub(crate) fn with_smin(mut self, robot: &Robot, j: &nalgebra::Matrix6<f64>) -> Self {
        self.smin = if self.weak {
            let a = normalised_jacobian(j, PerLength::MultiplyBy(1.0 / robot.scale()));
            // Not converged (NaN entries): 0, the point is taken as singular.
            a.try_svd(false, false, SVD_EPS, decomp_iters(6))
                .map_or(0.0, |s| s.singular_values.min())
        } else {
            TWIN_SIGMA
        };
        self
    }

    /// How far (rad) the root this point approximates can be from it: the pose error
    /// (residual, plus the floor [`Found::floor`], at least [`RESIDUAL_FLOOR`]·L, for
    /// the rounding of its evaluation)
    /// divided by `σ_min(J̃)`, to first order.
    fn uncertainty(res: f64, smin: f64, l: f64, floor: f64) -> f64 {
        (res + floor.max(RESIDUAL_FLOOR * l)) / (l * smin)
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
            smin: [TWIN_SIGMA; MAX_CANDIDATES],
            free: [0; MAX_CANDIDATES],
            floor: 0.0,
            accept: 0.0,
            n: 0,
            path,
            approx: false,
        }
    }

    fn set(&mut self, k: usize, q: Joints, e: &Eval) {
        self.q[k] = q.map(snap_pi);
        self.r[k] = e.res;
        self.det[k] = e.det;
        self.weak[k] = e.weak;
        self.smin[k] = e.smin;
        self.free[k] = 0;
    }

    /// Replaces entry `k` by `q` (evaluated as `e`) on a continuum whose null vectors
    /// move the joints `free` (a mask, see [`Found::free`]).
    pub(crate) fn set_on_continuum(&mut self, k: usize, q: Joints, e: &Eval, free: u8) {
        self.set(k, q, e);
        self.free[k] = free;
    }

    /// Appends `q` (evaluated as `e`) as an entry on a continuum whose null vectors
    /// move the joints `free`, without merging it into an entry near it (the
    /// uncertainty radius of a point on a continuum spans it): [`Found::merge_continua`]
    /// decides which point of a continuum stays. Dropped when the entries are full.
    pub(crate) fn push_on_continuum(&mut self, q: Joints, e: &Eval, free: u8) {
        if self.n < MAX_CANDIDATES {
            self.set_on_continuum(self.n, q, e, free);
            self.n += 1;
        }
    }

    /// One representative per continuum: two entries on continua are on the same one
    /// when they agree (within [`SAME`]) on every joint that neither one's null
    /// vectors move — the joints the pose determines (e.g. θ1, θ2, θ3, θ5 at a wrist
    /// continuum; when both are exact, also `connected`, see below;
    /// on the torus of joint angles a continuum θ4 + θ6 = c is one closed curve, on
    /// which the distance to the reference can have two local minima, so their
    /// projections need not coincide). Of each group the entry nearest `reference`
    /// (Euclidean norm of the wrapped differences) among the exact ones (residual ≤
    /// `exact`) is kept, else the nearest: an entry that could not move to the
    /// reference's point (near, not on, an exact continuum) and one that Newton left
    /// above the floor are both farther from the root than the exact ones (see
    /// [`continuum`](super::continuum)). Entries whose null vectors together move
    /// every joint are one when `connected(a, b)` (the point of `a`'s continuum
    /// nearest `b` is `b`), and two exact entries only when also `one(a, b)` (they
    /// agree on the joints a nearly free direction turns; see
    /// `continuum::one_continuum`).
    pub(crate) fn merge_continua(
        &mut self,
        reference: &Joints,
        exact: f64,
        connected: impl Fn(&Joints, &Joints) -> bool,
        one: impl Fn(&Joints, &Joints) -> bool,
    ) {
        let dist = |q: &Joints| -> f64 { (0..6).map(|i| wrap(q[i] - reference[i]).powi(2)).sum() };
        let better = |a: (f64, &Joints), b: (f64, &Joints)| match (a.0 <= exact, b.0 <= exact) {
            (true, false) => true,
            (false, true) => false,
            _ => dist(a.1) < dist(b.1),
        };
        let mut i = 0;
        while i < self.n {
            let mut j = i + 1;
            while j < self.n {
                let both = self.free[i] != 0 && self.free[j] != 0;
                let fixed = !(self.free[i] | self.free[j]) & 0b11_1111;
                // With no joint fixed (null vectors that move every joint: the seed's
                // elbow at θ3 = π exactly has two zero singular values) agreement on
                // the fixed joints says nothing (the two wrist flips there are
                // different continua): `connected` tells, by moving along the
                // continuum from one toward the other.
                // Two exact entries that agree there may still be two roots (near an
                // exact continuum the pose has exact roots along the nearly free
                // direction, the seed's elbow 1e-6 from θ3 = π: 0.9 rad apart, all
                // joints but θ3 turned by it, at 3e-6 per radian): `one` tells.
                let exact_pair = self.r[i] <= exact && self.r[j] <= exact;
                let same = both
                    && if fixed == 0 {
                        connected(&self.q[i], &self.q[j])
                    } else {
                        (0..6).all(|k| {
                            fixed & (1 << k) == 0 || wrap(self.q[i][k] - self.q[j][k]).abs() < SAME
                        }) && (!exact_pair || one(&self.q[i], &self.q[j]))
                    };
                if same {
                    if better((self.r[j], &self.q[j]), (self.r[i], &self.q[i])) {
                        let (qj, ej, fj) = (self.q[j], self.eval(j), self.free[j]);
                        self.set_on_continuum(i, qj, &ej, fj);
                    }
                    self.remove(j);
                } else {
                    j += 1;
                }
            }
            i += 1;
        }
    }

    /// The evaluation of entry `k`.
    pub(crate) fn eval(&self, k: usize) -> Eval {
        Eval {
            res: self.r[k],
            det: self.det[k],
            weak: self.weak[k],
            smin: self.smin[k],
        }
    }

    /// How far (rad) entry `k` (robot scale `l`) can be from its root: its residual
    /// plus the floor over `L·σ_min(J̃)` ([`Eval::uncertainty`]).
    pub(crate) fn uncertainty_of(&self, k: usize, l: f64) -> f64 {
        Eval::uncertainty(self.r[k], self.smin[k], l, self.floor)
    }

    /// The joint-space radius (rad) within which entry `k` and a point evaluated as
    /// `e` (with the robot scale `l`) are one solution: [`SAME`] when both are
    /// well-conditioned (distinct roots with `σ_min ≥ TWIN_SIGMA` are ≳ 2σ_min/κ ~
    /// 1e-3 apart, `κ` the curvature of the pose map), else the sum of their
    /// uncertainties (each is that close to its root), at most [`BLOB`]: two roots of a
    /// fold `s` apart have `σ_min ≈ κ s`, so they stay apart down to
    /// `s ≈ √(2·RESIDUAL_FLOOR/κ)` ≈ 1e-7, the resolution the input pose allows.
    fn radius(&self, k: usize, e: &Eval, l: f64) -> f64 {
        if !self.weak[k] && !e.weak {
            return SAME;
        }
        let u = Eval::uncertainty(self.r[k], self.smin[k], l, self.floor)
            + Eval::uncertainty(e.res, e.smin, l, self.floor);
        u.min(BLOB)
    }

    /// True when entry `k` and the point `q` (evaluated as `e`) are two distinct exact
    /// roots although within [`Found::radius`]: both exact (residual at most 2× the
    /// floor), farther apart than [`SAME`] beyond the smaller of their own
    /// uncertainties ([`Eval::uncertainty`], the ball in which the better-determined
    /// one's root lies), and the pose error rises between them above the exact level
    /// ([`same_solution`] fails). The radius (the sum of the uncertainties, capped at
    /// [`BLOB`]) bounds the distance to a root along the smallest singular direction
    /// only: a point on a continuum (σ_min ~ 1e-14, radius at the cap) swallowed the
    /// other root of a nearby fold (the Puma's wrist at θ5 = 0 with the elbow 7e-5 from
    /// its stretched fold: the other elbow root 1.3e-4 away, σ_min 1.1e-5, own
    /// uncertainty 2e-11, ridge 3e-10·L between them). Two points of one
    /// near-singular blob, each within the other's uncertainty (a UR5 pose at
    /// σ_min 1e-10…1e-8: 4e-7…1.5e-5 apart, uncertainties 4e-7…7e-5, a ridge of
    /// 1e-14…1e-11·L along their chord), stay one: the closeness bound `SAME + min(u)`
    /// keeps every pair within the tests' duplicate tolerance (1e-6) to the radius.
    fn ridge_between(&self, robot: &Robot, target: &Frame, k: usize, q: &Joints, e: &Eval) -> bool {
        let l = robot.scale();
        let exact = 2.0 * self.floor.max(RESIDUAL_FLOOR * l);
        if self.r[k].max(e.res) > exact {
            return false;
        }
        let own = self
            .uncertainty_of(k, l)
            .min(Eval::uncertainty(e.res, e.smin, l, self.floor));
        !within(&self.q[k], q, SAME + own) && !same_solution(robot, target, &self.q[k], q, exact)
    }

    /// How far apart (rad) entries `i` and `j` can be and still approximate one root:
    /// the sum of their uncertainties, not capped at [`BLOB`] (at most [`VALLEY_MAX`]).
    /// Near an exact continuum (a UR wrist 1e-10 from θ5 = π: σ_min(J̃) ≈ 3e-11) the
    /// solution set is a valley along which the pose error rises only by σ_min·L per
    /// radian: Newton leaves points on it at 1e-12·L, 0.01–0.2 rad from the exact root
    /// they approximate (their radius r/(L·σ_min) says as much), and the blob merge,
    /// capped at BLOB, kept nine of them beside the four exact roots — 18 entries for
    /// 16 slots, and a regular solution was dropped.
    fn reach(&self, i: usize, j: usize, l: f64) -> f64 {
        (self.uncertainty_of(i, l) + self.uncertainty_of(j, l)).min(VALLEY_MAX)
    }

    /// The first entry that `q` (evaluated as `e`) is the same solution as: within the
    /// radius of [`Found::radius`] and not a distinct exact root beside it
    /// ([`Found::ridge_between`]).
    fn known(&self, robot: &Robot, target: &Frame, q: &Joints, e: &Eval) -> Option<usize> {
        let l = robot.scale();
        (0..self.n).find(|&k| {
            within(&self.q[k], q, self.radius(k, e, l))
                && !self.ridge_between(robot, target, k, q, e)
        })
    }

    /// Inserts unless `q` is the same solution as an entry ([`Found::known`]; then
    /// keeps the better one).
    pub(crate) fn insert(&mut self, robot: &Robot, target: &Frame, q: Joints, e: &Eval) {
        if let Some(k) = self.known(robot, target, &q, e) {
            if e.res < self.r[k] {
                self.set(k, q, e);
            }
            return;
        }
        if self.n < MAX_CANDIDATES {
            self.set(self.n, q, e);
            self.n += 1;
        }
    }

    /// Adds the entries of `other` (solutions of `target`) that are not the same
    /// solution as one of these (or as one added before them) by the rule of
    /// [`Found::insert`] ([`Found::known`]), leaving the entries already here as they
    /// are; returns how many were added.
    pub(crate) fn add_new(&mut self, robot: &Robot, target: &Frame, other: &Found) -> usize {
        let n0 = self.n;
        for j in 0..other.n {
            let e = other.eval(j);
            if self.n < MAX_CANDIDATES && self.known(robot, target, &other.q[j], &e).is_none() {
                self.set(self.n, other.q[j], &e);
                self.free[self.n] = other.free[j];
                self.n += 1;
            }
        }
        self.n - n0
    }

    fn remove(&mut self, k: usize) {
        for j in k..self.n - 1 {
            self.q[j] = self.q[j + 1];
            self.r[j] = self.r[j + 1];
            self.det[j] = self.det[j + 1];
            self.weak[j] = self.weak[j + 1];
            self.smin[j] = self.smin[j + 1];
            self.free[j] = self.free[j + 1];
        }
        self.n -= 1;
    }

    /// Near a singular pose `{q : residual < 1e-10 L}` is a small blob, not a point:
    /// two entries closer than [`BLOB`] are one solution when they are within their
    /// uncertainty ([`Found::radius`]), or when the pose error does not rise between
    /// them above their own error level (residual at 1/4, 1/2, 3/4 of the segment below
    /// `max(10·max(r_a, r_b), RESIDUAL_FLOOR·L)`, at most ACCEPT·L): points of a flat valley (Newton
    /// stalled at various depths) merge, while the ridge `κ s²/4` between the two roots
    /// of a fold `s` apart (each with a residual ~1e-16·L) keeps them apart down to `s ≈
    /// 2√(RESIDUAL_FLOOR/κ)`. (A tolerance of the acceptance, 1e-10·L, merged fold
    /// pairs up to ~1e-5 apart and lost one root of each.) The merged entry is the one
    /// with the smaller residual.
    pub(crate) fn merge_blobs(&mut self, robot: &Robot, target: &Frame) {
        let l = robot.scale();
        let mut i = 0;
        while i < self.n {
            let mut j = i + 1;
            while j < self.n {
                let one = within(&self.q[i], &self.q[j], BLOB)
                    && ((within(&self.q[i], &self.q[j], self.radius(i, &self.eval(j), l))
                        && !self.ridge_between(robot, target, i, &self.q[j], &self.eval(j)))
                        || same_solution(
                            robot,
                            target,
                            &self.q[i],
                            &self.q[j],
                            self.level(i, j, l),
                        ));
                if one {
                    if self.r[j] < self.r[i] {
                        let (qj, ej, fj) = (self.q[j], self.eval(j), self.free[j]);
                        self.set(i, qj, &ej);
                        self.free[i] = fj;
                    }
                    self.remove(j);
                } else {
                    j += 1;
                }
            }
            i += 1;
        }
    }

    /// The pose-error level two entries must not rise above between them to be one
    /// solution: 10× the larger residual, at least the floor, never looser than the
    /// acceptance (the old tolerance: at a far base the residuals are ~1e-10·L of
    /// input rounding).
    fn level(&self, i: usize, j: usize, l: f64) -> f64 {
        (10.0 * self.r[i].max(self.r[j]))
            .max(self.floor.max(RESIDUAL_FLOOR * l))
            .min(ACCEPT * l)
    }

    /// The blob merge of [`Found::merge_blobs`] beyond [`BLOB`], after the continuum
    /// step: two entries not on a continuum (`free` 0), at least one of them above
    /// the exact level (2× the floor), farther apart than BLOB but within
    /// [`Found::reach`], are one solution when the valley of the pose error joins
    /// them at their level ([`on_valley`]); the one with the smaller residual stays.
    /// Two exact entries joined by a valley are points of a continuum (the continuum
    /// step keeps the one nearest the reference), so they are left alone, as are the
    /// representatives of continua.
    pub(crate) fn merge_valleys(&mut self, robot: &Robot, target: &Frame) {
        let l = robot.scale();
        let exact = 2.0 * self.floor.max(RESIDUAL_FLOOR * l);
        let mut i = 0;
        while i < self.n {
            let mut j = i + 1;
            while j < self.n {
                let one = self.free[i] == 0
                    && self.free[j] == 0
                    && self.r[i].max(self.r[j]) > exact
                    && !within(&self.q[i], &self.q[j], BLOB)
                    && within(&self.q[i], &self.q[j], self.reach(i, j, l))
                    && on_valley(robot, target, &self.q[i], &self.q[j], self.level(i, j, l));
                if one {
                    if self.r[j] < self.r[i] {
                        let (qj, ej) = (self.q[j], self.eval(j));
                        self.set(i, qj, &ej);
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

/// Largest distance (rad, max over joints) the valley test of [`Found::merge_valleys`]
/// spans: a move along a continuum by up to π is what the pose leaves free; beyond
/// that the chord is no guide to the valley.
const VALLEY_MAX: f64 = PI;

/// Gauss–Newton steps per point of [`on_valley`].
const VALLEY_STEPS: usize = 8;

/// True when `a` and `b` are joined by points of residual below `tol`: at 1/4, 1/2
/// and 3/4 of the chord a → b (differences modulo 2π), Gauss–Newton steps within the
/// hyperplane orthogonal to the chord (at most [`VALLEY_STEPS`], moving at most the
/// chord's length in all) reach a residual below `tol` — [`same_solution`] on a
/// curved valley (along a continuum the other joints move nonlinearly, so the
/// chord's midpoint of two points 0.1 rad apart is ~1e-3·L off the pose). Two
/// distinct roots keep their ridge: the hyperplane between them holds no point of
/// the pose error's valley floor below it.
pub(crate) fn on_valley(robot: &Robot, target: &Frame, a: &Joints, b: &Joints, tol: f64) -> bool {
    let l = robot.scale();
    let d = nalgebra::Vector6::from_fn(|i, _| wrap(b[i] - a[i]));
    let len = d.norm();
    if !(len.is_finite() && len > 0.0) {
        return false;
    }
    let dir = d / len;
    // Projector onto the hyperplane orthogonal to the chord.
    let proj = nalgebra::Matrix6::identity() - dir * dir.transpose();
    [0.25, 0.5, 0.75].iter().all(|&t| {
        let x0: Joints = std::array::from_fn(|i| a[i] + t * d[i]);
        let mut x = x0;
        for _ in 0..=VALLEY_STEPS {
            let (at, jac) = fk::forward_with_jacobian(robot, &x);
            let mut e = pose_error(target, &at);
            if polish::error_residual(&e, l) < tol {
                return true;
            }
            for r in 0..3 {
                e[r] /= l;
            }
            let jp = normalised_jacobian(&jac, PerLength::DivideBy(l)) * proj;
            let Some(svd) = jp.try_svd(true, true, SVD_EPS, decomp_iters(6)) else {
                return false;
            };
            let Ok(step) = svd.solve(&e, 1e-9 * svd.singular_values.max()) else {
                return false;
            };
            let step = proj * step;
            let next: Joints = std::array::from_fn(|i| x[i] + step[i]);
            let moved = (0..6)
                .map(|i| (next[i] - x0[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            if moved.is_nan() || moved > len {
                return false;
            }
            x = next;
        }
        false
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
