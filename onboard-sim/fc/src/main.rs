//! `hexa-fc`: the flight firmware on QEMU's `mps2-an386` (Cortex-M4), the board the
//! processor-in-the-loop flights started on. The image's code is the crate's library.

#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
hexa_fc::image!(hexa_fc::bsp::mps2::Mps2);

#[cfg(not(target_os = "none"))]
fn main() {
    hexa_fc::host_stub("hexa-fc", "mps2-an386, `--board mps2`");
}
