//! Panic and HardFault reporting over UART0.
//!
//! Both paths re-initialise UART0 from scratch via `steal_uart0`, because a
//! panic may occur before (or while) the owner set it up, and nothing else
//! will run afterwards.

use core::fmt::Write;
use core::panic::PanicInfo;
use cortex_m::peripheral::DCB;
use cortex_m_rt::{ExceptionFrame, exception};

use super::systick::CORE_HZ;
use super::uart::Uart;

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

#[panic_handler]
fn panic(info: &PanicInfo) -> ! {
    cortex_m::interrupt::disable();
    // SAFETY: the normal UART owner never runs again after this point.
    let mut uart = unsafe { Uart::steal_uart0() };
    uart.init(CORE_HZ, 115_200);
    // Formatting errors cannot be reported anywhere else; ignore them.
    let _ = write!(uart, "\r\nPANIC: {info}\r\n");
    halt()
}

#[exception]
unsafe fn HardFault(ef: &ExceptionFrame) -> ! {
    // SAFETY: as in `panic`.
    let mut uart = unsafe { Uart::steal_uart0() };
    uart.init(CORE_HZ, 115_200);
    let _ = write!(
        uart,
        "\r\nHARDFAULT pc={:#010x} lr={:#010x}\r\n",
        ef.pc(),
        ef.lr()
    );
    halt()
}
