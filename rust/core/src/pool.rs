//! The crate's own thread pools: every parallel loop of the core runs in one of them.
//!
//! Why not rayon's global pool: (1) after `fork()` (the default start method of
//! Python's `multiprocessing` on Linux) the child has only the forking thread, but a
//! global pool started by the parent still believes its workers exist, so the first
//! parallel call queues work for threads that are not there and waits forever; (2) when
//! the global pool cannot start (too many threads for the memory or process limits)
//! rayon panics; (3) a caller cannot choose the number of threads per call.
//!
//! Here pools are built lazily, one per requested size, and remembered together with
//! the process id that built them. In a new process (a forked child) the remembered
//! pools are abandoned — leaked, not dropped: their threads do not exist there and
//! their locks may be held — and new ones are built. A pool that cannot start is
//! retried with half the threads, down to two; if even that fails, or one thread is
//! asked for, the work runs on the calling thread. Nothing here panics.
//!
//! The size of a call's pool is chosen by [`with_threads`] (a scope on the calling
//! thread); by default it is `RAYON_NUM_THREADS` when that is a positive integer, else
//! the number of cores (what rayon's global pool would use); at most `max(8, 2 ×
//! cores)` threads start (more only compete for the cores and cost a stack each). Results never depend on
//! it: every kernel splits its work into chunks of a fixed number of rows, whatever
//! the number of threads.

use crate::error::{Error, Result};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, TryLockError};

/// Most threads a call may ask for: far above any core count, far below what makes
/// the halving retries of a pool that cannot start slow (each try spawns up to that
/// many threads before it fails).
pub const MAX_THREADS: usize = 1024;

/// Most threads a pool gets: `max(8, 2 × cores)`. More threads than that only
/// compete for the cores, and each costs address space: its stack (2 MiB) and,
/// with glibc, often a malloc arena of its own (64 MiB reserved). Under an
/// address-space limit, thousands of requested threads make the pool fail to start
/// (retried below) or — worse — start with so little address space left that the
/// next allocation of the process fails (measured: `RAYON_NUM_THREADS=3000` under a
/// 1 GiB limit, 64 threads took the process from 0.15 to 1.0 GB of address space and
/// OpenBLAS then failed to allocate; 8 threads leave room).
fn useful_max() -> usize {
    (2 * cores()).max(8)
}

/// The number of cores (`std::thread::available_parallelism`), read once per
/// process: that call reads the affinity mask and the cgroup files, which took 74 µs
/// per call in a container (measured) — paid by every parallel batch call and by each
/// chunk of a long one while it was read per call. An atomic, not a `OnceLock`: a
/// child forked while another thread was filling a `OnceLock` would wait for it
/// forever; two threads racing here store the same value.
fn cores() -> usize {
    static CORES: AtomicUsize = AtomicUsize::new(0);
    match CORES.load(Ordering::Relaxed) {
        0 => {
            let n = std::thread::available_parallelism().map_or(1, |n| n.get());
            CORES.store(n, Ordering::Relaxed);
            n
        }
        n => n,
    }
}

/// Pools kept at once (the default one and a few explicit sizes); the oldest goes when
/// another size is asked for (it lives on while a call still uses it).
const KEPT: usize = 4;

/// Attempts to take the registry lock before the calling thread gives up and runs the
/// work itself. The lock is held only to look a pool up or insert one (never while a
/// pool is built), so a waiting thread gets it within a few attempts; the bound only
/// matters in a child forked while another thread of the parent held it (that lock is
/// never released there).
const LOCK_ATTEMPTS: usize = 10_000;

thread_local! {
    /// The number of threads asked for by the innermost [`with_threads`] scope on
    /// this thread (`None`: the default).
    static REQUESTED: Cell<Option<usize>> = const { Cell::new(None) };
}

/// The pools of this process, by requested size (`None`: that size could not start,
/// run on the calling thread).
#[derive(Debug)]
struct Registry {
    pid: u32,
    pools: Vec<(usize, Option<Arc<rayon::ThreadPool>>)>,
}

static REGISTRY: Mutex<Option<Registry>> = Mutex::new(None);

/// Runs `f` with every parallel kernel it calls on this thread using `threads` threads
/// (`None`: the default, see the module docs; `Some(1)`: the calling thread only).
///
/// Errors: `threads` is 0 or above [`MAX_THREADS`] (`InvalidArgument` naming
/// `threads`); `f` is not called then.
pub fn with_threads<R>(threads: Option<usize>, f: impl FnOnce() -> R) -> Result<R> {
    if let Some(n) = threads {
        if n == 0 || n > MAX_THREADS {
            return Err(Error::InvalidArgument {
                param: "threads",
                reason: format!(
                    "expected 1 to {MAX_THREADS} threads (or None: all cores), got {n}"
                ),
            });
        }
    }
    /// Restores the outer scope's request, also when `f` unwinds.
    struct Restore(Option<usize>);
    impl Drop for Restore {
        fn drop(&mut self) {
            REQUESTED.with(|r| r.set(self.0));
        }
    }
    let _restore = Restore(REQUESTED.with(|r| r.replace(threads)));
    Ok(f())
}

/// The number of threads a call on this thread would use by default: a positive
/// integer in `RAYON_NUM_THREADS`, else the number of cores (capped at
/// [`MAX_THREADS`]).
pub fn default_threads() -> usize {
    let env = std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|s| s.trim().parse::<usize>().ok())
        .filter(|&n| n > 0);
    env.unwrap_or_else(cores).min(MAX_THREADS)
}

