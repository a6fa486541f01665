#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Calibrated arms at their folds (issue 16): poses of `ik_general_folds` (Puma 560,
//! IRB 2400, UR5 with DH errors 1e-7…1e-4, q at and near each elbow, wrist and
//! shoulder fold) where the near route's certificate failed and the fallback route
//! (route solutions, direct candidates, snapped seeds, perturb-and-track, images,
//! curve walk) still lost q's branch: perturb-and-track's candidate next to q stalls
//! (a close pair there), and the twin search started only from the first 8 stalled
//! points of all sources (the route's and the direct candidates' came first).
//! And one where the twin search toward q's root was skipped because the predicted
//! twin lay near a point that does not determine its root (`twin_known`).
//!
//! Every pose: every slot FK-checked (`common::general::check_sound`), and q's branch present by the
//! scan's rule: a valid slot within `max(1e-9, 1e-13/σ_min(J̃(q)))` of q and, beyond
//! 1e-7, joined to q by solutions (`polish::on_valley`).

mod common;
use common::general::{builtin_spec, has_branch};

use sixr_core::{Joints, Robot};

/// One calibrated arm (a built-in with these DH values) and the generating q.
struct Fold {
    what: &'static str,
    arm: &'static str,
    alpha: [f64; 6],
    a: [f64; 6],
    d: [f64; 6],
    offset: [f64; 6],
    q: Joints,
}

/// Poses whose twin search from the stalled point next to q was dropped (the
/// 9th or later stalled candidate).
const STALLED: [Fold; 4] = [
    Fold {
        what: "Puma 560, DH errors 1e-5, 1e-4 rad from the stretched elbow",
        arm: "puma560",
        alpha: [
            1.5707954455032074,
            -7.507650889854922e-6,
            -1.5708030958024153,
            1.5707978677467715,
            -1.5707877127946517,
            -5.731434008172476e-6,
        ],
        a: [
            -1.0256478768089404e-5,
            0.43179976834369865,
            0.020296124136373054,
            9.089235171030616e-6,
            -7.567187562748264e-6,
            -2.806512024126965e-6,
        ],
        d: [
            -1.1494123157261222e-6,
            8.33401551330636e-6,
            0.15004860705426884,
            0.43180492348464355,
            4.870149902831319e-6,
            -2.173895125875457e-6,
        ],
        offset: [
            4.166969308108633e-6,
            1.5672790434397335e-6,
            -7.803403753408116e-6,
            -5.349136801238659e-6,
            -5.834905272819203e-7,
            -2.211765631157379e-6,
        ],
        q: [
            2.6135431083753247,
            2.9158621214501537,
            1.6165290329209483,
            0.41793257643642506,
            -1.1866579871788825,
            -1.1850132751344395,
        ],
    },
    Fold {
        what: "Puma 560, DH errors 1e-5, 1e-3 rad from the stretched elbow",
        arm: "puma560",
        alpha: [
            1.5707918988214171,
            -3.4608238662180262e-6,
            -1.57080077416175,
            1.570789359559836,
            -1.570805711061754,
            -6.447246491158561e-6,
        ],
        a: [
            -1.898814582582309e-6,
            0.4317919089858855,
            0.02029908464119262,
            1.947904211326134e-7,
            4.885829074508614e-6,
            -1.001159655843129e-5,
        ],
        d: [
            6.0987774458942535e-6,
            2.4349923483917817e-6,
            0.1500583616144538,
            0.43180311800529236,
            -3.2283535119895885e-6,
            -1.8858281961917882e-6,
        ],
        offset: [
            -6.653877050791335e-6,
            7.70009921984593e-6,
            -4.724820689897096e-6,
            -6.502368570539586e-7,
            -2.8236570197484292e-6,
            1.3885752254642727e-6,
        ],
        q: [
            0.029460626105854596,
            0.1409575629958017,
            1.619283256013369,
            2.091665317008381,
            -2.7787491334115044,
            -2.2556536696497447,
        ],
    },
    Fold {
        what: "IRB 2400, DH errors 1e-6, 1e-8 rad from the shoulder set",
        arm: "irb2400",
        alpha: [
            2.2197299797161674e-7,
            -1.5707955368133641,
            -4.254952870598849e-9,
            -1.5707966340707433,
            1.5707956279869981,
            -1.5707967908719236,
        ],
        a: [
            -1.1276339080271662e-6,
            0.09999998310843264,
            0.7049997433266135,
            0.13500078263457088,
            9.472016433431339e-7,
            6.811024303006557e-7,
        ],
        d: [
            0.6150006106672343,
            -1.7360493043530447e-6,
            -8.692989102695117e-7,
            0.7549995579007444,
            -1.33450499723712e-6,
            0.08499851243494497,
        ],
        offset: [
            -8.569839169774765e-7,
            -1.570796119040399,
            8.841904151051283e-8,
            9.74223878625346e-7,
            2.3482029979870033e-7,
            -5.850986248013073e-7,
        ],
        q: [
            0.12612097411682907,
            2.6128754444986697,
            -0.22905761042481967,
            1.751586614147061,
            -1.8068342262042176,
            -2.298269325669879,
        ],
    },
    Fold {
        what: "UR5, DH errors 1e-5, θ5 1e-8 rad from 0",
        arm: "ur5",
        alpha: [
            1.570795447567185,
            -2.1984035438334938e-7,
            9.612106429743084e-7,
            1.570798042069312,
            -1.5708024644698624,
            3.744654348996077e-6,
        ],
        a: [
            2.6528323418094392e-6,
            -0.4250011018862921,
            -0.39224272126912985,
            -1.0772482195929783e-5,
            -9.995718703988653e-6,
            -5.264859682762493e-6,
        ],
        d: [
            0.08916553146262565,
            6.940342213773911e-6,
            1.0857842762859657e-6,
            0.1091424097514563,
            0.0946450596019795,
            0.08230831297390383,
        ],
        offset: [
            -4.99830034418106e-6,
            1.738768878235386e-7,
            -3.53718564492469e-7,
            -6.376660866911146e-6,
            9.177506493463382e-6,
            -2.7079718036080004e-7,
        ],
        q: [
            2.298621910157623,
            -1.9812887747986345,
            2.354860034105069,
            0.5778590573529312,
            -9.173829492779961e-6,
            -3.082075274307773,
        ],
    },
];

