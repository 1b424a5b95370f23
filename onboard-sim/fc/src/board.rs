//! The interface every board implements: what the server needs of the hardware, and
//! nothing more (as ArduPilot's AP_HAL or embassy's drivers keep the rest of the code
//! off the registers).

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
    /// The ground UART again, initialised from scratch, for the panic and fault reports.
    ///
    /// # Safety
    /// Only where the owner never runs again (a panic or a fault).
    unsafe fn steal_serial() -> Self::Serial;
}
