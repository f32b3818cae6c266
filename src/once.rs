//! A value computed on first use and then shared for the life of the program, without `std`.
//!
//! `std::sync::OnceLock` is not in `core`; this stands in for it in both builds (so the test
//! suite exercises the no_std path). Threads that race on the first use may each compute the
//! value; the first to publish it wins and the others drop theirs. Every initializer in the
//! crate is a pure parse of embedded data or a CPU query, so a duplicate computation changes
//! nothing but the time. No thread ever waits for another, and a panicking initializer leaves the
//! cell empty.

use alloc::boxed::Box;
use core::marker::PhantomData;
use core::ptr;
use core::sync::atomic::{AtomicPtr, Ordering};

/// A cell written at most once (see the module docs), readable from any thread.
pub(crate) struct Once<T> {
    /// Null until a value is published; then a pointer from `Box::into_raw` that is never freed.
    value: AtomicPtr<T>,
    /// Owns a `Box<T>`: `Send` only if `T` is, and `T` is dropped with the cell.
    owns: PhantomData<Box<T>>,
}

impl<T> Once<T> {
    /// An empty cell.
    pub(crate) const fn new() -> Self {
        Once {
            value: AtomicPtr::new(ptr::null_mut()),
            owns: PhantomData,
        }
    }

    /// The value, computing it with `init` if no thread has published one yet.
    pub(crate) fn get_or_init(&self, init: impl FnOnce() -> T) -> &T {
        let seen = self.value.load(Ordering::Acquire);
        let published = if seen.is_null() {
            let ours = Box::into_raw(Box::new(init()));
            match self.value.compare_exchange(
                ptr::null_mut(),
                ours,
                Ordering::AcqRel,
                Ordering::Acquire,
            ) {
                Ok(_) => ours,
                Err(theirs) => {
                    // SAFETY: `ours` came from `Box::into_raw` just above and was not published,
                    // so no other reference to it exists.
                    #[allow(unsafe_code)]
                    drop(unsafe { Box::from_raw(ours) });
                    theirs
                }
            }
        } else {
            seen
        };
        // SAFETY: a non-null pointer in `value` came from `Box::into_raw` of a fully written `T`
        // (made visible by the Release half of the exchange and the Acquire loads); it is never
        // freed, moved or written again, so a shared borrow tied to `&self` is valid.
        #[allow(unsafe_code)]
        unsafe {
            &*published
        }
    }
}

// SAFETY: a shared `Once<T>` hands out `&T` to any thread (needs `T: Sync`), and a value made on
// one thread may be owned and dropped by another (needs `T: Send`), as for `std::sync::OnceLock`.
// (Without this impl `AtomicPtr` would make the cell `Sync` for every `T`.)
#[allow(unsafe_code)]
unsafe impl<T: Send + Sync> Sync for Once<T> {}

impl<T> Drop for Once<T> {
    fn drop(&mut self) {
        let p = *self.value.get_mut();
        if !p.is_null() {
            // SAFETY: `p` came from `Box::into_raw`, and `&mut self` means no borrow of it is
            // alive.
            #[allow(unsafe_code)]
            drop(unsafe { Box::from_raw(p) });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Once;
    use core::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Barrier;

    #[test]
    fn first_value_is_kept() {
        let cell = Once::new();
        assert_eq!(*cell.get_or_init(|| 1), 1);
        assert_eq!(*cell.get_or_init(|| 2), 1);
    }

    #[test]
    fn racing_threads_see_one_value_and_losers_are_dropped() {
        static MADE: AtomicUsize = AtomicUsize::new(0);
        static DROPS: AtomicUsize = AtomicUsize::new(0);
        struct Counted(usize);
        impl Drop for Counted {
            fn drop(&mut self) {
                DROPS.fetch_add(1, Ordering::Relaxed);
            }
        }
        const THREADS: usize = 8;
        let cell = Once::new();
        let barrier = Barrier::new(THREADS);
        let seen: Vec<usize> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..THREADS)
                .map(|i| {
                    let (cell, barrier) = (&cell, &barrier);
                    s.spawn(move || {
                        barrier.wait();
                        cell.get_or_init(|| {
                            MADE.fetch_add(1, Ordering::Relaxed);
                            Counted(i)
                        })
                        .0
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert!(seen.iter().all(|&v| v == seen[0]), "{seen:?}");
        let made = MADE.load(Ordering::Relaxed);
        assert!((1..=THREADS).contains(&made));
        // The losers' values are dropped at once, the winner's with the cell.
        assert_eq!(DROPS.load(Ordering::Relaxed), made - 1);
        drop(cell);
        assert_eq!(DROPS.load(Ordering::Relaxed), made);
    }

    #[test]
    fn a_panicking_initializer_leaves_the_cell_empty() {
        let cell = Once::new();
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            cell.get_or_init(|| -> u8 { panic!("init failed") });
        }));
        assert!(caught.is_err());
        assert_eq!(*cell.get_or_init(|| 7), 7);
    }
}
