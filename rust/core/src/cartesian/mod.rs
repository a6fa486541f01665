//! Cartesian paths: the global branch choice along a sampled tool path, and
//! time-optimal re-timing of the followed joint path.
//!
//! The kernels take and return plain arrays and know nothing of the robot but its FK
//! (in the midpoint check): the caller (the `sixr.cartesian` Python package) samples
//! the path (with [`mod@path`]), solves the IK of every sample in one batch call and
//! passes the solutions `q (M, K, 6)` (NaN-padded) with their validity here.
//!
//! * [`mod@path`]: the poses of a tool path (lines, slerp, blends) at many `s`.
//! * [`mod@midpoint`]: how far the tool leaves the path between two samples (FK of
//!   the joint-space midpoints against the path).
//! * [`mod@follow`]: a layered graph (layers = samples, nodes = IK slots × 2π-equivalents
//!   inside the joint limits) searched by dynamic programming for the sequence with
//!   the fewest discontinuities and, among those, the least weighted joint distance.
//! * [`mod@rates`]: the joint rates `dq/ds` of the chosen sequence (numpy's
//!   `np.gradient` per continuous piece, bit for bit) and their trigger ratios.
//! * [`mod@topp`]: time-optimal path parametrisation by reachability analysis (TOPP-RA)
//!   under box joint velocity and acceleration limits, and the exact piecewise
//!   polynomial `q(t)` of the result.

pub mod follow;
pub mod midpoint;
pub mod path;
pub mod rates;
pub mod topp;

pub use follow::{follow, FollowParams, Followed, Gap, Layers};
pub use midpoint::midpoint_deviation;
pub use path::{pose_deviation, sample_path, PathGeometry};
pub use rates::{joint_rates, rate_ratio, RateTrigger};
pub use topp::{
    grid_knots, retime, retime_grouped, retime_samples, GroupedParams, RetimeParams, Retimed,
    SampleGrid, SampledPath,
};
