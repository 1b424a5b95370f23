//! Whether the vehicle's relative position was measured (`pv`), as the views need it: a
//! position nobody measured is drawn as unknown (greyed, no marker, labelled), never as
//! a place. The vehicle holds the last value while `pv` is 0, so the numbers alone
//! would look like a vehicle standing still.

use hexa_protocol::TokenId;

use crate::store::TelemetryStore;

/// What the station knows about the position's validity now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PositionValidity {
    /// The last `pv` said measured.
    Measured,
    /// The last `pv` said unknown: no vision fix within the vehicle's timeout.
    Unknown,
    /// No `pv` received (a vehicle whose firmware predates it): the position is shown
    /// as it comes.
    NotReported,
}

impl PositionValidity {
    /// From the newest `pv` in `store`.
    pub fn latest(store: &TelemetryStore) -> PositionValidity {
        match store.latest_value(TokenId::PosValid) {
            Some(0) => PositionValidity::Unknown,
            Some(_) => PositionValidity::Measured,
            None => PositionValidity::NotReported,
        }
    }

    /// The position should be drawn as a place.
    pub fn is_drawable(self) -> bool {
        self != PositionValidity::Unknown
    }
}

/// Time spans within `[t0, t1]` during which `pv` said unknown: from a `pv` 0 to the
/// next `pv` 1 (or to `t1`). Before the first `pv` nothing is marked.
pub fn unknown_spans(store: &TelemetryStore, t0: f64, t1: f64) -> Vec<(f64, f64)> {
    let mut spans = Vec::new();
    let mut start: Option<f64> = None;
    // From the last report at or before t0 (the state the window starts in) to the
    // first after t1: a long replay's hours before the window are not walked.
    for (t, v) in store.series(TokenId::PosValid).iter_from(t0) {
        if t > t1 {
            break;
        }
        match (start, v == 0.0) {
            (None, true) => start = Some(t),
            (Some(s), false) => {
                push_clipped(&mut spans, s, t, t0, t1);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        push_clipped(&mut spans, s, t1, t0, t1);
    }
    spans
}

fn push_clipped(spans: &mut Vec<(f64, f64)>, a: f64, b: f64, t0: f64, t1: f64) {
    let (a, b) = (a.max(t0), b.min(t1));
    if a < b {
        spans.push((a, b));
    }
}

/// `t` falls in one of `spans` (sorted, as [`unknown_spans`] returns them).
pub fn in_spans(spans: &[(f64, f64)], t: f64) -> bool {
    let i = spans.partition_point(|(_, b)| *b <= t);
    spans.get(i).is_some_and(|(a, _)| *a <= t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn store_with(pv: &[(f64, i32)]) -> TelemetryStore {
        let mut s = TelemetryStore::default();
        for (t, v) in pv {
            s.record(*t, TokenId::PosValid, *v);
        }
        s
    }

    #[test]
    fn spans_run_from_an_unknown_to_the_next_measured() {
        let s = store_with(&[(1.0, 1), (2.0, 0), (3.0, 0), (4.0, 1), (6.0, 0)]);
        assert_eq!(unknown_spans(&s, 0.0, 10.0), vec![(2.0, 4.0), (6.0, 10.0)]);
        assert_eq!(unknown_spans(&s, 3.0, 7.0), vec![(3.0, 4.0), (6.0, 7.0)]);
        assert_eq!(PositionValidity::latest(&s), PositionValidity::Unknown);
    }

    #[test]
    fn nothing_is_marked_without_a_validity_report() {
        let s = store_with(&[]);
        assert!(unknown_spans(&s, 0.0, 10.0).is_empty());
        assert_eq!(PositionValidity::latest(&s), PositionValidity::NotReported);
        assert!(PositionValidity::latest(&s).is_drawable());
    }

    #[test]
    fn in_spans_is_half_open() {
        let spans = [(2.0, 4.0), (6.0, 10.0)];
        assert!(!in_spans(&spans, 1.9));
        assert!(in_spans(&spans, 2.0));
        assert!(in_spans(&spans, 3.9));
        assert!(!in_spans(&spans, 4.0));
        assert!(in_spans(&spans, 9.0));
        assert!(!in_spans(&spans, 10.0));
    }
}
