//! pymavlink, a client the project did not write, flies the vehicle through the
//! station's bridge: `hexa-gcs monitor --mavlink udpin:… --mavlink-commands` on a
//! simulated vehicle's pty, and `tests/clients/pymavlink_flight.py`.
//!
//! Without Python or pymavlink (`pip install pymavlink`) the test says SKIPPED and
//! passes, except under `CI=true`, where CI installs it and its absence is a failure.

mod support;

use support::{free_udp_port, python_with, run_client, sim_pty, station_with_mavlink};

#[test]
fn pymavlink_takes_off_and_lands_through_the_bridge() {
    let Some(python) = python_with("pymavlink", "pip install pymavlink") else {
        return;
    };
    let (_sim, pty) = sim_pty(&["--seed", "8"]);
    let port = free_udp_port();
    let _station = station_with_mavlink(&pty, &format!("udpin:127.0.0.1:{port}"), "pymavlink");
    let stdout = run_client(python, "pymavlink_flight.py", &[port.to_string()]);
    println!("{stdout}");
}
