//! How many threads a call may use: [`set`] gives the calling OS thread a rayon
//! pool of n threads, which [`install`] then runs work in. With none set, rayon's
//! global pool (one thread per core). Each thread builds its own pools, once per
//! size, and keeps them while it lives (building one costs a thread spawn per
//! worker): two threads that each ask for one worker then run side by side
//! instead of queueing for a shared one. Results do not depend on the thread
//! count (docs/memories.md). The Python bindings' `psdm.threads(n)` is this.

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::Arc;

use rayon::{ThreadPool, ThreadPoolBuilder};

use crate::error::{CoreError, Result};

thread_local! {
    static CURRENT: RefCell<Option<(usize, Arc<ThreadPool>)>> = const { RefCell::new(None) };
    /// This thread's pools, by size.
    static POOLS: RefCell<HashMap<usize, Arc<ThreadPool>>> = RefCell::new(HashMap::new());
}

/// The most threads a pool may have: four per core (more only thrash; 10,000
/// froze a 2-core machine).
pub fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Sets the calling thread's pool to `n` threads (None: rayon's global pool);
/// returns the previous setting.
pub fn set(n: Option<usize>) -> Result<Option<usize>> {
    let pool = match n {
        None => None,
        Some(n) => {
            let most = max_threads();
            let refuse = |why: String| CoreError::parameter("threads", n, &why);
            if !(1..=most).contains(&n) {
                return Err(refuse(format!("an integer from 1 to {most} (4 per core on this machine)")));
            }
            let cached = POOLS.with(|c| c.borrow().get(&n).cloned());
            let pool = match cached {
                Some(p) => p,
                None => {
                    let p = ThreadPoolBuilder::new().num_threads(n).build();
                    let p = Arc::new(p.map_err(|e| refuse(format!("threads that can start ({e})")))?);
                    POOLS.with(|c| c.borrow_mut().insert(n, p.clone()));
                    p
                }
            };
            Some((n, pool))
        }
    };
    Ok(CURRENT.with(|c| c.replace(pool)).map(|(n, _)| n))
}

/// The calling thread's setting (None: rayon's global pool).
pub fn get() -> Option<usize> {
    CURRENT.with(|c| c.borrow().as_ref().map(|(n, _)| *n))
}

/// The calling thread's pool, if [`set`] set one: hand it to [`install`] on the
/// thread that runs the work.
pub fn current() -> Option<Arc<ThreadPool>> {
    CURRENT.with(|c| c.borrow().as_ref().map(|(_, p)| p.clone()))
}

/// Runs `f` inside `pool` if there is one, else on the calling thread.
pub fn install<T: Send>(pool: Option<Arc<ThreadPool>>, f: impl FnOnce() -> T + Send) -> T {
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pool_runs_its_own_thread_count_and_the_setting_is_per_thread() {
        assert_eq!(set(Some(3)).unwrap(), None);
        assert_eq!(install(current(), rayon::current_num_threads), 3);
        assert_eq!(std::thread::spawn(get).join().unwrap(), None);
        assert_eq!(set(None).unwrap(), Some(3));
        assert!(set(Some(max_threads() + 1)).is_err() && set(Some(0)).is_err());
    }
}
