//! Drawing only: every function here takes station state and an `egui::Ui`. The
//! station's logic lives in [`crate::station`]; these files only show it and turn
//! clicks into calls on it.

pub mod attitude;
pub mod banner;
pub mod camera;
pub mod commands;
pub mod connection_bar;
pub mod console;
pub mod dictionary_view;
pub mod gestures;
pub mod joystick;
pub mod motor_test;
pub mod plot_scale;
pub mod plots;
pub mod replay;
pub mod status;
pub mod tabs;
pub mod trace;
pub mod tuning;
pub mod xy_view;

/// Colours with meaning, used across the panels.
pub mod palette {
    use egui::Color32;
    pub const KILL: Color32 = Color32::from_rgb(200, 30, 30);
    pub const OK: Color32 = Color32::from_rgb(60, 170, 90);
    pub const WARN: Color32 = Color32::from_rgb(230, 160, 30);
    pub const BAD: Color32 = Color32::from_rgb(220, 60, 50);
    pub const LIT: Color32 = Color32::from_rgb(40, 110, 200);
}
