//! `hexa-gcs export REC OUT.tlog` (SPEC §10): a recorded session as a MAVLink telemetry
//! log, read back by pymavlink as the field's log tools read it
//! (`tests/clients/tlog_check.py`): the bridge's message types and rates, wall-clock
//! timestamps in order within the session, values equal to the CSV export's.
//!
//! Without pymavlink the test says SKIPPED and passes, except under `CI=true`.

mod support;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use support::{Proc, bin, python_with, run_client, sim_pty, temp_dir};

fn unix_us() -> u128 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_micros())
}

#[test]
fn a_recorded_session_exports_as_a_tlog_pymavlink_reads() {
    let Some(python) = python_with("pymavlink", "pip install pymavlink") else {
        return;
    };
    let dir = temp_dir("tlog");
    let (_sim, pty) = sim_pty(&["--seed", "4"]);
    let start = unix_us();
    let mut monitor = Proc(
        Command::new(bin("hexa-gcs"))
            .args(["monitor", "--port", &pty])
            .env("HEXA_GCS_DATA_DIR", &dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("hexa-gcs monitor"),
    );
    std::thread::sleep(Duration::from_secs(8));
    let _ = monitor.0.kill();
    let _ = monitor.0.wait();
    let end = unix_us();
    let rec = std::fs::read_dir(dir.join("recordings"))
        .expect("recordings")
        .flatten()
        .next()
        .expect("a recording")
        .path();
    let export = |out: &Path| {
        let o = Command::new(bin("hexa-gcs"))
            .arg("export")
            .arg(&rec)
            .arg(out)
            .output()
            .expect("export");
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{err}");
        err
    };
    let (tlog, csv) = (dir.join("session.tlog"), dir.join("session.csv"));
    let said = export(&tlog);
    assert!(said.contains("MAVLink messages"), "{said}");
    export(&csv);
    let stdout = run_client(
        python,
        "tlog_check.py",
        &[
            tlog.as_os_str().to_owned(),
            csv.as_os_str().to_owned(),
            start.to_string().into(),
            end.to_string().into(),
        ],
    );
    println!("{said}{stdout}");
    // Each record: 8-byte big-endian µs, then a MAVLink 2 frame (0xFD).
    let bytes = std::fs::read(&tlog).expect("tlog");
    assert_eq!(bytes.get(8), Some(&0xFD), "the first frame after its time");
    let first = u64::from_be_bytes(bytes[..8].try_into().expect("8 bytes"));
    assert!(
        u128::from(first) + 1_000_000 >= start && u128::from(first) <= end,
        "{first}"
    );
}
