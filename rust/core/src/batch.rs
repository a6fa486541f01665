//! Slice-in, slice-out batch kernels: what the Python binding calls, and what the
//! criterion benches measure. Inputs are flat row-major buffers; outputs are owned by
//! the caller; nothing here allocates per pose or panics on user data.
//!
//! Work is split over the crate's thread pool ([`crate::pool`]) in chunks of a fixed
//! number of rows ([`CHUNK`] for FK), so results do not depend on the number of
//! threads; batches smaller than [`PARALLEL_MIN`] rows run on the calling thread.

use crate::error::{Error, Result};
use crate::fk;
use crate::ik::closed::rows::Refs;
pub use crate::ik::solutions::IkBuffers;
use crate::ik::{IkModel, IkOptions, SlotsMut, Solutions, Solver, SolverKind, Status};
use crate::pool;
use crate::robot::{Joints, Robot};
use rayon::prelude::*;

/// Rows per parallel task.
pub const CHUNK: usize = 2048;
/// Below this many rows a batch runs on the calling thread.
pub const PARALLEL_MIN: usize = 4096;

/// Number of `width`-wide rows in `buf`, or a shape error naming `what`.
pub fn rows(what: &'static str, buf: &[f64], width: usize, shape: &str) -> Result<usize> {
    if buf.len() % width != 0 {
        return Err(Error::ShapeMismatch {
            what,
            expected: format!("a multiple of {width} values (shape {shape})"),
            found: format!("{} values", buf.len()),
        });
    }
    Ok(buf.len() / width)
}

fn check_out(what: &'static str, out: &[f64], expected: usize) -> Result<()> {
    if out.len() != expected {
        return Err(Error::ShapeMismatch {
            what,
            expected: format!("{expected} values"),
            found: format!("{} values", out.len()),
        });
    }
    Ok(())
}

#[inline]
fn joints(row: &[f64]) -> Joints {
    let mut q = [0.0; 6];
    q.copy_from_slice(row);
    q
}

/// Runs `block` on runs of rows of `input` (width `wi`) writing the matching rows of
/// `out` (width `wo`), in parallel chunks for large batches. `block` checks its rows
/// and returns the index (in its run) of the first with a non-finite input, if any
/// (it may stop there); such rows are reported by index (the smallest), and no output
/// is promised for the batch.
fn map_blocks<F>(input: &[f64], wi: usize, out: &mut [f64], wo: usize, block: F) -> Result<()>
where
    F: Fn(&[f64], &mut [f64]) -> Option<usize> + Sync,
{
    let n = input.len() / wi;
    let run = |inp: &[f64], o: &mut [f64], first_row: usize| -> Option<usize> {
        block(inp, o).map(|k| first_row + k)
    };
    let bad = match pool::parallel(n >= PARALLEL_MIN) {
        Some(p) => p.install(|| {
            input
                .par_chunks(wi * CHUNK)
                .zip(out.par_chunks_mut(wo * CHUNK))
                .enumerate()
                .filter_map(|(c, (inp, o))| run(inp, o, c * CHUNK))
                .min()
        }),
        None => run(input, out, 0),
    };
    match bad {
        Some(index) => Err(Error::NonFinite { what: "q", index }),
        None => Ok(()),
    }
}

/// Batch forward kinematics: `q` holds N×6 joint values (radians), `out` receives
/// N row-major 4×4 poses (N×16 values).
///
/// Errors: `q.len()` not a multiple of 6, `out.len() != 16·N`, or a non-finite joint
/// value (`NonFinite { index }` names the first bad row).
pub fn fk_batch(robot: &Robot, q: &[f64], out: &mut [f64]) -> Result<()> {
    let n = rows("q", q, 6, "(N, 6)")?;
    check_out("fk output", out, n * 16)?;
    map_blocks(q, 6, out, 16, |qi, o| fk::forward_rows(robot, qi, o))
}

/// Batch geometric Jacobian: `q` N×6, `out` N×36 (row-major 6×6 per pose; rows are
/// linear then angular velocity, columns are joints).
pub fn jacobian_batch(robot: &Robot, q: &[f64], out: &mut [f64]) -> Result<()> {
    let n = rows("q", q, 6, "(N, 6)")?;
    check_out("jacobian output", out, n * 36)?;
    map_blocks(q, 6, out, 36, |qs, os| {
        for (i, (qi, o)) in qs.chunks_exact(6).zip(os.chunks_exact_mut(36)).enumerate() {
            if !fk::all_finite(qi) {
                return Some(i);
            }
            let j = fk::jacobian(robot, &joints(qi));
            for (r, row) in o.chunks_exact_mut(6).enumerate() {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = j[(r, c)];
                }
            }
        }
        None
    })
}

