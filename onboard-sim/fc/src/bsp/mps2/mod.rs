//! QEMU's `mps2-an386`: ARM's Cortex-M4 FPGA prototyping image (AN386) on the MPS2
//! board, the first board the image ran on. 25 MHz core and APB clock, fixed (nothing
//! to bring up); the ground link on UART0 (a CMSDK APB UART, [`uart`]); 4 MiB of SSRAM
//! each for code and data (`memory.x`).

pub mod uart;

use crate::board::{Board, GROUND_BAUD};
use hexa_firmware::pil::board;
use uart::Uart;

/// The core (and APB) clock of QEMU's MPS2 models.
const CORE_HZ: u32 = 25_000_000;

pub struct Mps2 {
    uart: Uart,
}

impl Board for Mps2 {
    const CODE: u8 = board::MPS2_AN386;
    type Serial = Uart;

    fn init(baud: u32) -> Mps2 {
        let Some(mut uart) = Uart::take_uart0() else {
            panic!("UART0 taken twice");
        };
        uart.init(CORE_HZ, baud);
        Mps2 { uart }
    }

    fn core_hz(&self) -> u32 {
        CORE_HZ
    }

    fn serial(&mut self) -> &mut Uart {
        &mut self.uart
    }

    unsafe fn steal_serial() -> Uart {
        // SAFETY: the caller's promise (a panic or fault: the owner never runs again).
        let mut uart = unsafe { Uart::steal_uart0() };
        uart.init(CORE_HZ, GROUND_BAUD);
        uart
    }
}
