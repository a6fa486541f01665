//! The parallel solver near its UR wrist continuum (θ5 = 0, and π where the wrist
//! has both), issue 16: poses `fk(q)` with θ5 on the continuum and 1e-12 … 1e-6 from
//! it come back with q's branch; with `q_ref = q`, q itself. Expected values: the
//! generating q, and FK of every returned slot (its residual, by `polish`).

use crate::fk::forward;
use crate::ik::polish;
use crate::ik::solutions::{flags, IkOptions, Solutions};
use crate::ik::wrap::wrap;
use crate::ik::{IkModel, Solver, SolverKind};
use crate::robot::{Joints, Robot};
use crate::{models, Convention, RobotSpec};

/// The harness's random a5 ≠ 0 arm with a UR wrist (α5 = −α4; `tests/singular_cases`,
/// seed 16), without base and tool.
pub(super) fn a5_spec() -> RobotSpec {
    let mut s = RobotSpec::new(
        Convention::Modified,
        [
            0.4855779295358889,
            2.3808172350974166,
            std::f64::consts::PI,
            0.0,
            -1.8063582620859056,
            1.8063582620859056,
        ],
        [
            -0.25122341644691526,
            -0.47914561600770594,
            0.7597871204611948,
            -0.21773691856600774,
            0.6502647178417671,
            0.31409389202842314,
        ],
        [
            -0.956345944128612,
            -0.7898523582506385,
            0.2154285215308353,
            -0.31289588924342654,
            -0.724668791466854,
            0.23161809394833208,
        ],
    );
    s.offset = [
        -0.19198864529712484,
        -0.7281243586534217,
        -0.23144505664506806,
        0.5907431922082387,
        0.4183401881154466,
        -0.5694761600519052,
    ];
    s
}

fn a5_arm() -> Robot {
    Robot::new(a5_spec()).unwrap()
}

fn solve(robot: &Robot, q: &Joints, q_ref: Option<&Joints>) -> Solutions {
    let model = IkModel::new(robot);
    let Ok(solver) = Solver::new(&model, SolverKind::Parallel) else {
        panic!("not a parallel arm");
    };
    solver.solve(&forward(robot, q), q_ref, &IkOptions::default())
}

/// The largest joint distance from `q` of the valid slot nearest it, the smallest θ1,
/// θ5 distance of any valid slot, and the nearest slot (every valid slot's residual
/// checked by FK).
fn nearest(robot: &Robot, q: &Joints, sol: &Solutions) -> (f64, f64, usize) {
    let target = forward(robot, q);
    let mut best = (f64::INFINITY, f64::INFINITY, 0);
    for (k, qs) in sol.valid() {
        let (res, _) = polish::residual_and_det(robot, &target, qs);
        assert!(res <= 1e-10 * robot.scale(), "slot {k}: residual {res:e}");
        let d = (0..6).map(|j| wrap(qs[j] - q[j]).abs()).fold(0.0, f64::max);
        let d15 = wrap(qs[0] - q[0]).abs().max(wrap(qs[4] - q[4]).abs());
        if d < best.0 {
            (best.0, best.2) = (d, k);
        }
        best.1 = best.1.min(d15);
    }
    best
}

/// q with θ5 at `t5 + delta` (internal angle: the offset removed).
fn at(robot: &Robot, q: Joints, t5: f64, delta: f64) -> Joints {
    let mut q = q;
    q[4] = t5 + delta - robot.links()[4].offset;
    q
}

/// Two roots of a near-double pair closer than their conditioning are one (the
/// harness's rule): beyond 1e-7, `qs` and q are joined by solutions
/// ([`polish::on_valley`]).
fn segment_ok(robot: &Robot, q: &Joints, qs: &Joints) -> bool {
    let dq: Joints = std::array::from_fn(|j| wrap(qs[j] - q[j]));
    dq.iter().all(|x| x.abs() <= 1e-7) || polish::on_valley(robot, &forward(robot, q), q, &dq)
}

use polish::sigma_min;

/// The checks of `tests/singular_cases.py` for the pose `fk(q)`: with `q_ref = q`, q
/// to its conditioning (`max(1e-9, 1e-13/σ_min)`; 1e-7 where q is numerically on
/// the continuum, `π σ_min ≤ 1e-10`); without, the same, or on the continuum a
/// representative with q's θ1 and θ5 (1e-7); q's slot flagged singular where
/// |det J̃| < 0.5e-7.
fn check(robot: &Robot, q: &Joints, label: &str) {
    let s = sigma_min(robot, q);
    let on = std::f64::consts::PI * s <= 1e-10;
    let tol = (1e-13 / s).max(1e-9);
    let with_ref = solve(robot, q, Some(q));
    let (d, _, k) = nearest(robot, q, &with_ref);
    // Beyond 1e-7 the harness also accepts the twin of a near-double pair whose
    // segment to q stays a solution (checked below).
    let want = if on { 1e-7 } else { tol };
    assert!(
        d <= want,
        "{label} (σ_min {s:.2e}): q_ref = q gives {d:e}, allowed {want:e}"
    );
    assert!(
        segment_ok(robot, q, &with_ref.q[k]),
        "{label}: q_ref = q: a twin"
    );
    let plain = solve(robot, q, None);
    let (d, d15, k) = nearest(robot, q, &plain);
    if on {
        assert!(
            d15 <= 1e-7,
            "{label} (σ_min {s:.2e}): θ1, θ5 off by {d15:e}"
        );
    } else {
        assert!(d <= tol, "{label} (σ_min {s:.2e}): q's branch off by {d:e}");
        assert!(segment_ok(robot, q, &plain.q[k]), "{label}: a twin of q");
        let (_, det) = polish::residual_and_det(robot, &forward(robot, q), q);
        let flagged = plain.flags[k] & flags::SINGULAR != 0;
        assert!(
            flagged || det.abs() >= 0.5e-7,
            "{label}: q's slot not flagged singular"
        );
    }
}

