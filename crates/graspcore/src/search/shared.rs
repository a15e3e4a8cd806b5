//! What the threads of a pass share: an `f64` only ever lowered or raised ([`SharedF64`],
//! pass 2's threshold) and pass 1's running bounds ([`SharedBounds`]).

use crate::model::composite::Bounds;
use crate::model::indices::N_INDICES;
use std::sync::atomic::{AtomicU64, Ordering};

/// An `f64` shared between threads, only ever lowered (`min`) or raised (`max`).
pub(crate) struct SharedF64(AtomicU64);

impl SharedF64 {
    pub(crate) fn new(v: f64) -> Self {
        SharedF64(AtomicU64::new(v.to_bits()))
    }

    pub(crate) fn get(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }

    pub(crate) fn update(&self, v: f64, keep: impl Fn(f64, f64) -> bool) {
        let mut cur = self.0.load(Ordering::Relaxed);
        while keep(v, f64::from_bits(cur)) {
            match self.0.compare_exchange_weak(
                cur,
                v.to_bits(),
                Ordering::Relaxed,
                Ordering::Relaxed,
            ) {
                Ok(_) => return,
                Err(now) => cur = now,
            }
        }
    }
}

/// Pass-1 bounds shared by the threads: the exact extremes found so far.
pub(crate) struct SharedBounds {
    pub(crate) min: Vec<SharedF64>,
    pub(crate) max: Vec<SharedF64>,
}

impl SharedBounds {
    pub(crate) fn new() -> Self {
        SharedBounds {
            min: (0..N_INDICES)
                .map(|_| SharedF64::new(f64::INFINITY))
                .collect(),
            max: (0..N_INDICES)
                .map(|_| SharedF64::new(f64::NEG_INFINITY))
                .collect(),
        }
    }

    pub(crate) fn load(&self) -> Bounds {
        let mut b = Bounds::default();
        for k in 0..N_INDICES {
            b.min[k] = self.min[k].get();
            b.max[k] = self.max[k].get();
        }
        b
    }

    pub(crate) fn publish(&self, b: &Bounds) {
        for k in 0..N_INDICES {
            self.min[k].update(b.min[k], |v, cur| v < cur);
            self.max[k].update(b.max[k], |v, cur| v > cur);
        }
    }
}
