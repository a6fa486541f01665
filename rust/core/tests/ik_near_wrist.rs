#![allow(clippy::unwrap_used, clippy::expect_used)]
//! The calibrated UR5 next to its wrist continuum θ5 ∈ {0, π} (issue 16): the poses
//! of `examples/ik_general_folds.rs` (`SIXR_FOLDS_ARM=ur5 SIXR_FOLDS_SET=wrist`)
//! whose solution set lacked the generating joint vector q on main 21c56c0, the DH
//! tables and q written out:
//! - DH errors 1e-5, θ5 = 4.7e-6 (and 1e-8 from it): the near route certified the
//!   set (status OK, q's branch missing): the snapped arm's closed-form branch
//!   misses the pose by ~127 deviations because θ6 is amplified next to the
//!   continuum, so the near-miss rule did not fire;
//! - DH errors 1e-6, θ5 = π: every candidate on q's shoulder branch stalled
//!   1.4–2.4 rad along the near-continuum valley (σ_min 8e-7…7e-6);
//! - DH errors 1e-4, θ5 4.3e-5 from π: a regular pencil (no near route), q with
//!   σ_min(J̃) = 1.75e-11, the nearest direct solution 0.22 rad off.
//!
//! Each pose: every slot FK-checked (`common::general::check_sound`), and q's branch present by the
//! scan's rule: a valid slot within `max(1e-9, 1e-13/σ_min(J̃(q)))` of q and, beyond
//! 1e-7, joined to q by solutions (`polish::on_valley`).

mod common;
use common::general::{builtin_spec, has_branch};

use sixr_core::{Joints, Robot};

/// One calibrated UR5 (DH values) and the generating q.
struct Wrist {
    what: &'static str,
    alpha: [f64; 6],
    a: [f64; 6],
    d: [f64; 6],
    offset: [f64; 6],
    q: Joints,
}

/// The calibrated UR5 with DH errors 1e-5 (`ik_general_folds` draw 2).
const UR5_1E5: ([f64; 6], [f64; 6], [f64; 6], [f64; 6]) = (
    [
        1.5707967545570962,
        1.4326703522332075e-6,
        -3.3697695285648836e-6,
        1.5707987559043775,
        -1.5707927867519,
        2.089533784384827e-6,
    ],
    [
        -4.345773530791195e-6,
        -0.424989982487931,
        -0.3922613776611027,
        -8.741791121377128e-6,
        6.832356083187381e-6,
        9.099991563132789e-6,
    ],
    [
        0.08915029514943795,
        -1.1721602542196715e-5,
        7.0054705575204364e-6,
        0.10915933750319633,
        0.0946601377543845,
        0.08230314010850064,
    ],
    [
        4.60496800402586e-6,
        -5.327614130064791e-6,
        -9.4328537249186e-7,
        -5.468939517579073e-6,
        -1.5634818238757344e-6,
        -6.640221346912621e-6,
    ],
);

fn cases() -> [Wrist; 4] {
    let (a5, b5, c5, d5) = UR5_1E5;
    [
        Wrist {
            what: "UR5 1e-5, θ5 = 4.68e-6 (certified, q's branch missing)",
            alpha: a5,
            a: b5,
            d: c5,
            offset: d5,
            q: [
                1.4751043755268265,
                1.1662403874387448,
                0.2580544924361439,
                3.081076937764311,
                4.680359863126527e-6,
                -1.7861982354420596,
            ],
        },
        Wrist {
            what: "UR5 1e-5, θ5 = 4.67e-6 (certified, q's branch missing)",
            alpha: a5,
            a: b5,
            d: c5,
            offset: d5,
            q: [
                1.4751043755268265,
                1.1662403874387448,
                0.2580544924361439,
                3.081076937764311,
                4.670359863126527e-6,
                -1.7861982354420596,
            ],
        },
        Wrist {
            what: "UR5 1e-6, θ5 = π (stalled along the valley)",
            alpha: [
                1.57079593909367,
                -9.061835099622728e-8,
                7.268571847451798e-8,
                1.5707954234489492,
                -1.5707959831435339,
                8.164969243309405e-7,
            ],
            a: [
                -4.174333640687436e-7,
                -0.4249999420021454,
                -0.3922504486532398,
                4.1844700147088787e-7,
                1.1246238069582098e-6,
                4.6065418647453743e-7,
            ],
            d: [
                0.08915863936331797,
                -9.5525436721597e-7,
                -1.2344730312310797e-7,
                0.10914961723954651,
                0.09465019041635739,
                0.08230090980728945,
            ],
            offset: [
                -3.5590386058564703e-7,
                -9.287681979909816e-7,
                1.438618705281267e-7,
                -6.429202232896094e-7,
                3.6291123797598757e-7,
                2.947194751833373e-7,
            ],
            q: [
                -0.6788215413262516,
                0.800549420770402,
                2.7292310014951067,
                -1.8417093546606464,
                3.1415923106294814,
                2.034271020794097,
            ],
        },
        Wrist {
            what: "UR5 1e-4, θ5 4.3e-5 from π (regular pencil)",
            alpha: [
                1.5707918472036762,
                -5.1428621766745366e-5,
                -4.364381541940332e-5,
                1.5708750877069333,
                -1.5708352801494396,
                -6.6778231423745505e-6,
            ],
            a: [
                0.00011384566415961061,
                -0.42502526336806756,
                -0.39229274216750565,
                -0.00011290892287251987,
                -1.628471456599851e-5,
                4.075437329388408e-5,
            ],
            d: [
                0.08914271508978683,
                -7.381969279620635e-5,
                -2.1900408417481902e-5,
                0.10906836327613557,
                0.09470317773407244,
                0.08233524436868125,
            ],
            offset: [
                1.1612622292999464e-5,
                -4.592752696814344e-5,
                -5.424377695904834e-5,
                -9.1930330308817e-5,
                -3.957180947896371e-5,
                4.619634670225494e-5,
            ],
            q: [
                1.521023410137783,
                -0.5768702435722943,
                -2.9177073717256636,
                -2.9101920532661913,
                3.1416357471008864,
                -0.0974253700717913,
            ],
        },
    ]
}

#[test]
fn calibrated_ur5_next_to_its_wrist_continuum_keeps_q() {
    let missing: Vec<&str> = cases()
        .iter()
        .filter(|c| {
            let mut spec = builtin_spec("ur5");
            (spec.alpha, spec.a, spec.d, spec.offset) = (c.alpha, c.a, c.d, c.offset);
            !has_branch(&Robot::new(spec).unwrap(), &c.q, "wrist pose")
        })
        .map(|c| c.what)
        .collect();
    assert!(missing.is_empty(), "q's branch missing: {missing:?}");
}
