//! Is the magnetic field the one heading was learnt from? The Earth's field has one
//! norm and one dip (angle below the horizon) wherever the sensor points; a magnet, a
//! motor or steel nearby changes one or both. The field is judged against a reference
//! norm and dip, and a new reference is only accepted after it has stayed consistent
//! while the sensor turned (a field that moves with the sensor — a magnet on it — does
//! not keep one dip as the sensor turns; a new room's field does).

use super::lowpass2::{LowPass2, gain_from_tau};
use crate::params::InertialParams;
use crate::real::Real;

#[derive(Debug, Clone)]
pub struct MagReference {
    /// Low-passed norm (µT) and dip (rad) of the current reading.
    current: LowPass2<2>,
    /// The accepted field; `None` until one has been seen turning.
    reference: Option<(Real, Real)>,
    candidate: (Real, Real),
    candidate_s: Real,
    undisturbed_s: Real,
    disturbed: bool,
}

impl MagReference {
    pub fn new(p: &InertialParams) -> MagReference {
        MagReference {
            current: LowPass2::new(p.mag_current_tau_s),
            reference: None,
            candidate: (0.0, 0.0),
            candidate_s: 0.0,
            undisturbed_s: 0.0,
            disturbed: true,
        }
    }

    /// True while the field is not the reference one (and before any reference).
    pub fn disturbed(&self) -> bool {
        self.disturbed
    }

    pub fn reference(&self) -> Option<(Real, Real)> {
        self.reference
    }

    /// One reading: its norm (µT), its dip (rad, positive below the horizon), the
    /// low-passed rotation rate (rad/s) and the step.
    pub fn update(&mut self, p: &InertialParams, norm: Real, dip: Real, rate: Real, dt: Real) {
        let [norm, dip] = self.current.update([norm, dip], dt);
        let k_ref = gain_from_tau(p.mag_ref_tau_s, dt);
        let dip_th = p.mag_dip_threshold_deg.to_radians();
        let close = |(n0, d0): (Real, Real)| {
            (norm - n0).abs() < p.mag_norm_threshold * n0 && (dip - d0).abs() < dip_th
        };

        match self.reference {
            Some(r) if close(r) => {
                self.undisturbed_s += dt;
                if self.undisturbed_s >= p.mag_min_undisturbed_s {
                    self.disturbed = false;
                    self.reference = Some((r.0 + k_ref * (norm - r.0), r.1 + k_ref * (dip - r.1)));
                }
            }
            _ => {
                self.undisturbed_s = 0.0;
                self.disturbed = true;
            }
        }

        if close(self.candidate) {
            if rate >= p.mag_new_min_rate_dps.to_radians() {
                self.candidate_s += dt;
            }
            let c = self.candidate;
            self.candidate = (c.0 + k_ref * (norm - c.0), c.1 + k_ref * (dip - c.1));
            let needed = if self.reference.is_some() {
                p.mag_new_s
            } else {
                p.mag_new_first_s
            };
            if self.disturbed && self.candidate_s >= needed {
                self.reference = Some(self.candidate);
                self.disturbed = false;
                self.undisturbed_s = p.mag_min_undisturbed_s;
            }
        } else {
            self.candidate_s = 0.0;
            self.candidate = (norm, dip);
        }
    }
}
