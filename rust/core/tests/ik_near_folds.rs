#![allow(clippy::unwrap_used, clippy::expect_used)]
//! Calibrated arms at their folds where the certified route of nearly special arms
//! (`ik::general::near`) used to certify a solution set that lacked the generating
//! joint vector q (issue 16; `examples/ik_general_folds.rs`, the DH tables and q
//! below are its failures on main d34494f, written out): the UR5 with DH errors of
//! 1e-7 at its folded and stretched elbow and with 1e-5 at its wrist θ5 = π (the
//! snapped arm's branch there misses the pose by less than the arm's deviation from
//! it, so no seed starts there), and the Puma 560 with 1e-4 at θ5 ≈ π (nine
//! solutions found: an odd count, so one of a pair is missing).
//!
//! And the calibrated Puma 560 (1e-7) at its folded elbow, where q is a double root
//! in a shallow valley and no solution at all was found (UNREACHABLE): the walks
//! along the nearly free curves get a second pass with relaxed gates.
//!
//! Each pose: every valid slot FKs back to the pose, and q's branch is present by
//! the scan's rule (a valid slot within `max(1e-9, 1e-13/σ_min(J̃(q)))` of q, and
//! beyond 1e-7 joined to q by solutions, `polish::on_valley`); the certificate of the
//! route fails on these poses (the route alone did not find q).

use sixr_core::ik::polish;
use sixr_core::ik::{wrap, IkModel, ACCEPT};
use sixr_core::{fk, Joints, Robot};

struct Case {
    what: &'static str,
    arm: &'static str,
    alpha: [f64; 6],
    a: [f64; 6],
    d: [f64; 6],
    offset: [f64; 6],
    q: Joints,
}

const UR5_1E7: ([f64; 6], [f64; 6], [f64; 6], [f64; 6]) = (
    [
        1.570796348586945,
        -5.4162645899513047e-8,
        -1.3805455018139877e-8,
        1.5707962421463568,
        -1.5707963426868976,
        7.604165981629393e-8,
    ],
    [
        1.1893906575704292e-7,
        -0.4249998874497018,
        -0.3922500173436981,
        -3.643588789627408e-8,
        -9.61688372381558e-10,
        -4.701079969378452e-8,
    ],
    [
        0.08915900992610357,
        3.4493109326511284e-8,
        1.5463133560576897e-8,
        0.10914996639494362,
        0.09464995927536339,
        0.08230002371451765,
    ],
    [
        -8.507620446522312e-8,
        -6.797336996565684e-8,
        8.018899274334088e-8,
        1.9792475090261785e-8,
        3.2239164241655384e-8,
        -9.159933381188851e-8,
    ],
);

fn cases() -> Vec<Case> {
    let (a2, b2, c2, d2) = UR5_1E7;
    vec![
        Case {
            what: "UR5 1e-7, elbow 1e-8 from folded",
            arm: "ur5",
            alpha: [
                1.570796380002413,
                3.307281540261935e-8,
                6.683908461356876e-8,
                1.5707962499302084,
                -1.5707963526964788,
                -3.5501065345756075e-8,
            ],
            a: [
                5.999962459917558e-9,
                -0.42499999901030244,
                -0.3922499808579841,
                -2.689367036840347e-8,
                -5.69000547724922e-8,
                1.0019535132514965e-7,
            ],
            d: [
                0.08915907406898421,
                -3.050016217370477e-8,
                -7.050200343351238e-8,
                0.10914989918919284,
                0.09465004943749764,
                0.08230011543796686,
            ],
            offset: [
                -1.3066476476581611e-8,
                2.5878109093796994e-8,
                9.571784583618374e-8,
                4.833614373745578e-8,
                5.279896523255929e-8,
                -9.490206864868766e-8,
            ],
            q: [
                0.7039534121142706,
                -1.364941749855655,
                3.1415925535978,
                -2.3076178627849746,
                1.1128535573633898,
                -2.0334937151883,
            ],
        },
        Case {
            what: "UR5 1e-7, elbow stretched",
            arm: "ur5",
            alpha: a2,
            a: b2,
            d: c2,
            offset: d2,
            q: [
                2.232706696031725,
                1.9845117621083934,
                -4.250206215495454e-6,
                0.9766137788983248,
                3.1399825004801007,
                -1.0460901933237128,
            ],
        },
        Case {
            what: "UR5 1e-7, elbow 1e-4 from stretched",
            arm: "ur5",
            alpha: a2,
            a: b2,
            d: c2,
            offset: d2,
            q: [
                2.232706696031725,
                1.9845117621083934,
                9.574979378450455e-5,
                0.9766137788983248,
                3.1399825004801007,
                -1.0460901933237128,
            ],
        },
        Case {
            what: "UR5 1e-5, wrist at θ5 = π",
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
                -2.2850970457178894,
                -2.793203602001344,
                -0.5306359478364107,
                2.262050617831927,
                3.141583635935304,
                -1.179295033961969,
            ],
        },
        Case {
            what: "Puma 560 1e-4, wrist 1e-4 from θ5 = π",
            arm: "puma560",
            alpha: [
                1.5708191705137098,
                -1.5105719440144429e-5,
                -1.5707561391228297,
                1.5708756010263325,
                -1.5708870761771416,
                -2.9838179255568222e-5,
            ],
            a: [
                -4.820139932732053e-8,
                0.431740833684409,
                0.020389953345317586,
                3.468847355641938e-5,
                -9.696970951878453e-5,
                -1.6044529992896555e-5,
            ],
            d: [
                8.669534739164216e-6,
                7.568961956739355e-5,
                0.14998403061553633,
                0.43187826369239163,
                -3.622586885900925e-5,
                0.00010100606366130694,
            ],
            offset: [
                9.685283251821862e-5,
                -2.226633932157529e-5,
                3.271537686086732e-5,
                5.628602649350838e-5,
                -5.825507770651402e-5,
                -3.120691704475258e-5,
            ],
            q: [
                2.652038695994924,
                2.3055085074787116,
                2.1278896632249182,
                -2.8266736419984313,
                3.140685402347008,
                -0.9001394849874951,
            ],
        },
    ]
}

