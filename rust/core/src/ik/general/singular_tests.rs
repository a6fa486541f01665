//! The general solver at and near the singular sets of special arms (issue 16): the
//! failures `tests/test_singular_sets.py` found with `SIXR_SINGULAR_N=10`, one pose
//! each. Expected values: the generating joint vector `q` (its branch, or on a
//! continuum a representative with q's values on the joints the continuum fixes),
//! every slot checked by FK.
//!
//! One file over 600 lines by decision: one regression test per class the harness
//! or the fold scans (`examples/ik_general_folds.rs`) found, sharing the arms and
//! the branch rules defined here.

use crate::fk;
use crate::frame::Frame;
use crate::ik::polish;
use crate::ik::{wrap, IkModel, IkOptions, Solutions, ACCEPT};
use crate::robot::{Convention, Joints, Robot, RobotSpec};
use std::f64::consts::PI;

/// The seed robot (spherical wrist, a1 = a2 = a3 = d3 = 0): elbow continuum at θ3 ∈
/// {0, π} (θ2 ∓ θ4 free; θ1, θ3, θ5, θ6 fixed), wrist continuum at θ5 ∈ {0, π}.
fn seed() -> Robot {
    Robot::new(crate::models::seed()).unwrap()
}

/// The harness's "random parallel (a5 = 0, UR wrist)" arm (tests/singular_cases.py):
/// axes 2–4 parallel, axis 6 parallel to them at θ5 = 0 (a continuum fixing θ1, θ5),
/// a regular pencil (the direct eigenvalue path), base and tool off the identity.
fn random_parallel_ur_wrist() -> Robot {
    let mut spec = RobotSpec::new(
        Convention::Modified,
        [
            0.48222748922380043,
            0.9246135765240635,
            0.0,
            PI,
            -0.8385451486854785,
            0.8385451486854785,
        ],
        [
            0.2990313762678092,
            0.7300077165473884,
            -0.7493942405517049,
            0.7623081108929797,
            -0.9189102553051971,
            0.0,
        ],
        [
            -0.6230262876549428,
            0.28065476675198975,
            0.8246112394919369,
            -0.804124940375431,
            0.7818615498401043,
            -0.7673670771593667,
        ],
    );
    spec.offset = [
        -0.9533836214283578,
        0.6753496465126989,
        -0.5942120610638287,
        0.8272045872819442,
        0.3359798033801391,
        -0.8735812597294094,
    ];
    spec.base = Frame::from_row_major(&[
        0.9462654948074214,
        0.1669186711223182,
        0.2769833398737646,
        -0.14069758774091246,
        0.3177832621759439,
        -0.6387554456075013,
        -0.7007176885077027,
        -0.4804238241747083,
        0.059961751289312276,
        0.7510856395495269,
        -0.6574761976260409,
        0.2652991599010288,
        0.0,
        0.0,
        0.0,
        1.0,
    ]);
    spec.tool = Frame::from_row_major(&[
        0.3199323520578452,
        -0.052298535660169246,
        0.9459958526730111,
        0.01575388499053293,
        -0.17027865259981242,
        -0.98539103972603,
        0.003111156769725232,
        0.1875685386144959,
        0.9320131278987049,
        -0.16207825886112984,
        -0.32416379722143096,
        -0.21621677359972097,
        0.0,
        0.0,
        0.0,
        1.0,
    ]);
    Robot::new(spec).unwrap()
}

/// The general solver's solutions of `fk(q)` (with `q_ref` when given); every valid
/// slot's FK residual within the acceptance.
fn general(robot: &Robot, q: &Joints, q_ref: Option<&Joints>) -> Solutions {
    let t = fk::forward(robot, q);
    let model = IkModel::new(robot);
    let sol = model
        .general_solver()
        .solve_with(&t, q_ref, &IkOptions::default());
    for (_, s) in sol.valid() {
        let r = polish::residual(robot, &t, s);
        assert!(r <= ACCEPT * robot.scale(), "{s:?}: FK residual {r:e}");
    }
    sol
}

/// True when a valid slot has q's values (modulo 2π) on the joints in `fixed` to
/// `tol` rad.
fn has_branch(sol: &Solutions, q: &Joints, fixed: &[usize], tol: f64) -> bool {
    sol.valid()
        .any(|(_, s)| fixed.iter().all(|&j| wrap(s[j] - q[j]).abs() <= tol))
}

