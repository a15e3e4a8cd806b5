//! Progress and cancellation, the ground every long call stands on: the public
//! [`Observer`] a caller passes to a search, a batch of measures or an emulator run, and the
//! [`Progress`] accounting one pass shares between its threads.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Receives progress from a running search and may stop it.
pub trait Observer: Sync {
    /// Called after each chunk with the candidates finished so far out of `total`. A
    /// two-pass search reports both passes within one total of its candidate count (each
    /// candidate counts half when pass 1 finishes it and half when pass 2 does), so `done`
    /// reaches `total` once, at the end. Return `false` to stop the search, which then fails
    /// with [`crate::GraspError::Interrupted`].
    fn progress(&self, done: u64, total: u64) -> bool;
}

/// An observer that never stops anything.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;

impl Observer for Silent {
    fn progress(&self, _done: u64, _total: u64) -> bool {
        true
    }
}

/// Shared progress accounting of one search: `passes` passes over `total` candidates,
/// reported to the observer in candidates (finished units divided by `passes`).
pub(crate) struct Progress<'a> {
    observer: &'a dyn Observer,
    done: AtomicU64,
    total: u64,
    passes: u64,
    stop: AtomicBool,
}

impl<'a> Progress<'a> {
    /// One pass over `total` candidates (or grasps).
    pub(crate) fn new(observer: &'a dyn Observer, total: u64) -> Self {
        Self::passes(observer, total, 1)
    }

    /// `passes` passes over `total` candidates, reported within one total of `total`.
    pub(crate) fn passes(observer: &'a dyn Observer, total: u64, passes: u64) -> Self {
        Progress {
            observer,
            done: AtomicU64::new(0),
            total,
            passes,
            stop: AtomicBool::new(false),
        }
    }

    pub(crate) fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    pub(crate) fn finish(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        if !self.observer.progress(done / self.passes, self.total) {
            self.stop.store(true, Ordering::Relaxed);
        }
    }
}
