//! Decides the firmware's number type once: `f32` on a bare-metal target (the
//! Cortex-M4F's FPU is single precision), unless the `double` feature asks for `f64`
//! there too (the soft-float baseline docs/PERFORMANCE.md measures it against); `f64`
//! on the host.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(real_f32)");
    let bare_metal = std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("none");
    let double = std::env::var_os("CARGO_FEATURE_DOUBLE").is_some();
    if bare_metal && !double {
        println!("cargo::rustc-cfg=real_f32");
    }
}
