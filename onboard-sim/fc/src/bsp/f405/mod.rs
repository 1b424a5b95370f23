//! The STM32F405 (Cortex-M4F, 168 MHz, 1 MiB flash, 128 KiB SRAM + 64 KiB CCM): the
//! chip most F4 flight controllers carry, and QEMU's `netduinoplus2` model of it.
//! Registers through the `stm32f4` peripheral access crate (ARCHITECTURE.md says why
//! that and not a HAL). Clocks in [`clock`], the ground link on USART1 in [`usart`],
//! the memory map in `memory.x` (linked for the real chip's 128 KiB of SRAM).

pub mod clock;
pub mod usart;

use hexa_firmware::pil::board;
use stm32f4::stm32f405::{GPIOA, Peripherals, RCC, USART1};

use crate::board::{Board, GROUND_BAUD};
use clock::Clocks;
use usart::Usart1;

pub struct F405 {
    clocks: Clocks,
    usart: Usart1,
}

impl Board for F405 {
    const CODE: u8 = board::STM32F405;
    type Serial = Usart1;

    fn init(baud: u32) -> F405 {
        let Some(p) = Peripherals::take() else {
            panic!("the F405's peripherals taken twice");
        };
        let clocks = clock::bring_up(&p.RCC, &p.FLASH);
        let usart = Usart1::init(p.USART1, &p.RCC, &p.GPIOA, clocks.pclk2_hz, baud);
        F405 { clocks, usart }
    }

    fn core_hz(&self) -> u32 {
        self.clocks.sysclk_hz
    }

    fn serial(&mut self) -> &mut Usart1 {
        &mut self.usart
    }

    unsafe fn steal_serial() -> Usart1 {
        // SAFETY: the caller's promise: the owner of these peripherals never runs again.
        let (rcc, gpioa, usart1) = unsafe { (RCC::steal(), GPIOA::steal(), USART1::steal()) };
        Usart1::init(usart1, &rcc, &gpioa, clock::pclk2_now(&rcc), GROUND_BAUD)
    }
}
