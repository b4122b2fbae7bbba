//! Leak check of the FMI layer and the Bekker/Janosi model: 1,000 full
//! instance lifecycles through the C interface under a counting global
//! allocator. A test binary has one allocator, so this file holds one test:
//! the counter is global, and any other test running beside it would move it.

mod fmi_c;

use fmi_c::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::os::raw::{c_char, c_void};
use std::sync::atomic::{AtomicIsize, Ordering::Relaxed};
use std::time::Instant;

struct Counting;

/// Bytes and blocks allocated and not yet freed by the counted thread (the
/// test's own, which makes every FMI call). Other threads of the test
/// process (the harness's) allocate while the test runs, at moments that
/// depend on scheduling: a process-wide count saw 4 extra blocks of 900
/// bytes in the 50-cycle window in about half the runs on a loaded machine,
/// and none in 8 of 8 runs once only this thread was counted.
static LIVE_BYTES: AtomicIsize = AtomicIsize::new(0);
static LIVE_BLOCKS: AtomicIsize = AtomicIsize::new(0);

thread_local! {
    static COUNTED: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether the calling thread's allocations are counted (false while its
/// thread-locals are being torn down).
fn counted() -> bool {
    COUNTED.try_with(|c| c.get()).unwrap_or(false)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = System.alloc(l);
        if !p.is_null() && counted() {
            LIVE_BYTES.fetch_add(l.size() as isize, Relaxed);
            LIVE_BLOCKS.fetch_add(1, Relaxed);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        let p = System.alloc_zeroed(l);
        if !p.is_null() && counted() {
            LIVE_BYTES.fetch_add(l.size() as isize, Relaxed);
            LIVE_BLOCKS.fetch_add(1, Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l);
        if counted() {
            LIVE_BYTES.fetch_sub(l.size() as isize, Relaxed);
            LIVE_BLOCKS.fetch_sub(1, Relaxed);
        }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let q = System.realloc(p, l, new);
        if !q.is_null() && counted() {
            LIVE_BYTES.fetch_add(new as isize - l.size() as isize, Relaxed);
        }
        q
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn live() -> (isize, isize) {
    (LIVE_BYTES.load(Relaxed), LIVE_BLOCKS.load(Relaxed))
}

/// One lifecycle: instantiate, setup, initialise, three steps, get the state,
/// serialise it, deserialise it into a second state, restore that, free
/// both, terminate, free the instance. With `leak_blob` the serialised blob
/// is forgotten instead of freed (the test's own leak, to show the counter
/// sees one). Returns the blob's length.
fn cycle(k: usize, leak_blob: bool) -> usize {
    let f = Fmu::with_logger("leaks", false, null_logger);
    f.setup(0.0);
    f.enter_init();
    f.set_string(&[vr("material")], &[if k.is_multiple_of(2) { "1311" } else { "1111" }]);
    f.set_real(&[vr("v_travel"), vr("omega"), vr("output.filter_window")], &[0.08, 0.365, 0.02]);
    f.exit_init();
    for s in 0..3 {
        f.set_real(&[vr("slip_angle")], &[0.02 * s as f64]);
        f.do_step(s as f64 * 0.01, 0.01);
    }
    let mut state: *mut c_void = std::ptr::null_mut();
    let mut copy: *mut c_void = std::ptr::null_mut();
    let mut size = 0usize;
    let n = unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut state), OK);
        assert_eq!(fmi2SerializedFMUstateSize(f.c, state, &mut size), OK);
        let mut blob = vec![0u8; size];
        assert_eq!(fmi2SerializeFMUstate(f.c, state, blob.as_mut_ptr() as *mut c_char, size), OK);
        assert_eq!(fmi2DeSerializeFMUstate(f.c, blob.as_ptr() as *const c_char, size, &mut copy), OK);
        assert_eq!(fmi2SetFMUstate(f.c, copy), OK);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut state), OK);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut copy), OK);
        let n = blob.len();
        if leak_blob {
            std::mem::forget(blob);
        }
        n
    };
    f.do_step(0.03, 0.01);
    f.terminate();
    drop(f);
    n
}

/// Live bytes and blocks after 1,000 cycles equal those after one warm-up
/// cycle, exactly (the warm-up takes the process's one-time allocations).
/// That the counter can see a leak is shown first, in the same run: 50 cycles
/// that forget their serialised blob must leave exactly 50 blobs' bytes and
/// blocks behind. Checked by hand (2026-12-16) that it fails with the FMU at
/// fault too: with `fmi2FreeFMUstate` forgetting each snapshot it frees
/// (`std::mem::forget` instead of `drop` of the `Box` in
/// src/fmi2/instance.rs) the 50 cycles left 4,300 bytes in 10 blocks per
/// cycle beyond the forgotten blobs (two states of five blocks each); the
/// same again with the `Box<Snapshot>` `free_fmu_state` drops in
/// src/fmi2/step.rs forgotten, after the FMI layer's split.
#[test]
fn thousand_instantiate_step_serialize_free_cycles_leak_nothing() {
    COUNTED.with(|c| c.set(true));
    cycle(0, false);

    let before = live();
    let mut leaked = 0;
    for k in 0..50 {
        leaked += cycle(k, true);
    }
    let after = live();
    assert_eq!(
        (after.0 - before.0, after.1 - before.1),
        (leaked as isize, 50),
        "the counter must see exactly the 50 blobs the test forgot"
    );

    let t0 = Instant::now();
    let before = live();
    for k in 0..1000 {
        cycle(k, false);
    }
    let after = live();
    let secs = t0.elapsed().as_secs_f64();
    assert_eq!((after.0 - before.0, after.1 - before.1), (0, 0), "live bytes and blocks changed over 1,000 cycles");
    eprintln!("1,000 cycles in {secs:.2} s, {} bytes in {} blocks live before and after", before.0, before.1);
}
