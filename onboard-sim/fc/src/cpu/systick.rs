//! SysTick as the time base, in one of two modes:
//!
//! * [`FreeRunning`]: 24-bit down-counter on the core clock, no interrupt.
//!   Cheap cycle-level timestamps; any interval < 2^24 ticks (671 ms at
//!   25 MHz, 100 ms at 168 MHz) is measured exactly, longer ones alias (wrap).
//! * [`Millis`]: 1 kHz interrupt incrementing a millisecond counter, the
//!   on-hardware scheduler tick.
//!
//! SysTick counts the core clock (CLKSOURCE=1), whatever the board makes it: QEMU's
//! mps2-an386 runs it at 25 MHz, its netduinoplus2 at a fixed 168 MHz, a real
//! STM32F405 at what its clock tree was brought up to (`Board::core_hz`). Under QEMU's
//! `-icount shift=0` one guest instruction is 1 ns of virtual time, so one count is
//! 10⁹ / core_hz instructions: 40 on the mps2, about 6 on the F405.

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::{SYST, syst::SystClkSource};
/// SysTick RVR/CVR are 24 bits wide.
pub const COUNTER_MASK: u32 = 0x00FF_FFFF;

/// Ticks from `start` to `end`, two reads of the free-running counter.
/// The counter counts *down*, so elapsed = start - end modulo 2^24; correct
/// across one wrap, ambiguous beyond 2^24 ticks.
#[inline]
pub const fn elapsed(start: u32, end: u32) -> u32 {
    start.wrapping_sub(end) & COUNTER_MASK
}

pub struct FreeRunning {
    syst: SYST,
}

impl FreeRunning {
    pub fn start(mut syst: SYST) -> Self {
        syst.disable_counter();
        syst.disable_interrupt();
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(COUNTER_MASK);
        syst.clear_current();
        syst.enable_counter();
        Self { syst }
    }

    /// Current counter value (counts down from 0xFF_FFFF).
    #[inline(always)]
    pub fn now(&self) -> u32 {
        SYST::get_current()
    }

    /// Give the peripheral back, e.g. to switch to [`Millis`].
    pub fn release(self) -> SYST {
        self.syst
    }
}

/// Milliseconds since [`Millis::start`]; written only by the SysTick handler.
static MILLIS: AtomicU32 = AtomicU32::new(0);

pub struct Millis {
    /// Owned while the interrupt runs, so nobody reprograms the timer under it.
    _syst: SYST,
}

impl Millis {
    pub fn start(mut syst: SYST, core_hz: u32) -> Self {
        syst.disable_counter();
        syst.set_clock_source(SystClkSource::Core);
        // RVR = N-1 gives a period of N ticks.
        syst.set_reload((core_hz / 1000).saturating_sub(1) & COUNTER_MASK);
        syst.clear_current();
        MILLIS.store(0, Ordering::Relaxed);
        syst.enable_interrupt();
        syst.enable_counter();
        Self { _syst: syst }
    }

    #[inline]
    pub fn now_ms(&self) -> u32 {
        MILLIS.load(Ordering::Relaxed)
    }
}

/// The SysTick exception's work (each image's bin installs the handler).
#[inline]
pub fn on_interrupt() {
    // Single writer (this handler), so a Relaxed RMW is sufficient.
    MILLIS.fetch_add(1, Ordering::Relaxed);
}
