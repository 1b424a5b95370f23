//! Links each bare-metal image with cortex-m-rt's `link.x` and its board's `memory.x`:
//! `hexa-fc` with `src/bsp/mps2/memory.x`, `hexa-fc-f405` with `src/bsp/f405/memory.x`.
//!
//! Everything is conditional on `target_os = "none"` so the same crate can be
//! built for the host (as stub binaries) inside a workspace without the
//! Cortex-M linker script being forced onto the host linker.

use std::{env, error::Error, fs, path::PathBuf};

/// Each bin and its board's directory under `src/bsp/`.
const IMAGES: [(&str, &str); 2] = [("hexa-fc", "mps2"), ("hexa-fc-f405", "f405")];

fn main() -> Result<(), Box<dyn Error>> {
    println!("cargo:rerun-if-changed=build.rs");
    for (_, board) in IMAGES {
        println!("cargo:rerun-if-changed=src/bsp/{board}/memory.x");
    }

    // Build scripts run on the host; the *target* is only visible via CARGO_CFG_*.
    if env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("none") {
        return Ok(());
    }

    // cortex-m-rt's link.x does `INCLUDE memory.x`, found through the linker's search
    // path: each bin gets a directory of its own in OUT_DIR holding its board's copy.
    // The linker looks in its working directory (the workspace root) first, so a
    // memory.x there would silently replace both boards' maps: refuse it.
    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").ok_or("no CARGO_MANIFEST_DIR")?);
    for dir in [manifest.join("../.."), manifest.clone()] {
        if dir.join("memory.x").exists() {
            return Err(format!(
                "{} would be linked instead of the boards' memory maps: remove it",
                dir.join("memory.x").display()
            )
            .into());
        }
    }
    let out = PathBuf::from(env::var_os("OUT_DIR").ok_or("OUT_DIR not set by cargo")?);
    for (bin, board) in IMAGES {
        let dir = out.join(board);
        fs::create_dir_all(&dir)?;
        fs::copy(format!("src/bsp/{board}/memory.x"), dir.join("memory.x"))?;
        println!("cargo:rustc-link-arg-bin={bin}=-L{}", dir.display());
        println!("cargo:rustc-link-arg-bin={bin}=-Tlink.x");
    }
    // The measurement examples (examples/) run on the mps2.
    println!(
        "cargo:rustc-link-arg-examples=-L{}",
        out.join("mps2").display()
    );
    println!("cargo:rustc-link-arg-examples=-Tlink.x");
    Ok(())
}
