//! A fake transport the tests can unplug and replug.
#![allow(dead_code)]

use std::collections::VecDeque;
use std::io;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use hexa_gcs::link::{Connector, StationPort};

#[derive(Default)]
pub struct Line {
    pub plugged: bool,
    pub to_station: VecDeque<u8>,
    pub from_station: Vec<u8>,
    pub opens: u32,
    /// Writes block while this is set (a port, or a USB adapter, that stopped taking them).
    pub writes_stalled: bool,
}

#[derive(Clone, Default)]
pub struct Fake(Arc<Mutex<Line>>);

impl Fake {
    pub fn with<R>(&self, f: impl FnOnce(&mut Line) -> R) -> R {
        let mut l = self.0.lock().unwrap_or_else(|p| p.into_inner());
        f(&mut l)
    }
}

struct FakePort(Fake);

impl StationPort for FakePort {
    fn read_timeout(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        let got = self.0.with(|l| {
            if !l.plugged {
                return Err(io::Error::new(io::ErrorKind::BrokenPipe, "unplugged"));
            }
            let n = buf.len().min(l.to_station.len());
            for b in buf.iter_mut().take(n) {
                *b = l.to_station.pop_front().unwrap_or(0);
            }
            Ok(n)
        })?;
        if got == 0 {
            std::thread::sleep(timeout);
        }
        Ok(got)
    }

    fn write_all(&mut self, bytes: &[u8]) -> io::Result<()> {
        while self.0.with(|l| l.writes_stalled && l.plugged) {
            std::thread::sleep(Duration::from_millis(2));
        }
        self.0.with(|l| {
            if !l.plugged {
                return Err(io::Error::new(io::ErrorKind::BrokenPipe, "unplugged"));
            }
            l.from_station.extend_from_slice(bytes);
            Ok(())
        })
    }
}

impl Connector for Fake {
    fn open(&mut self) -> io::Result<Box<dyn StationPort>> {
        self.with(|l| {
            if l.plugged {
                l.opens += 1;
                Ok(())
            } else {
                Err(io::Error::new(io::ErrorKind::NotFound, "no such device"))
            }
        })?;
        Ok(Box::new(FakePort(self.clone())))
    }

    fn describe(&self) -> String {
        "fake".into()
    }
}

impl Fake {
    /// A plugged-in fake and a station connected to it.
    pub fn connected_station() -> (Fake, hexa_gcs::station::Station) {
        let fake = Fake::default();
        fake.with(|l| l.plugged = true);
        let mut station = hexa_gcs::station::Station::new();
        station.connect_with(
            Box::new(fake.clone()),
            hexa_gcs::station::LinkTarget::Serial {
                path: "fake".into(),
                baud: 115_200,
            },
        );
        (fake, station)
    }

    pub fn sent_text(&self) -> String {
        self.with(|l| String::from_utf8_lossy(&l.from_station).into_owned())
    }
}
pub mod mavlink_rig;
