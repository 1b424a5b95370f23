//! `hexa-fc-f405`: the flight firmware on an STM32F405 — the chip most F4 flight
//! controllers carry — and on QEMU's `netduinoplus2`, which emulates it. The image's
//! code is the crate's library.

#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
hexa_fc::image!(hexa_fc::bsp::f405::F405);

#[cfg(not(target_os = "none"))]
fn main() {
    hexa_fc::host_stub("hexa-fc-f405", "netduinoplus2, `--board f405`");
}
