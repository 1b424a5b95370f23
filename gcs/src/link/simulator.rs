//! The embedded simulator as a port (the `simulator` feature): the vehicle crate runs
//! in a thread of the station's process.

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use hexa_sim::clock::Micros;
use hexa_sim::faults::Fault;
use hexa_sim::onboard::gestures::GestureModel;
use hexa_sim::transport::{self, PipeEnd, Port as _};
use hexa_sim::{Vehicle, VehicleConfig};

use super::camera_bridge::CameraBridge;
use super::port::{Connector, StationPort};
use crate::camera::CameraFeed;
use crate::gestures::{OperatorFeed, OperatorRequest, OperatorSnapshot, VerdictDetail};

/// The embedded simulator: a vehicle in a thread of its own, in real time, talking
/// through an in-process pipe — the same bytes a serial line would carry.
pub struct SimulatorConnector {
    config: VehicleConfig,
    /// Where the vehicle's camera frames go for the Camera panel (the producer end:
    /// the vehicle thread publishes, the panel draws).
    camera: CameraFeed,
    /// The Gestures panel's slot: the tracker's skeleton and the recogniser's verdict
    /// out, the operator's buttons in.
    operator: OperatorFeed,
    running: Option<(Arc<AtomicBool>, std::thread::JoinHandle<()>)>,
}

impl SimulatorConnector {
    pub fn new(config: VehicleConfig) -> SimulatorConnector {
        SimulatorConnector::with_camera(config, CameraFeed::new())
    }

    /// A simulator whose camera frames go to `camera`.
    pub fn with_camera(config: VehicleConfig, camera: CameraFeed) -> SimulatorConnector {
        SimulatorConnector {
            config,
            camera,
            operator: OperatorFeed::new(),
            running: None,
        }
    }

    /// The same simulator with its operator's skeletons and requests through `operator`.
    pub fn with_operator(mut self, operator: OperatorFeed) -> SimulatorConnector {
        self.operator = operator;
        self
    }

    /// The producer end of the operator feed.
    pub fn operator(&self) -> &OperatorFeed {
        &self.operator
    }

    /// The producer end of the camera feed.
    pub fn camera(&self) -> &CameraFeed {
        &self.camera
    }
}

impl Drop for SimulatorConnector {
    fn drop(&mut self) {
        if let Some((stop, thread)) = self.running.take() {
            stop.store(true, Ordering::Relaxed);
            let _ = thread.join();
        }
    }
}

struct PipePort(PipeEnd);

impl StationPort for PipePort {
    fn read_timeout(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        self.0.read_timeout(buf, timeout)
    }

    fn write_all(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.0.send(bytes)
    }
}

impl Connector for SimulatorConnector {
    fn open(&mut self) -> io::Result<Box<dyn StationPort>> {
        if let Some((stop, thread)) = self.running.take() {
            stop.store(true, Ordering::Relaxed);
            let _ = thread.join();
        }
        let mut vehicle =
            Vehicle::new(&self.config).map_err(|e| io::Error::other(e.to_string()))?;
        // The embedded vehicle has an operator in front of its Kinect (the Gestures
        // panel's buttons make them gesture) and the shipped model.
        let model = GestureModel::shipped().map_err(|e| io::Error::other(e.to_string()))?;
        vehicle.enable_gestures(model);
        let mut bridge = OperatorBridge {
            feed: self.operator.clone(),
            published: None,
        };
        let (mut vehicle_end, station_end) = transport::pipe();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let camera = self.camera.clone();
        let thread = std::thread::Builder::new()
            .name("hexa-sim".into())
            .spawn(move || {
                let mut camera = CameraBridge::new(camera);
                let observe = |v: &mut Vehicle| {
                    camera.exchange(v);
                    bridge.step(v);
                };
                if let Err(e) =
                    transport::run_observed(&mut vehicle, &mut vehicle_end, &s, 1.0, observe)
                {
                    log::info!("simulator stopped: {e}");
                }
            })?;
        self.running = Some((stop, thread));
        Ok(Box::new(PipePort(station_end)))
    }

    fn describe(&self) -> String {
        "simulator".into()
    }
}

/// The vehicle side of the Gestures panel, run on the simulator's thread.
struct OperatorBridge {
    feed: OperatorFeed,
    /// The time of the frame published last.
    published: Option<Micros>,
}

impl OperatorBridge {
    /// Take the panel's requests; publish the tracker's newest frame once.
    fn step(&mut self, v: &mut Vehicle) {
        for r in self.feed.take_requests() {
            match r {
                OperatorRequest::Perform(g) => {
                    if !v.perform_gesture(g) {
                        log::warn!("gesture {}: the simulator has no operator", g.label());
                    }
                }
                OperatorRequest::Noise { seconds } => v.apply_fault(Fault::SkeletonNoise(seconds)),
            }
        }
        if let Some(s) = self.snapshot(v) {
            self.feed.publish(s);
        }
    }

    fn snapshot(&mut self, v: &Vehicle) -> Option<OperatorSnapshot> {
        let seen = v.seen_skeleton()?;
        if self.published == Some(seen.t) {
            return None;
        }
        self.published = Some(seen.t);
        let count = |n: usize| u8::try_from(n).unwrap_or(u8::MAX);
        let verdict = seen.verdict.map(|r| VerdictDetail {
            classes: r.classes,
            probabilities: r.probabilities.iter().map(|p| *p as f32).collect(),
            human: r.human,
            human_frames: count(r.human_frames),
            sampled_frames: count(r.sampled_frames),
        });
        Some(OperatorSnapshot {
            t: seen.t.as_secs_f64(),
            joints: seen.joints,
            performing: seen.operator_cue.to_owned(),
            noise: seen.noisy,
            verdict,
        })
    }
}
