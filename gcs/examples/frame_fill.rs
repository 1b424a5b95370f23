//! What one frame of the window asks a rasterizer for: triangles, and the area they
//! cover (each pixel counted once per triangle over it), egui's drawing against the
//! window's drawing for a CPU rasterizer (`renderer::draw_on_cpu`). On Mesa's llvmpipe
//! the cost of a frame follows these two numbers (docs/PERFORMANCE.md).
//!
//! ```sh
//! cargo run --release -p hexa-gcs --example frame_fill
//! ```
//!
//! The store holds a minute of every downlink quantity at 50 Hz, a slow sine with
//! noise of ±100 counts (seeded), and the Plots tab shows the last 30 s in a 1400×900
//! window.

use hexa_gcs::app::StationApp;
use hexa_gcs::station::Station;
use hexa_protocol::{Link, TokenId};

const SIZE: [f32; 2] = [1400.0, 900.0];

fn app() -> StationApp {
    let mut station = Station::new();
    let seconds = 60.0;
    let mut noise: u64 = 0x2545_f491_4f6c_dd1d;
    for k in 0..(seconds * 50.0) as u32 {
        let t = f64::from(k) / 50.0;
        for (i, id) in TokenId::on(Link::Downlink).enumerate() {
            // xorshift64: the same frame on every run.
            noise ^= noise << 13;
            noise ^= noise >> 7;
            noise ^= noise << 17;
            let v = ((t * 0.7 + i as f64).sin() * 300.0) as i32 + (noise % 201) as i32 - 100;
            station.store.record(t, id, v);
        }
    }
    let mut app = StationApp::new(station);
    app.fixed_now = Some(seconds);
    app.tabs.plots.view.window_s = 30.0;
    app
}

/// How the frame is drawn.
#[derive(Clone, Copy)]
enum Drawing {
    /// egui's own, as on a GPU.
    Egui,
    /// Without the feather only (what a CPU rasterizer got before the panels lost their
    /// fills and the series went into images).
    NoFeather,
    /// `renderer::draw_on_cpu`.
    OnCpu,
}

/// Triangles and covered area, px, of one frame (after two to settle the layout).
fn measure(drawing: Drawing) -> (usize, f64) {
    let ctx = egui::Context::default();
    match drawing {
        Drawing::Egui => {}
        Drawing::NoFeather => ctx.tessellation_options_mut(|o| o.feathering = false),
        Drawing::OnCpu => hexa_gcs::renderer::draw_on_cpu(&ctx),
    }
    let mut app = app();
    for _ in 0..2 {
        app.headless_frame(&ctx, egui::Vec2::from(SIZE));
    }
    hexa_gcs::renderer::raster_load(&app.headless_frame(&ctx, egui::Vec2::from(SIZE)))
}

fn main() {
    let window = f64::from(SIZE[0] * SIZE[1]);
    for (label, drawing) in [
        ("egui's drawing (a GPU)", Drawing::Egui),
        ("no feather only", Drawing::NoFeather),
        ("draw_on_cpu", Drawing::OnCpu),
    ] {
        let (triangles, area) = measure(drawing);
        println!(
            "{label:<24} {triangles:>7} triangles, {:>5.2} Mpx covered ({:.2} windows)",
            area / 1e6,
            area / window
        );
    }
}
