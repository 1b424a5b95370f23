//! The host's end of the exchange with QEMU: the board's UART on the emulator's stdio,
//! and — when the host asks for it — two FIFOs the image reaches through semihosting
//! (`hexa_firmware::pil::Channel`).
//!
//! One thread, no hop: `poll` waits on the emulator's stdout and the FIFO together, so
//! an answer is read the moment QEMU writes it, and the emulator's exit (its stdout
//! closing) or a panic's text on the UART ends the wait at once.

use std::collections::VecDeque;
use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::AsFd;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use hexa_firmware::pil::{self, Channel, Deframed, Deframer};
use nix::poll::{PollFd, PollFlags, PollTimeout, poll};

use super::{PilError, TamperKind};

/// Most of the MCU's text outside frames kept for an error message.
const MAX_NOISE: usize = 512;
/// How long text outside frames may run before it is taken for what it is: a panic or
/// fault report (sent in one go), not the start of a late answer.
const NOISE_GRACE: Duration = Duration::from_millis(200);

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
            let mode = nix::sys::stat::Mode::S_IRUSR | nix::sys::stat::Mode::S_IWUSR;
            nix::unistd::mkfifo(&path, mode).map_err(std::io::Error::from)?;
            std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .open(&path)
        };
        let made = fifo(pil::SEMIHOSTING_TO_FC)
            .and_then(|to_fc| Ok((to_fc, fifo(pil::SEMIHOSTING_FROM_FC)?)));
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
    /// Bytes of the frame being assembled (for "stopped after K bytes").
    in_frame: usize,
    /// Bytes skipped outside frames since the last frame.
    stray: usize,
}

/// A frame's payload, and how many stray bytes came before it.
type Framed = (Vec<u8>, usize);

impl Inbox {
    /// Deframe what was read; a frame's payload if one completed.
    fn next_frame(&mut self, noise: &mut Vec<u8>) -> Result<Option<Framed>, PilError> {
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
                    self.in_frame = if self.deframer.in_frame() {
                        self.in_frame + 1
                    } else {
                        0
                    }
                }
                Deframed::BadCrc => {
                    return Err(damaged(
                        "an answer from the flight controller arrived damaged (its checksum \
                         does not match)",
                    ));
                }
                Deframed::Frame => {
                    self.in_frame = 0;
                    let stray = std::mem::take(&mut self.stray);
                    return Ok(Some((self.deframer.payload().to_vec(), stray)));
                }
            }
        }
        Ok(None)
    }
}

fn damaged(what: &str) -> PilError {
    PilError::Damaged {
        tick: 0,
        what: what.into(),
    }
}

/// What a wait for a frame ended with.
pub(super) enum Got {
    /// A frame's payload, from the active channel.
    Frame(Vec<u8>),
    /// A frame on the UART while semihosting is active: the image refusing the switch,
    /// or saying its channel failed.
    UartFrame(Vec<u8>),
}

