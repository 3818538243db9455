//! How many threads a call may use: `psdm.threads(n)` (a context manager in
//! Python) sets a rayon pool of n threads for the calling Python thread, and every
//! binding runs its Rust work inside it with the GIL released ([`detach`]). With
//! none set, rayon's global pool (one thread per core). Pools are built once per
//! size and kept: building one costs a thread spawn per worker. Results do not
//! depend on the thread count (docs/memories.md).

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use pyo3::prelude::*;
use rayon::{ThreadPool, ThreadPoolBuilder};

use crate::errors::{ParameterError, Result};

thread_local! {
    static CURRENT: RefCell<Option<(usize, Arc<ThreadPool>)>> = const { RefCell::new(None) };
}

fn pools() -> &'static Mutex<HashMap<usize, Arc<ThreadPool>>> {
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<ThreadPool>>>> = OnceLock::new();
    POOLS.get_or_init(|| Mutex::new(HashMap::new()))
}

/// The most threads a pool may have: four per core (more only thrash; 10,000
/// froze a 2-core machine).
#[pyfunction]
pub fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Sets the pool of the calling Python thread to `n` threads (None: rayon's global
/// pool); returns the previous setting. `psdm.threads` wraps it.
#[pyfunction]
#[pyo3(signature = (n))]
pub fn set_threads(n: Option<usize>) -> Result<Option<usize>> {
    let pool = match n {
        None => None,
        Some(n) => {
            let most = max_threads();
            if !(1..=most).contains(&n) {
                return Err(ParameterError::new_err(format!(
                    "threads = {n}: expected an integer from 1 to {most} (4 per core on this machine)"
                ))
                .into());
            }
            let mut cache = pools().lock().unwrap_or_else(|e| e.into_inner());
            let pool = match cache.get(&n) {
                Some(p) => p.clone(),
                None => {
                    let p = ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| {
                        ParameterError::new_err(format!("threads = {n}: could not start the threads ({e})"))
                    })?;
                    let p = Arc::new(p);
                    cache.insert(n, p.clone());
                    p
                }
            };
            Some((n, pool))
        }
    };
    Ok(CURRENT.with(|c| c.replace(pool)).map(|(n, _)| n))
}

/// The calling Python thread's setting (None: rayon's global pool).
#[pyfunction]
pub fn get_threads() -> Option<usize> {
    CURRENT.with(|c| c.borrow().as_ref().map(|(n, _)| *n))
}

/// How many threads a call from here runs on: the pool's size if one is set, else
/// the global pool's.
#[pyfunction]
pub fn threads_in_use(py: Python<'_>) -> usize {
    detach(py, rayon::current_num_threads)
}

/// Runs `f` with the GIL released, inside the calling thread's pool if one is set.
pub fn detach<T, F>(py: Python<'_>, f: F) -> T
where
    F: FnOnce() -> T + Send,
    T: Send,
{
    let pool = CURRENT.with(|c| c.borrow().as_ref().map(|(_, p)| p.clone()));
    py.detach(|| match pool {
        Some(p) => p.install(f),
        None => f(),
    })
}
