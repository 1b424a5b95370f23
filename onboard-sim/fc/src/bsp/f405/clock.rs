//! The STM32F405's clock tree, brought up without waiting on anything that may never
//! answer.
//!
//! A real chip's RCC_CR is never 0: whatever clock it runs on has its ON and RDY bits
//! set, and HSITRIM resets to 16 (at reset it reads HSION | HSIRDY | HSITRIM). QEMU
//! 7.2's `netduinoplus2` has no RCC model (the block reads 0 and ignores writes), so no
//! ready bit ever sets there — a driver that waits for one (embassy-stm32's `init`
//! waits on HSIRDY) hangs. So:
//!
//! * RCC_CR reads 0: the clock tree is not modelled. Nothing to bring up; QEMU runs the
//!   core and SysTick at a fixed 168 MHz whatever RCC says, and its USART ignores the
//!   baud divider.
//! * Otherwise (silicon): back to HSI first if a bootloader left the chip on another
//!   clock, then the PLL from HSI to 168 MHz (APB2 84 MHz, APB1 42 MHz, 48 MHz for USB),
//!   every wait bounded. A step that does not complete leaves the chip on HSI at
//!   16 MHz — slower, but with every timer still true to its clock — and the boot
//!   message's core clock (16 MHz, not 168) says so.
//!
//! This path has run only on QEMU, where it takes the first branch: the silicon branch
//! follows RM0090 §6.3 and §3.5.1 but is untested on a chip.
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
    if rcc.cr().read().bits() == 0 {
        return Clocks {
            source: ClockSource::Unmodelled,
            sysclk_hz: PLL_HZ,
            pclk2_hz: PLL_HZ / 2,
        };
    }
    let on_hsi = Clocks {
        source: ClockSource::Hsi,
        sysclk_hz: HSI_HZ,
        pclk2_hz: HSI_HZ,
    };
    // From HSI, whatever a bootloader left: the PLL's configuration may be written only
    // while the PLL is off, and the PLL may not be stopped while it clocks the core.
    rcc.cr().modify(|_, w| w.hsion().on());
    if !poll(|| rcc.cr().read().hsirdy().is_ready()) {
        return on_hsi;
    }
    rcc.cfgr().modify(|_, w| {
        w.sw().hsi();
        w.hpre().div1();
        w.ppre1().div1();
        w.ppre2().div1()
    });
    if !poll(|| rcc.cfgr().read().sws().is_hsi()) {
        return on_hsi;
    }
    rcc.cr().modify(|_, w| w.pllon().off());
    if !poll(|| rcc.cr().read().pllrdy().is_not_ready()) {
        return on_hsi;
    }
    // 168 MHz at 3.3 V needs five flash wait states; prefetch and caches hide them.
    // Read back before the switch (RM0090 §3.5.1: the new latency must be in effect).
    flash.acr().modify(|_, w| {
        w.latency().ws5();
        w.prften().set_bit();
        w.icen().set_bit();
        w.dcen().set_bit()
    });
    if !poll(|| flash.acr().read().latency().is_ws5()) {
        return on_hsi;
    }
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
    rcc.cr().modify(|_, w| w.pllon().on());
    if !poll(|| rcc.cr().read().pllrdy().is_ready()) {
        rcc.cr().modify(|_, w| w.pllon().off());
        return on_hsi;
    }
    // The buses' dividers before the switch, so that neither runs above its limit
    // (APB1 42 MHz, APB2 84 MHz) for a cycle.
    rcc.cfgr().modify(|_, w| {
        w.ppre1().div4();
        w.ppre2().div2()
    });
    rcc.cfgr().modify(|_, w| w.sw().pll());
    if !poll(|| rcc.cfgr().read().sws().is_pll()) {
        rcc.cfgr()
            .modify(|_, w| w.sw().hsi().ppre1().div1().ppre2().div1());
        return on_hsi;
    }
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
