//! The merge rules of the solution set ([`Found`]) on their own: a point on a
//! continuum, whose merge radius is capped at [`BLOB`], beside a distinct exact root
//! of a nearby fold. Expected values: the spherical closed form (another solver),
//! every entry checked by FK.

use crate::fk;
use crate::frame::Frame;
use crate::ik::general::found::{joint_distance, Eval, Found, Path};
use crate::ik::general::params::{BLOB, RESIDUAL_FLOOR};
use crate::ik::polish;
use crate::ik::{IkModel, IkOptions, Solver, SolverKind, ACCEPT};
use crate::robot::{Joints, Robot};

/// The Puma 560 with its wrist on the continuum θ5 = 0 and the elbow 7.4e-5 from its
/// stretched fold (the pose of
/// `singular_tests::puma_wrist_continuum_beside_elbow_fold_keeps_the_other_root`):
/// the target, and per representative of the closed form on the continuum (the
/// two wrist flips, σ_min(J̃) below 1e-10) the closed form's solutions within
/// [`BLOB`] of it that are regular enough to be resolved (σ_min(J̃) 1e-6…1e-4: the
/// other elbow root, 1.3e-4 away, θ5 = ±6.4e-5), each exact by FK.
fn continuum_and_fold_partners() -> (Robot, Frame, Vec<(Joints, Vec<Joints>)>) {
    let (robot, q) = super::singular_tests::puma_continuum_beside_fold();
    let t = fk::forward(&robot, &q);
    let model = IkModel::new(&robot);
    let closed = Solver::new(&model, SolverKind::Spherical).unwrap();
    let cf = closed.solve(&t, None, &IkOptions::default());
    let l = robot.scale();
    let sols: Vec<(Joints, f64)> = cf
        .valid()
        .map(|(_, c)| {
            assert!(polish::residual(&robot, &t, c) <= ACCEPT * l, "{c:?}");
            (*c, polish::sigma_min(&robot, c))
        })
        .collect();
    let pairs = sols
        .iter()
        .filter(|(_, s)| *s < 1e-10)
        .map(|(on, _)| {
            let partners = sols
                .iter()
                .filter(|(c, s)| (1e-6..1e-4).contains(s) && joint_distance(c, on) < BLOB)
                .map(|(c, _)| *c)
                .collect();
            (*on, partners)
        })
        .collect();
    (robot, t, pairs)
}

/// `add_new` (the near route's extra passes) keeps the other root of the fold beside
/// a continuum point as `insert` does: within the continuum point's merge radius
/// (its uncertainty is above the cap BLOB), but a distinct exact root with a ridge
/// of the pose error between them. By the radius alone it was taken as known.
#[test]
fn add_new_keeps_the_fold_partner_beside_a_continuum_point() {
    let (robot, t, pairs) = continuum_and_fold_partners();
    assert_eq!(pairs.len(), 2, "both wrist flips on the continuum");
    for (on, partners) in &pairs {
        assert_eq!(partners.len(), 1, "the other elbow root beside {on:?}");
        let p = partners[0];
        let (e_on, e_p) = (Eval::at(&robot, &t, on), Eval::at(&robot, &t, &p));
        // Uncertainty (res + floor)/(L·σ_min) ≥ RESIDUAL_FLOOR/σ_min > BLOB: the
        // radius is BLOB, and the partner is within it.
        assert!(
            e_on.weak && e_on.smin < RESIDUAL_FLOOR / BLOB,
            "σ_min {:e}",
            e_on.smin
        );
        let d = joint_distance(on, &p);
        assert!(d > 1e-5 && d < BLOB, "{d:e}");
        let mut other = Found::empty(Path::Fallback);
        other.insert(&robot, &t, p, &e_p);
        let mut by_insert = Found::empty(Path::Fallback);
        by_insert.insert(&robot, &t, *on, &e_on);
        let mut by_add = by_insert;
        by_insert.insert(&robot, &t, p, &e_p);
        assert_eq!(
            by_add.add_new(&robot, &t, &other),
            1,
            "{p:?} taken as known"
        );
        for (name, found) in [("insert", &by_insert), ("add_new", &by_add)] {
            assert_eq!(found.n, 2, "{name}");
            assert!(joint_distance(&found.q[0], on) < 1e-12, "{name}");
            assert!(joint_distance(&found.q[1], &p) < 1e-12, "{name}");
        }
        // Once added, the partner is known.
        assert_eq!(by_add.add_new(&robot, &t, &other), 0, "again");
    }
}
