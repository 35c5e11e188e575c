//! How a model build spreads its stages over threads. Every stage is a pure function of its
//! inputs, so who computes it never changes a number: the results are the same, bit for bit, for
//! any number of threads. Scoped threads only: nothing outlives a call, and a thread with nothing
//! to claim yields until a stage is ready or the call ends (nothing spins between builds).
//! [`each_on_a_thread`] is the plain case, independent parts one thread each (Lanczos'
//! reorthogonalisation).

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicIsize, AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

/// `work` on every part, each on a thread of its own, the first on the calling thread; returns
/// when all are done. The parts are independent, so the results do not depend on the split.
pub(super) fn each_on_a_thread<T: Send>(parts: impl Iterator<Item = T>, work: impl Fn(T) + Sync) {
    let mut parts = parts;
    let Some(first) = parts.next() else {
        return;
    };
    let work = &work;
    std::thread::scope(|scope| {
        for part in parts {
            scope.spawn(move || work(part));
        }
        work(first);
    });
}

/// One value per stage, each put once and taken once, by any thread.
struct Slots<X>(Vec<Mutex<Option<X>>>);

impl<X> Slots<X> {
    fn empty(len: usize) -> Self {
        Slots((0..len).map(|_| Mutex::new(None)).collect())
    }
    fn filled(values: Vec<X>) -> Self {
        Slots(values.into_iter().map(|x| Mutex::new(Some(x))).collect())
    }
    fn put(&self, i: usize, x: X) {
        *self.0[i].lock().expect("a slot's lock is never poisoned") = Some(x);
    }
    fn take(&self, i: usize) -> Option<X> {
        self.0[i]
            .lock()
            .expect("a slot's lock is never poisoned")
            .take()
    }
}

/// A countdown from which the threads claim stage indices, highest first.
struct Countdown(AtomicIsize);

impl Countdown {
    fn starting_at(len: usize) -> Self {
        Countdown(AtomicIsize::new(
            isize::try_from(len).expect("a model's stage count fits isize"),
        ))
    }
    /// The next index, if it is at least `floor`.
    fn claim_from(&self, floor: isize) -> Option<usize> {
        let mut n = self.0.load(Ordering::Acquire);
        loop {
            let i = n - 1;
            if i < 0 || i < floor {
                return None;
            }
            match self
                .0
                .compare_exchange_weak(n, i, Ordering::AcqRel, Ordering::Acquire)
            {
                Ok(_) => return usize::try_from(i).ok(),
                Err(now) => n = now,
            }
        }
    }
    fn exhausted(&self) -> bool {
        self.0.load(Ordering::Acquire) <= 0
    }
}

