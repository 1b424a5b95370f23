//! A station's end of a vehicle's pty, and a child that dies with the test.

#![allow(dead_code)]

use std::fs::{File, OpenOptions};
use std::os::fd::AsFd;
use std::process::Child;

/// Kills the child when the test ends, also when it fails.
pub struct Reaper(pub Child);

impl Drop for Reaper {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Open a pty slave for reading and writing, raw (no echo, no line discipline).
pub fn open_raw(path: &str) -> File {
    let f = OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .expect("open pty slave");
    let mut t = nix::sys::termios::tcgetattr(f.as_fd()).expect("tcgetattr");
    nix::sys::termios::cfmakeraw(&mut t);
    nix::sys::termios::tcsetattr(f.as_fd(), nix::sys::termios::SetArg::TCSANOW, &t).expect("raw");
    f
}

/// Read what `port` has within `timeout_ms` into `buf`: the bytes read, 0 if none came.
pub fn read_ready(port: &mut File, buf: &mut [u8], timeout_ms: u8) -> usize {
    use std::io::Read;
    let mut fds = [nix::poll::PollFd::new(
        port.as_fd(),
        nix::poll::PollFlags::POLLIN,
    )];
    if nix::poll::poll(&mut fds, nix::poll::PollTimeout::from(timeout_ms)).unwrap_or(0) == 0 {
        return 0;
    }
    port.read(buf).expect("read pty")
}
