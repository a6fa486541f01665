//! The robot model: a validated, immutable 6R kinematic chain.
//!
//! Users give Denavit–Hartenberg tables in either convention. Internally every robot
//! is stored in the **modified (Craig)** form, link i being
//! `RotX(α_{i-1}) · TransX(a_{i-1}) · RotZ(θ_i) · TransZ(d_i)` with
//! `θ_i = q_i + offset_i`, so that one FK/IK code path serves both conventions.
//!
//! A standard table (`RotZ(θ_i) · TransZ(d_i) · TransX(a_i) · RotX(α_i)`) maps to the
//! modified form exactly: `α'_0 = a'_0 = 0`, `α'_i = α_{i-1}`, `a'_i = a_{i-1}` for
//! i = 1..5, and the last factor `TransX(a_6) · RotX(α_6)` moves into the tool.

use crate::error::{Error, Result};
use crate::frame::{check_homogeneous, polar_orthonormalize, Frame, InverseTranspose};

/// Six joint values (radians).
pub type Joints = [f64; 6];

/// Denavit–Hartenberg convention of a user-given table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// Craig's modified DH: `RotX(α_{i-1}) TransX(a_{i-1}) RotZ(θ_i) TransZ(d_i)`.
    Modified,
    /// Classic (standard) DH: `RotZ(θ_i) TransZ(d_i) TransX(a_i) RotX(α_i)`.
    Standard,
}

impl Convention {
    /// The lower-case name used in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Convention::Modified => "modified",
            Convention::Standard => "standard",
        }
    }
}

impl std::str::FromStr for Convention {
    type Err = Error;
    /// Parses a [`Convention::name`]; the error names the argument `convention`.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "modified" => Ok(Convention::Modified),
            "standard" => Ok(Convention::Standard),
            other => Err(Error::InvalidArgument {
                param: "convention",
                reason: format!("expected 'modified' or 'standard', got {other:?}"),
            }),
        }
    }
}

/// Everything a user specifies about an arm. Validated by [`Robot::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSpec {
    /// Display name.
    pub name: String,
    /// Convention of `alpha`, `a`, `d`.
    pub convention: Convention,
    /// Link twists (radians). Modified: `alpha[i] = α_{i}` of the link before joint i+1.
    pub alpha: Joints,
    /// Link lengths. Modified: `a[i] = a_{i}` of the link before joint i+1.
    pub a: Joints,
    /// Link offsets along the joint axes.
    pub d: Joints,
    /// Joint zero offsets (radians): `θ_i = q_i + offset_i`.
    pub offset: Joints,
    /// Lower joint limits (radians, may be `-inf`).
    pub lower: Joints,
    /// Upper joint limits (radians, may be `+inf`).
    pub upper: Joints,
    /// Optional joint speed limits (rad/s, > 0).
    pub vmax: Option<Joints>,
    /// Optional joint acceleration limits (rad/s², > 0).
    pub amax: Option<Joints>,
    /// Transform from the world frame to the robot base (link 0 frame).
    pub base: Frame,
    /// Transform from the flange (frame 6) to the tool.
    pub tool: Frame,
}

impl RobotSpec {
    /// A spec with no offsets, unlimited joints and identity base/tool.
    pub fn new(convention: Convention, alpha: Joints, a: Joints, d: Joints) -> Self {
        Self {
            name: "custom".to_string(),
            convention,
            alpha,
            a,
            d,
            offset: [0.0; 6],
            lower: [f64::NEG_INFINITY; 6],
            upper: [f64::INFINITY; 6],
            vmax: None,
            amax: None,
            base: Frame::IDENTITY,
            tool: Frame::IDENTITY,
        }
    }
}

/// One link of the internal modified-DH chain, with its twist's cosine and sine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Twist α_{i-1} (radians).
    pub alpha: f64,
    /// cos α_{i-1}.
    pub ca: f64,
    /// sin α_{i-1}.
    pub sa: f64,
    /// Length a_{i-1}.
    pub a: f64,
    /// Offset d_i.
    pub d: f64,
    /// Joint zero offset (radians).
    pub offset: f64,
}

/// Tolerance for accepting user base/tool matrices as rigid transforms; accepted
/// matrices are re-orthonormalised exactly.
pub const FRAME_TOLERANCE: f64 = 1e-6;

