//! The filters ours is compared with, each run as its authors or the benchmark set it
//! up: the `ahrs` crate's Madgwick (β = 0.12) and Mahony (Kp = 0.74, Ki = 0.0012), the
//! benchmark's trial-agnostic ("TAGP") parameter sets; and VQF (Laidig & Seel 2023)
//! through `vqf-rs`, a port of the reference implementation, with its default
//! parameters. Feature `peers` (on by default, off in the station's embedded
//! simulator) builds them in; the firmware uses none of them.

use nalgebra::UnitQuaternion;

use super::Trial;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Peer {
    Madgwick,
    Mahony,
    Vqf,
}

impl Peer {
    pub const ALL: [Peer; 3] = [Peer::Madgwick, Peer::Mahony, Peer::Vqf];

    pub fn name(self) -> &'static str {
        match self {
            Peer::Madgwick => "madgwick",
            Peer::Mahony => "mahony",
            Peer::Vqf => "vqf",
        }
    }
}

/// A peer over a trial, sensor-to-ENU for every sample; `None` when the peers are not
/// built in (without the `peers` feature).
#[cfg(feature = "peers")]
pub fn run_peer(trial: &Trial, which: Peer, use_mag: bool) -> Option<Vec<UnitQuaternion<f64>>> {
    Some(match which {
        Peer::Madgwick | Peer::Mahony => built::run_ahrs_crate(trial, which, use_mag),
        Peer::Vqf => built::run_vqf(trial, use_mag),
    })
}

#[cfg(not(feature = "peers"))]
pub fn run_peer(_trial: &Trial, _which: Peer, _use_mag: bool) -> Option<Vec<UnitQuaternion<f64>>> {
    None
}

#[cfg(feature = "peers")]
mod built {
    use ahrs::Ahrs;
    use nalgebra::{Rotation3, UnitQuaternion};

    use super::{Peer, Trial};
    use crate::clock::Micros;
    use crate::firmware::dcm::Dcm;
    use crate::imu_eval::{G, ned_to_enu, nwu_to_enu};

    /// Madgwick or Mahony, started at the attitude the first sample shows (as ours is).
    pub(super) fn run_ahrs_crate(
        trial: &Trial,
        which: Peer,
        use_mag: bool,
    ) -> Vec<UnitQuaternion<f64>> {
        let dt = sample_period(trial);
        let start = initial_nwu(trial, use_mag);
        let to_enu = nwu_to_enu();
        let mut out = Vec::with_capacity(trial.t.len());
        let mut madgwick = ahrs::Madgwick::new_with_quat(dt, 0.12, start);
        let mut mahony = ahrs::Mahony::new_with_quat(dt, 0.74, 0.0012, start);
        for i in 0..trial.t.len() {
            let (g, a, m) = (&trial.gyr[i], &trial.acc[i], &trial.mag[i]);
            let f: &mut dyn Ahrs<f64> = if which == Peer::Madgwick {
                &mut madgwick
            } else {
                &mut mahony
            };
            let q = if use_mag {
                f.update(g, a, m).copied()
            } else {
                f.update_imu(g, a).copied()
            };
            let q = q.unwrap_or_else(|_| *f.update_gyro(g));
            out.push(to_enu * q);
        }
        out
    }

    /// VQF with its defaults. Its earth frame is ENU, the benchmark's: no conversion. It
    /// starts from identity and, like ours, sets its attitude from the first samples.
    pub(super) fn run_vqf(trial: &Trial, use_mag: bool) -> Vec<UnitQuaternion<f64>> {
        let dt = sample_period(trial);
        let mut f = vqf_rs::VQF::new(dt, None, None, None);
        let mut out = Vec::with_capacity(trial.t.len());
        for i in 0..trial.t.len() {
            let (g, a, m) = (&trial.gyr[i], &trial.acc[i], &trial.mag[i]);
            f.update(
                [g.x, g.y, g.z],
                [a.x, a.y, a.z],
                use_mag.then_some([m.x, m.y, m.z]),
            );
            let q = if use_mag { f.quat_9d() } else { f.quat_6d() };
            out.push(UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                q.0, q.1, q.2, q.3,
            )));
        }
        out
    }

    /// The attitude the first sample shows, sensor-to-NWU (for the `ahrs` crate's start).
    fn initial_nwu(trial: &Trial, use_mag: bool) -> UnitQuaternion<f64> {
        let mut d = Dcm::new(0.0, 0.0, 0.0, 0.0);
        d.initialise(
            &(trial.acc[0] / G),
            use_mag.then_some(&trial.mag[0]),
            Micros::ZERO,
        );
        let ned =
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*d.rotation()));
        nwu_to_enu().inverse() * ned_to_enu() * ned
    }

    /// Mean sample period of a trial, s.
    fn sample_period(trial: &Trial) -> f64 {
        if trial.t.len() > 1 {
            (trial.t[trial.t.len() - 1] - trial.t[0]) / (trial.t.len() - 1) as f64
        } else {
            1.0 / 285.714
        }
    }
}
