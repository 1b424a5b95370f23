//! Six motors with the thesis's thrust curve, a first-order lag and reaction torque,
//! laid out hexa-X (SPEC §5).

use nalgebra::Vector3;

use crate::hal::Pwm;
use crate::params::PlantParams;

/// Kilogram-force in newtons.
pub const KGF: f64 = 9.80665;

/// Motor positions, degrees clockwise from the nose seen from above, and spin:
/// +1 = counter-clockwise propeller (SPEC §5, ArduPilot hexa-X).
pub const LAYOUT: [(f64, f64); 6] = [
    (90.0, -1.0),
    (-90.0, 1.0),
    (-30.0, -1.0),
    (150.0, 1.0),
    (30.0, 1.0),
    (-150.0, -1.0),
];

#[derive(Debug, Clone)]
pub struct Motors {
    /// Thrust of each motor now, N.
    thrust: [f64; 6],
    /// Position of each motor in the body frame (x forward, y right), m.
    arm: [(f64, f64); 6],
    curve: ThrustCurve,
    tau: f64,
    yaw_k: f64,
    /// Current per motor at thrust f is this × f^1.5 (A / N^1.5): the rated current at
    /// full thrust, `high_n`.
    current_per_n_1_5: f64,
    /// Lag coefficient cached for the last step size.
    lag: (f64, f64),
    /// Steady thrust of each motor's last PWM (`u32::MAX` = none yet): the PWM changes
    /// at the attitude loop's 150 Hz, the plant steps at 1 kHz, and the curve costs a
    /// division.
    steady: [(u32, f64); 6],
}

/// PWM → steady thrust (N): 0 at `pwm_stop`, linear from (pwm_low, thrust_low) to
/// (pwm_high, thrust_high), flat above; below `pwm_low` a parabola from zero that
/// meets the linear part at `pwm_low`.
#[derive(Debug, Clone, Copy)]
pub struct ThrustCurve {
    pub pwm_stop: f64,
    pub pwm_low: f64,
    pub pwm_high: f64,
    pub low_n: f64,
    pub high_n: f64,
}

impl ThrustCurve {
    pub fn from_params(p: &PlantParams) -> ThrustCurve {
        ThrustCurve {
            pwm_stop: p.pwm_stop,
            pwm_low: p.pwm_low,
            pwm_high: p.pwm_high,
            low_n: p.thrust_low_kgf * KGF,
            high_n: p.thrust_high_kgf * KGF,
        }
    }

    pub fn thrust_n(&self, pwm: f64) -> f64 {
        if pwm <= self.pwm_stop {
            0.0
        } else if pwm < self.pwm_low {
            let x = (pwm - self.pwm_stop) / (self.pwm_low - self.pwm_stop);
            self.low_n * x * x
        } else if pwm < self.pwm_high {
            let x = (pwm - self.pwm_low) / (self.pwm_high - self.pwm_low);
            self.low_n + (self.high_n - self.low_n) * x
        } else {
            self.high_n
        }
    }

    /// The PWM whose steady thrust is `n` newtons (inverse of the linear part).
    pub fn pwm_for(&self, n: f64) -> f64 {
        if n <= self.low_n {
            self.pwm_stop + (self.pwm_low - self.pwm_stop) * (n.max(0.0) / self.low_n).sqrt()
        } else {
            self.pwm_low
                + (self.pwm_high - self.pwm_low)
                    * ((n - self.low_n) / (self.high_n - self.low_n)).min(1.0)
        }
    }
}

impl Motors {
    pub fn new(p: &PlantParams) -> Motors {
        let mut arm = [(0.0, 0.0); 6];
        for (a, (deg, _)) in arm.iter_mut().zip(LAYOUT) {
            let r = deg.to_radians();
            *a = (p.arm_m * r.cos(), p.arm_m * r.sin());
        }
        Motors {
            thrust: [0.0; 6],
            arm,
            curve: ThrustCurve::from_params(p),
            tau: p.motor_tau_s,
            yaw_k: p.yaw_torque_per_thrust_m,
            current_per_n_1_5: {
                let high_n = p.thrust_high_kgf * KGF;
                p.motor_current_at_max_a / (high_n * high_n.sqrt())
            },
            lag: (f64::NAN, 0.0),
            steady: [(u32::MAX, 0.0); 6],
        }
    }

    pub fn curve(&self) -> &ThrustCurve {
        &self.curve
    }

    pub fn thrust_n(&self) -> &[f64; 6] {
        &self.thrust
    }

    /// Set every motor to the steady thrust of `pwm` (start airborne in tests).
    pub fn settle(&mut self, pwm: &Pwm) {
        for (t, &u) in self.thrust.iter_mut().zip(pwm) {
            *t = self.curve.thrust_n(f64::from(u));
        }
    }

    pub fn step(&mut self, dt: f64, pwm: &Pwm, lost: &[bool; 6]) {
        if self.lag.0 != dt {
            self.lag = (dt, 1.0 - (-dt / self.tau).exp());
        }
        let k = self.lag.1;
        for i in 0..6 {
            let (last_pwm, last_n) = &mut self.steady[i];
            if *last_pwm != u32::from(pwm[i]) {
                *last_pwm = u32::from(pwm[i]);
                *last_n = self.curve.thrust_n(f64::from(pwm[i]));
            }
            let target = if lost[i] { 0.0 } else { *last_n };
            self.thrust[i] += k * (target - self.thrust[i]);
        }
    }

    pub fn total_thrust_n(&self) -> f64 {
        self.thrust.iter().sum()
    }

    /// Body torque from thrust differences and propeller drag, N·m.
    pub fn torque_nm(&self) -> Vector3<f64> {
        let mut t = Vector3::zeros();
        for ((&(x, y), &f), &(_, spin)) in self.arm.iter().zip(&self.thrust).zip(&LAYOUT) {
            // r × (0, 0, −f) = (−y·f, x·f, 0)
            t.x -= y * f;
            t.y += x * f;
            t.z += spin * self.yaw_k * f;
        }
        t
    }

    /// Battery current drawn by the motors, A (∝ thrust^1.5, momentum theory).
    pub fn current_a(&self) -> f64 {
        // k·f·√f is current_at_max·(f / high_n)^1.5 to a few ulps, without the `powf`
        // (exp∘log, 10 % of a run) and without a division per motor.
        let k = self.current_per_n_1_5;
        self.thrust
            .iter()
            .map(|&f| {
                let f = f.max(0.0);
                k * f * f.sqrt()
            })
            .sum()
    }
}
