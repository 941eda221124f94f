//! The generated kernels never allocate: every kernel of every robot, called through its
//! `kernel_fn` slice wrapper with pre-allocated buffers, `CALLS` times, under a counting global
//! allocator.
//!
//! The counter is per thread (a `thread_local!` `Cell`, const-initialised so that reading it
//! never allocates) and only counts while the measuring thread has switched it on: the test
//! harness's own threads (output capture, other tests) allocate concurrently and are not
//! counted, so this test needs no `--test-threads=1`.

use aerovdc::robots::model as generated_model;
use aerovdc::robots::ROBOTS;
use aerovdc_sim::twins::random_inputs;
use rand::SeedableRng;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::hint::black_box;

const CALLS: usize = 1000;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// `System`, counting allocations and reallocations of the current thread while `COUNTING`.
struct Counting;

impl Counting {
    fn note() {
        // `try_with`: during thread teardown the thread-locals may be gone.
        let _ = COUNTING.try_with(|on| {
            if on.get() {
                let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
            }
        });
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        Self::note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        Self::note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        Self::note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` with counting on; returns its allocation count on this thread.
fn allocations_during(f: impl FnOnce()) -> usize {
    ALLOCATIONS.with(|n| n.set(0));
    COUNTING.with(|on| on.set(true));
    f();
    COUNTING.with(|on| on.set(false));
    ALLOCATIONS.with(|n| n.get())
}

#[test]
fn the_counter_sees_allocations() {
    let n = allocations_during(|| {
        black_box(vec![1.0_f64; 16]);
    });
    assert_eq!(n, 1);
}

#[test]
fn generated_kernels_do_not_allocate() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let (mut total, mut calls) = (0, 0);
    for info in ROBOTS {
        let model = generated_model(info.module).unwrap();
        for &(kernel, _, out_lens) in info.signatures {
            let f = (info.kernel_fn)(kernel).unwrap();
            let inputs = random_inputs(&model, kernel, &mut rng);
            let ins: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
            let mut bufs: Vec<Vec<f64>> = out_lens.iter().map(|&l| vec![0.0; l]).collect();
            let mut outs: Vec<&mut [f64]> = bufs.iter_mut().map(Vec::as_mut_slice).collect();
            let n = allocations_during(|| {
                for _ in 0..CALLS {
                    assert!(f(black_box(&ins), black_box(&mut outs)));
                }
            });
            println!(
                "{}::{kernel}: {n} allocations in {CALLS} calls",
                info.module
            );
            assert_eq!(n, 0, "{}::{kernel} allocated", info.module);
            total += n;
            calls += CALLS;
        }
    }
    println!("{calls} kernel calls, {total} allocations");
}

/// The batched forms (`NAME_x4`, 4 states per call) of every robot, likewise.
#[test]
fn batched_kernels_do_not_allocate() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(12);
    for info in ROBOTS {
        let model = generated_model(info.module).unwrap();
        assert!(
            !info.batched.is_empty(),
            "{} has no batched kernel",
            info.module
        );
        for &kernel in info.batched {
            let f = (info.batch_fn)(kernel).unwrap();
            let (_, _, out_lens) = *info.signatures.iter().find(|s| s.0 == kernel).unwrap();
            let sets: Vec<Vec<Vec<f64>>> = (0..4)
                .map(|_| random_inputs(&model, kernel, &mut rng))
                .collect();
            let lanes: Vec<Vec<[f64; 4]>> = (0..sets[0].len())
                .map(|a| {
                    (0..sets[0][a].len())
                        .map(|i| std::array::from_fn(|l| sets[l][a][i]))
                        .collect()
                })
                .collect();
            let ins: Vec<&[[f64; 4]]> = lanes.iter().map(Vec::as_slice).collect();
            let mut bufs: Vec<Vec<[f64; 4]>> =
                out_lens.iter().map(|&l| vec![[0.0; 4]; l]).collect();
            let mut outs: Vec<&mut [[f64; 4]]> = bufs.iter_mut().map(Vec::as_mut_slice).collect();
            let n = allocations_during(|| {
                for _ in 0..CALLS {
                    assert!(f(black_box(&ins), black_box(&mut outs)));
                }
            });
            println!(
                "{}::{kernel}_x4: {n} allocations in {CALLS} calls",
                info.module
            );
            assert_eq!(n, 0, "{}::{kernel}_x4 allocated", info.module);
        }
    }
}

/// A whole VDC controller step (issue 4: "one controller step is allocation-free") of every
/// scenario and form, after construction, on a hovering state.
#[test]
fn controller_steps_do_not_allocate() {
    use aerovdc_core::control::{Controller, Desired, Measured};
    use aerovdc_core::vdc::config::Scenario;
    for module in ["thesis_sim_octo_arm2", "thesis_octo_arm3"] {
        let info = aerovdc::robots::robot(module).unwrap();
        let model = info.model().unwrap();
        let hover = (model.hover_thrust_per_rotor() / model.rotors[0].k_thrust).sqrt();
        let mut x = Measured {
            euler: [0.05, -0.05, 0.3],
            ..Default::default()
        };
        for (i, r) in model.rotors.iter().enumerate() {
            x.velocity[6 + model.n_arm() + i] = r.direction.sign() * hover;
        }
        for rotors in [false, true] {
            for sc in [Scenario::I, Scenario::II, Scenario::III, Scenario::IV] {
                let mut c =
                    aerovdc::controllers::generated(info, &model, Some(sc), Some(rotors)).unwrap();
                c.reset(&x);
                let d = Desired::default();
                let mut ok = true;
                let n = allocations_during(|| {
                    for k in 0..100 {
                        ok &= black_box(c.step(k as f64 * 1e-3, 1e-3, &x, &d)).is_ok();
                    }
                });
                assert!(ok, "{module} {sc:?} rotors={rotors}: a step failed");
                assert_eq!(n, 0, "{module} {sc:?} rotors={rotors}: {n} allocations");
            }
        }
    }
}
