//! Classification of an arm's geometry, done once when its
//! [`IkModel`](super::IkModel) is built: which solver families apply, and which one
//! `solver="auto"` uses.
//!
//! Tolerances are tight on purpose ([`LENGTH_TOL`]·L for lengths, [`ANGLE_TOL`] rad
//! for twists): a calibrated arm whose axes are only nearly intersecting or nearly
//! parallel (say 1e-6 off) is **not** special, and goes to the general solver, which
//! solves it exactly. Within the tolerance a closed form is exact to ~1e-9 and the
//! Newton polish removes the rest.

use crate::error::{Error, Result};
use crate::robot::Link;
use nalgebra::{Matrix6, Vector3};

/// Lengths below `LENGTH_TOL · L` count as zero.
pub const LENGTH_TOL: f64 = 1e-10;
/// |sin α| below this counts as a parallel pair of axes.
pub const ANGLE_TOL: f64 = 1e-10;
/// Axes must be at least this far from parallel (|sin α|) to count as intersecting
/// at a single point.
const MIN_TWIST: f64 = 1e-6;

/// How the position part (θ1, θ2, θ3) of a spherical-wrist arm is solved; also fixes
/// the meaning of the two arm branch bits of a slot (see [`super::closed::spherical`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ArmCase {
    /// Axes 2 and 3 parallel: θ1 from the lateral offset (2 roots), then a planar
    /// 2R problem for θ3 (2 roots) and θ2. Puma 560, ABB/KUKA/Fanuc (OPW) arms.
    Parallel23,
    /// a1 = 0 (axes 1 and 2 meet): θ3 from the wrist centre's distance (2 roots), θ2
    /// from its height (2 roots), θ1 from its plane angle. The paper's seed robot.
    ShoulderIntersecting,
    /// α1 = 0 (axes 1 and 2 parallel): θ3 from the height (2 roots), θ2 from the
    /// distance (2 roots), θ1 from the plane angle.
    ShoulderParallel,
    /// General Pieper arm: a degree-4 trigonometric polynomial in θ3 (up to 4 real
    /// roots), then θ2 and θ1 uniquely.
    Quartic,
}

impl ArmCase {
    /// Name used in docs and the Python API.
    pub fn name(self) -> &'static str {
        match self {
            ArmCase::Parallel23 => "parallel23",
            ArmCase::ShoulderIntersecting => "shoulder-intersecting",
            ArmCase::ShoulderParallel => "shoulder-parallel",
            ArmCase::Quartic => "quartic",
        }
    }
}

/// What is special about an arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Geometry {
    /// Axes 4, 5, 6 meet in one point; how the arm part is solved.
    pub spherical: Option<ArmCase>,
    /// Axes 2, 3, 4 are parallel (UR type) and the closed form of
    /// [`super::closed::parallel`] applies: a2, a3 ≠ 0 and axes 1, 5, 6 not parallel to their
    /// neighbours.
    pub parallel: bool,
}

impl Geometry {
    /// The exact solver families that apply, fastest first (the general solver
    /// always applies).
    pub fn solvers(&self) -> Vec<SolverKind> {
        let mut v = Vec::with_capacity(3);
        if self.spherical.is_some() {
            v.push(SolverKind::Spherical);
        }
        if self.parallel {
            v.push(SolverKind::Parallel);
        }
        v.push(SolverKind::General);
        v
    }

    /// The solver `solver="auto"` uses: the fastest exact one that applies.
    pub fn auto_solver(&self) -> SolverKind {
        if self.spherical.is_some() {
            SolverKind::Spherical
        } else if self.parallel {
            SolverKind::Parallel
        } else {
            SolverKind::General
        }
    }
}

/// Solver families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SolverKind {
    /// Closed form for arms whose last three axes meet in a point (Pieper).
    Spherical,
    /// Closed form for arms with three consecutive parallel axes (UR type).
    Parallel,
    /// Eigenvalue solver for any 6R arm.
    General,
}

