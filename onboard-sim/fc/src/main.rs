//! `hexa-fc`: the flight firmware (`hexa-firmware`) as an image for a Cortex-M4F flight
//! controller, with board support for QEMU's `mps2-an386` (SPEC §11).
//!
//! The image speaks the processor-in-the-loop protocol (`hexa_firmware::pil`) on UART0:
//! `hexa-sim pil` feeds it sensor samples and the station's bytes each simulated
//! millisecond and flies the plant with the PWM it answers. On the host this binary is
//! a stub that says how to build the image.

#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod app;
#[cfg(target_os = "none")]
mod bsp;

#[cfg(target_os = "none")]
#[cortex_m_rt::entry]
fn main() -> ! {
    app::run()
}

#[cfg(not(target_os = "none"))]
fn main() {
    eprintln!(
        "hexa-fc is a firmware image for thumbv7em-none-eabihf: build it with\n  \
         cargo build -p hexa-fc --target thumbv7em-none-eabihf --profile fc\n\
         and fly it with `hexa-sim pil` (QEMU's mps2-an386)."
    );
    std::process::exit(2);
}
