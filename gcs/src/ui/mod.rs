//! Drawing only: every function here takes station state and an `egui::Ui`.

pub mod dictionary_view;
