//! The latest-value exchange between threads (thesis §10.3): the motion-capture (§10.3.1) and
//! arm (§10.3.2) threads each publish their newest sample, and the main thread "reads the
//! latest available" one, with its age, without blocking.
//!
//! A single-writer, multi-reader seqlock for a `Copy` type. The writer makes the stamp odd,
//! copies the value and its timestamp in, and makes the stamp even again; a reader copies the
//! value out between two loads of the stamp and keeps the copy only when the stamp was even and
//! unchanged, retrying otherwise. Neither side ever waits on the other: the writer never
//! blocks, and a reader that keeps colliding with writes (after a bounded number of tries)
//! returns the last sample it read successfully, whose timestamp says how old it is.
//!
//! This is the seqlock of crossbeam's `AtomicCell`: the copy-out may overlap a write, and is
//! then thrown away. It is read into a `MaybeUninit` and only turned into a `T` once the stamp
//! check has shown that no write overlapped it, so a torn copy is never seen as a `T`.
//!
//! Single writer is enforced by the types: [`LatestWriter`] is not `Clone` and publishes
//! through `&mut self`; [`LatestReader`] is `Clone`, one per reading thread.

use super::clock::now_ns;
use std::cell::UnsafeCell;
use std::mem::MaybeUninit;
use std::ptr;
use std::sync::atomic::{fence, AtomicU64, Ordering};
use std::sync::Arc;

/// Attempts of one read before falling back to the last good sample.
const READ_ATTEMPTS: usize = 64;

/// One published value with its time stamp and publication number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<T> {
    pub value: T,
    /// When it was published (ns, CLOCK_MONOTONIC, as [`super::clock::now_ns`]).
    pub timestamp_ns: u64,
    /// 1 for the first publication, then +1 each time.
    pub sequence: u64,
}

impl<T> Sample<T> {
    /// How old the sample is at `now_ns` (0 if the clock reads earlier).
    pub fn age_ns(&self, now_ns: u64) -> u64 {
        now_ns.saturating_sub(self.timestamp_ns)
    }
}

struct Slot<T> {
    /// Twice the number of completed publications; odd while a publication is in progress.
    stamp: AtomicU64,
    data: UnsafeCell<MaybeUninit<(T, u64)>>,
}

// SAFETY: the only shared mutable state is `data`, written by the single writer and read by
// readers that validate each copy against `stamp` (module doc); T: Copy has no drop glue and
// T: Send lets values cross threads.
unsafe impl<T: Copy + Send> Sync for Slot<T> {}

/// The publishing end (one per slot).
pub struct LatestWriter<T: Copy> {
    slot: Arc<Slot<T>>,
}

/// A reading end; clone one per reading thread.
#[derive(Clone)]
pub struct LatestReader<T: Copy> {
    slot: Arc<Slot<T>>,
    last_good: Option<Sample<T>>,
}

/// A new, empty exchange: its writer and a first reader.
pub fn latest<T: Copy + Send>() -> (LatestWriter<T>, LatestReader<T>) {
    let slot = Arc::new(Slot {
        stamp: AtomicU64::new(0),
        data: UnsafeCell::new(MaybeUninit::uninit()),
    });
    (
        LatestWriter { slot: slot.clone() },
        LatestReader {
            slot,
            last_good: None,
        },
    )
}

impl<T: Copy + Send> LatestWriter<T> {
    /// Publishes `value` stamped with the monotonic clock now; returns its sequence number.
    pub fn publish(&mut self, value: T) -> u64 {
        self.publish_at(value, now_ns())
    }

    /// Publishes `value` with an explicit time stamp (ns); returns its sequence number.
    pub fn publish_at(&mut self, value: T, timestamp_ns: u64) -> u64 {
        let slot = &*self.slot;
        // The writer is the only one to change the stamp, so it is even here.
        let before = slot.stamp.load(Ordering::Relaxed);
        // Odd: readers discard what they copy from now on. The acquire swap keeps the data
        // write below from moving before it, the release fence orders it for readers.
        slot.stamp.swap(before + 1, Ordering::Acquire);
        fence(Ordering::Release);
        // SAFETY: `data` is valid for writes; this is the only writer (&mut self, not Clone),
        // and readers overlapping this write see an odd or changed stamp and discard their
        // copy. Volatile so the write is not merged with or moved across the stamp updates.
        unsafe {
            ptr::write_volatile(slot.data.get(), MaybeUninit::new((value, timestamp_ns)));
        }
        slot.stamp.store(before + 2, Ordering::Release);
        (before + 2) / 2
    }

    /// A new reader of this exchange.
    pub fn reader(&self) -> LatestReader<T> {
        LatestReader {
            slot: self.slot.clone(),
            last_good: None,
        }
    }
}

impl<T: Copy + Send> LatestReader<T> {
    /// The newest sample, `None` before the first publication. Never blocks: after
    /// 64 collisions with the writer it returns the last sample it read.
    pub fn read(&mut self) -> Option<Sample<T>> {
        let slot = &*self.slot;
        for _ in 0..READ_ATTEMPTS {
            let stamp = slot.stamp.load(Ordering::Acquire);
            if stamp == 0 {
                return None;
            }
            if stamp & 1 == 1 {
                std::hint::spin_loop();
                continue;
            }
            // SAFETY: `data` is valid for reads of a MaybeUninit, which may hold any bytes, so
            // even a copy torn by a concurrent write is a valid MaybeUninit. It is only used
            // after the stamp check below.
            let copy = unsafe { ptr::read_volatile(slot.data.get()) };
            fence(Ordering::Acquire);
            if slot.stamp.load(Ordering::Relaxed) == stamp {
                // SAFETY: the stamp was even, non-zero (a publication completed, so `data` is
                // initialised) and unchanged across the copy: no write overlapped it.
                let (value, timestamp_ns) = unsafe { copy.assume_init() };
                let sample = Sample {
                    value,
                    timestamp_ns,
                    sequence: stamp / 2,
                };
                self.last_good = Some(sample);
                return Some(sample);
            }
        }
        self.last_good
    }

    /// Number of completed publications so far (cheap: one atomic load).
    pub fn published(&self) -> u64 {
        self.slot.stamp.load(Ordering::Acquire) / 2
    }
}
