//! Between the embedded simulator's vehicle and the Camera panel: each new frame the
//! onboard computer processed becomes a [`CameraSnapshot`] in the [`CameraFeed`], and
//! the panel's scene-fault requests become faults of the vehicle. Runs on the vehicle's
//! thread between steps, so the window's frame rate never touches the simulation.

use std::sync::Arc;

use hexa_sim::Vehicle;
use hexa_sim::faults::Fault;

use crate::camera::{CameraFeed, CameraSnapshot, FaultRequest, SceneFault};

pub struct CameraBridge {
    feed: CameraFeed,
    /// The onboard computer's frame count last published.
    published: u64,
}

impl CameraBridge {
    pub fn new(feed: CameraFeed) -> CameraBridge {
        CameraBridge { feed, published: 0 }
    }

    /// Apply the panel's fault requests, then publish the newest frame if it is new.
    pub fn exchange(&mut self, vehicle: &mut Vehicle) {
        for r in self.feed.take_requests() {
            let f = vehicle_fault(r);
            log::info!("camera panel: fault {f}");
            vehicle.apply_fault(f);
        }
        if let Some(s) = self.snapshot(vehicle) {
            self.feed.publish(s);
        }
    }

    /// The newest processed frame as a snapshot, if there is one not yet published.
    fn snapshot(&mut self, vehicle: &Vehicle) -> Option<CameraSnapshot> {
        let seen = vehicle.seen_frame()?;
        if seen.seq == self.published {
            return None;
        }
        self.published = seen.seq;
        let mut s = match CameraSnapshot::new(
            seen.width as u32,
            seen.height as u32,
            Arc::from(seen.rgb),
            Arc::from(seen.mask()),
            seen.exposed.as_secs_f64(),
        ) {
            Ok(s) => s,
            Err(e) => {
                log::warn!("camera panel: {e}");
                return None;
            }
        };
        s.pipeline_ms = seen.pipeline.as_secs_f32() * 1e3;
        s.area_px = seen.area_px;
        s.bbox = seen.bbox.map(|(a, b, c, d)| [a, b, c, d]);
        s.depth_m = seen.depth_m.map(|d| d as f32);
        s.centre_px = seen.centre_px.map(|(x, y)| [x as f32, y as f32]);
        Some(s)
    }
}

/// The vehicle's fault for a panel toggle, at the value the panel shows on hover.
pub fn vehicle_fault(r: FaultRequest) -> Fault {
    let value = r.fault.value(r.on);
    match r.fault {
        SceneFault::Lighting => Fault::Lighting(value),
        SceneFault::Distractor => Fault::Distractor(r.on),
        SceneFault::CameraNoise => Fault::CameraNoise(value),
        SceneFault::TargetOccluded => Fault::TargetOccluded(value),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The panel's hover names the command-line fault (`NAME=VALUE`); the toggle applies
    /// exactly that fault.
    #[test]
    fn every_toggle_applies_the_fault_its_hover_names() {
        for fault in SceneFault::ALL {
            for on in [true, false] {
                let applied = vehicle_fault(FaultRequest { fault, on });
                let hover = format!("{}={}", fault.name(), fault.value(on));
                assert_eq!(
                    Fault::parse(fault.name(), &fault.value(on).to_string()),
                    Ok(applied),
                    "{hover}"
                );
                assert_eq!(applied.to_string(), hover);
            }
        }
    }
}