/// The calibrated Puma 560 (DH errors 1e-7) with its elbow folded: q a double root
/// in a shallow valley, which main d34494f called unreachable (no solution).
fn puma_folded(q3: f64) -> Case {
    Case {
        what: "Puma 560 1e-7, elbow folded",
        arm: "puma560",
        alpha: [
            1.570796408147916,
            5.146937322136282e-8,
            -1.5707962830781472,
            1.5707963419722921,
            -1.570796304288438,
            -7.092132882660855e-8,
        ],
        a: [
            -4.9631461461942707e-8,
            0.43179994612739736,
            0.02029996657839475,
            -7.499701810831273e-8,
            4.1076823680634785e-8,
            -5.449096900138473e-8,
        ],
        d: [
            3.7473293629943774e-8,
            -8.170092961988544e-8,
            0.150050024055524,
            0.4317999671577903,
            2.5638742038663093e-8,
            6.37430691396928e-8,
        ],
        offset: [
            9.582924492089715e-8,
            6.0762437159629365e-9,
            1.1780970645837828e-8,
            7.32644817786973e-8,
            -1.4233050456576324e-8,
            -6.848993014419329e-8,
        ],
        q: [
            1.518804716204568,
            1.8985877374067346,
            q3,
            -2.7007628450531436,
            -0.9247889281571429,
            3.0227756111990804,
        ],
    }
}

#[test]
fn calibrated_folds_keep_the_generating_branch() {
    let mut all = cases();
    for q3 in [1.6177754139885556, 1.6177754039885557, 1.6177764139885555] {
        all.push(puma_folded(q3));
    }
    for c in all {
        let mut spec = sixr_core::models::by_name(c.arm).unwrap();
        spec.alpha = c.alpha;
        spec.a = c.a;
        spec.d = c.d;
        spec.offset = c.offset;
        let r = Robot::new(spec).unwrap();
        let model = IkModel::new(&r);
        let p = model.general_solver();
        let t = fk::forward(&r, &c.q);
        let l = r.scale();
        // The route alone does not certify these poses.
        let (_, holds) = p.near_route_set(&t).unwrap();
        assert!(!holds, "{}: certificate held", c.what);
        let sol = p.solve(&t);
        let tol = (1e-13 / polish::sigma_min(&r, &c.q)).max(1e-9);
        let mut best = f64::INFINITY;
        for (_, qs) in sol.valid() {
            let res = polish::residual(&r, &t, qs);
            assert!(res <= ACCEPT * l, "{}: residual {res:e} of {qs:?}", c.what);
            let dq: Joints = std::array::from_fn(|j| wrap(qs[j] - c.q[j]));
            let d = dq.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if d <= tol && (d <= 1e-7 || polish::on_valley(&r, &t, &c.q, &dq)) {
                best = best.min(d);
            }
        }
        assert!(
            best.is_finite(),
            "{}: q's branch missing ({} solutions)",
            c.what,
            sol.count()
        );
    }
}
