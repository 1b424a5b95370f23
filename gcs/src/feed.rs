//! A feed between the embedded simulator (the producer) and a panel (the view): the
//! producer's newest snapshot in a slot, which the view reads whenever it draws (a slow
//! window skips snapshots, it never queues them), and the view's requests the other way
//! as a short queue the producer drains. The camera's frames ([`crate::camera`]) and the
//! operator's skeletons ([`crate::gestures`]) each ride on one.

use std::sync::{Arc, Mutex, MutexGuard};

#[derive(Debug)]
struct Slot<S, R> {
    latest: Option<(u64, Arc<S>)>,
    published: u64,
    requests: Vec<R>,
}

/// The shared slot: snapshots `S` one way, requests `R` the other. Clones share it.
#[derive(Debug)]
pub struct Feed<S, R> {
    slot: Arc<Mutex<Slot<S, R>>>,
}

// By hand: derived, they would ask `S` and `R` to be `Clone` and `Default` too.
impl<S, R> Clone for Feed<S, R> {
    fn clone(&self) -> Feed<S, R> {
        Feed {
            slot: Arc::clone(&self.slot),
        }
    }
}

impl<S, R> Default for Feed<S, R> {
    fn default() -> Feed<S, R> {
        Feed {
            slot: Arc::new(Mutex::new(Slot {
                latest: None,
                published: 0,
                requests: Vec::new(),
            })),
        }
    }
}

impl<S, R> Feed<S, R> {
    pub fn new() -> Feed<S, R> {
        Feed::default()
    }

    /// A poisoned lock only means a producer panicked mid-publish; the slot's value is
    /// still whole (one assignment), so it is used.
    fn lock(&self) -> MutexGuard<'_, Slot<S, R>> {
        self.slot.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Producer: replace the newest snapshot; returns its sequence number (from 1).
    pub fn publish(&self, snapshot: S) -> u64 {
        let mut s = self.lock();
        s.published += 1;
        let seq = s.published;
        s.latest = Some((seq, Arc::new(snapshot)));
        seq
    }

    /// View: the newest snapshot and its sequence number (a view that uploads textures
    /// does so only when it changed).
    pub fn latest(&self) -> Option<(u64, Arc<S>)> {
        self.lock().latest.clone()
    }

    /// View: ask the producer for something.
    pub fn request(&self, r: R) {
        self.lock().requests.push(r);
    }

    /// Producer: the requests since the last call, oldest first.
    pub fn take_requests(&self) -> Vec<R> {
        std::mem::take(&mut self.lock().requests)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_view_sees_the_newest_snapshot_with_a_new_sequence_number() {
        let feed: Feed<f64, ()> = Feed::new();
        assert!(feed.latest().is_none());
        let producer = feed.clone();
        assert_eq!(producer.publish(1.0), 1);
        assert_eq!(producer.publish(2.0), 2);
        let (seq, s) = feed.latest().expect("a snapshot");
        assert_eq!((seq, *s), (2, 2.0));
    }

    #[test]
    fn requests_reach_the_producer_once_in_order() {
        let feed: Feed<(), &str> = Feed::new();
        feed.request("first");
        feed.request("second");
        let producer = feed.clone();
        assert_eq!(producer.take_requests(), vec!["first", "second"]);
        assert!(producer.take_requests().is_empty());
    }
}