impl SolverKind {
    /// Slots this family fills.
    pub fn max_solutions(self) -> usize {
        match self {
            SolverKind::Spherical | SolverKind::Parallel => 8,
            SolverKind::General => 16,
        }
    }
    /// Lower-case name used in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Spherical => "spherical",
            SolverKind::Parallel => "parallel",
            SolverKind::General => "general",
        }
    }
    /// Parses a name of [`SolverKind::name`].
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "spherical" => Some(SolverKind::Spherical),
            "parallel" => Some(SolverKind::Parallel),
            "general" => Some(SolverKind::General),
            _ => None,
        }
    }
}

/// The solver a call asks for: `"auto"` (the fastest exact one that applies, see
/// [`Geometry::auto_solver`]) or one family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SolverChoice {
    /// The fastest exact family that applies to the arm.
    Auto,
    /// This family (an error later if it does not apply).
    Family(SolverKind),
}

impl SolverChoice {
    /// The family this choice means for an arm of `geometry`.
    pub fn resolve(self, geometry: &Geometry) -> SolverKind {
        match self {
            SolverChoice::Auto => geometry.auto_solver(),
            SolverChoice::Family(kind) => kind,
        }
    }
}

impl std::str::FromStr for SolverChoice {
    type Err = crate::error::Error;
    /// Parses `"auto"` or a [`SolverKind::name`]; the error names the argument
    /// `solver` and the names allowed.
    fn from_str(s: &str) -> crate::error::Result<Self> {
        if s == "auto" {
            return Ok(SolverChoice::Auto);
        }
        SolverKind::from_name(s)
            .map(SolverChoice::Family)
            .ok_or_else(|| crate::error::Error::InvalidArgument {
                param: "solver",
                reason: format!("expected 'auto', 'spherical', 'parallel' or 'general', got {s:?}"),
            })
    }
}

/// The arm's own length scale `L_arm = Σ|a| + Σ|d|` of its internal links: the
/// classification and the closed forms' internal tolerances are relative to it, not to
/// `robot.scale()` (which includes the tool's translation: a tool 10⁶·L_arm long
/// does not change the arm's geometry, and relative to L it would make every length
/// of the arm "zero" and every equation "free"; diagnosis §6). The acceptance stays
/// relative to `robot.scale()`. Falls back to `robot_scale` when the links have no
/// length (or their sum is not finite).
pub fn arm_scale(links: &[Link; 6], robot_scale: f64) -> f64 {
    let l: f64 = links.iter().map(|l| l.a.abs() + l.d.abs()).sum();
    if l.is_finite() && l > 0.0 {
        l
    } else {
        robot_scale
    }
}

fn zero_len(x: f64, scale: f64) -> bool {
    x.abs() <= LENGTH_TOL * scale
}