const ALL: [usize; 6] = [0, 1, 2, 3, 4, 5];
/// The joints the seed's elbow continuum fixes.
const ELBOW_FIXED: [usize; 4] = [0, 2, 4, 5];

/// 1e-6 from θ3 = 0 the elbow direction is only nearly free (σ_min(J̃) ≈ 5e-14):
/// moving along it by t raises the residual by σ_min·L·t and turns θ1 and θ5 by
/// ~6e-7 per radian. The continuum step moved q's root 0.5 rad toward the joint
/// zeros, to a point 100× less exact whose θ1 and θ5 were 3e-7 off: q's branch was
/// missing. Also 1e-8 from it (θ3 turned by 1.4e-7 over 1.1 rad, residual still
/// below the floor) and 1e-6 from θ3 = π (two exact roots 0.9 rad apart along the
/// nearly free direction, merged into one representative, the other one).
#[test]
fn seed_elbow_near_its_continuum_keeps_q_branch() {
    let robot = seed();
    let poses: [Joints; 3] = [
        [
            -1.2457540414301402,
            -1.0490749045775887,
            1e-6,
            -2.0717328695890287,
            1.73531718311032,
            2.98794814217049,
        ],
        [
            -2.4807941657533097,
            -1.1746899074063297,
            -1e-8,
            1.0470636558488522,
            1.8043445143727226,
            0.431122527184987,
        ],
        [
            -2.2607050760541707,
            -2.038459838803301,
            PI - 1e-6,
            -1.464039686242212,
            -2.694915170196347,
            -0.6519812518067472,
        ],
    ];
    for q in &poses {
        let sol = general(&robot, q, None);
        assert!(
            has_branch(&sol, q, &ELBOW_FIXED, 1e-7),
            "q = {q:?}: no slot with q's θ1, θ3, θ5, θ6: {:?}",
            sol.valid().map(|(_, s)| *s).collect::<Vec<_>>()
        );
        // With the reference q the free direction takes q's value: q itself.
        let sol = general(&robot, q, Some(q));
        assert!(has_branch(&sol, q, &ALL, 1e-7), "q_ref = q = {q:?}");
    }
}

/// The UR-type wrist 1e-12 and 1e-6 from its continuum θ5 = 0 (internal angle) on an
/// arm with a regular pencil: the eigenproblem gave q's branches only as candidates
/// 1e-4·L off that Newton did not bring back (or brought onto the other elbow
/// branch), with or without `q_ref`, status OK at 1e-12.
#[test]
fn ur_wrist_near_its_continuum_keeps_q_branch() {
    let robot = random_parallel_ur_wrist();
    let theta5_zero = -robot.links()[4].offset;
    let poses: [Joints; 2] = [
        [
            -1.140358969084144,
            -0.07631926830970803,
            1.5234989092237683,
            -1.1880598658382788,
            theta5_zero + 1e-12,
            2.5785236242967002,
        ],
        [
            -1.5998633742790136,
            2.2587644995611615,
            0.0901490964325955,
            -1.887329260309744,
            theta5_zero + 1e-6,
            -0.19570186800357403,
        ],
    ];
    for q in &poses {
        // At 1e-12 a continuum (θ1, θ5 fixed); at 1e-6 isolated roots (q itself).
        let fixed: &[usize] = if wrap(q[4] - theta5_zero).abs() < 1e-9 {
            &[0, 4]
        } else {
            &ALL
        };
        let sol = general(&robot, q, None);
        assert!(
            has_branch(&sol, q, fixed, 1e-7),
            "q = {q:?}: {:?}",
            sol.valid().map(|(_, s)| *s).collect::<Vec<_>>()
        );
        let sol = general(&robot, q, Some(q));
        assert!(has_branch(&sol, q, &ALL, 1e-7), "q_ref = q = {q:?}");
    }
}

