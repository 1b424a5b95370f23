//! Links the bare-metal image with cortex-m-rt's `link.x` + our `memory.x`.
//!
//! Everything is conditional on `target_os = "none"` so the same crate can be
//! built for the host (as a stub binary) inside a workspace without the
//! Cortex-M linker script being forced onto the host linker.

use std::{env, error::Error, fs, path::PathBuf};

fn main() -> Result<(), Box<dyn Error>> {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=memory.x");

    // Build scripts run on the host; the *target* is only visible via CARGO_CFG_*.
    if env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("none") {
        return Ok(());
    }

    // cortex-m-rt's link.x does `INCLUDE memory.x`; the linker finds it through
    // a search path, so put a copy in OUT_DIR (keeps the source tree clean and
    // avoids picking up a stray memory.x from the current directory).
    let out = PathBuf::from(env::var_os("OUT_DIR").ok_or("OUT_DIR not set by cargo")?);
    fs::copy("memory.x", out.join("memory.x"))?;
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg=-Tlink.x");
    Ok(())
}
