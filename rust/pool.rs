//! The thread pool of the core's parallel loops, one per process.
//!
//! rayon's global pool does not survive `fork`: a forked child inherits the pool's state but
//! none of its threads, and its first parallel loop waits forever. Python's multiprocessing
//! forks (the study's process pool does), so the core keeps its own pool and builds a new one
//! in a process that did not build it. The inherited pool is leaked, not dropped: dropping it
//! would wait on threads that do not exist in the child.

use rayon::{ThreadPool, ThreadPoolBuilder};
use std::sync::{Arc, Mutex};

static POOL: Mutex<Option<(u32, Arc<ThreadPool>)>> = Mutex::new(None);

/// The pool of this process (RAYON_NUM_THREADS threads, or one per core).
pub fn pool() -> Arc<ThreadPool> {
    let pid = std::process::id();
    let mut slot = POOL.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((owner, pool)) = slot.as_ref() {
        if *owner == pid {
            return pool.clone();
        }
    }
    if let Some(inherited) = slot.take() {
        std::mem::forget(inherited); // from the parent: its threads are not ours
    }
    let pool = Arc::new(
        ThreadPoolBuilder::new()
            .build()
            .or_else(|_| ThreadPoolBuilder::new().num_threads(1).build())
            .expect("a thread pool of one thread"),
    );
    *slot = Some((pid, pool.clone()));
    pool
}

/// Runs `f` in this process's pool, so that its parallel iterators use it.
pub fn install<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    pool().install(f)
}
