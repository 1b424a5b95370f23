//! Between the embedded simulator's vehicle and the Camera panel: each new frame the
//! onboard computer processed becomes a [`CameraSnapshot`] in the [`CameraFeed`], and
//! the panel's scene-fault requests become faults of the vehicle. Runs on the vehicle's
//! thread between steps, so the window's frame rate never touches the simulation.

use std::sync::Arc;

use hexa_sim::Vehicle;
use hexa_sim::faults::Fault;

use crate::camera::{CameraFeed, CameraSnapshot};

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
        for r in self.feed.take_fault_requests() {
            match Fault::parse(r.name, &r.value.to_string()) {
                Ok(f) => {
                    log::info!("camera panel: fault {f}");
                    vehicle.apply_fault(f);
                }
                Err(e) => log::warn!("camera panel: {e}"),
            }
        }
        if let Some(s) = self.snapshot(vehicle) {
            self.feed.publish(s);
        }
    }

    /// The newest processed frame as a snapshot, if there is one not yet published.
    fn snapshot(&mut self, vehicle: &Vehicle) -> Option<CameraSnapshot> {
        let vision = vehicle.onboard().vision();
        let last = vision.last()?;
        if last.seq == self.published {
            return None;
        }
        self.published = last.seq;
        let f = &last.frame;
        let mask: Arc<[u8]> = match last.result {
            Some(_) => Arc::from(vision.mask()),
            None => Arc::from(vec![0u8; f.width * f.height]),
        };
        let mut s = match CameraSnapshot::new(
            f.width as u32,
            f.height as u32,
            Arc::from(f.rgb.as_slice()),
            mask,
            last.exposed.as_secs_f64(),
        ) {
            Ok(s) => s,
            Err(e) => {
                log::warn!("camera panel: {e}");
                return None;
            }
        };
        s.pipeline_ms = last.pipeline.as_secs_f32() * 1e3;
        if let Some(r) = last.result {
            s.area_px = r.area_px;
            s.bbox = r.blob_bbox.map(|(a, b, c, d)| [a, b, c, d]);
            s.depth_m = r.detection.map(|d| d.depth_m as f32);
            s.centre_px = r.detection.map(|d| [d.px as f32, d.py as f32]);
        }
        Some(s)
    }
}
