//! A doorbell for the station core: the threads that feed it — the link thread with a
//! read's tokens, the MAVLink sockets with a client's request — ring it, and the core
//! steps at once instead of at its next 5 ms grid point. What runs on a grid
//! (heartbeats, kill repeats, the Manual stream) keeps its grid: those duties fire on
//! their due times, whatever steps in between.

use std::sync::{Arc, Condvar, Mutex};
use std::time::Instant;

/// Cloned into every thread that may ring; one waiter (the core thread).
#[derive(Debug, Clone, Default)]
pub struct Wake(Arc<(Mutex<bool>, Condvar)>);

impl Wake {
    /// Ring: the next (or current) wait returns at once.
    pub fn notify(&self) {
        let (rung, bell) = &*self.0;
        *rung.lock().unwrap_or_else(|p| p.into_inner()) = true;
        bell.notify_one();
    }

    /// Whether `other` is this same doorbell (a clone of it).
    pub fn same(&self, other: &Wake) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }

    /// Wait until rung or `deadline`; whether it was rung. Each ring is taken once.
    pub fn wait_until(&self, deadline: Instant) -> bool {
        let (rung, bell) = &*self.0;
        let mut r = rung.lock().unwrap_or_else(|p| p.into_inner());
        while !*r {
            let now = Instant::now();
            if now >= deadline {
                return false;
            }
            r = match bell.wait_timeout(r, deadline - now) {
                Ok((g, _)) => g,
                Err(p) => p.into_inner().0,
            };
        }
        *r = false;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_ring_wakes_the_waiter_at_once_and_is_taken_once() {
        let w = Wake::default();
        let t0 = Instant::now();
        assert!(!w.wait_until(t0 + Duration::from_millis(20)), "nobody rang");
        assert!(t0.elapsed() >= Duration::from_millis(20));
        w.notify();
        w.notify();
        assert!(w.wait_until(Instant::now() + Duration::from_secs(1)));
        assert!(
            !w.wait_until(Instant::now() + Duration::from_millis(5)),
            "taken once"
        );
        let ringer = w.clone();
        let t = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(30));
            ringer.notify();
        });
        let t1 = Instant::now();
        assert!(w.wait_until(t1 + Duration::from_secs(5)));
        let waited = t1.elapsed();
        assert!(
            waited < Duration::from_secs(1),
            "woken by the ring: {waited:?}"
        );
        t.join().expect("ringer");
    }
}
