//! The processor-in-the-loop exchange over ARM semihosting: two host files opened by
//! name, a whole frame moved per trap (`BKPT 0xAB`), where the emulated UART moves one
//! byte per ≈90 µs (docs/PERFORMANCE.md, "PIL at the wall clock").
//!
//! Only under QEMU (started with `-semihosting-config enable=on`) or a debugger: on a
//! board on its own the trap is a HardFault. So the server opens these files only when
//! the host's configuration asks for [`Channel::Semihosting`](hexa_firmware::pil::Channel),
//! and the host asks only when it started the emulator with semihosting on.

use cortex_m_semihosting::{nr, syscall};
use hexa_firmware::pil::{SEMIHOSTING_FROM_FC, SEMIHOSTING_TO_FC};

use crate::board::FrameLink;

/// The two host files, open.
pub struct HostFiles {
    to_fc: usize,
    from_fc: usize,
}

/// `SYS_OPEN` of a NUL-terminated name; `None` if the host refused it.
fn open(name_nul: &[u8], mode: usize) -> Option<usize> {
    let len = name_nul.len().checked_sub(1)?;
    // SAFETY: the name is a NUL-terminated string that outlives the call; the host
    // reads `len` bytes of it.
    let fd = unsafe { syscall!(OPEN, name_nul.as_ptr(), mode, len) };
    (fd as isize >= 0).then_some(fd)
}

impl HostFiles {
    /// Open the host's two files (FIFOs it made before starting the emulator).
    pub fn open() -> Option<HostFiles> {
        let to_fc = open(SEMIHOSTING_TO_FC, nr::open::R_BINARY)?;
        let from_fc = open(SEMIHOSTING_FROM_FC, nr::open::W_TRUNC_BINARY)?;
        Some(HostFiles { to_fc, from_fc })
    }
}

impl FrameLink for HostFiles {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        // SYS_READ blocks until the host has written, and answers how many bytes it
        // did *not* read; all of them unread is the end of the file (the host left).
        // SAFETY: `buf` is writable for `buf.len()` bytes during the call.
        let left = unsafe { syscall!(READ, self.to_fc, buf.as_mut_ptr(), buf.len()) };
        buf.len().saturating_sub(left)
    }

    fn write_all(&mut self, mut bytes: &[u8]) {
        while !bytes.is_empty() {
            // SAFETY: `bytes` is readable for its length during the call.
            let left = unsafe { syscall!(WRITE, self.from_fc, bytes.as_ptr(), bytes.len()) };
            let done = bytes.len().saturating_sub(left);
            if done == 0 {
                // The host closed its end: nobody to answer.
                return;
            }
            bytes = &bytes[done..];
        }
    }

    fn whole_frames(&self) -> bool {
        // The host writes a frame at once (under the FIFO's atomic 4 KiB) and reads
        // here ask for a whole frame's length.
        true
    }
}
