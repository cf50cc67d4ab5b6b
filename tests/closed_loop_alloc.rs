//! The closed loop's per-step work does not touch the heap: a run of 3000 steps allocates as
//! often as a run of 300 (setup only), counted with a global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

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
fn closed_loop_steps_allocate_nothing() {
    for file in ["paper-trajectory.toml", "improved-trajectory.toml"] {
        let mut s = hauv::scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(file)).unwrap();
        let p = hauv::sim::setup::plant(&s, None).unwrap();
        let prop = s.propulsion.clone().unwrap();
        let count = |steps: f64, s: &mut hauv::scenario::Scenario| {
            s.duration = steps * s.dt;
            let lp = hauv::sim::setup::closed_loop(s, &p, &prop).unwrap();
            let before = allocs();
            let r = lp.run(false).unwrap();
            let n = allocs() - before;
            drop(r);
            n
        };
        let short = count(300.0, &mut s);
        let long = count(3000.0, &mut s);
        assert_eq!(short, long, "{file}: allocations grow with the number of steps ({short} vs {long})");
    }
}
