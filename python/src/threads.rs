//! Where a batch runs: on every core (rayon's global pool, the default), on
//! a pool of a chosen size, or on the calling thread alone
//! (`set_num_threads(1)`, for callers who parallelise themselves: threads
//! then run their batches side by side, the GIL being released).

use std::sync::{Arc, Mutex};

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::errors::Failure;

/// The setting of [`set_num_threads`].
#[derive(Clone)]
enum Threads {
    /// rayon's global pool: one thread per core.
    All,
    /// The calling thread.
    Caller,
    /// A pool of its own size.
    Pool(Arc<rayon::ThreadPool>),
}

static THREADS: Mutex<Threads> = Mutex::new(Threads::All);

fn setting() -> Threads {
    THREADS.lock().unwrap_or_else(|p| p.into_inner()).clone()
}

/// Sets how many threads a batch uses: `None` (the default) one per core,
/// `1` the calling thread only, `n` a pool of `n`.
#[pyfunction]
#[pyo3(signature = (n = None))]
pub(crate) fn set_num_threads(py: Python<'_>, n: Option<usize>) -> PyResult<()> {
    let threads = match n {
        None => Threads::All,
        Some(0) => {
            return Err(PyValueError::new_err(
                "set_num_threads(0): give at least 1 thread, or None for one per core",
            ));
        }
        Some(1) => Threads::Caller,
        Some(n) => Threads::Pool(Arc::new(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| {
                    Failure::Internal(format!("cannot start {n} threads: {e}")).into_pyerr(py)
                })?,
        )),
    };
    *THREADS.lock().unwrap_or_else(|p| p.into_inner()) = threads;
    Ok(())
}

/// The number of threads a batch uses.
#[pyfunction]
pub(crate) fn get_num_threads() -> usize {
    match setting() {
        Threads::All => rayon::current_num_threads(),
        Threads::Caller => 1,
        Threads::Pool(pool) => pool.current_num_threads(),
    }
}

/// States per piece of work: the model is looked up once per piece, and
/// 10,000 states still make 157 pieces to share among the threads.
const STATES_PER_PIECE: usize = 64;

/// `f(first, piece)` for each piece of `out` (up to [`STATES_PER_PIECE`]
/// results of `chunk` values each, the first of them state `first`), on
/// the threads set; the failure of the piece that starts lowest if any
/// fails (so, as `f` stops at its first failing state, the lowest failing
/// state, whatever the threads).
pub(crate) fn for_each_piece(
    out: &mut [f64],
    chunk: usize,
    f: impl Fn(usize, &mut [f64]) -> Result<(), Failure> + Sync,
) -> Result<(), Failure> {
    let size = chunk * STATES_PER_PIECE;
    let failure =
        |(k, piece): (usize, &mut [f64])| f(k * STATES_PER_PIECE, piece).err().map(|e| (k, e));
    let parallel = |out: &mut [f64]| {
        out.par_chunks_mut(size)
            .enumerate()
            .filter_map(failure)
            .min_by_key(|&(k, _)| k)
    };
    let first = match setting() {
        Threads::All => parallel(out),
        Threads::Caller => out.chunks_mut(size).enumerate().find_map(failure),
        Threads::Pool(pool) => pool.install(|| parallel(out)),
    };
    first.map_or(Ok(()), |(_, e)| Err(e))
}