/// The same arm exactly at θ5 = 0 (`benches/singular_survey.py`, seed 16): the
/// self-motion of the four parallel axes 2, 3, 4, 6 joins both elbow branches, and
/// the projection from the solver's one point of it toward `q_ref = q` stopped 2.7
/// rad short (a curved continuum), so q was not among the slots with its own
/// reference. The reference carried onto the pose is q itself.
#[test]
fn ur_wrist_on_its_continuum_returns_the_reference() {
    let robot = random_parallel_ur_wrist();
    let q: Joints = [
        1.6589927389123318,
        -2.7187595083368583,
        0.0737347071205341,
        -1.6613288976451135,
        -0.33597980338013933,
        1.3371637171204656,
    ];
    let sol = general(&robot, &q, Some(&q));
    assert!(
        has_branch(&sol, &q, &ALL, 1e-9),
        "q_ref = q = {q:?}: {:?}",
        sol.valid().map(|(_, s)| *s).collect::<Vec<_>>()
    );
    // Without a reference: a representative with q's θ1 and θ5 (the joints the
    // continuum fixes).
    let sol = general(&robot, &q, None);
    assert!(has_branch(&sol, &q, &[0, 4], 1e-9), "q = {q:?}");
}

/// The seed's wrist exactly at θ5 = π, the upper limit: the general solver's slot had
/// θ5 = −π + 2e-16 (π + 2e-16 wrapped), whose only equivalent inside the limits ±π is
/// itself, so `ik_nearest(fk(q), q)` chose another solution, 2π away in θ5.
#[test]
fn seed_wrist_at_its_limit_pi_keeps_q_in_limits() {
    let robot = seed();
    let q: Joints = [
        -0.8676111714372752,
        -1.3046028010960518,
        -1.8215578998068103,
        1.7442766935455003,
        PI,
        -1.667289537689346,
    ];
    assert_eq!(robot.upper()[4], PI);
    let sol = general(&robot, &q, Some(&q));
    let limits = Some((robot.lower(), robot.upper()));
    let near = sol.valid().any(|(_, s)| {
        crate::select::equivalent_near(s, &q, limits)
            .is_some_and(|e| (0..6).all(|j| (e[j] - q[j]).abs() <= 1e-7))
    });
    assert!(
        near,
        "no in-limits equivalent of q: {:?}",
        sol.valid().map(|(_, s)| *s).collect::<Vec<_>>()
    );
}

/// The harness's "random general 0" arm (tests/singular_cases.py): every twist,
/// length and offset generic, base and tool off the identity (the direct path).
fn random_general_0() -> Robot {
    let mut spec = RobotSpec::new(
        Convention::Modified,
        [
            2.6408040562336197,
            0.8220317283337621,
            -2.3260848481695096,
            1.7828209668718846,
            -0.9749865960678579,
            -1.889692436210609,
        ],
        [
            0.6290453397352068,
            -0.11798954607424388,
            -0.559654261023674,
            -0.8656909055379735,
            -0.7923717142790971,
            0.2995127352243142,
        ],
        [
            0.5600426448596417,
            0.3031335473587065,
            0.1549417605630245,
            -0.35587507338651136,
            -0.7169272831950477,
            0.32970939035186503,
        ],
    );
    spec.offset = [
        -0.4724800840791308,
        0.6888684514583436,
        -0.5650831213512874,
        0.69212091764941,
        -0.9691021678276623,
        -0.38318332884073414,
    ];
    spec.base = Frame::from_row_major(&[
        -0.5058110858213603,
        0.5411261294629979,
        0.671816684425604,
        -0.8316714482310743,
        -0.7793429234518895,
        0.04723598936578616,
        -0.6248146677008293,
        0.62134653411378,
        -0.36983746852594435,
        -0.8396137643708745,
        0.3978303326209437,
        0.48252213942315625,
        0.0,
        0.0,
        0.0,
        1.0,
    ]);
    spec.tool = Frame::from_row_major(&[
        -0.24526610158147588,
        0.7213109417456236,
        -0.6477307038677937,
        -0.01681351191002911,
        0.9683126948241704,
        0.21470819614441594,
        -0.12755749899854762,
        -0.2650511694910476,
        0.04706447128544791,
        -0.6584913938894366,
        -0.7511151840537963,
        -0.23623173272442596,
        0.0,
        0.0,
        0.0,
        1.0,
    ]);
    Robot::new(spec).unwrap()
}

