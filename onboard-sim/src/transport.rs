//! Where the vehicle's bytes go: a serial device, a pty the simulator opens itself, or
//! an in-process pipe (the station's embedded simulator). All carry the same bytes; on
//! each the vehicle runs in real time and its UART paces output at the baud.

use std::fs::File;
use std::io::{self, Read, Write};
use std::os::fd::AsFd;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, TryRecvError};

use crate::fc::FlightController;
use crate::vehicle::Vehicle;

/// A byte port the real-time loop can poll.
pub trait Port {
    /// Read what has arrived, without waiting long; `Ok(0)` when nothing has.
    fn read_some(&mut self, buf: &mut [u8]) -> io::Result<usize>;
    /// Send bytes; a port with no listener may drop them.
    fn send(&mut self, bytes: &[u8]) -> io::Result<()>;
}

/// A serial device through `serialport`.
pub struct SerialDevice(Box<dyn serialport::SerialPort>);

impl SerialDevice {
    pub fn open(path: &str, baud: u32) -> Result<SerialDevice, serialport::Error> {
        let port = serialport::new(path, baud)
            .timeout(Duration::from_millis(1))
            .open()?;
        Ok(SerialDevice(port))
    }
}

impl Port for SerialDevice {
    fn read_some(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match self.0.read(buf) {
            Ok(n) => Ok(n),
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut
                        | io::ErrorKind::WouldBlock
                        | io::ErrorKind::Interrupted
                ) =>
            {
                Ok(0)
            }
            Err(e) => Err(e),
        }
    }

    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.0.write_all(bytes)
    }
}

/// The master side of a pty pair the simulator opened; the slave's path is what a
/// station connects to. The slave is kept open here too, so the master never sees a
/// hang-up when a station closes and reopens it.
pub struct PtyHost {
    master: File,
    _slave: File,
    pub path: PathBuf,
}

impl PtyHost {
    pub fn open() -> io::Result<PtyHost> {
        use nix::fcntl::{FcntlArg, OFlag, fcntl};
        use nix::sys::termios::{self, SetArg};
        let pty = nix::pty::openpty(None, None).map_err(io::Error::from)?;
        for fd in [pty.master.as_fd(), pty.slave.as_fd()] {
            let mut t = termios::tcgetattr(fd).map_err(io::Error::from)?;
            termios::cfmakeraw(&mut t);
            termios::tcsetattr(fd, SetArg::TCSANOW, &t).map_err(io::Error::from)?;
        }
        let flags = fcntl(pty.master.as_fd(), FcntlArg::F_GETFL).map_err(io::Error::from)?;
        fcntl(
            pty.master.as_fd(),
            FcntlArg::F_SETFL(OFlag::from_bits_truncate(flags) | OFlag::O_NONBLOCK),
        )
        .map_err(io::Error::from)?;
        let path = nix::unistd::ttyname(pty.slave.as_fd()).map_err(io::Error::from)?;
        Ok(PtyHost {
            master: File::from(pty.master),
            _slave: File::from(pty.slave),
            path,
        })
    }
}

impl Port for PtyHost {
    fn read_some(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match self.master.read(buf) {
            Ok(n) => Ok(n),
            Err(e)
                if e.kind() == io::ErrorKind::WouldBlock
                    || e.kind() == io::ErrorKind::Interrupted =>
            {
                Ok(0)
            }
            Err(e) => Err(e),
        }
    }

    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        match self.master.write(bytes) {
            // A full pty buffer (nobody reading) loses bytes, as a radio would.
            Ok(_) => Ok(()),
            Err(e)
                if e.kind() == io::ErrorKind::WouldBlock
                    || e.kind() == io::ErrorKind::Interrupted =>
            {
                Ok(())
            }
            Err(e) => Err(e),
        }
    }
}

/// One end of an in-process byte pipe.
pub struct PipeEnd {
    rx: Receiver<Vec<u8>>,
    tx: Sender<Vec<u8>>,
    held: Vec<u8>,
}

/// A connected pair: what one end sends, the other reads.
pub fn pipe() -> (PipeEnd, PipeEnd) {
    let (a_tx, a_rx) = crossbeam_channel::unbounded();
    let (b_tx, b_rx) = crossbeam_channel::unbounded();
    (
        PipeEnd {
            rx: a_rx,
            tx: b_tx,
            held: Vec::new(),
        },
        PipeEnd {
            rx: b_rx,
            tx: a_tx,
            held: Vec::new(),
        },
    )
}

