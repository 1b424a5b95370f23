//! The thread's CPU clock for benches that should not count what other processes on a
//! shared machine take (criterion's `iter_custom` with these instead of the wall clock).

use std::time::Duration;

/// CPU time this thread has used.
pub fn thread_cpu_time() -> Duration {
    nix::time::clock_gettime(nix::time::ClockId::CLOCK_THREAD_CPUTIME_ID)
        .map(Duration::from)
        .expect("a thread CPU clock")
}

/// `iters` runs of `f`, timed by this thread's CPU clock.
#[allow(dead_code)] // not every bench that includes this file times closures
pub fn cpu_timed(iters: u64, mut f: impl FnMut()) -> Duration {
    let start = thread_cpu_time();
    for _ in 0..iters {
        f();
    }
    thread_cpu_time().saturating_sub(start)
}
