//! The motor test panel: consent, per-motor and master sliders, the vehicle's reported
//! outputs beside them.

use crate::motor_test::{MAX_TEST_US, MotorTest, Reset};
use crate::station::Station;

use super::palette;

pub fn motor_test_ui(ui: &mut egui::Ui, panel: &mut MotorTest, station: &mut Station) {
    ui.heading("Motor test");
    ui.label("Spins the motors on the bench. The vehicle accepts it only on the ground; outputs fall back to 1000 µs 0.5 s after the last command, and everything is zeroed when you leave this panel, when the window loses focus or stops drawing, or on disconnect.");
    let mut consent = panel.consent;
    ui.checkbox(
        &mut consent,
        egui::RichText::new("Propellers removed — I am clear of the motors")
            .strong()
            .color(palette::WARN),
    );
    if consent != panel.consent {
        if consent {
            panel.consent = true;
        } else {
            panel.reset(station, Reset::ConsentWithdrawn);
        }
    }
    ui.add_enabled_ui(panel.consent, |ui| {
        let mut master = panel.master;
        if ui
            .add(egui::Slider::new(&mut master, 1000..=MAX_TEST_US).text("all motors (µs)"))
            .changed()
        {
            panel.set_master(master);
        }
        ui.separator();
        let reported = MotorTest::reported(station);
        egui::Grid::new("motor-sliders")
            .num_columns(3)
            .show(ui, |ui| {
                for (k, (out, rep)) in panel.outputs.iter_mut().zip(reported).enumerate() {
                    ui.add(
                        egui::Slider::new(out, 1000..=MAX_TEST_US).text(format!("M{} (µs)", k + 1)),
                    );
                    ui.label(rep.map_or("—".to_owned(), |v| format!("vehicle: {v} µs")));
                    let frac = rep.map_or(0.0, |v| ((v - 1000) as f32 / 1000.0).clamp(0.0, 1.0));
                    ui.add(egui::ProgressBar::new(frac).desired_width(120.0));
                    ui.end_row();
                }
            });
        if ui.button("All to 1000 µs").clicked() {
            panel.set_master(1000);
        }
    });
}
