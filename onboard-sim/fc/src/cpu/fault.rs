//! Panic and HardFault reports on the board's ground UART.
//!
//! Both paths take the UART afresh (`Board::steal_serial`), because a panic may come
//! before (or while) its owner set it up, and nothing else runs afterwards. The host
//! shows what arrives outside frames in its error (`hexa-sim pil`: "it said: …").

use core::fmt::Write;
use core::panic::PanicInfo;
use cortex_m::peripheral::DCB;
use cortex_m_rt::ExceptionFrame;

use crate::board::Board;

fn halt() -> ! {
    // With a debugger attached, stop right here; without one `bkpt` would
    // escalate to HardFault, so just idle (WFI keeps QEMU's host CPU quiet).
    if DCB::is_debugger_attached() {
        cortex_m::asm::bkpt();
    }
    loop {
        cortex_m::asm::wfi();
    }
}

/// The panic handler's body.
pub fn panicked<B: Board>(info: &PanicInfo) -> ! {
    cortex_m::interrupt::disable();
    // SAFETY: the normal UART owner never runs again after this point.
    let mut uart = unsafe { B::steal_serial() };
    // Formatting errors cannot be reported anywhere else; ignore them.
    let _ = write!(uart, "\r\nPANIC: {info}\r\n");
    halt()
}

/// The HardFault handler's body.
pub fn hard_fault<B: Board>(frame: &ExceptionFrame) -> ! {
    // SAFETY: as in `panicked`.
    let mut uart = unsafe { B::steal_serial() };
    let _ = write!(
        uart,
        "\r\nHARDFAULT pc={:#010x} lr={:#010x}\r\n",
        frame.pc(),
        frame.lr()
    );
    halt()
}
