//! The RK4 step of the dynamics must not touch the heap (counted with a global allocator).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use hauv::math::{Vector3, Vector6, Vector12};
use hauv::sim::step::{DivergenceBounds, step_body};

struct Counting;
thread_local! {
    // per thread: the test harness's other threads allocate too
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn allocs() -> usize {
    ALLOCS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn rk4_step_allocates_nothing() {
    let s = hauv::scenario::builtin_default().unwrap();
    let model = s.body.model().clone();
    let tau = Vector6::new(100.0, 0.0, -98.0, 0.0, 0.0, 10.0);
    let current = Vector3::new(0.1, 0.05, 0.0);
    let bounds = DivergenceBounds::default();
    let mut x = Vector12::zeros();
    let before = allocs();
    for k in 0..1000 {
        x = step_body(&model, &x, &tau, &current, k as f64 * 0.01, 0.01, &bounds).unwrap();
    }
    let after = allocs();
    assert_eq!(after - before, 0, "heap allocations in 1000 RK4 steps");
    assert!(x[0] > 0.0);
}
