//! Each thread's built dynamics models. A `Box<dyn Dynamics>` keeps its
//! workspace and is not `Send`, so it cannot live in the (shared) Python
//! object: every thread, the caller's and rayon's workers alike, builds the
//! model it is asked for once and keeps it, with its buffers, among its
//! [`SLOTS`] most recently used.

use std::cell::RefCell;

use armcheck::ArmModel;
use armcheck::dynamics::Dynamics;
use armcheck::registry::ModelBuilder;

use crate::errors::{Failure, guard};
use crate::kernels::Scratch;

/// Models kept per thread; the least recently used is dropped beyond.
const SLOTS: usize = 8;

struct Slot {
    /// The Python model's identity ([`crate::model::Model`]'s `id`).
    id: u64,
    dynamics: Box<dyn Dynamics>,
    scratch: Scratch,
}

thread_local! {
    static CACHE: RefCell<Vec<Slot>> = const { RefCell::new(Vec::new()) };
}

/// `f` with this thread's model `id` (built by `builder` for `arm` on
/// first use) and its buffers. A panic in `f` becomes
/// [`Failure::Internal`] and empties the thread's cache, since the model
/// it left may be half-updated.
pub(crate) fn with_model<R>(
    id: u64,
    arm: &ArmModel,
    builder: &ModelBuilder,
    f: impl FnOnce(&mut dyn Dynamics, &mut Scratch) -> Result<R, Failure>,
) -> Result<R, Failure> {
    let result = guard(|| {
        CACHE.with(|cache| {
            let mut cache = cache.borrow_mut();
            match cache.iter().position(|s| s.id == id) {
                Some(k) => cache[..=k].rotate_right(1),
                None => {
                    let slot = Slot {
                        id,
                        dynamics: builder.build(arm)?,
                        scratch: Scratch::new(arm),
                    };
                    cache.truncate(SLOTS - 1);
                    cache.insert(0, slot);
                }
            }
            let slot = &mut cache[0];
            f(slot.dynamics.as_mut(), &mut slot.scratch)
        })
    });
    if let Err(Failure::Internal(_)) = result {
        CACHE.with(|cache| cache.borrow_mut().clear());
    }
    result
}