/// Classifies the internal modified-DH chain (`links[i]` carries α_{i}, a_{i} of the
/// link before joint i+1, and d_{i+1}).
pub fn classify(links: &[Link; 6], scale: f64) -> Geometry {
    let sa = |i: usize| links[i].sa.abs();
    // Wrist: a4 = a5 = 0 and d5 = 0 put axes 4, 5, 6 through one point (origin 4).
    let spherical_wrist = zero_len(links[4].a, scale)
        && zero_len(links[5].a, scale)
        && zero_len(links[4].d, scale)
        && sa(4) > MIN_TWIST
        && sa(5) > MIN_TWIST;
    let spherical = if !spherical_wrist {
        None
    } else if sa(2) <= ANGLE_TOL && sa(1) > MIN_TWIST && !zero_len(links[2].a, scale) {
        Some(ArmCase::Parallel23)
    } else if zero_len(links[1].a, scale)
        && zero_len(links[2].a, scale)
        && zero_len(links[1].d, scale)
    {
        // a1 = a2 = d2 = 0: axes 1, 2, 3 meet in one point; the wrist centre's
        // distance from it does not depend on θ3 (a rank-deficient arm, refused by
        // `check_generic_rank`): no closed form.
        None
    } else if zero_len(links[1].a, scale) && sa(1) > MIN_TWIST {
        Some(ArmCase::ShoulderIntersecting)
    } else if sa(1) <= ANGLE_TOL && !zero_len(links[1].a, scale) && sa(2) > MIN_TWIST {
        Some(ArmCase::ShoulderParallel)
    } else if sa(1) > MIN_TWIST && sa(2) > MIN_TWIST {
        Some(ArmCase::Quartic)
    } else {
        None
    };
    // Axes 2, 3, 4 parallel; a2, a3 ≠ 0 (else two of them coincide); axis 1 not
    // parallel to axis 2, axis 5 not to axis 4, axis 6 not to axis 5 (else θ1, θ5 or
    // θ6 leaves the projected equations and every pose has a continuum).
    let parallel = sa(2) <= ANGLE_TOL
        && sa(3) <= ANGLE_TOL
        && !zero_len(links[2].a, scale)
        && !zero_len(links[3].a, scale)
        && sa(1) > MIN_TWIST
        && sa(4) > MIN_TWIST
        && sa(5) > MIN_TWIST;
    Geometry {
        spherical,
        parallel,
    }
}

/// An arm is refused when σ_min(J̃) ≤ `RANK_TOL · σ_max(J̃)` at every one of the
/// `RANK_SAMPLES` configurations tried: there every pose is numerically on a
/// continuum (moving by π along the null direction changes the pose by at most
/// `π · RANK_TOL = ACCEPT` relative to the arm's size and J̃'s largest singular
/// value), i.e. the arm has fewer than six
/// independent joints. A generic-rank-6 arm's ratio at a random configuration is a
/// plain number (≥ 1e-3 for every arm of the test suites; an arm only 1e-6 from a
/// degenerate one has ~1e-6), a rank-deficient one's is rounding (≲ 1e-15).
pub const RANK_TOL: f64 = super::solutions::ACCEPT / std::f64::consts::PI;

/// Configurations [`check_generic_rank`] tries (fixed, so the decision is
/// deterministic: a quasi-random sequence in [−π, π)⁶).
const RANK_SAMPLES: usize = 8;

/// The Jacobian of the internal chain `links` at `q` (no base, no tool: neither
/// changes the rank), referred to the origin of frame 6, position rows divided by
/// their largest entry (the arm's effective size at `q`; scaling rows does not
/// change the rank, and `Σ|a| + Σ|d|` overstates the size of a table whose long
/// offsets cancel, as the exact table of nearly parallel axes).
fn chain_jacobian(links: &[Link; 6], q: &[f64; 6]) -> Matrix6<f64> {
    let (mut c, mut p) = ([Vector3::x(), Vector3::y(), Vector3::z()], Vector3::zeros());
    let mut axes = [Vector3::zeros(); 6];
    let mut origins = [Vector3::zeros(); 6];
    for i in 0..6 {
        let (s, co) = (q[i] + links[i].offset).sin_cos();
        crate::fk::apply_link_cs(&mut c, &mut p, &links[i], co, s);
        axes[i] = c[2];
        origins[i] = p;
    }
    let lin: [Vector3<f64>; 6] = std::array::from_fn(|i| axes[i].cross(&(p - origins[i])));
    // Largest entry, not norm: squares of lengths 1e±200 under/overflow.
    let size = lin.iter().fold(0.0f64, |m, v| m.max(v.amax()));
    let unit = if size.is_finite() && size > 0.0 {
        size
    } else {
        1.0
    };
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&(lin[i] / unit));
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&axes[i]);
    }
    j
}

