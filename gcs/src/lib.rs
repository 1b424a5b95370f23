//! The Hexa ground station as a library: station logic in plain types that tests drive
//! without a window, and `ui/`, which only draws them.

pub mod app;
pub mod ui;
