//! A measurement, not a channel: the frame echo over QEMU's host memory backend on
//! `mps2-an386`, the third way the PIL exchange could have gone (docs/PERFORMANCE.md,
//! "PIL at the wall clock"). The machine's 16 MiB PSRAM at 0x2100_0000 is a file the
//! host maps too; the host writes a request and bumps its sequence number, this image
//! spins on it, copies the bytes back and bumps the answer's. `cargo bench -p hexa-sim
//! --bench pil_exchange` times it beside the UART and semihosting.
//!
//! Build: `cargo build -p hexa-fc --example shm_echo --target thumbv7em-none-eabihf
//! --profile fc`. On the host this example is a stub.

#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod image {
    use core::ptr::{read_volatile, write_volatile};
    use core::sync::atomic::{Ordering, fence};

    /// The shared window (layout shared with `onboard-sim/benches/pil_exchange.rs`):
    /// request sequence, length, bytes at +0, +4, +8; answer the same at +0x200.
    const BASE: usize = 0x2100_0000;
    const ANSWER: usize = 0x200;
    const MAX: usize = 0x1F8;

    fn word(offset: usize) -> *mut u32 {
        (BASE + offset) as *mut u32
    }

    #[cortex_m_rt::entry]
    fn main() -> ! {
        // The host zeroed the file and counts from 1: a request written before this
        // image booted is still answered.
        let mut last = 0;
        loop {
            let seq = loop {
                // SAFETY: the PSRAM window is plain RAM this image alone uses on the
                // guest side; the host writes it, volatile so every poll reads.
                let s = unsafe { read_volatile(word(0)) };
                if s != last {
                    break s;
                }
            };
            fence(Ordering::SeqCst);
            // SAFETY: as above; the length is clamped to the window.
            unsafe {
                let len = (read_volatile(word(4)) as usize).min(MAX);
                for i in 0..len {
                    let b = read_volatile((BASE + 8 + i) as *const u8);
                    write_volatile((BASE + ANSWER + 8 + i) as *mut u8, b);
                }
                write_volatile(word(ANSWER + 4), len as u32);
                fence(Ordering::SeqCst);
                write_volatile(word(ANSWER), seq);
            }
            last = seq;
        }
    }

    #[panic_handler]
    fn panic(_: &core::panic::PanicInfo) -> ! {
        loop {
            cortex_m::asm::wfi();
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    eprintln!("shm_echo is a measurement image for thumbv7em-none-eabihf (see its header)");
}