/// Poses per parallel IK task.
pub const IK_CHUNK: usize = 64;

/// Rows per call of the general solver in a batch ([`Solver::solve_rows_many_into`]).
const GROUP: usize = 4;

/// Batch IK with the solver `kind` of `model`: `poses` holds N row-major 4×4 world
/// poses of the tool; `q_ref` is
/// `None`, one joint vector (6 values, for every pose) or N·6 values: references for
/// representatives at singular poses. Every row gets a status; only shape errors fail
/// the call.
pub fn ik_batch(
    model: &IkModel,
    kind: SolverKind,
    poses: &[f64],
    q_ref: Option<&[f64]>,
    opts: &IkOptions,
    out: IkBuffers<'_>,
) -> Result<()> {
    let n = rows("T", poses, 16, "(N, 4, 4)")?;
    let k = kind.max_solutions();
    check_out("ik q output", out.q, n * k * 6)?;
    check_out("ik residual output", out.residual, n * k)?;
    if out.flags.len() != n * k || out.status.len() != n {
        return Err(Error::ShapeMismatch {
            what: "ik flags/status output",
            expected: format!("{} and {n} values", n * k),
            found: format!("{} and {}", out.flags.len(), out.status.len()),
        });
    }
    let per_row_ref = match q_ref {
        None => None,
        Some(r) if r.len() == 6 => Some(false),
        Some(r) if r.len() == n * 6 => Some(true),
        Some(r) => {
            return Err(Error::ShapeMismatch {
                what: "q_ref",
                expected: format!("6 or {} values (shape (6,) or (N, 6))", n * 6),
                found: format!("{} values", r.len()),
            })
        }
    };
    if let Some(i) = q_ref.and_then(|r| r.iter().position(|x| !x.is_finite())) {
        return Err(Error::NonFinite {
            what: "q_ref",
            index: i / 6,
        });
    }
    let solver = Solver::new(model, kind)?;
    // The closed forms' common cases solve four poses at a time (same results).
    let kernel = solver.kernel(opts);
    let run =
        |first: usize, p: &[f64], q: &mut [f64], res: &mut [f64], fl: &mut [u8], st: &mut [u8]| {
            let refs = match (q_ref, per_row_ref) {
                (Some(r), Some(true)) => Refs::PerRow(&r[first * 6..]),
                (Some(r), Some(false)) => Refs::Same(joints(r)),
                _ => Refs::None,
            };
            if let Some(kernel) = kernel {
                let out = IkBuffers {
                    q,
                    residual: res,
                    flags: fl,
                    status: st,
                };
                kernel.solve_rows(p, refs, opts, out);
                return;
            }
            // Rows four at a time (the general solver solves their eigenproblems
            // together; same results as one at a time), the last n mod 4 alone.
            let row = |i: usize| -> [f64; 16] {
                let mut m = [0.0; 16];
                m.copy_from_slice(&p[i * 16..(i + 1) * 16]);
                m
            };
            let n = p.len() / 16;
            let groups = q
                .chunks_mut(GROUP * k * 6)
                .zip(res.chunks_mut(GROUP * k))
                .zip(fl.chunks_mut(GROUP * k))
                .zip(st.chunks_mut(GROUP))
                .take(n.div_ceil(GROUP))
                .enumerate();
            for (j, (((qg, rg), fg), sg)) in groups {
                let first = GROUP * j;
                let mut slots = qg
                    .chunks_mut(k * 6)
                    .zip(rg.chunks_mut(k))
                    .zip(fg.chunks_mut(k))
                    .map(|((q, residual), flags)| SlotsMut { q, residual, flags });
                if sg.len() == GROUP {
                    let m: [[f64; 16]; GROUP] = std::array::from_fn(|l| row(first + l));
                    let refs: [Option<Joints>; GROUP] = std::array::from_fn(|l| refs.of(first + l));
                    // `slots` has GROUP entries here (the chunk of GROUP rows).
                    let outs: [SlotsMut<'_>; GROUP] = std::array::from_fn(|_| {
                        slots.next().unwrap_or(SlotsMut {
                            q: &mut [],
                            residual: &mut [],
                            flags: &mut [],
                        })
                    });
                    let status = solver.solve_rows_many_into(
                        m.each_ref(),
                        refs.each_ref().map(Option::as_ref),
                        opts,
                        outs,
                    );
                    for (s, st) in sg.iter_mut().zip(status) {
                        *s = st as u8;
                    }
                } else {
                    for ((l, s), out) in sg.iter_mut().enumerate().zip(slots) {
                        let reference = refs.of(first + l);
                        *s = solver.solve_row_into(&row(first + l), reference.as_ref(), opts, out)
                            as u8;
                    }
                }
            }
        };
    let IkBuffers {
        q,
        residual,
        flags,
        status,
    } = out;
    match pool::parallel(n >= IK_CHUNK * 2) {
        Some(pl) => pl.install(|| {
            poses
                .par_chunks(16 * IK_CHUNK)
                .zip(q.par_chunks_mut(6 * k * IK_CHUNK))
                .zip(residual.par_chunks_mut(k * IK_CHUNK))
                .zip(flags.par_chunks_mut(k * IK_CHUNK))
                .zip(status.par_chunks_mut(IK_CHUNK))
                .enumerate()
                .for_each(|(c, ((((p, q), res), fl), st))| run(c * IK_CHUNK, p, q, res, fl, st));
        }),
        None => run(0, poses, q, residual, flags, status),
    }
    Ok(())
}

