//! Work sharing for the parallel sweeps: the calling thread and its helpers claim items in
//! order from one shared counter.
//!
//! Every parallel loop of the crate (frequencies in chunks, cases, profile and Monte Carlo
//! samples, Filon panels) runs through [`try_map`]. The calling thread works from the first
//! item on; helper threads join as soon as they are scheduled and take whatever is left, so a
//! helper that starts late costs nothing but its share. On the 2-core machine of the README's
//! table this reached the two-thread ceiling where rayon's `par_iter` from outside its pool did
//! not: its caller sleeps while the pool's threads are woken, and a sleeping worker was often
//! scheduled milliseconds late (in interleaved runs, 10 000 frequencies: median speed-up 2.1
//! against 1.2).
//!
//! Threads: as many as rayon's [`current_num_threads`](rayon::current_num_threads) (so
//! `RAYON_NUM_THREADS` and [`ThreadPool::install`](rayon::ThreadPool::install) set them).
//! Outside a rayon pool the helpers are scoped `std` threads, spawned per call (tens of µs,
//! against loops of milliseconds; a helper that cannot be spawned is simply not used); inside a
//! rayon worker (a parallel loop nested in the user's own) they are rayon jobs of that pool, so
//! nesting does not oversubscribe the cores.
//!
//! Code that calls a parallel loop from many threads of its own (not rayon's) that already
//! keep every core busy should ask for the serial loop: each call would add its helpers.
//!
//! Results are returned in item order and each item is computed by the same code on whichever
//! thread claims it, so a parallel loop is bit-identical to the serial one.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// `f(0), f(1), …, f(n − 1)` in order, in parallel when `parallel`; the first error in item
/// order if any item fails (items after a failure may be skipped; every item before it is
/// computed).
pub(crate) fn try_map<R: Send, E: Send>(
    n: usize,
    parallel: bool,
    f: impl Fn(usize) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E> {
    let threads = if parallel {
        rayon::current_num_threads()
    } else {
        1
    };
    share(threads, n, f)
}

/// [`try_map`] on `threads` threads (the caller included; at most `n`).
fn share<R: Send, E: Send>(
    threads: usize,
    n: usize,
    f: impl Fn(usize) -> Result<R, E> + Sync,
) -> Result<Vec<R>, E> {
    let threads = threads.min(n);
    if threads <= 1 {
        return (0..n).map(f).collect();
    }
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    // claims items until none is left or one has failed; an item once claimed is computed, so
    // every item before a failing one is present
    let work = || {
        let mut done = Vec::new();
        while !failed.load(Ordering::Relaxed) {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= n {
                break;
            }
            let r = f(k);
            if r.is_err() {
                failed.store(true, Ordering::Relaxed);
            }
            done.push((k, r));
        }
        done
    };
    let mut parts = if rayon::current_thread_index().is_some() {
        let found = Mutex::new(Vec::new());
        let claim = || {
            let part = work();
            found
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .extend(part);
        };
        rayon::in_place_scope(|s| {
            for _ in 1..threads {
                s.spawn(|_| claim());
            }
            claim();
        });
        found
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    } else {
        std::thread::scope(|s| {
            let helpers: Vec<_> = (1..threads)
                .filter_map(|_| std::thread::Builder::new().spawn_scoped(s, work).ok())
                .collect();
            let mut all = work();
            for h in helpers {
                // a panic in `f` on a helper is re-raised here, as it would be serially
                all.extend(h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)));
            }
            all
        })
    };
    parts.sort_unstable_by_key(|&(k, _)| k);
    parts.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    }

    fn square(k: usize) -> Result<usize, ()> {
        Ok(k * k)
    }

    #[test]
    fn results_in_item_order_with_std_and_rayon_helpers() {
        let want: Vec<usize> = (0..1000).map(|k| k * k).collect();
        for threads in [1, 2, 3, 8] {
            // a test thread is outside any pool: std helpers …
            assert_eq!(share(threads, 1000, square), Ok(want.clone()));
            // … and inside a pool, rayon jobs
            assert_eq!(
                pool(threads).install(|| share(threads, 1000, square)),
                Ok(want.clone())
            );
            assert_eq!(share(threads, 0, square), Ok(vec![]));
            assert_eq!(share(threads, 1, square), Ok(vec![0]));
        }
        assert_eq!(
            pool(3).install(|| try_map(1000, true, square)),
            Ok(want.clone())
        );
        assert_eq!(try_map(1000, false, square), Ok(want));
    }

    /// Counts the calls per item and the threads that made them, each item long enough that
    /// the helpers are scheduled before the caller is done.
    fn claims(threads: usize, nested: bool) -> (Vec<usize>, usize) {
        let calls: Vec<AtomicUsize> = (0..300).map(|_| AtomicUsize::new(0)).collect();
        let ids = Mutex::new(std::collections::HashSet::new());
        let run = || {
            share(threads, 300, |k| -> Result<(), ()> {
                calls[k].fetch_add(1, Ordering::Relaxed);
                ids.lock().unwrap().insert(std::thread::current().id());
                std::thread::sleep(std::time::Duration::from_micros(500));
                Ok(())
            })
        };
        let r = if nested {
            pool(threads).install(run)
        } else {
            run()
        };
        assert_eq!(r.map(|v| v.len()), Ok(300));
        let calls = calls.iter().map(|c| c.load(Ordering::Relaxed)).collect();
        (calls, ids.into_inner().unwrap().len())
    }

    #[test]
    fn every_item_once_and_the_work_shared() {
        for nested in [false, true] {
            for threads in [2, 3] {
                let (calls, ids) = claims(threads, nested);
                assert!(calls.iter().all(|&c| c == 1), "{calls:?}");
                assert!(
                    ids >= 2,
                    "{threads} threads (nested {nested}): {ids} did the work"
                );
            }
        }
    }

    #[test]
    fn the_first_failure_in_item_order_is_returned() {
        let every_97th = |k: usize| if k % 97 == 96 { Err(k) } else { Ok(k) };
        let from_300 = |k: usize| if k >= 300 { Err(k) } else { Ok(k) };
        for threads in [1, 2, 4] {
            assert_eq!(share(threads, 500, every_97th), Err(96));
            assert_eq!(share(threads, 500, from_300), Err(300));
            assert_eq!(
                pool(threads).install(|| share(threads, 500, every_97th)),
                Err(96)
            );
            assert_eq!(
                pool(threads).install(|| share(threads, 500, from_300)),
                Err(300)
            );
        }
        assert_eq!(try_map(500, true, every_97th), Err(96));
        assert_eq!(try_map(500, false, from_300), Err(300));
    }

    #[test]
    fn a_panic_in_an_item_reaches_the_caller() {
        for nested in [false, true] {
            let run = || {
                share(2, 64, |k| -> Result<(), ()> {
                    std::thread::sleep(std::time::Duration::from_micros(100));
                    assert!(k != 7, "item 7");
                    Ok(())
                })
            };
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                if nested {
                    pool(2).install(run)
                } else {
                    run()
                }
            }));
            let msg = r.expect_err("the panic was lost");
            let msg = msg
                .downcast_ref::<String>()
                .map(String::as_str)
                .or(msg.downcast_ref::<&str>().copied());
            assert_eq!(msg, Some("item 7"), "nested {nested}");
        }
    }
}
