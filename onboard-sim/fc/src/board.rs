//! The interface every board implements: what the server needs of the hardware, and
//! nothing more (as ArduPilot's AP_HAL or embassy's drivers keep the rest of the code
//! off the registers).

/// The ground UART's rate (QEMU's UARTs ignore it; a bench adapter would not).
pub const GROUND_BAUD: u32 = 115_200;

/// A serial port, polled: the ground link, and the processor-in-the-loop exchange's
/// first channel.
pub trait Serial: core::fmt::Write {
    /// The byte waiting, if one is.
    fn read_byte(&mut self) -> Option<u8>;
    /// Send every byte, waiting while the transmitter is full.
    fn write_all(&mut self, bytes: &[u8]);
}

/// A flight-controller board.
pub trait Board: Sized {
    /// `hexa_firmware::pil::board`'s code, sent in the boot message.
    const CODE: u8;
    /// The UART the ground station is on.
    type Serial: Serial;

    /// Bring the board up — clocks, the ground UART at `baud` — without waiting on
    /// anything an emulator might never answer.
    fn init(baud: u32) -> Self;
    /// What SysTick counts per second on the core clock, as brought up.
    fn core_hz(&self) -> u32;
    fn serial(&mut self) -> &mut Self::Serial;
    /// The ground UART again, initialised from scratch at [`GROUND_BAUD`], for the
    /// panic and fault reports.
    ///
    /// # Safety
    /// Only where the owner never runs again (a panic or a fault).
    unsafe fn steal_serial() -> Self::Serial;
}

/// Where the exchange's frames come from and go: the board's UART ([`UartLink`]) or
/// semihosting (`crate::cpu::semihosting`).
pub trait FrameLink {
    /// Wait for bytes; how many were put in `buf` (at least one, or 0: the channel
    /// failed or the other end is gone).
    fn read(&mut self, buf: &mut [u8]) -> usize;
    fn write_all(&mut self, bytes: &[u8]);
    /// Whether every read returns whole frames (one host write is one read), so that
    /// a read ending inside a frame means the frame was cut short.
    fn whole_frames(&self) -> bool;
}

/// The UART as a frame link: polled until a byte comes, then what else is waiting.
pub struct UartLink<'a, S: Serial>(pub &'a mut S);

impl<S: Serial> FrameLink for UartLink<'_, S> {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        let mut n = 0;
        while n < buf.len() {
            match self.0.read_byte() {
                Some(b) => {
                    buf[n] = b;
                    n += 1;
                }
                None if n > 0 => break,
                None => continue,
            }
        }
        n
    }
    fn write_all(&mut self, bytes: &[u8]) {
        self.0.write_all(bytes);
    }
    fn whole_frames(&self) -> bool {
        // Bytes come one at a time: a read is whatever had arrived.
        false
    }
}