/// IK of one pose: the row-major 4×4 world pose of the tool `row` by the solver
/// `kind` of `model`, with an optional reference `q_ref` (as one row of
/// [`ik_batch`], and with its checks: an error when `kind` does not apply or `q_ref`
/// is not finite; an invalid row is a status, not an error).
pub fn ik_one(
    model: &IkModel,
    kind: SolverKind,
    row: &[f64; 16],
    q_ref: Option<&Joints>,
    opts: &IkOptions,
) -> Result<Solutions> {
    let mut sol = Solutions::empty(Status::Unreachable);
    ik_one_into(model, kind, row, q_ref, opts, &mut sol)?;
    Ok(sol)
}

/// [`ik_one`] written into `sol` (every slot and the status), for callers that keep
/// one [`Solutions`] in place (the binding's single-pose path: no copies of it).
pub fn ik_one_into(
    model: &IkModel,
    kind: SolverKind,
    row: &[f64; 16],
    q_ref: Option<&Joints>,
    opts: &IkOptions,
    sol: &mut Solutions,
) -> Result<()> {
    if q_ref.is_some_and(|r| r.iter().any(|x| !x.is_finite())) {
        return Err(Error::NonFinite {
            what: "q_ref",
            index: 0,
        });
    }
    let solver = Solver::new(model, kind)?;
    sol.status = solver.solve_row_into(row, q_ref, opts, sol.slots_mut());
    Ok(())
}

/// Boolean views of batch IK flags (`ik::flags` bits), one per slot, and the number
/// of valid slots per pose; `flags` holds N·K bytes (K = `k`). Runs in parallel.
#[derive(Debug)]
pub struct FlagMasks<'a> {
    /// `VALID` bit per slot (N·K).
    pub valid: &'a mut [bool],
    /// `SINGULAR` bit per slot (N·K).
    pub singular: &'a mut [bool],
    /// `IN_LIMITS` bit per slot (N·K).
    pub in_limits: &'a mut [bool],
    /// `APPROXIMATE` bit per slot (N·K).
    pub approximate: &'a mut [bool],
    /// Valid slots per pose (N).
    pub count: &'a mut [isize],
}

/// The flag bits of the four masks of [`FlagMasks`], in its field order (valid,
/// singular, in limits, approximate).
pub const MASK_BITS: [u8; 4] = [
    crate::ik::flags::VALID,
    crate::ik::flags::SINGULAR,
    crate::ik::flags::IN_LIMITS,
    crate::ik::flags::APPROXIMATE,
];

