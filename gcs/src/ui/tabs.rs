//! The central panel's tabs, each a small [`TabView`] (as egui_demo_lib's `View`): it
//! draws itself from the station core, and owns its own "on leave" safety, so the
//! motor test cannot forget to stop its motors when the operator switches away.
//!
//! `tabs!` below is the one list of tabs, as egui's demo app lists its demos: a tab
//! is added there in one line (and its view written), and the [`Tab`] the settings
//! remember, the window's order and the app's views all follow from it.

use serde::{Deserialize, Serialize};

use crate::replay::ReplaySession;
use crate::station_core::StationCore;

use super::camera::CameraTab;
use super::gestures::GesturesTab;
use super::plots::{PlotGroup, PlotView};

/// Each line: the tab (as the settings store it: renaming one forgets it), the field of
/// [`Tabs`] holding its view, and the view's type.
macro_rules! tabs {
    ($( $tab:ident => $field:ident: $view:ty, )*) => {
        /// A tab of the central panel, as the settings remember it.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
        pub enum Tab { $( $tab, )* }

        impl Tab {
            /// Every tab, in the order the window shows them.
            pub const ALL: [Tab; [$( Tab::$tab ),*].len()] = [$( Tab::$tab ),*];
        }

        /// Every tab's view, one field each.
        #[derive(Default)]
        pub struct Tabs {
            $( pub $field: $view, )*
        }

        impl Tabs {
            /// The view of `tab`.
            pub fn view_mut(&mut self, tab: Tab) -> &mut dyn TabView {
                match tab {
                    $( Tab::$tab => &mut self.$field, )*
                }
            }
        }
    };
}

tabs! {
    Plots => plots: PlotsTab,
    MotorTest => motor_test: MotorTestTab,
    Joystick => joystick: JoystickTab,
    Tuning => tuning: TuningTab,
    Camera => camera: CameraTab,
    Gestures => gestures: GesturesTab,
}

/// The first tab of the list.
impl Default for Tab {
    fn default() -> Tab {
        Tab::ALL[0]
    }
}

/// What a tab may use while it draws.
pub struct TabContext<'a> {
    pub core: &'a mut StationCore,
    /// Station clock of this frame, s.
    pub now: f64,
    /// The window has the keyboard focus.
    pub focused: bool,
    /// A recording is shown instead of a live link.
    pub replay: Option<&'a ReplaySession>,
}

pub trait TabView {
    fn title(&self) -> &'static str;

    /// Offered when viewing a recording (a recording cannot be commanded).
    fn in_replay(&self) -> bool {
        true
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut TabContext<'_>);

    /// The operator switched to another tab (or the window closes).
    fn on_leave(&mut self, _core: &mut StationCore) {}
}

pub struct PlotsTab {
    pub view: PlotView,
    pub groups: Vec<PlotGroup>,
}

impl Default for PlotsTab {
    fn default() -> PlotsTab {
        PlotsTab {
            view: PlotView::default(),
            groups: super::plots::groups(),
        }
    }
}

impl TabView for PlotsTab {
    fn title(&self) -> &'static str {
        "Plots"
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut TabContext<'_>) {
        let now = cx.replay.map_or(cx.now, |r| r.position);
        super::plots::plots_tab_ui(
            ui,
            &cx.core.station.store,
            &self.groups,
            &mut self.view,
            now,
        );
    }
}

#[derive(Default)]
pub struct MotorTestTab;

impl TabView for MotorTestTab {
    fn title(&self) -> &'static str {
        "Motor test"
    }

    fn in_replay(&self) -> bool {
        false
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut TabContext<'_>) {
        // Tell the core the panel is on screen: its stream stops without this.
        cx.core.motor_test_panel_drawn(cx.now, cx.focused);
        let core = &mut *cx.core;
        super::motor_test::motor_test_ui(ui, &mut core.motor_test, &mut core.station);
    }

    fn on_leave(&mut self, core: &mut StationCore) {
        core.motor_test_panel_left();
    }
}

#[derive(Default)]
pub struct JoystickTab;

impl TabView for JoystickTab {
    fn title(&self) -> &'static str {
        "Joystick"
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut TabContext<'_>) {
        let core = &mut *cx.core;
        super::joystick::joystick_ui(ui, &mut core.joystick, core.gamepad_error.as_deref());
    }
}

#[derive(Default)]
pub struct TuningTab;

impl TabView for TuningTab {
    fn title(&self) -> &'static str {
        "Tuning"
    }

    fn in_replay(&self) -> bool {
        false
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut TabContext<'_>) {
        let core = &mut *cx.core;
        super::tuning::tuning_ui(ui, &mut core.tuning, &mut core.station);
    }
}