#[test]
fn ur5_wrist_near_its_continua_keeps_q_and_the_reference() {
    let robot = Robot::new(models::ur5()).unwrap();
    // The harness's examples (θ5 = −1e-10): q's branch lost without / with q_ref.
    let cases = [
        [
            2.6686741549655144,
            1.4316740535613324,
            -1.3223078343247934,
            2.8388022894196823,
            -1e-10,
            -1.0447940899716386,
        ],
        [
            1.7883354668563243,
            -2.9813760959453766,
            3.4391988096271753e-03,
            -1.78674079024787,
            -1e-10,
            0.26030845624901877,
        ],
    ];
    for (i, q) in cases.iter().enumerate() {
        check(&robot, q, &format!("example {i}"));
    }
    let mut next = crate::ik::test_uniform(0x51D2_E7A3_0C4B_9F61);
    for i in 0..40 {
        let q0: Joints = std::array::from_fn(|_| 3.0 * next());
        for t5 in [0.0, std::f64::consts::PI] {
            for delta in [0.0, 1e-12, -1e-10, 1e-10, 1e-8, -1e-6] {
                let q = at(&robot, q0, t5, delta);
                check(&robot, &q, &format!("{i}: θ5 = {t5} + {delta:e}"));
            }
        }
    }
}

#[test]
fn a5_arm_wrist_near_its_continuum_keeps_q_and_the_reference() {
    let robot = a5_arm();
    let model = IkModel::new(&robot);
    assert!(model.parallel_arm().is_some_and(|a| a.is_quartic()));
    let example = [
        0.4824267713591519,
        -2.60865433393735,
        2.6608478552449677,
        -2.275773951453928,
        -0.4183401881154465,
        2.973244488048665,
    ];
    let mut next = crate::ik::test_uniform(0x7A1C_3E59_B2D4_0F87);
    for i in 0..41 {
        let q0: Joints = if i == 0 {
            example
        } else {
            std::array::from_fn(|_| 3.0 * next())
        };
        for delta in [0.0, 1e-12, -1e-10, 1e-8, -1e-8, 1e-6] {
            let q = at(&robot, q0, 0.0, delta);
            check(&robot, &q, &format!("{i}: δ = {delta:e}"));
        }
    }
}

/// The general solver on the a5 ≠ 0 arm at its wrist continuum exactly (the harness
/// pose that it called UNREACHABLE): the arm's pencil is regular, so the direct path
/// alone ran, and at a pose on a continuum its eigenproblem gives no exact
/// candidate. It now falls back to the closed form's solutions. Expected values: the
/// generating q on the joints the pose fixes there (θ1, θ5), FK of every slot.
#[test]
fn general_solver_at_the_a5_arm_wrist_continuum_finds_a_representative() {
    // The harness arm's base and tool (with them the direct path finds nothing).
    let frame = |r: [f64; 9], p: [f64; 3]| {
        crate::Frame::from_row_major(&[
            r[0], r[1], r[2], p[0], r[3], r[4], r[5], p[1], r[6], r[7], r[8], p[2], 0.0, 0.0, 0.0,
            1.0,
        ])
    };
    let mut spec = a5_spec();
    spec.base = frame(
        [
            0.7379981272823186,
            -0.03212218929516933,
            -0.6740377801597445,
            -0.5300312690180768,
            0.5906159119677987,
            -0.608473251995133,
            0.41764293121143303,
            0.8063132204579873,
            0.4188476722196167,
        ],
        [0.12959164269660217, -0.9967851205524441, 0.3185545833575387],
    );
    spec.tool = frame(
        [
            0.29546965114113377,
            -0.7017460787251251,
            -0.6482670177083263,
            0.9436222993870662,
            0.10836359412029345,
            0.31278473039583987,
            -0.14924691405185792,
            -0.7041376090390592,
            0.6942014017435822,
        ],
        [
            -0.07435303128242587,
            -0.2665615478890581,
            -0.2514480400437467,
        ],
    );
    let robot = Robot::new(spec).unwrap();
    let q: Joints = [
        1.0581660600372853,
        0.15751539140405635,
        -2.7052948127558043,
        -0.5532851449604235,
        -0.4183401881154465,
        1.5162208291851158,
    ];
    let target = forward(&robot, &q);
    let model = IkModel::new(&robot);
    for q_ref in [None, Some(&q)] {
        let Ok(general) = Solver::new(&model, SolverKind::General) else {
            panic!("no general solver");
        };
        let sol = general.solve(&target, q_ref, &IkOptions::default());
        assert!(sol.count() > 0, "q_ref {q_ref:?}: {:?}", sol.status);
        for (k, qs) in sol.valid() {
            let res = polish::residual(&robot, &target, qs);
            assert!(res <= 1e-10 * robot.scale(), "slot {k}: residual {res:e}");
        }
        assert!(
            sol.valid()
                .any(|(_, s)| wrap(s[0] - q[0]).abs() < 1e-9 && wrap(s[4] - q[4]).abs() < 1e-9),
            "q_ref {q_ref:?}: no slot with q's θ1 and θ5"
        );
    }
}

