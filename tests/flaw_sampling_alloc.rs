//! The update of a sampled point allocates nothing: a counting global allocator (per
//! thread) sees no allocation over a damaging path to failure, after one warm-up increment
//! (which may size the per-thread scratch buffer of a material with many bins).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use tonge_ramesh::tensor::diag;
use tonge_ramesh::{Material, Params};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: forwarded contract.
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: forwarded contract.
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn sampled_update_allocates_nothing() {
    for nb in [20.0, 50.0] {
        let mut p = Params::preset("basalt").unwrap();
        p.set("flaw_sampling", 1.0).unwrap();
        p.set("num_bins", nb).unwrap();
        let m = Material::new(p).unwrap();
        let mut s = vec![0.0; m.state_len()];
        m.init_state_sampled(&mut s, 1e-9, 4).unwrap();
        let f = |e: f64| diag((-e).exp(), (0.3 * e).exp(), (0.3 * e).exp());
        let mut sig = [0.0; 6];
        m.update(1e-6, &f(0.0), &f(1e-4), &mut sig, &mut s).unwrap();
        let before = allocations();
        let mut e = 1e-4;
        let i_fail = m.layout().failed.unwrap();
        while s[i_fail] == 0.0 && e < 0.1 {
            m.update(1e-6, &f(e), &f(e + 1e-4), &mut sig, &mut s)
                .unwrap();
            e += 1e-4;
        }
        assert_eq!(allocations(), before, "{nb} bins");
        assert!(s[m.layout().damage.unwrap()] > 0.0);
    }
}
