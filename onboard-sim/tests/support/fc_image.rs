//! The flight controller's images for the processor-in-the-loop tests, built once per
//! test binary (`cargo build -p hexa-fc --target thumbv7em-none-eabihf --profile fc`
//! builds both). Shared with the end-to-end tests (`tests/support/mod.rs` includes this
//! file). Without the target or `qemu-system-arm` the caller's test is SKIPPED and
//! passes, except under `CI=true`, where CI installs both and their absence fails.

#![allow(dead_code)]

use std::io::Write;
use std::process::Command;
use std::sync::OnceLock;

/// Whether the images are built (building them if missing or stale); `false`: skip.
pub fn built() -> bool {
    static BUILT: OnceLock<Result<(), String>> = OnceLock::new();
    let built = BUILT.get_or_init(|| {
        if Command::new("qemu-system-arm")
            .arg("--version")
            .output()
            .is_err()
        {
            return Err(
                "qemu-system-arm is not installed (apt-get install qemu-system-arm)".into(),
            );
        }
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        // Run from this package's directory: cargo finds the workspace from there.
        let out = Command::new(cargo)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args([
                "build",
                "-p",
                "hexa-fc",
                "--target",
                "thumbv7em-none-eabihf",
            ])
            .args(["--profile", "fc"])
            .output()
            .map_err(|e| format!("cannot run cargo: {e}"))?;
        if out.status.success() {
            Ok(())
        } else {
            Err(format!(
                "the image does not build (rustup target add thumbv7em-none-eabihf?):\n{}",
                String::from_utf8_lossy(&out.stderr)
            ))
        }
    });
    match built {
        Ok(()) => true,
        Err(why) => {
            assert!(
                std::env::var("CI").as_deref() != Ok("true"),
                "CI must run the processor-in-the-loop tests: {why}"
            );
            let _ = writeln!(std::io::stderr(), "SKIPPED: {why}");
            false
        }
    }
}