/// Fills `out` from `flags` (N·K bytes, K = `k` ≥ 1).
pub fn flag_masks(flags: &[u8], k: usize, out: FlagMasks<'_>) -> Result<()> {
    use crate::ik::flags as f;
    let n = out.count.len();
    let lens = [
        out.valid.len(),
        out.singular.len(),
        out.in_limits.len(),
        out.approximate.len(),
    ];
    if k == 0 || flags.len() != n * k || lens.iter().any(|l| *l != n * k) {
        return Err(Error::ShapeMismatch {
            what: "ik flag masks",
            expected: format!("{} flags and masks for {n} poses of {k} slots", n * k),
            found: format!("{} flags, masks {lens:?}", flags.len()),
        });
    }
    let split = |fl: &[u8],
                 va: &mut [bool],
                 si: &mut [bool],
                 li: &mut [bool],
                 ap: &mut [bool],
                 co: &mut [isize]| {
        for (i, x) in fl.iter().enumerate() {
            let [v, s, l, a] = MASK_BITS;
            va[i] = x & v != 0;
            si[i] = x & s != 0;
            li[i] = x & l != 0;
            ap[i] = x & a != 0;
        }
        for (c, row) in co.iter_mut().zip(fl.chunks_exact(k)) {
            *c = row.iter().map(|x| isize::from(x & f::VALID)).sum();
        }
    };
    let rows = IK_CHUNK * 16;
    let FlagMasks {
        valid,
        singular,
        in_limits,
        approximate,
        count,
    } = out;
    // One chunk runs on the calling thread (no task for the pool).
    match pool::parallel(n > rows) {
        Some(p) => p.install(|| {
            flags
                .par_chunks(k * rows)
                .zip(valid.par_chunks_mut(k * rows))
                .zip(singular.par_chunks_mut(k * rows))
                .zip(in_limits.par_chunks_mut(k * rows))
                .zip(approximate.par_chunks_mut(k * rows))
                .zip(count.par_chunks_mut(rows))
                .for_each(|(((((fl, va), si), li), ap), co)| split(fl, va, si, li, ap, co));
        }),
        None => split(flags, valid, singular, in_limits, approximate, count),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models;

    #[test]
    fn batch_equals_single_across_chunk_boundaries() {
        let robot = Robot::new(models::puma560()).unwrap();
        let n = PARALLEL_MIN + CHUNK + 3;
        let q: Vec<f64> = (0..n * 6)
            .map(|k| ((k * 7919) % 1000) as f64 * 0.00628 - 3.1)
            .collect();
        let mut out = vec![0.0; n * 16];
        fk_batch(&robot, &q, &mut out).unwrap();
        for i in [0, 1, CHUNK - 1, CHUNK, n - 1] {
            let t = fk::forward(&robot, &joints(&q[i * 6..i * 6 + 6])).to_row_major();
            assert_eq!(&out[i * 16..i * 16 + 16], &t[..], "row {i}");
        }
    }

    #[test]
    fn flag_masks_split_the_bits_and_count_valid_slots() {
        use crate::ik::flags as f;
        let k = 3;
        // 2000 poses (several parallel chunks), flags cycling through every bit mix.
        let flags: Vec<u8> = (0..2000 * k).map(|i| (i * 7 % 16) as u8).collect();
        let n = flags.len() / k;
        let (mut va, mut si, mut li, mut ap) = (
            vec![false; n * k],
            vec![false; n * k],
            vec![false; n * k],
            vec![false; n * k],
        );
        let mut co = vec![-1isize; n];
        flag_masks(
            &flags,
            k,
            FlagMasks {
                valid: &mut va,
                singular: &mut si,
                in_limits: &mut li,
                approximate: &mut ap,
                count: &mut co,
            },
        )
        .unwrap();
        for (i, x) in flags.iter().enumerate() {
            assert_eq!(va[i], x & f::VALID != 0);
            assert_eq!(si[i], x & f::SINGULAR != 0);
            assert_eq!(li[i], x & f::IN_LIMITS != 0);
            assert_eq!(ap[i], x & f::APPROXIMATE != 0);
        }
        for p in 0..n {
            let want = (0..k).filter(|s| flags[p * k + s] & 1 == 1).count();
            assert_eq!(co[p], want as isize);
        }
        let mut short = vec![0isize; n - 1];
        let bad = FlagMasks {
            valid: &mut va,
            singular: &mut si,
            in_limits: &mut li,
            approximate: &mut ap,
            count: &mut short,
        };
        assert!(flag_masks(&flags, k, bad).is_err());
    }

    #[test]
    fn reports_first_non_finite_row_and_bad_lengths() {
        let robot = Robot::new(models::seed()).unwrap();
        let n = PARALLEL_MIN * 2;
        let mut q = vec![0.1; n * 6];
        q[6 * 5000 + 2] = f64::NAN;
        q[6 * 7000] = f64::INFINITY;
        let mut out = vec![0.0; n * 16];
        assert_eq!(
            fk_batch(&robot, &q, &mut out),
            Err(Error::NonFinite {
                what: "q",
                index: 5000
            })
        );
        assert!(fk_batch(&robot, &q[..7], &mut out).is_err());
        assert!(fk_batch(&robot, &q[..6], &mut out).is_err());
        let mut empty: [f64; 0] = [];
        assert_eq!(fk_batch(&robot, &[], &mut empty), Ok(()));
    }
}
