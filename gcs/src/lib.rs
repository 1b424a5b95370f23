//! The Hexa ground station as a library: station logic in plain types that tests drive
//! without a window ([`station`], [`link`], [`store`], [`commands`], [`recording`],
//! [`replay`], [`export`], [`monitor`]), and [`ui`], which only draws them.

pub mod app;
pub mod bridge;
pub mod camera;
pub mod capture;
pub mod commands;
pub mod draw_budget;
pub mod export;
pub mod feed;
pub mod gestures;
pub mod joystick;
pub mod kill;
pub mod link;
pub mod monitor;
pub mod motor_test;
pub mod position_validity;
pub mod recording;
pub mod renderer;
pub mod replay;
pub mod settings;
pub mod station;
pub mod station_core;
pub mod stepinfo;
pub mod store;
pub mod tuning;
pub mod ui;
pub mod wake;
