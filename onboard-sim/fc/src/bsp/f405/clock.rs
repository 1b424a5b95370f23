//! The STM32F405's clock tree, brought up without waiting on anything that may never
//! answer.
//!
//! At reset the chip runs on its 16 MHz internal oscillator (HSI), and a real chip
//! shows it: RCC_CR reads HSION | HSIRDY. QEMU 7.2's `netduinoplus2` has no RCC model
//! (the block reads 0 and ignores writes), so no ready bit ever sets there — a driver
//! that waits for one (embassy-stm32's `init` waits on HSIRDY) hangs. So:
//!
//! * HSIRDY clear: the clock tree is not modelled. Nothing to bring up; QEMU runs the
//!   core and SysTick at a fixed 168 MHz whatever RCC says, and its USART ignores the
//!   baud divider.
//! * HSIRDY set (silicon): the PLL is brought up from HSI to 168 MHz (APB2 84 MHz,
//!   APB1 42 MHz, 48 MHz for USB), with a bounded wait for its lock. A PLL that does not
//!   lock leaves the chip on HSI at 16 MHz — slower, but with every timer still true
//!   to its clock — and says so in [`Clocks::source`].
//!
//! From HSI and not a crystal: flight controllers carry 8 MHz or other HSE crystals,
//! and this image must start on any of them; HSI's 1 % is plenty for a UART.

use stm32f4::stm32f405::{FLASH, RCC};

/// Where the core clock comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockSource {
    /// The PLL, locked: 168 MHz.
    Pll,
    /// The PLL did not lock in time: the reset clock, 16 MHz.
    Hsi,
    /// No RCC answered (QEMU's model): its fixed 168 MHz.
    Unmodelled,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Clocks {
    pub source: ClockSource,
    /// The core clock, which SysTick counts.
    pub sysclk_hz: u32,
    /// APB2's clock, which USART1 divides for its baud rate.
    pub pclk2_hz: u32,
}

const HSI_HZ: u32 = 16_000_000;
const PLL_HZ: u32 = 168_000_000;
/// Polls of a ready bit before giving up: the PLL locks in well under 1 ms, and 100 000
/// polls take about 20 ms at 16 MHz.
const READY_POLLS: u32 = 100_000;

fn poll(mut ready: impl FnMut() -> bool) -> bool {
    (0..READY_POLLS).any(|_| ready())
}

/// Bring the clocks up (see the module's comment for what happens where).
pub fn bring_up(rcc: &RCC, flash: &FLASH) -> Clocks {
    if rcc.cr().read().hsirdy().bit_is_clear() {
        return Clocks {
            source: ClockSource::Unmodelled,
            sysclk_hz: PLL_HZ,
            pclk2_hz: PLL_HZ / 2,
        };
    }
    // 168 MHz at 3.3 V needs five flash wait states; prefetch and caches hide them.
    flash.acr().modify(|_, w| {
        w.latency().ws5();
        w.prften().set_bit();
        w.icen().set_bit();
        w.dcen().set_bit()
    });
    // HSI / 16 = 1 MHz into the VCO, × 336, / 2 = 168 MHz; / 7 = 48 MHz.
    rcc.pllcfgr().write(|w| {
        w.pllsrc().hsi();
        // SAFETY: M = 16 and N = 336 are within the reference manual's ranges
        // (M 2..=63, N 50..=432) for a 1 MHz VCO input and a 336 MHz VCO.
        unsafe {
            w.pllm().bits(16);
            w.plln().bits(336);
        }
        w.pllp().div2();
        // SAFETY: Q = 7 is within 2..=15.
        unsafe { w.pllq().bits(7) }
    });
    rcc.cfgr().modify(|_, w| {
        w.hpre().div1();
        w.ppre1().div4();
        w.ppre2().div2()
    });
    rcc.cr().modify(|_, w| w.pllon().on());
    if !poll(|| rcc.cr().read().pllrdy().is_ready()) {
        rcc.cr().modify(|_, w| w.pllon().off());
        rcc.cfgr().modify(|_, w| w.ppre1().div1().ppre2().div1());
        return Clocks {
            source: ClockSource::Hsi,
            sysclk_hz: HSI_HZ,
            pclk2_hz: HSI_HZ,
        };
    }
    rcc.cfgr().modify(|_, w| w.sw().pll());
    // The switch takes a few cycles; bounded like the lock, and harmless if it lags.
    poll(|| rcc.cfgr().read().sws().is_pll());
    Clocks {
        source: ClockSource::Pll,
        sysclk_hz: PLL_HZ,
        pclk2_hz: PLL_HZ / 2,
    }
}

/// APB2's clock as the tree stands (read back, for a fault report's UART; QEMU,
/// whose RCC reads 0, ignores the divider anyway).
pub fn pclk2_now(rcc: &RCC) -> u32 {
    if rcc.cfgr().read().sws().is_pll() {
        PLL_HZ / 2
    } else {
        HSI_HZ
    }
}
