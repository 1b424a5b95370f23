//! `hexa-fc`: the flight firmware (`hexa-firmware`) as an image for a Cortex-M4F flight
//! controller (SPEC §11). Two boards, two bins, one server:
//!
//! * `hexa-fc` — QEMU's `mps2-an386` ([`bsp::mps2`]);
//! * `hexa-fc-f405` — an STM32F405, the chip most F4 flight controllers carry, and
//!   QEMU's `netduinoplus2` model of it ([`bsp::f405`]).
//!
//! What differs per board — clocks, the ground UART's registers, the memory map — lives
//! under `bsp/<board>/` behind [`board::Board`]; no board register appears outside it.
//! [`server`] is the same for both: the processor-in-the-loop exchange
//! (`hexa_firmware::pil`) and the board on its own time. The Cortex-M core's own pieces
//! (SysTick, the stack gauge, fault reports, semihosting) are in [`cpu`].
//!
//! On the host the crate is empty and each bin a stub that says how to build the image.

#![cfg_attr(target_os = "none", no_std)]

#[cfg(target_os = "none")]
pub mod board;
#[cfg(target_os = "none")]
pub mod bsp;
#[cfg(target_os = "none")]
pub mod cpu;
#[cfg(target_os = "none")]
pub mod server;

/// The body of an image's bin: its entry point and the handlers every image needs
/// (panic, HardFault, the SysTick that drives the board on its own time), for `$board`.
#[cfg(target_os = "none")]
#[macro_export]
macro_rules! image {
    ($board:ty) => {
        #[cortex_m_rt::entry]
        fn main() -> ! {
            $crate::server::run::<$board>()
        }

        #[panic_handler]
        fn panic(info: &core::panic::PanicInfo) -> ! {
            $crate::cpu::fault::panicked::<$board>(info)
        }

        #[cortex_m_rt::exception]
        unsafe fn HardFault(frame: &cortex_m_rt::ExceptionFrame) -> ! {
            $crate::cpu::fault::hard_fault::<$board>(frame)
        }

        #[cortex_m_rt::exception]
        fn SysTick() {
            $crate::cpu::systick::on_interrupt();
        }
    };
}

/// What a bin says on the host, where it cannot run.
#[cfg(not(target_os = "none"))]
pub fn host_stub(bin: &str, machine: &str) -> ! {
    eprintln!(
        "{bin} is a firmware image for thumbv7em-none-eabihf: build it with\n  \
         cargo build -p hexa-fc --target thumbv7em-none-eabihf --profile fc\n\
         and fly it with `hexa-sim pil` (QEMU's {machine})."
    );
    std::process::exit(2);
}
