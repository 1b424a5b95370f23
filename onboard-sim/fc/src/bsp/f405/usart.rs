//! USART1 of the STM32F405, polled, through the `stm32f4` register map: the ground link
//! (and the processor-in-the-loop exchange's first channel). TX on PA9, RX on PA10
//! (alternate function 7), the pins most F405 flight controllers label UART1.
//!
//! QEMU's model (`hw/char/stm32f2xx_usart.c`) holds one received byte at a time and
//! offers the next once the guest has read DR, as the real chip's single data register
//! does; it sends a written byte at once and ignores BRR.

use stm32f4::stm32f405::{GPIOA, RCC, USART1};

use crate::board::Serial;

pub struct Usart1 {
    regs: USART1,
}

impl Usart1 {
    /// Enable USART1 at `baud` on APB2's `pclk2_hz` (8 data bits, no parity, one stop
    /// bit) on PA9/PA10. (QEMU models neither the RCC nor the GPIOs: there these
    /// writes go nowhere, harmlessly.) Receive is on before this returns: QEMU drops,
    /// silently, what arrives while CR1's UE or RE is clear.
    pub fn init(regs: USART1, rcc: &RCC, gpioa: &GPIOA, pclk2_hz: u32, baud: u32) -> Usart1 {
        rcc.apb2enr().modify(|_, w| w.usart1en().enabled());
        rcc.ahb1enr().modify(|_, w| w.gpioaen().enabled());
        // The errata sheet (ES0182, "Delay after an RCC peripheral clock enabling"):
        // an access right after a clock enable may be lost; the barrier lets the
        // enable land first.
        cortex_m::asm::dsb();
        gpioa.afrh().modify(|_, w| w.afrh9().af7().afrh10().af7());
        gpioa
            .moder()
            .modify(|_, w| w.moder9().alternate().moder10().alternate());
        // Oversampling by 16: BRR = f / baud, rounded (mantissa and fraction together).
        let brr = pclk2_hz
            .saturating_add(baud / 2)
            .checked_div(baud)
            .unwrap_or(0);
        regs.cr1().write(|w| w);
        // SAFETY: every 16-bit value is a legal divider; 0 only stops the clock.
        regs.brr()
            .write(|w| unsafe { w.bits(brr.min(0xFFFF) as u16) });
        regs.cr1()
            .write(|w| w.ue().enabled().te().enabled().re().enabled());
        Usart1 { regs }
    }
}

impl Serial for Usart1 {
    #[inline]
    fn read_byte(&mut self) -> Option<u8> {
        // Reading SR then DR also clears an overrun (a byte lost while we were busy).
        let sr = self.regs.sr().read();
        (sr.rxne().bit_is_set() || sr.ore().bit_is_set())
            .then(|| self.regs.dr().read().dr().bits() as u8)
    }

    fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            while self.regs.sr().read().txe().bit_is_clear() {}
            // SAFETY: any 9-bit value is a legal data word; a byte is one.
            self.regs
                .dr()
                .write(|w| unsafe { w.dr().bits(u16::from(b)) });
        }
    }
}

impl core::fmt::Write for Usart1 {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        self.write_all(s.as_bytes());
        Ok(())
    }
}
