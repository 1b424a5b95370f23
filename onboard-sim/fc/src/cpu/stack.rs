//! Stack depth, measured: a window below the stack pointer is painted with a pattern,
//! and the deepest word no longer holding it is the peak, counted from the top of the
//! stack (the reset stack pointer): every frame above it counts, whichever function
//! painted. The window is 64 KiB, half the SRAM the F405 image is linked for: a
//! deeper stack reads as 64 KiB, and would crowd the firmware's 38 KiB of statics.

use core::ptr::{read_volatile, write_volatile};
use core::sync::atomic::{AtomicU32, Ordering};

const WINDOW: u32 = 64 * 1024;
const PATTERN: u32 = 0xC0DE_5AFE;
/// Left alone just below the stack pointer while painting: `paint`'s own frame.
const MARGIN: u32 = 256;

static TOP: AtomicU32 = AtomicU32::new(0);
static BOTTOM: AtomicU32 = AtomicU32::new(0);

unsafe extern "C" {
    /// Lowest address the stack may use, and its top (cortex-m-rt's linker script).
    static _stack_end: u32;
    static _stack_start: u32;
}

/// Paint the window below the caller's stack pointer. Call first thing after reset,
/// and again from the main loop to forget a deep setup; never with an interrupt
/// enabled.
pub fn paint() {
    let sp = cortex_m::register::msp::read() & !3;
    // Only the symbols' addresses are taken, never their values.
    let floor = core::ptr::addr_of!(_stack_end) as u32;
    let top = core::ptr::addr_of!(_stack_start) as u32;
    let bottom = top.saturating_sub(WINDOW).max(floor);
    TOP.store(top, Ordering::Relaxed);
    BOTTOM.store(bottom, Ordering::Relaxed);
    let mut addr = bottom;
    while addr + MARGIN < sp {
        // SAFETY: [bottom, sp - MARGIN) is unused stack: below the stack pointer and
        // above everything the linker placed; no interrupt is enabled yet.
        unsafe { write_volatile(addr as *mut u32, PATTERN) };
        addr += 4;
    }
}

/// The deepest stack use since [`paint`], bytes from the top of the stack.
pub fn peak_bytes() -> u32 {
    let top = TOP.load(Ordering::Relaxed);
    let mut addr = BOTTOM.load(Ordering::Relaxed);
    while addr < top {
        // SAFETY: inside the painted window, 4-byte aligned.
        if unsafe { read_volatile(addr as *const u32) } != PATTERN {
            break;
        }
        addr += 4;
    }
    top - addr
}
