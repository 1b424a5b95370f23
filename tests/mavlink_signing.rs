//! MAVLink 2 signing end to end (SPEC §10, `--mavlink-signing-key`), pymavlink's
//! signing as the client (`tests/clients/pymavlink_signing.py`): unsigned, wrong-key,
//! stale and replayed messages do nothing and are counted; signed commands fly; what
//! goes out verifies with the key. And `--mavlink-commands` beyond loopback without a
//! key is refused at start, naming the flag.
//!
//! Without pymavlink the flight test says SKIPPED and passes, except under `CI=true`.

mod support;

use std::process::{Command, Stdio};

use support::{Proc, bin, free_udp_port, python_with, run_client, sim_pty, temp_dir};

const PASSPHRASE: &str = "hexa field test 2026";

#[test]
fn only_signed_fresh_messages_command_the_vehicle() {
    let Some(python) = python_with("pymavlink", "pip install pymavlink") else {
        return;
    };
    let (_sim, pty) = sim_pty(&["--seed", "8"]);
    let port = free_udp_port();
    let dir = temp_dir("signing");
    let key = dir.join("mavlink.key");
    std::fs::write(&key, format!("{PASSPHRASE}\n")).expect("key file");
    let status = dir.join("monitor.out");
    let station = Proc(
        Command::new(bin("hexa-gcs"))
            .args(["monitor", "--port", &pty, "--no-record"])
            .args(["--mavlink", &format!("udpin:127.0.0.1:{port}")])
            .arg("--mavlink-commands")
            .arg("--mavlink-signing-key")
            .arg(&key)
            .env("HEXA_GCS_DATA_DIR", &dir)
            .stdout(std::fs::File::create(&status).expect("status file"))
            .stderr(Stdio::null())
            .spawn()
            .expect("hexa-gcs monitor"),
    );
    let stdout = run_client(
        python,
        "pymavlink_signing.py",
        &[port.to_string(), PASSPHRASE.to_owned()],
    );
    println!("{stdout}");
    // The station's own count of what it dropped, from its last status line.
    std::thread::sleep(std::time::Duration::from_millis(1200));
    drop(station);
    let text = std::fs::read_to_string(&status).expect("status");
    let last = text
        .lines()
        .rev()
        .find(|l| l.contains("bad signature"))
        .unwrap_or_else(|| panic!("no signing counters in the status line:\n{text}"));
    println!("{last}");
    let count = |label: &str| -> u64 {
        last.split(label)
            .nth(1)
            .and_then(|rest| rest.trim_start().split([',', ')']).next())
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or_else(|| panic!("{label} in {last}"))
    };
    // Three strangers, six messages each; the wrong key's, the stale ones and the replay.
    assert!(count("unsigned ") >= 6, "{last}");
    assert!(count("bad signature ") >= 13, "{last}");
}

#[test]
fn commands_beyond_loopback_need_a_key() {
    let dir = temp_dir("signing-refused");
    let pty = dir.join("tty"); // exists: the check is the bridge's, not the port's
    std::fs::write(&pty, "").expect("file");
    for endpoint in [
        "udpin:0.0.0.0:14599",
        "udpout:192.0.2.7:14550",
        "tcpin:0.0.0.0:5799",
    ] {
        let out = Command::new(bin("hexa-gcs"))
            .args(["monitor", "--port"])
            .arg(&pty)
            .args(["--no-record", "--mavlink", endpoint, "--mavlink-commands"])
            .env("HEXA_GCS_DATA_DIR", &dir)
            .output()
            .expect("hexa-gcs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{endpoint}: {err}");
        assert!(err.contains("--mavlink-signing-key"), "{endpoint}: {err}");
    }
    // A key that cannot be read is an error naming the flag, before anything binds.
    let out = Command::new(bin("hexa-gcs"))
        .args(["monitor", "--port"])
        .arg(&pty)
        .args([
            "--no-record",
            "--mavlink",
            "udpin:0.0.0.0:14599",
            "--mavlink-commands",
        ])
        .args(["--mavlink-signing-key", "/nonexistent/key"])
        .env("HEXA_GCS_DATA_DIR", &dir)
        .output()
        .expect("hexa-gcs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--mavlink-signing-key /nonexistent/key"),
        "{err}"
    );
}