/// 1e-6 from a θ3 fold of a general arm (σ_min(J̃) 7.6e-8, the two roots 4e-6
/// apart): back-substitution gave one candidate 2e-6 from both, at residual
/// 1.2e-11·L, where Newton makes no progress (the minimum of the pose error along
/// the singular direction). It passed the acceptance; the twin search took it for a
/// root, stopped at the first root it reached (which replaced it) and lost q.
#[test]
fn general_fold_candidate_between_the_roots_keeps_both() {
    let robot = random_general_0();
    let q: Joints = [
        1.3112040313140243,
        -1.404921746401523,
        -0.880989083221193,
        -1.1772275461089312,
        2.964616467115923,
        -0.25878845448352283,
    ];
    for q_ref in [None, Some(&q)] {
        let sol = general(&robot, &q, q_ref);
        assert!(
            has_branch(&sol, &q, &ALL, 1e-8),
            "q_ref {q_ref:?}: q missing from {:?}",
            sol.valid().map(|(_, s)| *s).collect::<Vec<_>>()
        );
        // Its fold twin (4e-6 away, an exact root too) stays a solution of its own.
        let near_q = sol
            .valid()
            .filter(|(_, s)| (0..6).all(|j| wrap(s[j] - q[j]).abs() < 1e-4))
            .count();
        assert_eq!(near_q, 2, "q_ref {q_ref:?}: the fold pair");
    }
}

/// UR5 1e-10 and 3e-10 from its wrist continuum θ5 = π (and θ5 = 0): σ_min(J̃) ≈
/// 3e-11, just above the continuum threshold, so the solution set near each of the
/// four near-continuum roots is a valley along which the pose error rises by only
/// σ_min·L per radian. Newton left fallback candidates on it at 1e-12·L, 0.01–0.2 rad
/// from the exact roots (within their own uncertainty r/(L·σ_min)), and the blob
/// merge, capped at 1e-3 rad, kept them: 16 or more entries, and at 18 a regular
/// solution (σ_min 1.5e-2) fell out of the 16 slots. Expected: every regular solution
/// of the closed form (another solver) and q's branch.
#[test]
fn ur_wrist_near_its_continuum_keeps_every_regular_solution() {
    let robot = Robot::new(crate::models::ur5()).unwrap();
    let poses: [Joints; 4] = [
        [
            0.4608949090966483,
            1.1154706866392585,
            3.0229816808566223,
            2.1567185042299233,
            PI - 1e-10,
            -1.5430047506411564,
        ],
        [
            -2.9832760451812703,
            -0.8030836174594742,
            -2.950896129846968,
            -2.3694388026468665,
            PI - 1e-10,
            0.9912399010279191,
        ],
        [
            1.3807201640711453,
            -0.2826334889367992,
            -2.7848688139781292,
            3.1124491002643717,
            PI + 3e-10,
            2.6158404312520753,
        ],
        [
            1.3807201640711453,
            -0.2826334889367992,
            -2.7848688139781292,
            3.1124491002643717,
            3e-10,
            2.6158404312520753,
        ],
    ];
    let model = IkModel::new(&robot);
    let closed = crate::ik::Solver::new(&model, crate::ik::SolverKind::Parallel).unwrap();
    for q in &poses {
        let t = fk::forward(&robot, q);
        let cf = closed.solve(&t, None, &IkOptions::default());
        let sol = general(&robot, q, None);
        let got = || sol.valid().map(|(_, s)| *s).collect::<Vec<_>>();
        for (_, c) in cf.valid() {
            if crate::ik::general::sigma_ratio(&robot, c) > 1e-6 {
                assert!(
                    has_branch(&sol, c, &ALL, 1e-8),
                    "q = {q:?}: closed-form {c:?} missing from {:?}",
                    got()
                );
            }
        }
        // q's root to the accuracy the pose determines it (the harness's rule: σ_min(J̃)
        // ≈ 1.5e-11 at q, the closed form's own root is 5e-7 from q).
        let tol = (1e-13 / sigma_min(&robot, q)).max(1e-9);
        assert!(has_branch(&sol, q, &ALL, tol), "q = {q:?}: {:?}", got());
        // Near the continuum, no more solutions than the closed form's (a root each)
        // and the representatives of the continuum itself.
        assert!(sol.count() <= cf.count() + 2, "q = {q:?}: {:?}", got());
        // With the reference: the same (q is not numerically on the continuum,
        // π·σ_min > 1e-10, so the reference does not fix a free joint).
        let sol = general(&robot, q, Some(q));
        assert!(has_branch(&sol, q, &ALL, tol), "q_ref = q = {q:?}");
    }
}

