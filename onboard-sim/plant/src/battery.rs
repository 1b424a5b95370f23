//! A 6S LiPo: open-circuit voltage from the state of charge, sag with current.

use crate::params::PlantParams;

/// Open-circuit cell voltage at state of charge 0, 0.1, … 1.0 (typical LiPo curve,
/// 3.4 V empty to 4.2 V full per SPEC §5).
const OCV: [f64; 11] = [
    3.40, 3.62, 3.70, 3.74, 3.77, 3.80, 3.84, 3.89, 3.96, 4.06, 4.20,
];

#[derive(Debug, Clone)]
pub struct Battery {
    soc: f64,
    capacity_as: f64,
    resistance: f64,
    current: f64,
}

impl Battery {
    pub fn new(p: &PlantParams) -> Battery {
        Battery {
            soc: p.battery_initial_soc,
            capacity_as: p.battery_capacity_ah * 3600.0,
            resistance: p.battery_resistance_ohm,
            current: 0.0,
        }
    }

    pub fn step(&mut self, dt: f64, current_a: f64) {
        self.current = current_a;
        self.soc = (self.soc - current_a * dt / self.capacity_as).max(0.0);
    }

    pub fn soc(&self) -> f64 {
        self.soc
    }

    pub fn current_a(&self) -> f64 {
        self.current
    }

    fn ocv(&self) -> f64 {
        let x = self.soc.clamp(0.0, 1.0) * 10.0;
        let i = (x.floor() as usize).min(9);
        let f = x - i as f64;
        OCV[i] + (OCV[i + 1] - OCV[i]) * f
    }

    pub fn cell_volts(&self) -> [f64; 6] {
        [self.ocv() - self.current * self.resistance / 6.0; 6]
    }

    pub fn pack_volts(&self) -> f64 {
        6.0 * self.ocv() - self.current * self.resistance
    }
}