/// A build's four passes over its stages, in descending stage order, on `threads` threads (the
/// calling thread one of them):
///
/// - `first(i, item)` for every stage, on any thread (the first-order derivatives);
/// - `link(i, ·)` on the calling thread, for i = len − 1 down to 0 (the adjoint sweep: each
///   stage's weights depend on the stages after it);
/// - `second(i, ·)` on any thread, once stage i is linked (the second-order derivatives);
/// - `step(i, &·)` on the calling thread, for i = len − 1 down to 0, until a step fails (the
///   Riccati sweep behind the build). Then, with `stop`, every thread stops after the stage it
///   is computing and there are no results; without, the rest are still computed (and no further
///   step is taken).
///
/// The calling thread takes the next step or link as soon as its stage is ready and computes a
/// stage otherwise. A stage's second order is computed by the thread that computed its first
/// order, whose caches still hold most of what the first left for it; each thread prefers its
/// linked second-order stages (they feed the sweep) to claiming first-order ones. So the
/// sequential sweeps and the stages share the cores, and the passes overlap instead of each
/// waiting for the one before to finish. The results, in stage order, and the first failure.
#[allow(clippy::too_many_arguments)] // the four passes, their input, the threads, the stop rule
pub(super) fn pipelined_backward<T: Send, A: Send, B: Send, U: Send + Sync, E>(
    threads: usize,
    items: Vec<T>,
    first: impl Fn(usize, T) -> A + Sync,
    mut link: impl FnMut(usize, A) -> B,
    second: impl Fn(usize, B) -> U + Sync,
    mut step: impl FnMut(usize, &U) -> Result<(), E>,
    stop: bool,
) -> (Option<Vec<U>>, Option<E>) {
    let len = items.len();
    let items = Slots::filled(items);
    let firsts: Slots<A> = Slots::empty(len);
    let linked: Slots<B> = Slots::empty(len);
    let results: Vec<OnceLock<U>> = (0..len).map(|_| OnceLock::new()).collect();
    let first_claims = Countdown::starting_at(len);
    // The lowest linked stage: second-order stages from there up can be computed.
    let linked_from = AtomicIsize::new(isize::try_from(len).expect("fits, as above"));
    let halt = AtomicBool::new(false);
    let workers = AtomicUsize::new(threads.max(1) - 1);
    // Compute one stage of this thread's: the second order of the highest stage whose first order
    // it computed, once linked, else a newly claimed first order; false when neither can be had
    // now. `own` holds those stages, claimed in descending order and taken from the front.
    let work = |own: &mut VecDeque<usize>| {
        if let Some(&i) = own.front()
            && isize::try_from(i).expect("fits, as above") >= linked_from.load(Ordering::Acquire)
        {
            own.pop_front();
            let b = linked.take(i).expect("a linked stage is taken once");
            let _ = results[i].set(second(i, b));
            return true;
        }
        if let Some(i) = first_claims.claim_from(0) {
            let t = items.take(i).expect("a stage is claimed once");
            firsts.put(i, first(i, t));
            own.push_back(i);
            return true;
        }
        false
    };
    let mut failure = None;
    std::thread::scope(|scope| {
        for _ in 1..threads.max(1) {
            scope.spawn(|| {
                // Counted down on every exit, unwinding included, so the calling thread can tell
                // a lost stage from one still being computed.
                struct Leaving<'a>(&'a AtomicUsize);
                impl Drop for Leaving<'_> {
                    fn drop(&mut self) {
                        self.0.fetch_sub(1, Ordering::Release);
                    }
                }
                let _leaving = Leaving(&workers);
                let mut own = VecDeque::new();
                // Until halted, or every stage is claimed and this thread's are done.
                let finished = |own: &VecDeque<usize>| first_claims.exhausted() && own.is_empty();
                while !halt.load(Ordering::Relaxed) && !finished(&own) {
                    if !work(&mut own) {
                        std::thread::yield_now();
                    }
                }
            });
        }
        // However the calling thread leaves (done, stopped, or unwinding from a panic of its
        // own), the other threads leave after their current stage.
        struct Halt<'a>(&'a AtomicBool);
        impl Drop for Halt<'_> {
            fn drop(&mut self) {
                self.0.store(true, Ordering::Relaxed);
            }
        }
        let _halt = Halt(&halt);
        let (mut to_step, mut to_link) = (len, len);
        let mut own = VecDeque::new();
        let mut idle_alone = false;
        while to_step > 0 {
            let i = to_step - 1;
            if let Some(value) = results[i].get() {
                if failure.is_none()
                    && let Err(e) = step(i, value)
                {
                    failure = Some(e);
                    if stop {
                        return;
                    }
                }
                to_step -= 1;
                continue;
            }
            if to_link > 0
                && let Some(a) = firsts.take(to_link - 1)
            {
                let l = to_link - 1;
                linked.put(l, link(l, a));
                linked_from.store(isize::try_from(l).expect("fits"), Ordering::Release);
                to_link -= 1;
                continue;
            }
            if work(&mut own) {
                continue;
            }
            // Nothing to do here: the stage waited for is in another thread's hands, unless every
            // other thread has left without it (their results are visible after the acquiring
            // load, so one more round tells).
            if workers.load(Ordering::Acquire) == 0 {
                assert!(!idle_alone, "a stage evaluation panicked");
                idle_alone = true;
            }
            std::thread::yield_now();
        }
    });
    if stop && failure.is_some() {
        return (None, failure);
    }
    let out = results
        .into_iter()
        .map(|v| v.into_inner().expect("every stage was computed"))
        .collect();
    (Some(out), failure)
}

#[cfg(test)]
mod tests {
    use super::pipelined_backward;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A pass whose value depends on its stage and its input only.
    fn mix(i: usize, x: u64) -> u64 {
        x.wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(i as u64 + 1_442_695_040_888_963_407)
    }

    const LEN: usize = 300;

    /// The four passes one after the other on one thread, without the executor: the results
    /// in stage order.
    fn sequential() -> Vec<u64> {
        let firsts: Vec<u64> = (0..LEN).map(|i| mix(i, i as u64)).collect();
        let mut carry = 0;
        let mut out = vec![0; LEN];
        for i in (0..LEN).rev() {
            carry = mix(i, firsts[i] ^ carry);
            out[i] = mix(i, carry);
        }
        out
    }