/// σ_min of the normalised Jacobian J̃ at `q` (its SVD).
fn sigma_min(robot: &Robot, q: &Joints) -> f64 {
    let j = crate::ik::general::twins::normalised_jacobian(robot, q);
    let svd = j.try_svd(false, false, f64::EPSILON, 600).unwrap();
    svd.singular_values.min()
}

/// Asserts q's branch among the general solver's solutions of `fk(q)` by the
/// harness's rule (`tests/singular_cases.py`): a valid slot within
/// `max(1e-9, 1e-13/σ_min(J̃(q)))` of q and, beyond 1e-7, joined to q by solutions
/// ([`polish::on_valley`]); every slot exact ([`general`]).
fn assert_branch_by_harness_rule(robot: &Robot, q: &Joints, label: &str) {
    let t = fk::forward(robot, q);
    let sol = general(robot, q, None);
    let tol = (1e-13 / polish::sigma_min(robot, q)).max(1e-9);
    let found = sol.valid().any(|(_, s)| {
        let dq: Joints = std::array::from_fn(|j| wrap(s[j] - q[j]));
        let d = dq.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        d <= tol && (d <= 1e-7 || polish::on_valley(robot, &t, q, &dq))
    });
    assert!(
        found,
        "{label}: q's branch missing ({} solutions), q = {q:?}",
        sol.count()
    );
}

/// A calibrated arm: the table `alpha`, `a`, `d`, `offset` in `convention`.
fn calibrated(
    convention: Convention,
    alpha: [f64; 6],
    a: [f64; 6],
    d: [f64; 6],
    offset: [f64; 6],
) -> Robot {
    let mut spec = RobotSpec::new(convention, alpha, a, d);
    spec.offset = offset;
    Robot::new(spec).unwrap()
}

/// A calibrated Puma 560 (every DH parameter moved by up to 1e-7; a table of
/// `examples/ik_general_folds.rs`, standard DH) with its elbow folded, 1e-6 rad
/// from the true arm's fold (θ3 ≈ 1.6178, the planar chain (a2, u'_xy) folded): on
/// the nominal arm that fold is nearly free (the wrist centre 0.5 mm from axis 2),
/// and the true arm's pair there, q and a twin 1.9e-3 rad from it (`σ_min(J̃)`
/// 8.9e-10 both), lies on a curve of near-solutions closer together than one step
/// of the curve walk: no sign change of the curve's error between two steps, and
/// only the twin was found. Expected: q's branch by the harness's rule.
#[test]
fn calibrated_puma_folded_elbow_keeps_both_roots_of_a_close_pair() {
    let robot = calibrated(
        Convention::Standard,
        [
            1.5707963000295881,
            9.690241191597461e-8,
            -1.5707963513763248,
            1.5707963481829115,
            -1.5707962719299962,
            -9.326142939139958e-9,
        ],
        [
            -8.497403243036014e-8,
            0.43179992981960164,
            0.020300074457361907,
            4.615122930918804e-8,
            -1.1214617228555843e-8,
            -1.2986428616793094e-8,
        ],
        [
            -6.172160462567168e-8,
            -5.090257040653561e-8,
            0.15005003628320543,
            0.43179992108355697,
            5.129854822596696e-8,
            -2.5522823958132845e-8,
        ],
        [
            2.335344986604948e-9,
            6.230376353345037e-8,
            4.23736395692885e-8,
            6.797950169551292e-8,
            1.9637412282928454e-8,
            -1.1311368088119588e-8,
        ],
    );
    let q = [
        -0.40600748852060725,
        -2.481583306847646,
        1.6177537341325483,
        0.25251864108989047,
        -2.6190572655569864,
        -0.40070979194330425,
    ];
    assert_branch_by_harness_rule(&robot, &q, "Puma, θ3 1e-6 from its fold");
}