/// Refuses an arm without six independent joints (diagnosis §5): checks the
/// generic rank of J̃ at `RANK_SAMPLES` fixed configurations (see [`RANK_TOL`]).
/// The error names the joints that move together without moving the flange (the
/// null vector at the best-conditioned sample) and the arm's degrees of freedom.
/// Called where robots are built for the user (the Python constructor); the core's
/// `Robot::new` stays permissive (tests build degenerate arms on purpose).
pub fn check_generic_rank(links: &[Link; 6]) -> Result<()> {
    // (ratio, rank, null vector) of the best-conditioned sample.
    let mut best: Option<(f64, usize, [f64; 6])> = None;
    for k in 0..RANK_SAMPLES {
        // Additive recurrence with the plastic-number-like irrationals: well spread.
        let q: [f64; 6] = std::array::from_fn(|j| {
            let x = ((k + 1) as f64 * (0.5698402909980532 + 0.1234 * j as f64)).fract();
            std::f64::consts::PI * (2.0 * x - 1.0)
        });
        let jac = chain_jacobian(links, &q);
        // Bounded: a non-converging SVD (non-finite lengths) says nothing; skip.
        let Some(svd) = jac.try_svd(false, true, f64::EPSILON, 1000) else {
            continue;
        };
        let sv = svd.singular_values;
        let (mut imax, mut imin) = (0, 0);
        for i in 0..6 {
            if sv[i] > sv[imax] {
                imax = i;
            }
            if sv[i] < sv[imin] {
                imin = i;
            }
        }
        if sv[imax].is_nan() || sv[imax] <= 0.0 {
            continue;
        }
        let ratio = sv[imin] / sv[imax];
        if ratio > RANK_TOL {
            return Ok(());
        }
        if best.is_none_or(|b| ratio > b.0) {
            let rank = (0..6).filter(|&i| sv[i] > RANK_TOL * sv[imax]).count();
            let null = svd
                .v_t
                .map_or([0.0; 6], |vt| std::array::from_fn(|j| vt[(imin, j)]));
            best = Some((ratio, rank, null));
        }
    }
    let Some((_, rank, null)) = best else {
        return Ok(());
    };
    let big = null.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let joints: Vec<String> = (0..6)
        .filter(|&j| null[j].abs() > 0.1 * big)
        .map(|j| (j + 1).to_string())
        .collect();
    Err(Error::InvalidRobot {
        param: "alpha, a, d",
        reason: format!(
            "the arm has {rank} independent joints, not 6: at every configuration joints {} \
             can move together without moving the flange (parallel, coincident or \
             concurrent axes); inverse kinematics needs six independent joints",
            joints.join(", ")
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{models, Robot};
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn solver_names_parse_back() {
        for kind in [
            SolverKind::Spherical,
            SolverKind::Parallel,
            SolverKind::General,
        ] {
            let choice: SolverChoice = kind.name().parse().unwrap();
            assert_eq!(choice, SolverChoice::Family(kind));
        }
        assert_eq!("auto".parse::<SolverChoice>(), Ok(SolverChoice::Auto));
        let e = "fast".parse::<SolverChoice>().unwrap_err();
        assert!(e.to_string().contains("solver") && e.to_string().contains("\"fast\""));
        let ur5 = geometry(models::ur5());
        assert_eq!(SolverChoice::Auto.resolve(&ur5), SolverKind::Parallel);
    }

    #[test]
    fn auto_solver_is_the_first_that_applies() {
        for spec in [
            models::seed(),
            models::puma560(),
            models::ur5(),
            models::irb2400(),
        ] {
            let g = geometry(spec);
            assert_eq!(g.solvers()[0], g.auto_solver());
            assert_eq!(g.solvers().last(), Some(&SolverKind::General));
        }
    }

    fn geometry(spec: crate::RobotSpec) -> Geometry {
        let r = Robot::new(spec).unwrap();
        classify(r.links(), arm_scale(r.links(), r.scale()))
    }

    #[test]
    fn builtin_models_are_classified_as_published() {
        assert_eq!(
            geometry(models::seed()).spherical,
            Some(ArmCase::ShoulderIntersecting)
        );
        assert_eq!(
            geometry(models::puma560()).spherical,
            Some(ArmCase::Parallel23)
        );
        assert_eq!(
            geometry(models::irb2400()).spherical,
            Some(ArmCase::Parallel23)
        );
        let ur5 = geometry(models::ur5());
        assert_eq!(ur5.spherical, None);
        assert!(ur5.parallel);
    }

    #[test]
    fn degenerate_parallel_arms_are_not_parallel() {
        assert!(geometry(models::ur5()).parallel);
        // a3 = 0 (standard a[2]): axes 3 and 4 coincide.
        let mut spec = models::ur5();
        spec.a[2] = 0.0;
        assert!(!geometry(spec).parallel);
        // α1 = 0 (standard alpha[0]): axis 1 parallel to axis 2 (four parallel axes).
        let mut spec = models::ur5();
        spec.alpha[0] = 0.0;
        assert!(!geometry(spec).parallel);
        // α5 = 0 (standard alpha[4]): axis 6 parallel to axis 5.
        let mut spec = models::ur5();
        spec.alpha[4] = 0.0;
        assert!(!geometry(spec).parallel);
        // Axes 3 and 4 only nearly parallel (1e-6 rad): general.
        let mut spec = models::ur5();
        spec.alpha[2] = 1e-6;
        assert!(!geometry(spec).parallel);
        // Puma: axes 2, 3 parallel but not 4.
        assert!(!geometry(models::puma560()).parallel);
    }

    fn links_of(spec: crate::RobotSpec) -> [Link; 6] {
        *Robot::new(spec).unwrap().links()
    }

    #[test]
    fn rank_deficient_arms_are_refused_naming_the_joints() {
        for spec in [
            models::seed(),
            models::puma560(),
            models::ur5(),
            models::irb2400(),
        ] {
            assert_eq!(check_generic_rank(&links_of(spec)), Ok(()));
        }
        // A calibrated UR5, 1e-6 rad from four parallel axes: rank 6.
        let mut spec = models::ur5();
        spec.alpha[0] = 1e-6;
        assert_eq!(check_generic_rank(&links_of(spec)), Ok(()));
        // α1 = 0 (standard alpha[0]): axes 1–4 parallel, 5 independent joints; the
        // null vector moves joints 1–4 (θ2, θ3, θ4 rotate about parallel axes and θ1
        // compensates the orientation).
        let mut spec = models::ur5();
        spec.alpha[0] = 0.0;
        let e = check_generic_rank(&links_of(spec)).unwrap_err().to_string();
        assert!(e.contains("5 independent joints"), "{e}");
        // a3 = 0 (standard a[2]): axes 3, 4 coincide.
        let mut spec = models::ur5();
        spec.a[2] = 0.0;
        let e = check_generic_rank(&links_of(spec)).unwrap_err().to_string();
        assert!(e.contains("joints 3, 4") && e.contains("not 6"), "{e}");
        // The concurrent shoulder of the issue (a1 = a2 = d2 = 0, modified DH): not
        // shoulder-intersecting, and refused.
        let mut spec = models::seed();
        spec.convention = crate::Convention::Modified;
        spec.alpha = [0.0, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2];
        spec.a = [0.0; 6];
        spec.d = [0.3, 0.0, 0.0, 0.4, 0.0, 0.1];
        let links = links_of(spec);
        assert_eq!(classify(&links, 0.8).spherical, None);
        assert!(check_generic_rank(&links).is_err());
    }

    #[test]
    fn a_calibrated_wrist_is_not_spherical() {
        let mut spec = models::puma560();
        spec.d[4] = 1e-6; // d5 of a real, slightly offset wrist
        assert_eq!(geometry(spec).spherical, None);
    }
}
