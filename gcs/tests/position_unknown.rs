//! A position the vehicle reports unknown (`pv` 0) is drawn as unknown: no marker in
//! the X–Y view, greyed and labelled in the position plot.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use hexa_gcs::position_validity::{PositionValidity, unknown_spans};
use hexa_gcs::store::TelemetryStore;
use hexa_gcs::ui::plots::{PlotView, groups, plot_group_ui, validity_runs};
use hexa_gcs::ui::xy_view::{place_label, xy_view_ui};
use hexa_protocol::TokenId;
use proptest::prelude::*;

/// A minute of a vehicle that loses the target at 40 s and finds it again at 50 s.
fn store_losing_the_target() -> TelemetryStore {
    let mut store = TelemetryStore::default();
    for k in 0..600 {
        let t = f64::from(k) * 0.1;
        let lost = (40.0..50.0).contains(&t);
        store.record(t, TokenId::PosX, -1500 + (k % 7));
        store.record(t, TokenId::PosY, 20);
        if k % 2 == 0 {
            store.record(t, TokenId::PosValid, i32::from(!lost));
        }
    }
    store
}

#[test]
fn the_unknown_span_is_where_the_vehicle_said_so() {
    let store = store_losing_the_target();
    let spans = unknown_spans(&store, 0.0, 60.0);
    assert_eq!(spans.len(), 1, "{spans:?}");
    let (a, b) = spans[0];
    assert!(
        (a - 40.0).abs() < 1e-9 && (b - 50.0).abs() < 1e-9,
        "{spans:?}"
    );
    // The px line is cut there: measured, unknown, measured again.
    let pts: Vec<[f64; 2]> = store
        .series(TokenId::PosX)
        .iter()
        .map(|(t, v)| [t, f64::from(v)])
        .collect();
    let runs = validity_runs(pts, |p| p[0], &spans, true);
    let kinds: Vec<bool> = runs.iter().map(|(_, known)| *known).collect();
    assert_eq!(kinds, vec![true, false, true]);
    assert!(
        runs[1]
            .0
            .iter()
            .skip(1)
            .all(|p| (40.0..50.0).contains(&p[0]))
    );
}

fn xy_harness(store: TelemetryStore) -> Harness<'static, TelemetryStore> {
    let mut h = Harness::builder()
        .with_size(egui::vec2(300.0, 300.0))
        .build_ui_state(
            |ui, store: &mut TelemetryStore| xy_view_ui(ui, store, 260.0),
            store,
        );
    h.run();
    h
}

#[test]
fn the_xy_view_draws_no_vehicle_where_the_position_is_unknown() {
    let mut store = store_losing_the_target();
    store.record(60.0, TokenId::PosValid, 0);
    assert_eq!(PositionValidity::latest(&store), PositionValidity::Unknown);
    let h = xy_harness(store);
    assert!(
        h.query_by_label("Position view: position unknown (no vision fix)")
            .is_some()
    );
    // Measured again: the vehicle is placed.
    let mut store = store_losing_the_target();
    store.record(60.0, TokenId::PosValid, 1);
    let h = xy_harness(store);
    assert!(
        h.query_by_label_contains("vehicle -1.50 m north, 0.02 m east")
            .is_some()
    );
}

#[test]
fn the_position_plot_draws_the_unknown_span_without_panicking() {
    let store = store_losing_the_target();
    let group = groups()
        .into_iter()
        .find(|g| g.series.iter().any(|s| s.id == TokenId::PosX))
        .expect("a position plot");
    assert!(
        group.series.iter().all(|s| s.id != TokenId::PosValid),
        "validity is not a line of its own"
    );
    let mut h = Harness::builder()
        .with_size(egui::vec2(600.0, 300.0))
        .build_ui_state(
            move |ui, (store, view): &mut (TelemetryStore, PlotView)| {
                view.window_s = 60.0;
                plot_group_ui(ui, store, &group, view, 60.0);
            },
            (store, PlotView::default()),
        );
    h.run();
    assert!(h.query_by_label("Position vs setpoint (m) plot").is_some());
}

proptest! {
    /// The vehicle holds its setpoint most of a flight, so their markers often share
    /// pixels: wherever the two are, the second label never covers the first (nor the
    /// target's, already placed above right of the centre).
    #[test]
    fn the_vehicle_and_setpoint_labels_never_cover_each_other(
        vx in 0.0f32..260.0, vy in 0.0f32..260.0,
        dx in -80.0f32..80.0, dy in -80.0f32..80.0,
    ) {
        let target = egui::Rect::from_min_size(egui::pos2(138.0, 108.0), egui::vec2(36.0, 14.0));
        let vehicle = place_label(egui::pos2(vx, vy), egui::vec2(44.0, 14.0), &[target]);
        let setpoint = place_label(
            egui::pos2(vx + dx, vy + dy),
            egui::vec2(50.0, 14.0),
            &[target, vehicle],
        );
        prop_assert!(!vehicle.intersects(target), "{vehicle:?} over the target's {target:?}");
        prop_assert!(!setpoint.intersects(vehicle), "{setpoint:?} over {vehicle:?}");
        prop_assert!(!setpoint.intersects(target), "{setpoint:?} over the target's {target:?}");
    }
}

#[test]
fn a_setpoint_on_the_vehicle_labels_beside_it() {
    let at = egui::pos2(100.0, 100.0);
    let vehicle = place_label(at, egui::vec2(44.0, 14.0), &[]);
    let setpoint = place_label(at, egui::vec2(50.0, 14.0), &[vehicle]);
    // Same marker, other side: read apart, and both still next to it.
    assert!(
        vehicle.min.x > at.x && setpoint.max.x < at.x,
        "{vehicle:?} {setpoint:?}"
    );
    assert!((vehicle.min.y - setpoint.min.y).abs() < 1.0);
}
