//! Ports the link thread can open: a serial device, the embedded simulator (with the
//! `simulator` feature), or (in tests) anything else that implements [`Connector`].

use std::io::{self, Read, Write};
use std::time::Duration;

#[cfg(feature = "simulator")]
pub use super::simulator::SimulatorConnector;

/// An open port.
pub trait StationPort: Send {
    /// Wait up to `timeout` for bytes; `Ok(0)` when none came. An error means the port
    /// is gone (unplugged, closed) and the link should reconnect.
    fn read_timeout(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize>;
    fn write_all(&mut self, bytes: &[u8]) -> io::Result<()>;
}

/// Opens a port, again and again if it fails.
pub trait Connector: Send {
    fn open(&mut self) -> io::Result<Box<dyn StationPort>>;
    fn describe(&self) -> String;
}

/// A serial device by path (a pty slave path works too).
pub struct SerialConnector {
    pub path: String,
    pub baud: u32,
}

struct SerialPort(Box<dyn serialport::SerialPort>);

impl StationPort for SerialPort {
    fn read_timeout(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        self.0.set_timeout(timeout).map_err(io::Error::other)?;
        match self.0.read(buf) {
            // A serial read that returns nothing at all means end of file: the device went.
            Ok(0) => Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                "the device closed",
            )),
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

    fn write_all(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.0.write_all(bytes)
    }
}

impl Connector for SerialConnector {
    fn open(&mut self) -> io::Result<Box<dyn StationPort>> {
        if !std::path::Path::new(&self.path).exists() {
            return Err(io::Error::new(
                io::ErrorKind::NotFound,
                format!("{} does not exist", self.path),
            ));
        }
        let port = serialport::new(&self.path, self.baud)
            .timeout(Duration::from_millis(5))
            .open()
            .map_err(|e| io::Error::other(format!("{}: {e}", self.path)))?;
        Ok(Box::new(SerialPort(port)))
    }

    fn describe(&self) -> String {
        format!("{} @ {}", self.path, self.baud)
    }
}

/// Serial ports the system lists (pseudo-terminals are never listed; type their path).
pub fn list_serial_ports() -> Vec<String> {
    match serialport::available_ports() {
        Ok(ports) => ports
            .into_iter()
            .map(|p| p.port_name)
            .filter(|p| !p.contains("/pts/"))
            .collect(),
        Err(e) => {
            log::debug!("listing serial ports: {e}");
            Vec::new()
        }
    }
}