impl PipeEnd {
    /// Wait up to `timeout` for bytes.
    pub fn read_timeout(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        if self.held.is_empty() {
            match self.rx.recv_timeout(timeout) {
                Ok(v) => self.held = v,
                Err(crossbeam_channel::RecvTimeoutError::Timeout) => return Ok(0),
                Err(crossbeam_channel::RecvTimeoutError::Disconnected) => {
                    return Err(io::Error::new(
                        io::ErrorKind::BrokenPipe,
                        "the other end is gone",
                    ));
                }
            }
        }
        self.read_some(buf)
    }

    pub fn is_connected(&self) -> bool {
        !self.rx.is_empty() || self.tx.send(Vec::new()).is_ok()
    }
}

impl Port for PipeEnd {
    fn read_some(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        while self.held.is_empty() {
            match self.rx.try_recv() {
                Ok(v) => self.held = v,
                Err(TryRecvError::Empty) => return Ok(0),
                Err(TryRecvError::Disconnected) => {
                    return Err(io::Error::new(
                        io::ErrorKind::BrokenPipe,
                        "the other end is gone",
                    ));
                }
            }
        }
        let n = buf.len().min(self.held.len());
        buf[..n].copy_from_slice(&self.held[..n]);
        self.held.drain(..n);
        Ok(n)
    }

    fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        if bytes.is_empty() {
            return Ok(());
        }
        self.tx
            .send(bytes.to_vec())
            .map_err(|_| io::Error::new(io::ErrorKind::BrokenPipe, "the other end is gone"))
    }
}

/// Longest the vehicle steps between two visits to the port, wall time.
const SERVE_EVERY: Duration = Duration::from_millis(20);

/// Run `vehicle` in real time on `port` until `stop` is set or the port fails.
///
/// Every millisecond of wall time: read what arrived, step the simulation up to the
/// wall clock, send what the UART put on the wire.
pub fn run_realtime<F: FlightController>(
    vehicle: &mut Vehicle<F>,
    port: &mut dyn Port,
    stop: &AtomicBool,
) -> io::Result<()> {
    run_scaled(vehicle, port, stop, 1.0)
}

/// As [`run_realtime`], with simulated time running `speed` times faster than the
/// wall clock (tests that do not measure timing run the vehicle faster). The UART
/// paces in simulated time, so bytes per simulated second stay those of the baud.
pub fn run_scaled<F: FlightController>(
    vehicle: &mut Vehicle<F>,
    port: &mut dyn Port,
    stop: &AtomicBool,
    speed: f64,
) -> io::Result<()> {
    run_observed(vehicle, port, stop, speed, |_| {})
}

/// As [`run_scaled`], calling `observe` once a loop (about every millisecond of wall
/// time) between the steps: the embedded simulator hands camera frames to the station
/// and takes its scene-fault requests there, without a second thread on the vehicle.
pub fn run_observed<F: FlightController>(
    vehicle: &mut Vehicle<F>,
    port: &mut dyn Port,
    stop: &AtomicBool,
    speed: f64,
    mut observe: impl FnMut(&mut Vehicle<F>),
) -> io::Result<()> {
    let start = Instant::now();
    let sim_start = vehicle.now();
    let mut buf = [0u8; 4096];
    let mut out = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        loop {
            let n = port.read_some(&mut buf)?;
            if n == 0 {
                break;
            }
            vehicle.receive(&buf[..n]);
        }
        let target = sim_start.saturating_add_secs(start.elapsed().as_secs_f64() * speed);
        // After a stall (a suspended process) catch up at most a second at once, and
        // never for more than 20 ms of wall time without serving the port: a flight
        // controller slower than the wall clock (the MCU in QEMU) must still hear a
        // kill within a few tens of milliseconds, not after a second of catching up.
        let mut budget = (1000.0 * speed.max(1.0)) as u32;
        let serve_by = Instant::now() + SERVE_EVERY;
        while vehicle.now() < target && budget > 0 && Instant::now() < serve_by {
            vehicle.step();
            budget -= 1;
        }
        if let Some(why) = vehicle.fc().failure() {
            return Err(io::Error::other(format!(
                "the flight controller stopped: {why}"
            )));
        }
        vehicle.take_transmitted(&mut out);
        if !out.is_empty() {
            port.send(&out)?;
            out.clear();
        }
        observe(vehicle);
        std::thread::sleep(Duration::from_millis(1));
    }
    Ok(())
}
