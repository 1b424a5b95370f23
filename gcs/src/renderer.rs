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

/// Where a frame's cost on a CPU rasterizer goes, and what the window does about it
/// once [`draw_on_cpu`] has said so. llvmpipe shades every pixel a triangle covers
/// (blended, through egui's texture sampler), so the cost is the area painted and the
/// triangles of thin lines; its clear is a fill of memory. On such a window:
/// - no anti-aliasing feather (a fringe of triangles on every edge);
/// - the panels paint no background: the clear colour is the panels' own, so a
///   whole window of fill (1.26 Mpx of the 2.19 a Plots tab frame painted) is gone;
/// - the plots' series are painted into an image on the CPU (`ui/trace.rs`).
///
/// A GPU keeps all three as egui draws them.
pub fn draw_on_cpu(ctx: &egui::Context) {
    ctx.tessellation_options_mut(|o| o.feathering = false);
    ctx.data_mut(|d| d.insert_temp(cpu_key(), true));
}

/// Whether [`draw_on_cpu`] was said for this context.
pub fn draws_on_cpu(ctx: &egui::Context) -> bool {
    ctx.data(|d| d.get_temp::<bool>(cpu_key())).unwrap_or(false)
}

fn cpu_key() -> egui::Id {
    egui::Id::unique("hexa-gcs-draws-on-cpu")
}

/// A panel's frame: egui's, without its background fill on a CPU rasterizer (the clear
/// colour, [`clear_color`], is the same colour).
pub fn panel_frame(ctx: &egui::Context, frame: egui::Frame) -> egui::Frame {
    if draws_on_cpu(ctx) {
        frame.fill(egui::Color32::TRANSPARENT)
    } else {
        frame
    }
}

/// The colour the window is cleared to: the panels' fill, so a panel that paints none
/// looks the same.
pub fn clear_color(visuals: &egui::Visuals) -> [f32; 4] {
    visuals.panel_fill.to_normalized_gamma_f32()
}

/// What a tessellated frame asks a rasterizer for: its triangles, and the area they
/// cover in points² (a pixel counted once for every triangle over it). On a CPU
/// rasterizer a frame's cost follows both (docs/PERFORMANCE.md, `examples/frame_fill.rs`).
pub fn raster_load(primitives: &[egui::ClippedPrimitive]) -> (usize, f64) {
    let (mut triangles, mut area) = (0, 0.0);
    for p in primitives {
        let egui::epaint::Primitive::Mesh(m) = &p.primitive else {
            continue;
        };
        for t in m.indices.chunks_exact(3) {
            let corner = |k: usize| m.vertices.get(t[k] as usize).map(|v| v.pos);
            let (Some(a), Some(b), Some(c)) = (corner(0), corner(1), corner(2)) else {
                continue;
            };
            triangles += 1;
            area += f64::from(((b - a).x * (c - a).y - (b - a).y * (c - a).x).abs()) / 2.0;
        }
    }
    (triangles, area)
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

    #[test]
    fn a_cpu_rasterizer_gets_panels_without_fills_and_no_feather() {
        let ctx = egui::Context::default();
        let frame = egui::Frame::central_panel(&ctx.global_style());
        assert!(!draws_on_cpu(&ctx));
        assert_eq!(panel_frame(&ctx, frame), frame, "a GPU keeps egui's panels");
        assert!(ctx.tessellation_options(|o| o.feathering));
        draw_on_cpu(&ctx);
        assert!(draws_on_cpu(&ctx));
        assert!(!ctx.tessellation_options(|o| o.feathering));
        assert_eq!(panel_frame(&ctx, frame).fill, egui::Color32::TRANSPARENT);
        // What the panel would have painted is what the window is cleared to.
        let visuals = ctx.global_style().visuals.clone();
        assert_eq!(clear_color(&visuals), frame.fill.to_normalized_gamma_f32());
    }
}
