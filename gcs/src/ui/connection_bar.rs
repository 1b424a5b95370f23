//! The connection bar: ports (refreshed), a path field for what is not listed (ptys),
//! baud, Simulator (when built with it), connect/disconnect, and the link's state and quality.

use crate::bridge::Bridge;
use crate::link::port::list_serial_ports;
use crate::station::{LinkTarget, Station};

/// The bar's own form state (what the operator is typing), not the link's.
#[derive(Debug, Clone, PartialEq)]
pub struct ConnectionForm {
    pub path: String,
    pub baud: u32,
    pub ports: Vec<String>,
    pub last_refresh: f64,
}

impl Default for ConnectionForm {
    fn default() -> ConnectionForm {
        ConnectionForm {
            path: String::new(),
            baud: hexa_protocol::serial::DEFAULT_BAUD,
            ports: Vec::new(),
            last_refresh: f64::NEG_INFINITY,
        }
    }
}

pub const BAUDS: [u32; 6] = [9600, 19_200, 38_400, 57_600, 115_200, 230_400];
/// Ports are listed again this often, s.
const REFRESH_S: f64 = 2.0;

/// What the operator asked for in the bar; the app carries it out (so it can make the
/// motor test safe before a disconnect).
#[derive(Debug, Clone, PartialEq)]
pub enum BarAction {
    Connect(LinkTarget),
    Disconnect,
}

pub fn connection_bar_ui(
    ui: &mut egui::Ui,
    station: &Station,
    form: &mut ConnectionForm,
    now: f64,
) -> Option<BarAction> {
    let mut action = None;
    if now - form.last_refresh > REFRESH_S {
        form.ports = list_serial_ports();
        form.last_refresh = now;
    }
    ui.horizontal_wrapped(|ui| {
        let connected = station.is_connected();
        #[cfg(feature = "simulator")]
        {
            if ui
                .add_enabled(!connected, egui::Button::new("Simulator"))
                .on_hover_text("Fly the embedded simulated vehicle")
                .clicked()
            {
                action = Some(BarAction::Connect(LinkTarget::Simulator));
            }
            ui.separator();
        }
        egui::ComboBox::from_label("ports")
            .selected_text(if form.ports.is_empty() {
                "none found".to_owned()
            } else {
                format!("{} found", form.ports.len())
            })
            .show_ui(ui, |ui| {
                for p in form.ports.clone() {
                    ui.selectable_value(&mut form.path, p.clone(), p);
                }
            });
        let label = ui.label("Port:");
        ui.add(
            egui::TextEdit::singleline(&mut form.path)
                .hint_text("/dev/ttyUSB0 or a pty path")
                .desired_width(180.0),
        )
        .labelled_by(label.id);
        egui::ComboBox::from_label("baud")
            .selected_text(form.baud.to_string())
            .show_ui(ui, |ui| {
                for b in BAUDS {
                    ui.selectable_value(&mut form.baud, b, b.to_string());
                }
            });
        if connected {
            if ui.button("Disconnect").clicked() {
                action = Some(BarAction::Disconnect);
            }
        } else {
            let ok = !form.path.trim().is_empty();
            if ui.add_enabled(ok, egui::Button::new("Connect")).clicked() {
                action = Some(BarAction::Connect(LinkTarget::Serial {
                    path: form.path.trim().to_owned(),
                    baud: form.baud,
                }));
            }
        }
        ui.separator();
        let target = station
            .target()
            .map_or("—".to_owned(), LinkTarget::describe);
        ui.label(format!("{target}: {}", station.link_state_at(now).label()));
        let q = &station.quality;
        ui.label(format!(
            "{:.0} tok/s · rx {:.0} B/s · tx {:.0} B/s",
            q.tokens_per_s(),
            q.rx_bytes_per_s(),
            q.tx_bytes_per_s()
        ));
        let c = q.counters;
        let errors = c.dropped();
        ui.label(format!("errors {errors}")).on_hover_text(format!(
            "syntax {} · overflow {} · checksum {} · unknown {} · range {} · noise bytes {}",
            c.syntax, c.overflow, c.checksum, c.unknown, c.range, c.noise
        ));
        if q.drops.total() > 0 {
            ui.label(
                egui::RichText::new(format!("queue full: {} dropped", q.drops.total()))
                    .color(super::palette::BAD),
            )
            .on_hover_text(format!(
                "{} events the station was not taking in time (a stalled station; the \
                 recording has their bytes) · {} commands the port was not taking",
                q.drops.events, q.drops.commands
            ));
        }
        match q.silence_s(now) {
            Some(s) => ui.label(format!("heard {s:.1} s ago")),
            None => ui.label("never heard"),
        };
        if let Some(p) = &station.recording_path {
            ui.label(
                egui::RichText::new("REC")
                    .color(super::palette::BAD)
                    .strong(),
            )
            .on_hover_text(p.display().to_string());
        }
    });
    action
}

/// The MAVLink bridge's line: endpoints, whether commands are allowed, clients heard,
/// messages each way and what was dropped (hover: who the clients are).
pub fn mavlink_line_ui(ui: &mut egui::Ui, bridge: &Bridge, now: f64) {
    let clients: Vec<String> = bridge
        .clients(now)
        .map(|c| {
            format!(
                "system {} component {} at {}",
                c.system, c.component, c.peer
            )
        })
        .collect();
    let t = bridge.totals();
    let text = egui::RichText::new(bridge.status_line(now));
    let text = if t.dropped() > 0 {
        text.color(super::palette::WARN)
    } else {
        text
    };
    ui.label(text).on_hover_text(if clients.is_empty() {
        "no MAVLink client heard in the last 5 s".to_owned()
    } else {
        clients.join("\n")
    });
}
