//! What the station remembers between runs (eframe's storage): the last link, the
//! joystick mapping and calibration, the panel layout, the plot window.

use serde::{Deserialize, Serialize};

use crate::joystick::Mapping;
use crate::station::LinkTarget;
/// The tabs are listed once, with their views (`ui/tabs.rs`).
pub use crate::ui::tabs::Tab;

/// Key in eframe's storage.
/// v2: the layout became one nested value (v1's settings are not read; the defaults
/// apply once).
pub const KEY: &str = "hexa-gcs-settings-v2";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SavedLink {
    Simulator,
    Serial { path: String, baud: u32 },
}

impl SavedLink {
    pub fn from_target(t: &LinkTarget) -> SavedLink {
        match t {
            LinkTarget::Simulator => SavedLink::Simulator,
            LinkTarget::Serial { path, baud } => SavedLink::Serial {
                path: path.clone(),
                baud: *baud,
            },
        }
    }
}

/// The window's layout: which tab and panels are shown, the plot window. The app holds
/// this value itself, so saving and restoring copy it whole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Layout {
    pub tab: Tab,
    pub show_console: bool,
    pub show_views: bool,
    pub show_dictionary: bool,
    pub plot_window_s: f64,
}

impl Default for Layout {
    fn default() -> Layout {
        Layout {
            tab: Tab::Plots,
            show_console: true,
            show_views: true,
            show_dictionary: false,
            plot_window_s: 30.0,
        }
    }
}

impl Layout {
    /// What to save: never reopen on the motor test panel.
    pub fn to_save(&self) -> Layout {
        Layout {
            tab: if self.tab == Tab::MotorTest {
                Tab::Plots
            } else {
                self.tab
            },
            ..self.clone()
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct Settings {
    pub last_link: Option<SavedLink>,
    pub mapping: Mapping,
    pub layout: Layout,
}

impl Settings {
    pub fn load(storage: Option<&dyn eframe::Storage>) -> Settings {
        storage
            .and_then(|s| eframe::get_value(s, KEY))
            .unwrap_or_default()
    }

    pub fn save(&self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, KEY, self);
    }

    /// What to connect to at start-up, and a notice when the remembered port is gone
    /// (the station then flies the simulator rather than failing; built without the
    /// simulator, it waits for the port).
    pub fn startup_link(&self) -> (LinkTarget, Option<String>) {
        match &self.last_link {
            Some(SavedLink::Serial { path, baud }) => {
                if std::path::Path::new(path).exists() {
                    (
                        LinkTarget::Serial {
                            path: path.clone(),
                            baud: *baud,
                        },
                        None,
                    )
                } else if cfg!(feature = "simulator") {
                    (
                        LinkTarget::Simulator,
                        Some(format!(
                            "{path} (last used) is not here; connected to the simulator instead"
                        )),
                    )
                } else {
                    // No simulator to fall back to: wait for the port to come back.
                    (
                        LinkTarget::Serial {
                            path: path.clone(),
                            baud: *baud,
                        },
                        Some(format!("{path} (last used) is not here yet")),
                    )
                }
            }
            _ => (LinkTarget::Simulator, None),
        }
    }
}
