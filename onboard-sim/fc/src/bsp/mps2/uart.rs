//! Driver for the ARM CMSDK APB UART (UART0 of the MPS2 AN385/AN386 images).
//! This board's register map stays in this directory (`crate::board`).
//!
//! Register map (ARM DDI0479C; same as QEMU hw/char/cmsdk-apb-uart.c):
//!   0x00 DATA      r: RX byte (reading clears RXFULL)   w: TX byte
//!   0x04 STATE     b0 TXFULL(ro) b1 RXFULL(ro) b2 TXOVERRUN(w1c) b3 RXOVERRUN(w1c)
//!   0x08 CTRL      b0 TX_EN b1 RX_EN b2 TX_INTEN b3 RX_INTEN b4 TXO_INTEN
//!                  b5 RXO_INTEN b6 HSTEST
//!   0x0C INTSTATUS r: b0 TX b1 RX b2 TXO b3 RXO; w: INTCLEAR (w1c)
//!   0x10 BAUDDIV   20 bits, minimum 16; baud = PCLK / BAUDDIV
//!
//! There is no FIFO: one holding byte each way. In QEMU the TX byte is handed
//! to the chardev immediately (no baud-rate timing), and RX is back-pressured:
//! QEMU offers the next host byte only once the guest has read DATA.

use core::ptr::{read_volatile, write_volatile};
use core::sync::atomic::{AtomicBool, Ordering};

use crate::board::Serial;

/// UART0 on AN385/AN386 (IRQ 0 = RX, 1 = TX; overruns ORed onto IRQ 12).
pub const UART0_BASE: usize = 0x4000_4000;

const DATA: usize = 0x00;
const STATE: usize = 0x04;
const CTRL: usize = 0x08;
#[allow(dead_code)] // documented for the interrupt-driven variant
const INTSTATUS: usize = 0x0C;
const BAUDDIV: usize = 0x10;

const STATE_TXFULL: u32 = 1 << 0;
const STATE_RXFULL: u32 = 1 << 1;
const STATE_RXOVERRUN: u32 = 1 << 3;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;
const BAUDDIV_MIN: u32 = 16;

static UART0_TAKEN: AtomicBool = AtomicBool::new(false);

pub struct Uart {
    base: usize,
}

impl Uart {
    /// Hands out UART0 once; `None` if it was already taken.
    pub fn take_uart0() -> Option<Self> {
        // swap is an ldrex/strex loop on ARMv7E-M, so this is race-free even
        // against an interrupt handler calling it.
        if UART0_TAKEN.swap(true, Ordering::AcqRel) {
            None
        } else {
            Some(Self { base: UART0_BASE })
        }
    }

    /// Second handle to UART0 regardless of ownership.
    ///
    /// # Safety
    /// Only for the panic/fault path, where the normal owner will never run
    /// again; concurrent use interleaves bytes but cannot violate memory safety
    /// of anything other than the UART's own output.
    pub unsafe fn steal_uart0() -> Self {
        Self { base: UART0_BASE }
    }

    #[inline(always)]
    fn read(&self, off: usize) -> u32 {
        // SAFETY: base+off is a valid, aligned MMIO register of this UART.
        unsafe { read_volatile((self.base + off) as *const u32) }
    }

    #[inline(always)]
    fn write(&mut self, off: usize, v: u32) {
        // SAFETY: as in `read`; `&mut self` serialises register writes.
        unsafe { write_volatile((self.base + off) as *mut u32, v) }
    }

    /// Program the baud divider and enable TX + RX (polled, no interrupts).
    /// QEMU ignores the rate for stdio but logs a guest error if TX is
    /// enabled with BAUDDIV < 16, so always program a legal value first.
    pub fn init(&mut self, pclk_hz: u32, baud: u32) {
        let div = pclk_hz
            .checked_div(baud)
            .unwrap_or(0)
            .clamp(BAUDDIV_MIN, 0xF_FFFF);
        self.write(CTRL, 0);
        self.write(BAUDDIV, div);
        // Clear stale overrun flags (w1c) before enabling.
        self.write(STATE, STATE_RXOVERRUN | (1 << 2));
        self.write(CTRL, CTRL_TX_EN | CTRL_RX_EN);
    }
}

impl Serial for Uart {
    /// Blocking: waits while the single TX holding byte is still occupied
    /// (in QEMU only when the host side of the chardev is not draining).
    fn write_all(&mut self, bytes: &[u8]) {
        for &b in bytes {
            while self.read(STATE) & STATE_TXFULL != 0 {}
            self.write(DATA, u32::from(b));
        }
    }

    /// Non-blocking: the received byte, if one is waiting.
    #[inline]
    fn read_byte(&mut self) -> Option<u8> {
        if self.read(STATE) & STATE_RXFULL != 0 {
            // Reading DATA clears RXFULL and lets QEMU deliver the next byte.
            Some(self.read(DATA) as u8)
        } else {
            None
        }
    }
}

impl core::fmt::Write for Uart {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        self.write_all(s.as_bytes());
        Ok(())
    }
}