#[test]
fn stalled_points_of_every_source_start_the_twin_search() {
    let missing: Vec<&str> = STALLED
        .iter()
        .filter(|case| {
            let mut spec = builtin_spec(case.arm);
            (spec.alpha, spec.a, spec.d, spec.offset) = (case.alpha, case.a, case.d, case.offset);
            !has_branch(&Robot::new(spec).unwrap(), &case.q, "fold pose")
        })
        .map(|case| case.what)
        .collect();
    assert!(missing.is_empty(), "q's branch missing: {missing:?}");
}

/// A pose whose twin search was skipped: the predicted twin lay near a point that
/// does not determine its root (`twin_known`).
const UNRESOLVED_TWIN: Fold = Fold {
    what: "IRB 2400, DH errors 1e-7, θ5 1e-8 rad from π",
    arm: "irb2400",
    alpha: [
        -6.895700150213896e-8,
        -1.5707962944952787,
        5.9414173474552734e-8,
        -1.570796375056302,
        1.570796240773334,
        -1.5707962282779064,
    ],
    a: [
        4.1124356236546265e-8,
        0.09999994547358976,
        0.7050001879418818,
        0.1349998329812946,
        -2.5698348764631115e-8,
        1.2797191361863777e-7,
    ],
    d: [
        0.6150000981395168,
        1.4785487726177805e-7,
        1.3005256863715348e-7,
        0.7549998806330374,
        2.323657177346652e-7,
        0.08500015080169566,
    ],
    offset: [
        -3.3845018350540323e-9,
        -1.5707963988047542,
        -2.3738822186512997e-8,
        4.064930560573301e-8,
        5.169937454550082e-8,
        -2.572282682950322e-8,
    ],
    q: [
        -2.782620675283888,
        1.3622371148842327,
        1.191979004096139,
        0.021731938794309003,
        3.141592092791589,
        0.023625472316972426,
    ],
};

#[test]
fn twin_search_is_not_skipped_for_an_unresolved_neighbour() {
    let c = &UNRESOLVED_TWIN;
    let mut spec = builtin_spec(c.arm);
    (spec.alpha, spec.a, spec.d, spec.offset) = (c.alpha, c.a, c.d, c.offset);
    assert!(
        has_branch(&Robot::new(spec).unwrap(), &c.q, "fold pose"),
        "{}: q's branch missing",
        c.what
    );
}
