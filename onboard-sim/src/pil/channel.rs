//! The host's end of the exchange with QEMU: the board's UART on the emulator's stdio,
//! and — when the host asks for it — two FIFOs the image reaches through semihosting
//! (`hexa_firmware::pil::Channel`).
//!
//! One thread, no hop: `poll` waits on the emulator's stdout and the FIFO together, so
//! an answer is read the moment QEMU writes it, and the emulator's exit (its stdout
//! closing) or a panic text on the UART is seen while waiting on the FIFO.

use std::collections::VecDeque;
use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::AsFd;
use std::path::PathBuf;
use std::process::{ChildStdin, ChildStdout};
use std::time::{Duration, Instant};

use hexa_firmware::pil::{self, Channel, Deframed, Deframer};
use nix::poll::{PollFd, PollFlags, PollTimeout, poll};

use super::{PilError, TamperKind};

/// Most of the MCU's text outside frames kept for an error message.
const MAX_NOISE: usize = 512;

/// The FIFOs of the semihosting channel, in a directory of their own that is QEMU's
/// working directory (the image opens them by relative name).
pub(super) struct Fifos {
    pub dir: PathBuf,
    to_fc: File,
    from_fc: File,
}

impl Fifos {
    /// Make the directory and the two FIFOs, and open both ends read-write: on Linux
    /// that returns at once (no peer needed), so neither our open nor QEMU's — made
    /// inside the emulator's big lock — ever blocks, and a FIFO never reads as ended
    /// while this host holds it.
    pub fn create() -> std::io::Result<Fifos> {
        let base = std::env::temp_dir();
        let mut dir = None;
        for n in 0..100u32 {
            let d = base.join(format!("hexa-pil-{}-{n}", std::process::id()));
            match std::fs::create_dir(&d) {
                Ok(()) => {
                    dir = Some(d);
                    break;
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
        let dir = dir.ok_or_else(|| std::io::Error::other("no free directory for the FIFOs"))?;
        let fifo = |name: &[u8]| -> std::io::Result<File> {
            let name = std::str::from_utf8(name.strip_suffix(&[0]).unwrap_or(name))
                .map_err(std::io::Error::other)?;
            let path = dir.join(name);
            nix::unistd::mkfifo(
                &path,
                nix::sys::stat::Mode::S_IRUSR | nix::sys::stat::Mode::S_IWUSR,
            )
            .map_err(std::io::Error::from)?;
            std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .open(&path)
        };
        let made = (|| {
            Ok::<_, std::io::Error>((
                fifo(pil::SEMIHOSTING_TO_FC)?,
                fifo(pil::SEMIHOSTING_FROM_FC)?,
            ))
        })();
        match made {
            Ok((to_fc, from_fc)) => Ok(Fifos {
                dir,
                to_fc,
                from_fc,
            }),
            Err(e) => {
                let _ = std::fs::remove_dir_all(&dir);
                Err(e)
            }
        }
    }
}

impl Drop for Fifos {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Bytes read from one source and not yet deframed, with the source's deframer.
#[derive(Default)]
struct Inbox {
    bytes: VecDeque<u8>,
    deframer: Deframer,
    /// Bytes of the frame being assembled (for "stopped after K bytes of a frame").
    in_frame: usize,
    /// Bytes skipped outside frames since the last frame.
    stray: usize,
}

impl Inbox {
    /// Deframe what was read; a frame's payload if one completed.
    fn next_frame(&mut self, noise: &mut Vec<u8>) -> Result<Option<Vec<u8>>, PilError> {
        while let Some(b) = self.bytes.pop_front() {
            let skipped = self.deframer.skipped;
            let step = self.deframer.push(b);
            if self.deframer.skipped != skipped {
                self.stray += 1;
                if noise.len() >= MAX_NOISE {
                    noise.remove(0);
                }
                noise.push(b);
            }
            match step {
                Deframed::Pending => {
                    self.in_frame = if self.deframer.skipped == skipped {
                        self.in_frame + 1
                    } else {
                        0
                    }
                }
                Deframed::BadCrc => {
                    return Err(PilError::Damaged {
                        tick: 0,
                        what: "an answer from the flight controller arrived damaged (its checksum does not match)".into(),
                    });
                }
                Deframed::Frame => {
                    self.in_frame = 0;
                    return Ok(Some(self.deframer.payload().to_vec()));
                }
            }
        }
        Ok(None)
    }
}

/// What a wait for a frame ended with.
pub(super) enum Got {
    /// A frame's payload, from the active channel.
    Frame(Vec<u8>),
    /// A frame on the UART while semihosting is active: the image refusing the switch.
    UartFrame(Vec<u8>),
}

pub(super) struct Pipes {
    stdin: ChildStdin,
    stdout: ChildStdout,
    pub fifos: Option<Fifos>,
    pub active: Channel,
    uart: Inbox,
    fifo: Inbox,
    /// Text outside frames on the UART (a panic or fault report).
    noise: Vec<u8>,
    /// Bytes of the awaited answer read so far (where a test's tamper strikes).
    answer_bytes: usize,
    pub bytes_to_fc: u64,
    pub bytes_from_fc: u64,
}

impl Pipes {
    pub fn new(stdin: ChildStdin, stdout: ChildStdout, fifos: Option<Fifos>) -> Pipes {
        Pipes {
            stdin,
            stdout,
            fifos,
            active: Channel::Uart,
            uart: Inbox::default(),
            fifo: Inbox::default(),
            noise: Vec::new(),
            answer_bytes: 0,
            bytes_to_fc: 0,
            bytes_from_fc: 0,
        }
    }

    /// What the MCU printed outside frames, for an error.
    pub fn said(&self) -> String {
        String::from_utf8_lossy(&self.noise).trim().to_owned()
    }

    /// Send one frame on the active channel (a test's tamper may damage it first).
    pub fn send(&mut self, frame: &[u8], tamper: Option<TamperKind>) -> Result<(), PilError> {
        let mut bytes = frame.to_vec();
        match tamper {
            Some(TamperKind::CorruptToFc) => {
                let mid = bytes.len() / 2;
                bytes[mid] ^= 0x5A;
            }
            Some(TamperKind::TruncateToFc) => bytes.truncate(frame.len() / 2),
            _ => {}
        }
        // One write per frame: a FIFO write of up to 4 KiB is never split.
        match (&mut self.fifos, self.active) {
            (Some(f), Channel::Semihosting) => f.to_fc.write_all(&bytes)?,
            _ => {
                self.stdin.write_all(&bytes)?;
                self.stdin.flush()?;
            }
        }
        self.bytes_to_fc += bytes.len() as u64;
        Ok(())
    }

    /// Wait up to `timeout` for the next frame on the active channel.
    pub fn receive(
        &mut self,
        timeout: Duration,
        tamper: Option<TamperKind>,
    ) -> Result<Got, PilError> {
        let deadline = Instant::now() + timeout;
        self.answer_bytes = 0;
        loop {
            let semihosting = self.active == Channel::Semihosting;
            if let Some(payload) = self.uart.next_frame(&mut self.noise)? {
                if semihosting {
                    return Ok(Got::UartFrame(payload));
                }
                let stray = std::mem::take(&mut self.uart.stray);
                if stray > 0 {
                    return Err(PilError::Damaged {
                        tick: 0,
                        what: format!("{stray} stray bytes on the UART before the answer"),
                    });
                }
                return Ok(Got::Frame(payload));
            }
            if semihosting {
                if let Some(payload) = self.fifo.next_frame(&mut Vec::new())? {
                    return Ok(Got::Frame(payload));
                }
                // The FIFO carries nothing but frames: a stray byte is damage, not text.
                if self.fifo.stray > 0 {
                    return Err(PilError::Damaged {
                        tick: 0,
                        what: "bytes outside any frame on the semihosting channel".into(),
                    });
                }
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                let partial = if semihosting {
                    self.fifo.in_frame
                } else {
                    self.uart.in_frame
                };
                return Err(PilError::Timeout {
                    tick: 0,
                    after: timeout,
                    said: self.said(),
                    partial,
                });
            }
            self.wait(left, tamper)?;
        }
    }

    /// Block until either source has bytes (or `left` passes), and read them.
    fn wait(&mut self, left: Duration, tamper: Option<TamperKind>) -> Result<(), PilError> {
        let ms = u16::try_from(left.as_millis().clamp(1, 1000)).unwrap_or(1000);
        let (uart_ready, fifo_ready) = {
            let mut fds = vec![PollFd::new(self.stdout.as_fd(), PollFlags::POLLIN)];
            if let Some(f) = &self.fifos {
                fds.push(PollFd::new(f.from_fc.as_fd(), PollFlags::POLLIN));
            }
            match poll(&mut fds, PollTimeout::from(ms)) {
                Ok(_) => {}
                Err(nix::errno::Errno::EINTR) => return Ok(()),
                Err(e) => return Err(PilError::Io(e.into())),
            }
            let ready = |i: usize| {
                fds.get(i).and_then(|fd| fd.revents()).is_some_and(|r| {
                    r.intersects(PollFlags::POLLIN | PollFlags::POLLHUP | PollFlags::POLLERR)
                })
            };
            (ready(0), ready(1))
        };
        let mut buf = [0u8; 4096];
        if uart_ready {
            let n = self.stdout.read(&mut buf)?;
            if n == 0 {
                return Err(PilError::Exited { said: self.said() });
            }
            let keep = if self.active == Channel::Uart {
                self.bytes_from_fc += n as u64;
                self.tamper_answer(&mut buf[..n], tamper);
                self.answer_kept(n, tamper)
            } else {
                n
            };
            self.uart.bytes.extend(&buf[..n.min(keep)]);
        }
        if fifo_ready && let Some(f) = &mut self.fifos {
            let n = f.from_fc.read(&mut buf)?;
            self.bytes_from_fc += n as u64;
            self.tamper_answer(&mut buf[..n], tamper);
            let n = n.min(self.answer_kept(n, tamper));
            self.fifo.bytes.extend(&buf[..n]);
        }
        Ok(())
    }

    /// A test's tamper on the answer: one byte of its payload flipped.
    fn tamper_answer(&mut self, bytes: &mut [u8], tamper: Option<TamperKind>) {
        if tamper == Some(TamperKind::CorruptFromFc) {
            // The sixth byte of the answer: inside the payload of any frame.
            if let Some(b) = 5usize
                .checked_sub(self.answer_bytes)
                .and_then(|i| bytes.get_mut(i))
            {
                *b ^= 0x5A;
            }
        }
    }

    /// How many of `n` fresh bytes of the answer a test's truncating tamper lets
    /// through (the first 8 of the answer), and the count moved on.
    fn answer_kept(&mut self, n: usize, tamper: Option<TamperKind>) -> usize {
        let before = self.answer_bytes;
        self.answer_bytes += n;
        if tamper == Some(TamperKind::TruncateFromFc) {
            8usize.saturating_sub(before)
        } else {
            n
        }
    }
}
