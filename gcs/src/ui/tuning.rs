//! The tuning panel: pick a loop, amplitude and duration, run a step, see the response
//! over its setpoint with the metrics beside the previous run and the thesis's loop;
//! edit and upload gains, confirmed by the vehicle's echo; revert at one click.

use crate::stepinfo::StepInfo;
use egui_plot::{Legend, Line, Plot, PlotPoints};
use hexa_protocol::LoopAxis;

use crate::station::Station;
use crate::tuning::{self, Tuning, axis_label, axis_unit};

use super::palette;

/// The station core updates `t` each step (`Tuning::update`); this only draws it.
pub fn tuning_ui(ui: &mut egui::Ui, t: &mut Tuning, station: &mut Station) {
    ui.heading("PID tuning");
    ui.horizontal_wrapped(|ui| {
        egui::ComboBox::from_label("loop").selected_text(axis_label(t.axis)).show_ui(ui, |ui| {
            for a in LoopAxis::ALL {
                ui.selectable_value(&mut t.axis, a, axis_label(a));
            }
        });
        let unit = axis_unit(t.axis);
        ui.add(egui::DragValue::new(&mut t.amplitude).speed(0.1).suffix(unit)).on_hover_text("step amplitude");
        ui.add(egui::DragValue::new(&mut t.duration_s).range(0.2..=10.0).speed(0.1).suffix(" s")).on_hover_text("step duration");
        let measuring = t.runs.last().is_some_and(|r| r.is_measuring());
        if ui
            .add_enabled(!measuring, egui::Button::new(if measuring { "Measuring…" } else { "Run step" }))
            .on_hover_text("Attitude steps in Tracking or Manual; position steps in Tracking")
            .clicked()
            && let Err(e) = t.run_step(station)
        {
            station.last_error = Some(format!("step: {e}"));
        }
        ui.label("Attitude steps hold the position loop and let the vehicle drift: keep them short (about 1 s) and small. The vehicle refuses a step outside Tracking (attitude steps: or Manual) with reason 5.");
    });
    ui.separator();
    ui.columns(2, |cols| {
        response_plot(&mut cols[0], t);
        metrics_table(&mut cols[1], t);
        gains_editor(&mut cols[1], t, station);
    });
}

fn response_plot(ui: &mut egui::Ui, t: &Tuning) {
    let (last, previous) = t.last_two();
    let running = t
        .runs
        .last()
        .filter(|r| r.is_measuring() && r.axis == t.axis);
    let Some(run) = running.or(last) else {
        ui.label("No step yet.");
        return;
    };
    if let Some(why) = t.runs.last().and_then(|r| r.failure.as_deref()) {
        ui.colored_label(palette::WARN, format!("Last step not measured: {why}."));
    }
    let points = |s: &[[f64; 2]]| PlotPoints::new(s.to_vec());
    let shown = Plot::new("tuning-response")
        .height(260.0)
        .legend(Legend::default())
        .x_axis_label("vehicle time since the step (s)")
        .y_axis_label(format!(
            "{} ({})",
            axis_label(run.axis),
            axis_unit(run.axis)
        ))
        .show(ui, |p| {
            p.line(Line::new("response", points(&run.response)));
            p.line(Line::new("setpoint", points(&run.setpoint)));
            if let Some(prev) = previous.filter(|p| !std::ptr::eq(*p, run)) {
                p.line(
                    Line::new("previous response", points(&prev.response))
                        .color(egui::Color32::from_gray(120)),
                );
            }
        });
    // The plot is a control (pan, zoom, hover): name it for a screen reader.
    shown
        .response
        .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Figure, true, "step response plot"));
}

/// A metrics row: label, how to read it, and its unit ("s" or "%").
type MetricRow = (&'static str, fn(&StepInfo) -> f64, &'static str);

fn metrics_table(ui: &mut egui::Ui, t: &Tuning) {
    let (last, previous) = t.last_two();
    let thesis = tuning::thesis_metrics(t.axis);
    ui.strong("Step metrics (python-control step_info conventions)");
    egui::Grid::new("tuning-metrics")
        .striped(true)
        .num_columns(4)
        .show(ui, |ui| {
            for h in ["", "this run", "previous", "thesis (identified)"] {
                ui.strong(h);
            }
            ui.end_row();
            let cell =
                |ui: &mut egui::Ui, s: Option<StepInfo>, f: fn(&StepInfo) -> f64, fmt: &str| {
                    ui.monospace(s.map_or("—".to_owned(), |s| {
                        if fmt == "%" {
                            format!("{:.1} %", f(&s))
                        } else {
                            format!("{:.3} s", f(&s))
                        }
                    }));
                };
            let rows: [MetricRow; 4] = [
                ("rise time", |s| s.rise_time, "s"),
                ("settling time", |s| s.settling_time, "s"),
                ("overshoot", |s| s.overshoot_pct, "%"),
                ("peak time", |s| s.peak_time, "s"),
            ];
            for (name, f, fmt) in rows {
                ui.label(name);
                cell(ui, last.and_then(|r| r.info), f, fmt);
                cell(ui, previous.and_then(|r| r.info), f, fmt);
                cell(ui, thesis, f, fmt);
                ui.end_row();
            }
        });
}

fn gains_editor(ui: &mut egui::Ui, t: &mut Tuning, station: &mut Station) {
    ui.separator();
    ui.strong(format!("Gains of the {} loop", axis_label(t.axis)));
    let reported = Tuning::reported_gains(station, t.axis);
    let loaded = t.edit_axis == Some(t.axis);
    ui.horizontal(|ui| {
        for (k, name) in ["P", "I", "D"].iter().enumerate() {
            ui.label(*name);
            ui.add_enabled(
                loaded,
                egui::DragValue::new(&mut t.edit[k])
                    .speed(0.01)
                    .range(0.0..=1000.0),
            )
            .on_hover_text(format!("{name} gain to upload"));
            ui.label(reported[k].map_or("(vehicle: —)".to_owned(), |v| {
                format!("(vehicle: {v:.3})")
            }));
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Load vehicle's gains").clicked() && !t.load_reported(station) {
            station.last_error = Some("the vehicle has not reported these gains yet".into());
        }
        if ui
            .add_enabled(loaded, egui::Button::new("Upload"))
            .on_disabled_hover_text("waiting for the vehicle to report this loop's gains")
            .clicked()
            && let Err(e) = t.upload(station)
        {
            station.last_error = Some(format!("upload: {e}"));
        }
        if ui
            .add_enabled(
                t.previous.is_some(),
                egui::Button::new("Revert to previous gains"),
            )
            .clicked()
            && let Err(e) = t.revert(station)
        {
            station.last_error = Some(format!("revert: {e}"));
        }
        match t.confirmed(station) {
            Some(true) => {
                ui.colored_label(palette::OK, "confirmed by the vehicle");
            }
            Some(false) => {
                ui.colored_label(palette::WARN, "waiting for the vehicle's echo…");
            }
            None => {}
        }
    });
}
