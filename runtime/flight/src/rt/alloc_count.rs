//! Counting allocations of the real-time threads: [`CountingAlloc`] wraps the system
//! allocator and counts every allocation made by a thread that called [`watch_this_thread`].
//! `aerovdc`'s binary installs it as the global allocator; `fly` watches its main loop and the
//! arm and mocap threads, counts from arming to the end of the flight, and reports the counts in
//! `summary.json` (`allocations`), so a HIL flight shows whether the loop allocates.
//!
//! A binary that does not install it reports `counting: false`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Which watched thread allocated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Watched {
    Main = 0,
    Arm = 1,
    Mocap = 2,
}

static COUNTS: [AtomicU64; 3] = [AtomicU64::new(0), AtomicU64::new(0), AtomicU64::new(0)];
/// Counting is on (from arming to the end of the flight).
static ON: AtomicBool = AtomicBool::new(false);

thread_local! {
    static WATCHED: Cell<Option<Watched>> = const { Cell::new(None) };
}

/// `System`, counting the allocations of watched threads.
pub struct CountingAlloc;

fn note() {
    // `try_with`: thread-locals may be gone during thread teardown.
    if !ON.load(Ordering::Relaxed) {
        return;
    }
    let _ = WATCHED.try_with(|w| {
        if let Some(k) = w.get() {
            COUNTS[k as usize].fetch_add(1, Ordering::Relaxed);
        }
    });
}

// SAFETY: every method forwards to `System` unchanged; counting touches only atomics and a
// const-initialised thread-local, neither of which allocates.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Switches counting on (at arming) or off (at the end of the flight), for every watched
/// thread at once.
pub fn set_counting(on: bool) {
    ON.store(on, Ordering::Relaxed);
}

/// Counts this thread's allocations under `as_` while counting is on (`None`: never).
pub fn watch_this_thread(as_: Option<Watched>) {
    let _ = WATCHED.try_with(|w| w.set(as_));
}

/// Allocations counted so far for `w`.
pub fn allocations(w: Watched) -> u64 {
    COUNTS[w as usize].load(Ordering::Relaxed)
}

/// Whether [`CountingAlloc`] is the global allocator (probes with one allocation).
pub fn counting() -> bool {
    let was_on = ON.swap(true, Ordering::Relaxed);
    let before = WATCHED.with(|w| w.replace(Some(Watched::Main)));
    let n = allocations(Watched::Main);
    drop(std::hint::black_box(Box::new(1u8)));
    let installed = allocations(Watched::Main) > n;
    if installed {
        COUNTS[Watched::Main as usize].fetch_sub(1, Ordering::Relaxed);
    }
    WATCHED.with(|w| w.set(before));
    ON.store(was_on, Ordering::Relaxed);
    installed
}

/// The counts, for `summary.json`.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, PartialEq, Eq)]
pub struct AllocationCounts {
    /// Whether counting was on (the binary installed [`CountingAlloc`]).
    pub counting: bool,
    /// In the main loop after arming.
    pub main_loop: u64,
    pub arm_thread: u64,
    pub mocap_thread: u64,
}

impl AllocationCounts {
    pub fn now() -> Self {
        AllocationCounts {
            counting: counting(),
            main_loop: allocations(Watched::Main),
            arm_thread: allocations(Watched::Arm),
            mocap_thread: allocations(Watched::Mocap),
        }
    }
}
