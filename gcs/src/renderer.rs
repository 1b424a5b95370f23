//! Which of eframe's renderers draws the window. On a GPU, wgpu. Without one — a VM, a
//! lab PC without drivers, a remote desktop — Mesa rasterizes on the CPU, and there the
//! glow renderer (OpenGL on llvmpipe) drew several times the frames per CPU second that
//! wgpu on lavapipe (Vulkan) did (docs/PERFORMANCE.md, "The window without a GPU"). So
//! `auto` asks wgpu which adapter it would get and takes glow when that is a CPU, or
//! when there is none.

use eframe::egui_wgpu::wgpu;

/// `--renderer`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum RendererChoice {
    /// wgpu on a GPU; glow when the only adapter is a CPU rasterizer.
    #[default]
    Auto,
    Wgpu,
    Glow,
}

/// The renderer to open the window with, and why (for the log).
pub fn choose(choice: RendererChoice) -> (eframe::Renderer, &'static str) {
    match choice {
        RendererChoice::Wgpu => (eframe::Renderer::Wgpu, "asked for (--renderer wgpu)"),
        RendererChoice::Glow => (eframe::Renderer::Glow, "asked for (--renderer glow)"),
        RendererChoice::Auto => match probe_adapter() {
            Some(wgpu::DeviceType::Cpu) => (
                eframe::Renderer::Glow,
                "the only adapter is a CPU rasterizer: OpenGL draws it cheaper",
            ),
            None => (eframe::Renderer::Glow, "wgpu found no adapter"),
            Some(_) => (eframe::Renderer::Wgpu, "a GPU adapter"),
        },
    }
}

/// The kind of adapter wgpu would pick for the window, if it finds one.
fn probe_adapter() -> Option<wgpu::DeviceType> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        ..Default::default()
    }));
    match adapter {
        Ok(a) => {
            let info = a.get_info();
            log::debug!(
                "wgpu adapter: {} ({:?}, {:?})",
                info.name,
                info.device_type,
                info.backend
            );
            Some(info.device_type)
        }
        Err(e) => {
            log::debug!("wgpu adapter: none ({e})");
            None
        }
    }
}

/// Whether an OpenGL renderer string names a CPU rasterizer (Mesa's llvmpipe or
/// softpipe, Google's SwiftShader, Microsoft's GDI/WARP fallbacks).
pub fn is_software_gl(renderer: &str) -> bool {
    let r = renderer.to_ascii_lowercase();
    [
        "llvmpipe",
        "softpipe",
        "swiftshader",
        "gdi generic",
        "microsoft basic render",
    ]
    .iter()
    .any(|s| r.contains(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn software_gl_renderers_are_told_from_gpus() {
        assert!(is_software_gl("llvmpipe (LLVM 15.0.6, 256 bits)"));
        assert!(is_software_gl("Google SwiftShader"));
        assert!(!is_software_gl("NVIDIA GeForce RTX 3060/PCIe/SSE2"));
        assert!(!is_software_gl("Mesa Intel(R) UHD Graphics 620 (KBL GT2)"));
    }
}