    #[test]
    fn any_thread_count_gives_the_sequential_results_and_order() {
        let expected = sequential();
        for threads in [1, 2, 3, 8] {
            let (mut linked, mut stepped, mut carry) = (Vec::new(), Vec::new(), 0);
            let (out, failure) = pipelined_backward(
                threads,
                (0..LEN as u64).collect(),
                mix,
                |i, a| {
                    linked.push(i);
                    carry = mix(i, a ^ carry);
                    carry
                },
                mix,
                |i, u: &u64| {
                    stepped.push((i, *u));
                    Ok::<(), ()>(())
                },
                false,
            );
            assert_eq!(out.as_ref(), Some(&expected), "{threads} threads");
            assert_eq!(failure, None);
            let descending: Vec<usize> = (0..LEN).rev().collect();
            assert_eq!(
                linked, descending,
                "{threads} threads: links in descending order"
            );
            let steps: Vec<(usize, u64)> = descending.iter().map(|&i| (i, expected[i])).collect();
            assert_eq!(
                stepped, steps,
                "{threads} threads: steps in descending order"
            );
        }
    }

    #[test]
    fn a_stage_s_second_order_runs_on_the_thread_of_its_first() {
        use std::collections::HashMap;
        use std::sync::Mutex;
        for threads in [2, 3] {
            let ran_first: Mutex<HashMap<usize, std::thread::ThreadId>> = Mutex::default();
            let moved = AtomicUsize::new(0);
            let threads_seen: Mutex<Vec<std::thread::ThreadId>> = Mutex::default();
            let (out, _) = pipelined_backward(
                threads,
                (0..LEN as u64).collect(),
                |i, x| {
                    let me = std::thread::current().id();
                    ran_first.lock().unwrap().insert(i, me);
                    let mut seen = threads_seen.lock().unwrap();
                    if !seen.contains(&me) {
                        seen.push(me);
                    }
                    drop(seen);
                    // Slow enough that every thread takes some stages.
                    std::thread::sleep(std::time::Duration::from_micros(50));
                    mix(i, x)
                },
                mix,
                |i, b| {
                    if ran_first.lock().unwrap()[&i] != std::thread::current().id() {
                        moved.fetch_add(1, Ordering::Relaxed);
                    }
                    mix(i, b)
                },
                |_, _: &u64| Ok::<(), ()>(()),
                false,
            );
            assert!(out.is_some());
            assert!(
                threads_seen.lock().unwrap().len() > 1,
                "{threads} threads: the stages were shared"
            );
            assert_eq!(
                moved.load(Ordering::Relaxed),
                0,
                "{threads} threads: second orders away from their first order's thread"
            );
        }
    }

    #[test]
    fn a_failing_step_ends_the_steps_and_with_stop_the_work() {
        let expected = sequential();
        for threads in [1, 2, 3] {
            for stop in [false, true] {
                let firsts = AtomicUsize::new(0);
                let mut stepped = Vec::new();
                let mut carry = 0;
                let (out, failure) = pipelined_backward(
                    threads,
                    (0..LEN as u64).collect(),
                    |i, x| {
                        firsts.fetch_add(1, Ordering::Relaxed);
                        mix(i, x)
                    },
                    |i, a| {
                        carry = mix(i, a ^ carry);
                        carry
                    },
                    mix,
                    |i, _: &u64| {
                        stepped.push(i);
                        if i == 150 { Err(i) } else { Ok(()) }
                    },
                    stop,
                );
                let what = format!("{threads} threads, stop {stop}");
                assert_eq!(failure, Some(150), "{what}");
                assert_eq!(stepped, (150..LEN).rev().collect::<Vec<_>>(), "{what}");
                if stop {
                    assert_eq!(out, None, "{what}");
                } else {
                    assert_eq!(out.as_ref(), Some(&expected), "{what}");
                }
                if stop && threads == 1 {
                    // Stage by stage on one thread: nothing below the failing stage was started.
                    assert_eq!(firsts.load(Ordering::Relaxed), LEN - 150, "{what}");
                }
            }
        }
    }

    #[test]
    #[should_panic(expected = "a stage evaluation panicked")]
    fn a_stage_panicking_on_another_thread_is_reported_not_waited_for() {
        let caller = std::thread::current().id();
        let _ = pipelined_backward(
            2,
            (0..LEN as u64).collect(),
            |i, x| {
                // Every stage the other thread takes panics; the calling thread's are slow enough
                // that it takes some.
                assert_eq!(
                    std::thread::current().id(),
                    caller,
                    "a worker's stage fails"
                );
                std::thread::sleep(std::time::Duration::from_millis(1));
                mix(i, x)
            },
            |_, a| a,
            mix,
            |_, _: &u64| Ok::<(), ()>(()),
            false,
        );
    }

    #[test]
    #[should_panic(expected = "the link fails")]
    fn a_panic_on_the_calling_thread_ends_the_other_threads_too() {
        let _ = pipelined_backward(
            3,
            (0..LEN as u64).collect(),
            mix,
            |i, a| {
                assert_ne!(i, 200, "the link fails");
                a
            },
            mix,
            |_, _: &u64| Ok::<(), ()>(()),
            false,
        );
    }
}
