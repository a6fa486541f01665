//! Classification of an arm's geometry, done once when its
//! [`IkModel`](super::IkModel) is built: which solver families apply, and which one
//! `solver="auto"` uses.
//!
//! Tolerances are tight on purpose ([`LENGTH_TOL`]·L for lengths, [`ANGLE_TOL`] rad
//! for twists): a calibrated arm whose axes are only nearly intersecting or nearly
//! parallel (say 1e-6 off) is **not** special, and goes to the general solver, which
//! solves it exactly. Within the tolerance a closed form is exact to ~1e-9 and the
//! Newton polish removes the rest.

use crate::robot::Link;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{models, Robot};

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
        classify(r.links(), r.scale())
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

    #[test]
    fn a_calibrated_wrist_is_not_spherical() {
        let mut spec = models::puma560();
        spec.d[4] = 1e-6; // d5 of a real, slightly offset wrist
        assert_eq!(geometry(spec).spherical, None);
    }
}
