//! Independent work items mapped on all cores with rayon when the feature
//! `parallel` is on, and in order on this thread when it is off; the results
//! come out in input order either way.

/// `f(state, k, item)` for every item of `items`, with one `state` from
/// `init` per worker thread (one in all without `parallel`).
#[cfg(feature = "parallel")]
pub(crate) fn map_init<T, S, R>(
    items: &[T],
    init: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, usize, &T) -> R + Sync + Send,
) -> Vec<R>
where
    T: Sync,
    R: Send,
{
    use rayon::prelude::*;
    items
        .par_iter()
        .enumerate()
        .map_init(init, |state, (k, item)| f(state, k, item))
        .collect()
}

/// `f(state, k, item)` for every item of `items`, in order, with one `state`.
#[cfg(not(feature = "parallel"))]
pub(crate) fn map_init<T, S, R>(
    items: &[T],
    init: impl Fn() -> S,
    f: impl Fn(&mut S, usize, &T) -> R,
) -> Vec<R> {
    let mut state = init();
    items
        .iter()
        .enumerate()
        .map(|(k, item)| f(&mut state, k, item))
        .collect()
}

/// The threads that [`map_init`] spreads its items over (one without
/// `parallel`).
#[cfg(feature = "parallel")]
pub(crate) fn threads() -> usize {
    rayon::current_num_threads().max(1)
}

/// The threads that [`map_init`] spreads its items over (one without
/// `parallel`).
#[cfg(not(feature = "parallel"))]
pub(crate) fn threads() -> usize {
    1
}