/// Largest length scale `L` (and base distance from the origin) a robot may have.
/// Residuals and the Newton steps measure position errors by Euclidean norms, i.e.
/// sums of squares of lengths up to a few `L`: beyond `√f64::MAX ≈ 1.3e154` they
/// overflow and every tolerance decision becomes wrong (a valid slot with a residual
/// of 1e301 was seen at L = 6e300). `1e150` keeps a margin of 1e4 for the sums of six
/// links and the target's distance; no physical arm comes near it in any unit.
pub const MAX_SCALE: f64 = 1e150;
/// Smallest length scale `L`: the squares of pose errors must stay normal floats
/// (≥ `f64::MIN_POSITIVE ≈ 2.2e-308`) down to the finest bar the solvers test
/// (about 1e-14·L), else a wrong joint vector could measure as exact: `(1e-14·L)² ≥
/// 2.2e-308` needs `L ≥ 1.5e-140`; `1e-140` rounds that.
pub const MIN_SCALE: f64 = 1e-140;

/// A validated 6R arm: geometry, joint limits and frames. Immutable after
/// construction, `Send + Sync`. What the IK solvers prepare from it (classification,
/// closed-form constants, the general solver's matrices) lives in
/// [`IkModel`](crate::ik::IkModel), so FK-only users pay for none of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    spec: RobotSpec,
    links: [Link; 6],
    base: Frame,
    /// Tool transform including, for standard tables, the last link's
    /// `TransX(a_6) RotX(α_6)` factor.
    tool: Frame,
    base_is_identity: bool,
    tool_is_identity: bool,
    scale: f64,
    /// Joints whose range is narrower than 2π.
    limited: [bool; 6],
}

fn check_finite(param: &'static str, v: &Joints) -> Result<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(Error::InvalidRobot {
            param,
            reason: format!("value {} (joint {}) is not finite", v[i], i + 1),
        }),
        None => Ok(()),
    }
}

fn check_frame(param: &'static str, f: &Frame) -> Result<Frame> {
    if let Some(why) = check_homogeneous(&f.to_row_major(), FRAME_TOLERANCE) {
        return Err(Error::InvalidRobot {
            param,
            reason: format!("not a rigid transform: {why}"),
        });
    }
    // Three polar Newton steps (quadratic convergence from 1e-6 off); a matrix
    // without inverse is kept as it is.
    let rot = polar_orthonormalize(&f.rot, 3, InverseTranspose::TryInverse).unwrap_or(f.rot);
    Ok(Frame::new(rot, f.pos))
}

