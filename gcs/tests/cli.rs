//! `hexa-gcs` on the command line: wrong input gives a clear message and exit code 2.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_hexa-gcs");

#[test]
fn bad_input_exits_2_with_a_message() {
    let dir = std::env::temp_dir().join(format!("hexa-gcs-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp");
    let not_a_recording = dir.join("x.hexarec");
    std::fs::write(&not_a_recording, b"hello").expect("write");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "export".into(),
                not_a_recording.display().to_string(),
                dir.join("o.csv").display().to_string(),
            ],
            "not a Hexa recording",
        ),
        (
            vec!["export".into(), "/no/such.hexarec".into(), "o.csv".into()],
            "/no/such.hexarec",
        ),
        (
            vec![
                "monitor".into(),
                "--port".into(),
                "/dev/no-such-port".into(),
            ],
            "does not exist",
        ),
        (
            vec!["--port".into(), "/dev/no-such-port".into()],
            "does not exist",
        ),
        (vec!["--baud".into(), "7".into()], "invalid value"),
        (vec!["--frobnicate".into()], "unexpected argument"),
    ];
    for (args, needle) in cases {
        let o = Command::new(BIN)
            .args(&args)
            .env("HEXA_GCS_DATA_DIR", &dir)
            .output()
            .expect("run hexa-gcs");
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        // Each cause said once (a chain printed with {:#} must not repeat itself).
        let line = err.lines().find(|l| l.contains(needle)).unwrap_or_default();
        let words: Vec<&str> = line.split(": ").collect();
        for (i, w) in words.iter().enumerate() {
            assert!(!words[i + 1..].contains(w), "{args:?}: repeated: {line}");
        }
    }
    let o = Command::new(BIN).arg("--help").output().expect("help");
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("monitor"));
}
