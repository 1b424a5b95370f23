//! MAVProxy (`pip install mavproxy`), driven through pexpect as a person types, flies
//! the vehicle through the station's bridge: online, `param fetch`/`show`/`set`,
//! `arm throttle`, `takeoff 1`, `mode LAND`, disarmed on touchdown
//! (`tests/clients/mavproxy_session.py`). The station listens (`udpin`) and MAVProxy
//! connects to it (`--master=udpout:…`).
//!
//! Without MAVProxy and pexpect the test says SKIPPED and passes, except under `CI=true`.

mod support;

use support::{free_udp_port, python_with, run_client, sim_pty, station_with_mavlink};

#[test]
fn mavproxy_arms_takes_off_and_lands_by_mode_as_a_person_types() {
    let Some(python) = python_with("MAVProxy, pexpect", "pip install mavproxy pexpect") else {
        return;
    };
    let (_sim, pty) = sim_pty(&["--seed", "8"]);
    let port = free_udp_port();
    let _station = station_with_mavlink(&pty, &format!("udpin:127.0.0.1:{port}"), "mavproxy");
    let out = run_client(python, "mavproxy_session.py", &[port.to_string()]);
    println!("{out}");
    for said in [
        "COMPONENT_ARM_DISARM: ACCEPTED",
        "NAV_TAKEOFF: ACCEPTED",
        "DO_SET_MODE: ACCEPTED",
        "DISARMED",
    ] {
        assert!(out.contains(said), "{said}: {out}");
    }
}