impl Robot {
    /// Validates a spec and builds the robot.
    ///
    /// Errors name the bad parameter: non-finite DH values, `lower > upper`, NaN
    /// limits, non-positive speed/acceleration limits, base or tool not rigid, or a
    /// chain with no length at all.
    pub fn new(mut spec: RobotSpec) -> Result<Self> {
        check_finite("alpha", &spec.alpha)?;
        check_finite("a", &spec.a)?;
        check_finite("d", &spec.d)?;
        check_finite("offset", &spec.offset)?;
        for i in 0..6 {
            let (lo, hi) = (spec.lower[i], spec.upper[i]);
            if lo.is_nan() || hi.is_nan() {
                return Err(Error::InvalidRobot {
                    param: if lo.is_nan() { "lower" } else { "upper" },
                    reason: format!("joint {} limit is NaN", i + 1),
                });
            }
            if lo > hi {
                return Err(Error::InvalidRobot {
                    param: "lower",
                    reason: format!("joint {}: lower limit {lo} > upper limit {hi}", i + 1),
                });
            }
            if lo == f64::INFINITY || hi == f64::NEG_INFINITY {
                return Err(Error::InvalidRobot {
                    param: "lower",
                    reason: format!("joint {}: empty range [{lo}, {hi}]", i + 1),
                });
            }
        }
        for (param, lim) in [("vmax", &spec.vmax), ("amax", &spec.amax)] {
            if let Some(v) = lim {
                if let Some(i) = v.iter().position(|x| x.is_nan() || *x <= 0.0) {
                    return Err(Error::InvalidRobot {
                        param,
                        reason: format!("joint {}: limit {} must be > 0", i + 1, v[i]),
                    });
                }
            }
        }
        let base = check_frame("base", &spec.base)?;
        let user_tool = check_frame("tool", &spec.tool)?;
        spec.base = base;
        spec.tool = user_tool;

        let (alpha, a, tool) = match spec.convention {
            Convention::Modified => (spec.alpha, spec.a, user_tool),
            Convention::Standard => {
                let mut alpha = [0.0; 6];
                let mut a = [0.0; 6];
                alpha[1..].copy_from_slice(&spec.alpha[..5]);
                a[1..].copy_from_slice(&spec.a[..5]);
                let flange = Frame::translation(spec.a[5], 0.0, 0.0) * Frame::rot_x(spec.alpha[5]);
                (alpha, a, flange * user_tool)
            }
        };
        let mut links = [Link {
            alpha: 0.0,
            ca: 1.0,
            sa: 0.0,
            a: 0.0,
            d: 0.0,
            offset: 0.0,
        }; 6];
        for (i, link) in links.iter_mut().enumerate() {
            let (sa, ca) = alpha[i].sin_cos();
            *link = Link {
                alpha: alpha[i],
                ca,
                sa,
                a: a[i],
                d: spec.d[i],
                offset: spec.offset[i],
            };
        }
        let scale = links.iter().map(|l| l.a.abs() + l.d.abs()).sum::<f64>() + tool.pos.norm();
        if scale.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::InvalidRobot {
                param: "a",
                reason: "all link lengths, offsets and the tool translation are zero".into(),
            });
        }
        // L must be finite: every tolerance of the solvers is relative to it (1e-10·L
        // = inf would count every length as 0), and decompositions of the non-finite
        // matrices that follow do not converge. More: see [`MAX_SCALE`]. Refuse,
        // naming the larger part.
        if !(MIN_SCALE..=MAX_SCALE).contains(&scale) {
            let sum = |f: fn(&Link) -> f64| links.iter().map(|l| f(l).abs()).sum::<f64>();
            let (sa, sd) = (sum(|l| l.a), sum(|l| l.d));
            let tn = tool.pos.norm();
            let param = if tn > sa && tn > sd {
                "tool"
            } else if sd > sa {
                "d"
            } else {
                "a"
            };
            return Err(Error::InvalidRobot {
                param,
                reason: format!(
                    "the length scale L = Σ|a| + Σ|d| + |tool translation| = {scale:e} is \
                     outside [{MIN_SCALE:e}, {MAX_SCALE:e}] (a: {sa:e}, d: {sd:e}, tool: \
                     {tn:e}); express the lengths in another unit"
                ),
            });
        }
        let pb = base.pos.norm();
        if pb.is_nan() || pb > MAX_SCALE {
            return Err(Error::InvalidRobot {
                param: "base",
                reason: format!(
                    "the base translation |p| = {pb:e} exceeds {MAX_SCALE:e}; express the \
                     lengths in another unit"
                ),
            });
        }
        let limited: [bool; 6] =
            std::array::from_fn(|i| spec.upper[i] - spec.lower[i] < 2.0 * std::f64::consts::PI);
        Ok(Self {
            base_is_identity: base.is_identity(),
            tool_is_identity: tool.is_identity(),
            spec,
            links,
            base,
            tool,
            scale,
            limited,
        })
    }

    /// The user-given specification (original convention).
    pub fn spec(&self) -> &RobotSpec {
        &self.spec
    }
    /// The internal modified-DH links.
    pub fn links(&self) -> &[Link; 6] {
        &self.links
    }
    /// World-to-base transform.
    pub fn base(&self) -> &Frame {
        &self.base
    }
    /// Flange-to-tool transform of the internal modified chain (for standard tables it
    /// includes the last link's x-factor).
    pub fn tool(&self) -> &Frame {
        &self.tool
    }
    /// True when the base transform is the identity.
    pub fn base_is_identity(&self) -> bool {
        self.base_is_identity
    }
    /// True when the internal tool transform is the identity.
    pub fn tool_is_identity(&self) -> bool {
        self.tool_is_identity
    }
    /// Length scale `L = Σ|a| + Σ|d| + |tool translation|`: residuals and tolerances
    /// on positions are relative to it.
    pub fn scale(&self) -> f64 {
        self.scale
    }
    /// Lower joint limits (radians).
    pub fn lower(&self) -> &Joints {
        &self.spec.lower
    }
    /// Upper joint limits (radians).
    pub fn upper(&self) -> &Joints {
        &self.spec.upper
    }
    /// Display name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }
    /// True when some joint's range is narrower than 2π (so some angles cannot be
    /// reached by any 2π-equivalent).
    pub fn any_limited(&self) -> bool {
        self.limited.iter().any(|x| *x)
    }
    /// Per joint: is its range narrower than 2π?
    pub fn limited(&self) -> &[bool; 6] {
        &self.limited
    }
    /// A copy of this robot with its internal modified-DH chain perturbed (twists and
    /// joint offsets by `dalpha`, `doff` rad, lengths by `da`, `dd`), with the same
    /// scale, limits, base and tool: the perturbed arms of the general solver's
    /// perturb-and-track fallback.
    pub(crate) fn perturbed(
        &self,
        dalpha: &Joints,
        da: &Joints,
        dd: &Joints,
        doff: &Joints,
    ) -> Robot {
        let mut r = self.clone();
        for i in 0..6 {
            let l = &mut r.links[i];
            l.alpha += dalpha[i];
            let (sa, ca) = l.alpha.sin_cos();
            l.sa = sa;
            l.ca = ca;
            l.a += da[i];
            l.d += dd[i];
            l.offset += doff[i];
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> RobotSpec {
        RobotSpec::new(
            Convention::Modified,
            [0.0; 6],
            [0.0, 1.0, 1.0, 0.0, 0.0, 0.0],
            [0.0; 6],
        )
    }

    #[test]
    fn rejects_non_finite_parameters_by_name() {
        let mut s = spec();
        s.d[2] = f64::NAN;
        let e = Robot::new(s).unwrap_err();
        assert!(matches!(e, Error::InvalidRobot { param: "d", .. }), "{e}");
    }

    #[test]
    fn rejects_lengths_whose_sum_overflows() {
        for (big, param) in [(1e308, "a"), (f64::MAX / 2.0, "a")] {
            let mut s = spec();
            s.a = [big; 6];
            let e = Robot::new(s).unwrap_err();
            assert!(
                matches!(e, Error::InvalidRobot { param: p, .. } if p == param),
                "{e}"
            );
        }
        let mut s = spec();
        s.d = [0.0, 0.0, f64::MAX, f64::MAX, 0.0, 0.0];
        let e = Robot::new(s).unwrap_err();
        assert!(matches!(e, Error::InvalidRobot { param: "d", .. }), "{e}");
        // Finite but beyond what the residuals' squares carry: refused.
        let mut s = spec();
        s.a = [0.0, 1e300, 1e300, 0.0, 0.0, 0.0];
        assert!(matches!(
            Robot::new(s),
            Err(Error::InvalidRobot { param: "a", .. })
        ));
        let mut s = spec();
        s.a = [0.0, 1e-200, 1e-200, 0.0, 0.0, 0.0];
        s.d = [1e-200, 0.0, 0.0, 1e-200, 0.0, 1e-200];
        assert!(matches!(
            Robot::new(s),
            Err(Error::InvalidRobot { param: "d", .. })
        ));
        // Large but inside the range: accepted.
        let mut s = spec();
        s.a = [0.0, 1e100, 1e100, 0.0, 0.0, 0.0];
        assert!(Robot::new(s).unwrap().scale().is_finite());
    }

    #[test]
    fn rejects_inverted_limits() {
        let mut s = spec();
        s.lower[1] = 1.0;
        s.upper[1] = -1.0;
        let e = Robot::new(s).unwrap_err();
        assert!(e.to_string().contains("joint 2"), "{e}");
    }

    #[test]
    fn rejects_zero_length_chain_and_bad_tool() {
        let s = RobotSpec::new(Convention::Modified, [0.3; 6], [0.0; 6], [0.0; 6]);
        assert!(Robot::new(s).is_err());
        let mut s = spec();
        s.tool.rot[(0, 0)] = 2.0;
        let e = Robot::new(s).unwrap_err();
        assert!(
            matches!(e, Error::InvalidRobot { param: "tool", .. }),
            "{e}"
        );
    }

    #[test]
    fn standard_table_moves_last_link_into_tool() {
        let mut s = spec();
        s.convention = Convention::Standard;
        s.alpha = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        s.a = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let r = Robot::new(s).unwrap();
        assert_eq!(r.links()[0].a, 0.0);
        assert_eq!(r.links()[3].a, 3.0);
        assert_eq!(r.links()[5].alpha, 0.5);
        assert!((r.tool().pos[0] - 6.0).abs() < 1e-15);
    }
}
