//! The joystick panel: device picker, live preview of raw and mapped values, mapping
//! and calibration of each stick, the button assignments.

use crate::joystick::manual::{ManualControl, StickState};

pub fn joystick_ui(ui: &mut egui::Ui, control: &mut ManualControl, backend: Option<&str>) {
    ui.heading("Joystick");
    if let Some(why) = backend {
        ui.label(format!("No gamepad support here: {why}"));
    }
    ui.horizontal(|ui| {
        let selected = control
            .device
            .and_then(|d| control.devices.iter().find(|(id, _)| *id == d))
            .map_or("none".to_owned(), |(_, n)| n.clone());
        egui::ComboBox::from_label("device")
            .selected_text(selected)
            .show_ui(ui, |ui| {
                for (id, name) in control.devices.clone() {
                    ui.selectable_value(&mut control.device, Some(id), name);
                }
            });
        ui.label(match control.state() {
            StickState::Absent => "no device",
            StickState::WaitingForCentre => "waiting for centred sticks and low throttle",
            StickState::Live => "live",
        });
    });
    ui.separator();
    egui::Grid::new("stick-mapping")
        .num_columns(8)
        .striped(true)
        .show(ui, |ui| {
            for h in [
                "stick",
                "axis",
                "raw",
                "mapped",
                "invert",
                "deadband",
                "expo",
                "calibrate",
            ] {
                ui.strong(h);
            }
            ui.end_row();
            let mut mapping = control.mapping.clone();
            for (stick, axis, m) in mapping.axes.iter_mut() {
                ui.label(stick.label());
                ui.add(egui::DragValue::new(axis).range(0..=3))
                    .on_hover_text(format!("raw axis number for {}", stick.label()));
                let raw = control.raw_axis(*axis);
                ui.monospace(raw.map_or("—".to_owned(), |r| format!("{r:+.3}")));
                let mapped = control.stick(*stick);
                ui.monospace(mapped.map_or("—".to_owned(), |v| format!("{v:+.3}")));
                ui.checkbox(&mut m.invert, format!("invert {}", stick.label()));
                ui.add(
                    egui::Slider::new(&mut m.deadband, 0.0..=0.3)
                        .text(format!("{} deadband", stick.label())),
                );
                ui.add(
                    egui::Slider::new(&mut m.expo, 0.0..=1.0)
                        .text(format!("{} expo", stick.label())),
                );
                ui.horizontal(|ui| {
                    if ui
                        .add_enabled(
                            raw.is_some(),
                            egui::Button::new(format!("set {} centre", stick.label())),
                        )
                        .clicked()
                        && let Some(r) = raw
                    {
                        m.centre = r;
                    }
                    if ui
                        .add_enabled(
                            raw.is_some(),
                            egui::Button::new(format!("set {} end", stick.label())),
                        )
                        .clicked()
                        && let Some(r) = raw
                    {
                        if r > m.centre { m.max = r } else { m.min = r }
                    }
                });
                ui.end_row();
            }
            control.mapping = mapping;
        });
    ui.separator();
    ui.label("Buttons (standard gamepad numbering: 0 South, 1 East, 2 North, 3 West, 4 Select, 5 left shoulder, 6 right shoulder). KILL needs both kill buttons held together.");
    egui::Grid::new("button-mapping")
        .num_columns(2)
        .show(ui, |ui| {
            for (action, button) in control.mapping.buttons.iter_mut() {
                let name = match action {
                    crate::joystick::Action::TakeOff => "take off",
                    crate::joystick::Action::Land => "land",
                    crate::joystick::Action::Proceed => "proceed",
                    crate::joystick::Action::Retreat => "retreat",
                    crate::joystick::Action::Manual => "manual on/off",
                    crate::joystick::Action::KillA => "kill (first of two)",
                    crate::joystick::Action::KillB => "kill (second of two)",
                };
                ui.label(name);
                ui.add(egui::DragValue::new(button).range(0..=6))
                    .on_hover_text(format!("button for {name}"));
                ui.end_row();
            }
        });
}
