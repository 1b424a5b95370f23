//! The embedded simulator as a port (the `simulator` feature): the vehicle crate runs
//! in a thread of the station's process.

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use hexa_sim::transport::{self, PipeEnd, Port as _};
use hexa_sim::{Vehicle, VehicleConfig};

use super::port::{Connector, StationPort};
use crate::camera::CameraFeed;

/// The embedded simulator: a vehicle in a thread of its own, in real time, talking
/// through an in-process pipe — the same bytes a serial line would carry.
pub struct SimulatorConnector {
    config: VehicleConfig,
    /// Where the vehicle's camera frames go for the Camera panel (the producer end:
    /// the vehicle thread publishes, the panel draws).
    camera: CameraFeed,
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
            running: None,
        }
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
        let (mut vehicle_end, station_end) = transport::pipe();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let thread = std::thread::Builder::new()
            .name("hexa-sim".into())
            .spawn(move || {
                if let Err(e) = transport::run_realtime(&mut vehicle, &mut vehicle_end, &s) {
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
