//! Allocation counts of the "plan once" calls: `Stack::sample` allocates only the storage of the
//! stack it returns, and `Material::index_at` nothing, on success (issue 12, item 6).
//!
//! A counting global allocator counts the allocations (alloc, alloc_zeroed, realloc) made by the
//! current thread while a closure runs; the count of a call is compared with the count of cloning
//! its result, which allocates exactly what the value holds.

#![allow(unsafe_code)] // a GlobalAlloc impl is unsafe by definition; it only forwards to System

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use multifilm::{Layer, Material, Roughness, Stack, library, paper};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: thread-locals may be gone while a thread shuts down.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counters are
// const-initialized thread-locals without destructors, so touching them does not allocate.
unsafe impl GlobalAlloc for Counting {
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

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The value of `f` and the number of allocations this thread made while it ran.
fn counted<T>(f: impl FnOnce() -> T) -> (T, usize) {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|on| on.set(true));
    let value = f();
    COUNTING.with(|on| on.set(false));
    (value, COUNT.with(Cell::get))
}

fn constant(n: f64, k: f64) -> Material {
    Material::constant(n, k).unwrap()
}

/// A quarter-wave stack of `pairs` high/low pairs on glass.
fn quarter_wave(pairs: usize) -> Stack {
    let mut layers = Vec::new();
    for _ in 0..pairs {
        layers.push(Layer::new(constant(2.3, 0.0), 550.0 / (4.0 * 2.3)));
        layers.push(Layer::new(constant(1.38, 0.0), 550.0 / (4.0 * 1.38)));
    }
    Stack::with_ambient_index(1.0, layers, constant(1.52, 0.0)).unwrap()
}

#[test]
fn sample_allocates_only_the_returned_stack() {
    let rough = paper::teapot()
        .unwrap()
        .with_roughness(Roughness::new(50.0, 300.0).unwrap())
        .unwrap();
    let formula = Stack::new(
        library::from_name("air").unwrap(),
        vec![Layer::new(library::from_name("SiO2").unwrap(), 120.0)],
        library::from_name("BK7").unwrap(),
    )
    .unwrap();
    let stacks = [
        ("Teapot (library tables)", paper::teapot().unwrap()),
        (
            "Teapot (constant indices)",
            paper::teapot_constant().unwrap(),
        ),
        ("rough Teapot", rough),
        ("formulas (SiO2 on BK7)", formula),
        ("bare substrate", quarter_wave(0)),
        ("15 layers", {
            let mut s = quarter_wave(7).layers().to_vec();
            s.push(Layer::new(constant(2.3, 0.0), 60.0));
            Stack::with_ambient_index(1.0, s, constant(1.52, 0.0)).unwrap()
        }),
    ];
    for (name, stack) in &stacks {
        // Warm up: the library parses its tables once, on first use.
        stack.sample(550.0).unwrap();
        let (sampled, during_sample) = counted(|| stack.sample(550.0).unwrap());
        let (copy, during_clone) = counted(|| sampled.clone());
        assert_eq!(copy, sampled);
        eprintln!("{name}: {during_sample} allocation(s) in sample, {during_clone} in clone");
        assert_eq!(
            during_sample, during_clone,
            "{name}: sample makes {during_sample} allocations, its result holds {during_clone}"
        );
        assert_eq!(
            during_clone, 1,
            "{name}: the sampled stack holds one vector"
        );
    }
}

/// Long stacks too: the media go straight into the returned stack, whatever the layer count.
#[test]
fn long_stacks_allocate_only_the_returned_stack() {
    for pairs in [8, 40, 500] {
        let stack = quarter_wave(pairs);
        let (sampled, during_sample) = counted(|| stack.sample(550.0).unwrap());
        let (_, during_clone) = counted(|| sampled.clone());
        assert_eq!(during_sample, during_clone, "{} layers", 2 * pairs);
        assert_eq!(during_sample, 1, "{} layers", 2 * pairs);
    }
}

#[test]
fn index_at_allocates_nothing_on_success() {
    for name in ["Ag", "Si", "BK7", "SiO2", "air"] {
        let m = library::from_name(name).unwrap();
        m.index_at(550.0).unwrap();
        let (_, n) = counted(|| m.index_at(550.0).unwrap());
        assert_eq!(n, 0, "{name}");
    }
    // The error path names the material (and so allocates); it still reports the range.
    let ag = library::from_name("Ag").unwrap();
    let (e, n) = counted(|| ag.index_at(100.0).unwrap_err());
    assert!(n > 0 && e.to_string().contains("Ag_McPeak2015"), "{e}");
}
