//! Samples of chosen tokens against the vehicle's own clock.
//!
//! The store stamps every value with the station's clock when its bytes arrive. A link
//! that buffers (an XBee packetising, a busy machine running the embedded simulator in
//! bursts) delivers telemetry cycles late or several at once, which squeezes or stretches
//! a response drawn in station time. Each telemetry cycle starts with the vehicle clock
//! `tm`, and the vehicle samples the cycle's values at that instant, so a measurement
//! taken in vehicle time is as exact as the vehicle's own sampling, whatever the link did.

use hexa_protocol::TokenId;

/// At most this many samples are kept (a 10 s step at 30 Hz on two tokens is 600).
pub const CAPTURE_LIMIT: usize = 20_000;

/// One sample: vehicle time (s), physical value.
pub type Sample = (f64, f64);

#[derive(Debug, Clone, PartialEq)]
pub struct VehicleCapture {
    ids: Vec<TokenId>,
    samples: Vec<(f64, TokenId, f64)>,
}

impl VehicleCapture {
    pub fn new(ids: &[TokenId]) -> VehicleCapture {
        VehicleCapture {
            ids: ids.to_vec(),
            samples: Vec::new(),
        }
    }

    /// Take a decoded value (ignored unless its token is captured) at vehicle time `t`.
    pub fn push(&mut self, t: f64, id: TokenId, physical: f64) {
        if self.ids.contains(&id) && self.samples.len() < CAPTURE_LIMIT {
            self.samples.push((t, id, physical));
        }
    }

    /// One token's samples in arrival order (vehicle time may step back if it rebooted).
    pub fn series(&self, id: TokenId) -> Vec<Sample> {
        self.samples
            .iter()
            .filter(|s| s.1 == id)
            .map(|s| (s.0, s.2))
            .collect()
    }

    pub fn len(&self) -> usize {
        self.samples.len()
    }

    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_only_its_tokens_in_order_and_stays_bounded() {
        let mut c = VehicleCapture::new(&[TokenId::EstPitch, TokenId::RefPitch]);
        c.push(1.0, TokenId::EstPitch, 0.5);
        c.push(1.0, TokenId::EstRoll, 9.0);
        c.push(1.0, TokenId::RefPitch, 3.0);
        c.push(1.1, TokenId::EstPitch, 0.7);
        assert_eq!(c.series(TokenId::EstPitch), vec![(1.0, 0.5), (1.1, 0.7)]);
        assert_eq!(c.series(TokenId::RefPitch), vec![(1.0, 3.0)]);
        assert!(c.series(TokenId::EstRoll).is_empty());
        for i in 0..2 * CAPTURE_LIMIT {
            c.push(i as f64, TokenId::EstPitch, 0.0);
        }
        assert_eq!(c.len(), CAPTURE_LIMIT);
    }
}