/// The calibrated IRB 2400 of
/// `calibrated_irb2400_wrist_centre_near_axis1_keeps_q_branch` (DH errors 1e-7,
/// modified DH); shared with `curve::tests`.
pub(super) fn calibrated_irb2400() -> Robot {
    calibrated(
        Convention::Modified,
        [
            -4.68028034017222e-8,
            -1.5707963301611338,
            -7.181200619514702e-8,
            -1.5707963045311975,
            1.5707962746516906,
            -1.5707964096764038,
        ],
        [
            -1.3337766897371303e-7,
            0.09999977086966311,
            0.7049999204628472,
            0.13499991993291077,
            -1.015424966684927e-7,
            2.2159388794423192e-7,
        ],
        [
            0.6150000698577209,
            -3.442664055485417e-8,
            -1.6863025204741768e-7,
            0.7550001702775041,
            -3.419534129809851e-8,
            0.08500012318694175,
        ],
        [
            3.2759871784866836e-8,
            -1.5707962939497766,
            5.84694198916055e-8,
            5.34737640658182e-8,
            -9.600601987116721e-8,
            9.539308909732944e-8,
        ],
    )
}

/// A calibrated IRB 2400 (DH errors 1e-7, modified DH) with the wrist centre at its
/// closest to axis 1 (the true arm's root of `det J̃` along θ2; on the nominal arm
/// W on axis 1, θ1 free): the solutions lie on a nearly free curve along θ1
/// (`σ_min(J̃)` 5e-8…9e-8), and q is its double root (σ_min 6e-17): the curve walk
/// found the roots with a sign change and not q (16 of 30 such poses).
#[test]
fn calibrated_irb2400_wrist_centre_near_axis1_keeps_q_branch() {
    let robot = calibrated_irb2400();
    for q in [
        [
            0.6916988557620573,
            2.6990469967342423,
            -0.39974922458315176,
            1.30253518171192,
            1.3219978450207535,
            -0.6038249947528908,
        ],
        [
            -2.9474101233726815,
            -2.8786908298947598,
            -1.7654763538107605,
            -2.451104822280211,
            1.5956796073371513,
            -2.0010176856870614,
        ],
    ] {
        assert_branch_by_harness_rule(&robot, &q, "IRB 2400, W nearest axis 1");
    }
}

/// The Puma 560 and a joint vector with the wrist on its continuum (θ5 = 0) and the
/// elbow 7.4e-5 from its stretched fold (θ3 = −1.52382); shared with `found_tests`.
pub(super) fn puma_continuum_beside_fold() -> (Robot, Joints) {
    let robot = Robot::new(crate::models::puma560()).unwrap();
    let q: Joints = [
        0.24829896041225652,
        1.933465133385074,
        -1.5237543007409555,
        0.43380789951015464,
        0.0,
        1.8550470472695562,
    ];
    (robot, q)
}

/// Puma 560 with the wrist on its continuum (θ5 = 0) and the elbow 7.4e-5 from its
/// stretched fold (θ3 = −1.52382): the other elbow root (θ3 1.3e-4 away, θ5 =
/// ±6.4e-5, σ_min(J̃) 1.1e-5) is a distinct solution, each of its wrist flips too.
/// Expected values: the spherical closed form (another solver), every solution of it
/// that is regular enough to be resolved (σ_min(J̃) > 1e-6, the harness's cross-check).
#[test]
fn puma_wrist_continuum_beside_elbow_fold_keeps_the_other_root() {
    let (robot, q) = puma_continuum_beside_fold();
    let model = IkModel::new(&robot);
    let closed = crate::ik::Solver::new(&model, crate::ik::SolverKind::Spherical).unwrap();
    let t = fk::forward(&robot, &q);
    let cf = closed.solve(&t, None, &IkOptions::default());
    let sol = general(&robot, &q, None);
    let got = || sol.valid().map(|(_, s)| *s).collect::<Vec<_>>();
    let mut checked = 0;
    for (_, c) in cf.valid() {
        let s = sigma_min(&robot, c);
        if s > 1e-6 {
            let tol = (1e-13 / s).max(1e-9);
            assert!(
                has_branch(&sol, c, &ALL, tol),
                "closed-form {c:?} (σ_min {s:e}) missing from {:?}",
                got()
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 6, "the closed form's regular solutions");
}
