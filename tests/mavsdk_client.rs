//! MAVSDK (the C++ SDK behind many apps, here through `pip install mavsdk`), a client
//! the project did not write, flies the vehicle through the station's bridge:
//! connect, version, a parameter set and restored, arm → take off → in air → land →
//! landed → disarmed (`tests/clients/mavsdk_flight.py`). The station sends to MAVSDK's
//! port (`udpout`), as a vehicle does to 14540.
//!
//! Without MAVSDK the test says SKIPPED and passes, except under `CI=true`.

mod support;

use support::{free_udp_port, python_with, run_client, sim_pty, station_with_mavlink};

#[test]
fn mavsdk_arms_takes_off_waits_for_in_air_lands_and_sees_it_disarm() {
    let Some(python) = python_with("mavsdk.asyncio", "pip install mavsdk") else {
        return;
    };
    let (_sim, pty) = sim_pty(&["--seed", "8"]);
    let port = free_udp_port();
    let _station = station_with_mavlink(&pty, &format!("udpout:127.0.0.1:{port}"), "mavsdk");
    let out = run_client(python, "mavsdk_flight.py", &[port.to_string()]);
    println!("{out}");
    for step in [
        "version:",
        "armed: True",
        "in_air: True",
        "ON_GROUND",
        "armed: False",
    ] {
        assert!(out.contains(step), "{step}: {out}");
    }
}
