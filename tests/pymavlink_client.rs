//! pymavlink, a client the project did not write, flies the vehicle through the
//! station's bridge: `hexa-gcs monitor --mavlink udpin:… --mavlink-commands` on a
//! simulated vehicle's pty, and `tests/clients/pymavlink_flight.py`.
//!
//! Without Python or pymavlink (`pip install pymavlink`) the test says SKIPPED and
//! passes, except under `CI=true`, where CI installs it and its absence is a failure.

mod support;

use std::io::Write;
use std::net::UdpSocket;
use std::path::Path;
use std::process::{Command, Stdio};

use support::{Proc, bin, sim_pty, temp_dir};

fn pymavlink() -> Option<String> {
    let ok = Command::new("python3")
        .args(["-c", "import pymavlink"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    ok.then(|| "python3".to_owned())
}

#[test]
fn pymavlink_takes_off_and_lands_through_the_bridge() {
    let Some(python) = pymavlink() else {
        let msg = "SKIPPED: python3 with pymavlink not found (pip install pymavlink)";
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{msg}: CI installs it"
        );
        // Past the harness's capture, so the skip is seen.
        let _ = writeln!(std::io::stderr(), "{msg}");
        return;
    };
    let (_sim, pty) = sim_pty(&["--seed", "8"]);
    // A free port: bind one, let it go, hand it to the station.
    let port = UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .expect("free port")
        .port();
    let dir = temp_dir("pymavlink");
    let _station = Proc(
        Command::new(bin("hexa-gcs"))
            .args(["monitor", "--port", &pty, "--no-record"])
            .args([
                "--mavlink",
                &format!("udpin:127.0.0.1:{port}"),
                "--mavlink-commands",
            ])
            .env("HEXA_GCS_DATA_DIR", &dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("hexa-gcs monitor"),
    );
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/clients/pymavlink_flight.py");
    let out = Command::new(python)
        .arg(&script)
        .arg(port.to_string())
        .output()
        .expect("python3");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    println!("{stdout}");
    assert!(stdout.starts_with("ok:"), "{stdout}");
}
