//! How near the machine's cores are: what the parallel solver's workers pay at each hand-over.

use std::time::Instant;

/// The mean time for a value to go from one thread to another and back, ns: how near the two cores
/// are that the parallel solver's workers run on (its stages end in hand-overs of this kind, a few
/// hundred a step). `tracksim bench` reports it so that a 2-thread figure can be read against the
/// machine it was taken on (docs/simulation.md, "Two threads against one").
///
/// The fastest of up to five timed batches of 4 000 round trips, after 1 000 untimed ones that wake
/// the second core; no batch starts after 50 ms, so that a busy machine costs a reading little
/// time. `None` on a machine with one core.
pub fn core_round_trip_ns() -> Option<f64> {
    use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
    use std::time::Duration;
    const WARM_UP: u32 = 1_000;
    const BATCH: u32 = 4_000;
    const BATCHES: u32 = 5;
    const BUDGET: Duration = Duration::from_millis(50);
    if std::thread::available_parallelism().map_or(true, |n| n.get() < 2) {
        return None;
    }
    // Odd: the echoing thread's turn; even: the timing thread's.
    let ball = AtomicU32::new(0);
    let done = AtomicBool::new(false);
    // False when the reading ended first. A spinner that waits long yields its core: on a busy
    // machine the other thread may be waiting for it.
    let wait_for = |value: u32| {
        let mut spins = 0u32;
        while ball.load(Ordering::Acquire) != value {
            if done.load(Ordering::Relaxed) {
                return false;
            }
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(1024) {
                std::thread::yield_now();
            }
            std::hint::spin_loop();
        }
        true
    };
    let round_trip = |i: u32| {
        ball.store(2 * i + 1, Ordering::Release);
        wait_for(2 * i + 2);
    };
    std::thread::scope(|s| {
        s.spawn(|| {
            for i in 0..WARM_UP + BATCHES * BATCH {
                if !wait_for(2 * i + 1) {
                    return;
                }
                ball.store(2 * i + 2, Ordering::Release);
            }
        });
        let start = Instant::now();
        (0..WARM_UP).for_each(round_trip);
        let mut fastest = f64::INFINITY;
        for b in 0..BATCHES {
            let first = WARM_UP + b * BATCH;
            let t0 = Instant::now();
            (first..first + BATCH).for_each(round_trip);
            fastest = fastest.min(1e9 * t0.elapsed().as_secs_f64() / f64::from(BATCH));
            if start.elapsed() > BUDGET {
                break;
            }
        }
        done.store(true, Ordering::Relaxed);
        Some(fastest)
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_round_trip_takes_two_cache_line_transfers() {
        // CI's machines and this project's have two cores. A transfer between cores takes tens to
        // hundreds of ns; under 5 ns the two threads did not hand anything over. With the other
        // core busy (tests run side by side) the two threads take turns on one, a few ms a trip.
        if let Some(ns) = super::core_round_trip_ns() {
            assert!(5.0 < ns && ns < 1e8, "{ns} ns");
        }
    }
}