/// The number of threads the kernels called on this thread run on right now: the
/// request of the innermost [`with_threads`] scope (or [`default_threads`]), capped at
/// `max(8, 2 × cores)`, as far as the system could start them (1: the calling
/// thread). Builds the pool if needed.
pub fn current_threads() -> usize {
    match pool() {
        Some(p) => p.current_num_threads(),
        None => 1,
    }
}

/// The registry lock, or `None` after [`LOCK_ATTEMPTS`] failed attempts. A poisoned
/// lock is taken as it is: the registry is consistent between statements.
fn lock() -> Option<MutexGuard<'static, Option<Registry>>> {
    for _ in 0..LOCK_ATTEMPTS {
        match REGISTRY.try_lock() {
            Ok(g) => return Some(g),
            Err(TryLockError::Poisoned(p)) => return Some(p.into_inner()),
            Err(TryLockError::WouldBlock) => std::thread::yield_now(),
        }
    }
    None
}

/// The registry of this process: a fresh one in a new process, where the parent's
/// pools are leaked (their worker threads were not copied by `fork`, and dropping them
/// would signal threads that do not exist).
fn registry_of_this_process(slot: &mut Option<Registry>) -> &mut Registry {
    let pid = std::process::id();
    if slot.as_ref().is_some_and(|r| r.pid != pid) {
        std::mem::forget(slot.take());
    }
    slot.get_or_insert_with(|| Registry {
        pid,
        pools: Vec::new(),
    })
}

/// A pool of `n` ≥ 2 threads, else of fewer (halving down to 2) when the system
/// cannot start that many; `None` when not even two start.
fn build(n: usize) -> Option<rayon::ThreadPool> {
    let mut k = n;
    while k >= 2 {
        let built = rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .thread_name(|i| format!("sixr-{i}"))
            .build();
        if let Ok(p) = built {
            return Some(p);
        }
        k /= 2;
    }
    None
}

/// The pool for this thread's current request; `None`: run on the calling thread
/// (one thread asked for, no pool could start, or the registry lock was lost).
fn pool() -> Option<Arc<rayon::ThreadPool>> {
    let n = REQUESTED
        .with(Cell::get)
        .unwrap_or_else(default_threads)
        .min(useful_max());
    if n <= 1 {
        return None;
    }
    {
        let mut guard = lock()?;
        let reg = registry_of_this_process(&mut guard);
        if let Some((_, p)) = reg.pools.iter().find(|(k, _)| *k == n) {
            return p.clone();
        }
    }
    // Built without the lock (it may take a while); another thread may have built the
    // same size meanwhile: then its pool is used and this one dropped (same process).
    let built = build(n).map(Arc::new);
    let mut guard = lock()?;
    let reg = registry_of_this_process(&mut guard);
    if let Some((_, p)) = reg.pools.iter().find(|(k, _)| *k == n) {
        return p.clone();
    }
    if reg.pools.len() >= KEPT {
        reg.pools.remove(0);
    }
    reg.pools.push((n, built.clone()));
    built
}

/// Where a kernel's parallel loop runs: in this call's pool, or (for a kernel nested in
/// another parallel loop) in the rayon pool it already runs in.
#[derive(Debug)]
pub(crate) struct Parallel(Option<Arc<rayon::ThreadPool>>);

impl Parallel {
    /// Runs `f` (which uses rayon's parallel iterators) there.
    pub(crate) fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.0 {
            Some(p) => p.install(f),
            None => f(),
        }
    }
}

/// Where a kernel runs its loop: `Some` — run it in parallel there; `None` — run it on
/// the calling thread, because `wanted` is false (a small batch), one thread is asked
/// for, or no pool can start. Usage: `match pool::parallel(n >= MIN) { Some(p) =>
/// p.install(|| par_loop), None => serial_loop }`.
pub(crate) fn parallel(wanted: bool) -> Option<Parallel> {
    if !wanted {
        return None;
    }
    if rayon::current_thread_index().is_some() {
        return Some(Parallel(None));
    }
    pool().map(|p| Parallel(Some(p)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_are_scoped_and_checked() {
        assert!(with_threads(Some(0), || ()).is_err());
        assert!(with_threads(Some(MAX_THREADS + 1), || ()).is_err());
        let outer = with_threads(Some(3), || {
            let inner = with_threads(Some(1), current_threads).unwrap();
            (inner, current_threads())
        })
        .unwrap();
        assert_eq!(outer, (1, 3));
        // Restored after an unwinding scope too.
        let caught = std::panic::catch_unwind(|| {
            with_threads(Some(2), || panic!("inside")).unwrap();
        });
        assert!(caught.is_err());
        assert_eq!(REQUESTED.with(Cell::get), None);
    }

    #[test]
    fn loops_run_in_the_requested_pool_or_on_the_calling_thread() {
        let on_worker = |n, wanted| {
            with_threads(Some(n), || {
                parallel(wanted).map(|p| p.install(rayon::current_num_threads))
            })
            .unwrap()
        };
        assert_eq!(on_worker(1, true), None);
        assert_eq!(on_worker(2, true), Some(2));
        assert_eq!(on_worker(5, true), Some(5));
        assert_eq!(on_worker(5, false), None);
        // Nested in a pool: that pool.
        let nested = with_threads(Some(3), || {
            parallel(true).map(|p| p.install(|| on_worker(5, true)))
        });
        assert_eq!(nested.unwrap(), Some(Some(3)));
    }
}