pub(super) struct Pipes {
    /// The emulator's stdin and stdout: the board's first UART.
    stdin: File,
    stdout: File,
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
    pub fn new(stdin: File, stdout: File, fifos: Option<Fifos>) -> Pipes {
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
        // One write per frame: a FIFO write of up to 4 KiB is never split, and the
        // image reads it in one trap.
        let written = match (&mut self.fifos, self.active) {
            (Some(f), Channel::Semihosting) => f.to_fc.write_all(&bytes),
            _ => self
                .stdin
                .write_all(&bytes)
                .and_then(|()| self.stdin.flush()),
        };
        match written {
            Ok(()) => {}
            // The emulator is gone: say that, with what it said, not "broken pipe".
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
                return Err(PilError::Exited { said: self.said() });
            }
            Err(e) => return Err(e.into()),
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
        let skipped_before = self.uart.deframer.skipped;
        let mut noise_since: Option<Instant> = None;
        loop {
            let semihosting = self.active == Channel::Semihosting;
            if let Some((payload, stray)) = self.uart.next_frame(&mut self.noise)? {
                if semihosting {
                    return Ok(Got::UartFrame(payload));
                }
                if stray > 0 {
                    return Err(PilError::Damaged {
                        tick: 0,
                        what: format!("{stray} stray bytes on the UART before the answer"),
                    });
                }
                return Ok(Got::Frame(payload));
            }
            if semihosting && let Some((payload, stray)) = self.fifo.next_frame(&mut Vec::new())? {
                // The FIFO carries nothing but frames: a stray byte is damage, not text.
                if stray > 0 {
                    return Err(damaged(
                        "bytes outside any frame on the semihosting channel",
                    ));
                }
                return Ok(Got::Frame(payload));
            }
            // Text outside frames, and no frame after it: a panic or a fault report.
            if self.uart.deframer.skipped != skipped_before && self.uart.in_frame == 0 {
                let since = *noise_since.get_or_insert_with(Instant::now);
                if since.elapsed() >= NOISE_GRACE {
                    return Err(PilError::Crashed {
                        tick: 0,
                        said: self.said(),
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
            let wait = if noise_since.is_some() {
                left.min(NOISE_GRACE / 4)
            } else {
                left
            };
            self.wait(wait, tamper)?;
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
                self.tamper_answer(&mut buf[..n], tamper)
            } else {
                n
            };
            self.uart.bytes.extend(&buf[..keep]);
        }
        if fifo_ready && let Some(f) = &mut self.fifos {
            let n = f.from_fc.read(&mut buf)?;
            self.bytes_from_fc += n as u64;
            let keep = self.tamper_answer(&mut buf[..n], tamper);
            self.fifo.bytes.extend(&buf[..keep]);
        }
        Ok(())
    }

    /// A test's tamper on the answer's bytes as they arrive: the sixth byte flipped (in
    /// an `Out`'s payload), or all but the first 8 dropped. How many bytes to keep.
    fn tamper_answer(&mut self, bytes: &mut [u8], tamper: Option<TamperKind>) -> usize {
        let before = self.answer_bytes;
        self.answer_bytes += bytes.len();
        match tamper {
            Some(TamperKind::CorruptFromFc) => {
                if let Some(b) = 5usize.checked_sub(before).and_then(|i| bytes.get_mut(i)) {
                    *b ^= 0x5A;
                }
                bytes.len()
            }
            Some(TamperKind::TruncateFromFc) => 8usize.saturating_sub(before).min(bytes.len()),
            _ => bytes.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pipes on two OS pipes: what the test writes to `mcu` arrives as the UART's
    /// bytes, and the host's writes go to `sent`.
    fn rig(semihosting: bool) -> (Pipes, File, File) {
        let (stdout_r, stdout_w) = nix::unistd::pipe().unwrap();
        let (stdin_r, stdin_w) = nix::unistd::pipe().unwrap();
        let fifos = semihosting.then(|| Fifos::create().unwrap());
        let mut p = Pipes::new(File::from(stdin_w), File::from(stdout_r), fifos);
        if semihosting {
            p.active = Channel::Semihosting;
        }
        (p, File::from(stdout_w), File::from(stdin_r))
    }

    fn framed(payload: &[u8]) -> Vec<u8> {
        let mut f = [0u8; pil::MAX_FRAME];
        let n = pil::frame(payload, &mut f).unwrap();
        f[..n].to_vec()
    }

    const SHORT: Duration = Duration::from_millis(300);

    #[test]
    fn a_clean_frame_on_the_uart_is_taken() {
        let (mut p, mut mcu, _sent) = rig(false);
        mcu.write_all(&framed(b"Xhello")).unwrap();
        match p.receive(SHORT, None) {
            Ok(Got::Frame(payload)) => assert_eq!(payload, b"Xhello"),
            _ => panic!("no frame"),
        }
    }

    #[test]
    fn stray_bytes_before_an_answer_are_damage() {
        let (mut p, mut mcu, _sent) = rig(false);
        let mut bytes = b"zz".to_vec();
        bytes.extend(framed(b"Xhello"));
        mcu.write_all(&bytes).unwrap();
        let e = p.receive(SHORT, None).err().expect("refused");
        assert!(e.to_string().contains("2 stray bytes"), "{e}");
    }

    #[test]
    fn a_damaged_answer_is_caught() {
        let (mut p, mut mcu, _sent) = rig(false);
        let mut bytes = framed(b"Xhello");
        bytes[3] ^= 1;
        mcu.write_all(&bytes).unwrap();
        let e = p.receive(SHORT, None).err().expect("refused");
        assert!(e.to_string().contains("arrived damaged"), "{e}");
    }

    #[test]
    fn a_truncated_answer_times_out_with_its_length() {
        let (mut p, mut mcu, _sent) = rig(false);
        mcu.write_all(&framed(b"Xhello")[..5]).unwrap();
        match p.receive(SHORT, None) {
            Err(PilError::Timeout { partial, .. }) => assert_eq!(partial, 5),
            _ => panic!("not a timeout"),
        }
    }

    #[test]
    fn a_panic_on_the_uart_ends_the_wait_on_semihosting() {
        let (mut p, mut mcu, _sent) = rig(true);
        mcu.write_all(b"\r\nPANIC: at server.rs:1\r\n").unwrap();
        let started = Instant::now();
        match p.receive(Duration::from_secs(20), None) {
            Err(PilError::Crashed { said, .. }) => assert!(said.contains("PANIC"), "{said}"),
            _ => panic!("not a crash"),
        }
        assert!(
            started.elapsed() < Duration::from_secs(2),
            "did not wait for the timeout"
        );
    }

    #[test]
    fn garbage_on_the_fifo_is_damage_even_before_a_whole_frame() {
        let (mut p, _mcu, _sent) = rig(true);
        let mut bytes = b"?".to_vec();
        bytes.extend(framed(b"Xhello"));
        let fifos = p.fifos.as_mut().unwrap();
        fifos.from_fc.write_all(&bytes).unwrap();
        let e = p.receive(SHORT, None).err().expect("refused");
        assert!(e.to_string().contains("outside any frame"), "{e}");
    }

    #[test]
    fn a_frame_on_the_uart_after_the_switch_is_reported_as_such() {
        let (mut p, mut mcu, _sent) = rig(true);
        mcu.write_all(&framed(&[b'E', b'C', pil::code::CHANNEL]))
            .unwrap();
        assert!(matches!(p.receive(SHORT, None), Ok(Got::UartFrame(_))));
    }

    #[test]
    fn the_emulator_gone_is_said_either_way() {
        let (mut p, mcu, sent) = rig(false);
        drop(mcu);
        assert!(matches!(
            p.receive(SHORT, None),
            Err(PilError::Exited { .. })
        ));
        drop(sent);
        assert!(matches!(
            p.send(&framed(b"X"), None),
            Err(PilError::Exited { .. })
        ));
    }

    #[test]
    fn a_tamper_strikes_the_bytes_it_names() {
        let (mut p, _mcu, sent) = rig(false);
        let frame = framed(b"Xhello");
        p.send(&frame, Some(TamperKind::TruncateToFc)).unwrap();
        p.send(&frame, Some(TamperKind::CorruptToFc)).unwrap();
        drop(p);
        let mut got = Vec::new();
        let mut sent = sent;
        sent.read_to_end(&mut got).unwrap();
        assert_eq!(got.len(), frame.len() / 2 + frame.len());
        let corrupt = &got[frame.len() / 2..];
        assert_eq!(
            corrupt.iter().zip(&frame).filter(|(a, b)| a != b).count(),
            1
        );
    }
}