/// The a5 ≠ 0 arm at small θ5 (1e-5 … 1e-3), issue 16: outside the near-continuum
/// route (`|sin θ5| ≤ NEAR_Y`) θ1 came from the squared quartic F, whose roots carry
/// ~ε/|F'| (5e-10 rad at θ5 = 3e-5), more than the downstream joints allow; 31 of
/// 1,000 random poses lost q's branch at 3e-5. Expected values: the generating q (to
/// its conditioning) and FK of every slot.
#[test]
fn a5_arm_wrist_at_small_angles_keeps_q_and_the_reference() {
    let robot = a5_arm();
    let example = [
        -2.682564321938356,
        -0.8168303054806447,
        0.1873516787592493,
        -0.38716568063978896,
        -0.4183101881154466,
        1.9290027937800627,
    ];
    check(&robot, &example, "example (θ5 = 3e-5)");
    // A simple root of F with sin θ5 = −5e-6 beside two others (sin θ5 = 3.8e-3,
    // −1.1e-3), taken for a near pair's and replaced by two spurious roots:
    // UNREACHABLE at θ5 = −5e-6 and −1e-5.
    let lone = [
        -3.014331396681517,
        -2.4261385570277945,
        -3.1018063809525622,
        0.5201929004765407,
        0.0,
        0.7233926110410227,
    ];
    for delta in [-5e-6, -1e-5] {
        check(
            &robot,
            &at(&robot, lone, 0.0, delta),
            &format!("lone root, δ = {delta:e}"),
        );
    }
    let mut next = crate::ik::test_uniform(0x3C5E_91A7_D20F_6B48);
    for i in 0..60 {
        let q0: Joints = std::array::from_fn(|_| 3.0 * next());
        for delta in [1e-5, -2e-5, 3e-5, -5e-5, 1e-4, -3e-4, 1e-3] {
            let q = at(&robot, q0, 0.0, delta);
            check(&robot, &q, &format!("{i}: δ = {delta:e}"));
        }
    }
}

/// θ5 = ±5e-6 from the a5 ≠ 0 arm's wrist continuum (the harness's random arm, 2 of
/// 1,000 random poses of its "wrist θ5=0" family, seed 5): a near pair of G with
/// half-width h > 1e-4 (here 1.75e-4, 1.33e-4: one root at θ5 = ∓5e-6, its twin at
/// sin θ5 ≈ 2e-4). F's copy of the twin lay more than 1e-4 from the centre and was
/// kept beside G's; of the five roots q's came last and was dropped — UNREACHABLE
/// (no slot passed the checks). Expected: the generating q and FK of every slot.
#[test]
fn a5_arm_wrist_wide_near_pairs_keep_q_and_the_reference() {
    let robot = a5_arm();
    let wide = [
        [
            -0.8787254696698814,
            2.1635960293795167,
            -0.10155898442906164,
            0.24592806936931844,
            -0.41834518811544646,
            0.3135779862217447,
        ],
        [
            2.914245113385605,
            -2.1539093259746016,
            -1.7749688301105324,
            -1.3223816345080754,
            -0.4183351881154465,
            -0.33740333695526203,
        ],
    ];
    for (i, q) in wide.iter().enumerate() {
        check(&robot, q, &format!("wide pair {i}"));
    }
}

/// θ5 = −1e-6 beside an elbow fold (internal θ3 ≈ 6e-3; 1 of 500 random poses of the
/// same family, seed 5): σ_min(J̃) = 1.3e-11, q is numerically on the continuum, but
/// |v_xy| ≈ 1e-6 > `WRIST_NEAR` took θ6 from the pose (1.6e-9 off, which the pose
/// does not resolve), and the continuum's joints moved 1.4e-6: `q_ref = q` did not
/// return q. Expected: q with `q_ref = q` (1e-7) and FK of every slot.
#[test]
fn a5_arm_wrist_beside_an_elbow_fold_keeps_the_reference() {
    let robot = a5_arm();
    let fold = [
        -1.8137400394760226,
        -1.5860003520763777,
        0.22555294464544673,
        -1.8034657313449178,
        -0.41834118811544646,
        2.025793859815721,
    ];
    check(&robot, &fold, "θ5 = −1e-6 beside an elbow fold");
}
