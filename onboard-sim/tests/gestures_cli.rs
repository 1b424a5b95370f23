//! `hexa-sim gestures synth | train | classify` as a person uses them (SPEC §9): the
//! shipped model rebuilt byte for byte from its documented command, same seed → same
//! bytes, any label set, and bad files → exit 2 with a message.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_hexa-sim");
const SHIPPED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../assets/gestures/default_model.json"
);

fn tempdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hexa-gestures-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn hexa(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run hexa-sim")
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", stderr(&o));
    o
}

/// docs/GESTURES.md's command rebuilds `assets/gestures/default_model.json` exactly,
/// well within the 5 minutes the issue allows for 2 000 windows (these are 5 000), and prints Table A.1.
#[test]
fn the_shipped_model_is_rebuilt_byte_for_byte_by_its_command() {
    let d = tempdir("rebuild");
    let data = d.join("train.csv");
    let model = d.join("model.json");
    ok(hexa(&[
        "--seed",
        "1",
        "gestures",
        "synth",
        "--persons",
        "40",
        "--out",
        s(&data),
    ]));
    let started = std::time::Instant::now();
    let o = ok(hexa(&[
        "--seed",
        "1",
        "gestures",
        "train",
        "--data",
        s(&data),
        "--out",
        s(&model),
    ]));
    let took = started.elapsed().as_secs_f64();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("5-fold cross-validation, 800 points"), "{out}");
    assert!(out.contains("σ=0.8") && out.contains("λ=1e-4"), "{out}");
    assert!(out.contains("4000 gesture and 1000 noise windows"), "{out}");
    assert!(took < 300.0, "train took {took:.0} s");
    let built = std::fs::read(&model).expect("model written");
    let shipped = std::fs::read(SHIPPED).expect("shipped model");
    assert!(
        built == shipped,
        "the shipped model is not what its command builds"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Same data and seed: the same model bytes; another seed: another model. Labels are
/// anything, and without noise windows `train` makes its own.
#[test]
fn same_seed_same_bytes_and_any_label_set() {
    let d = tempdir("labels");
    let data = d.join("two.csv");
    ok(hexa(&[
        "--seed",
        "5",
        "gestures",
        "synth",
        "--persons",
        "2",
        "--out",
        s(&data),
    ]));
    // Relabel: the flight classes become other names, noise windows go away.
    let text = std::fs::read_to_string(&data).expect("csv");
    let mut relabelled = String::new();
    for (i, line) in text.lines().enumerate() {
        if i == 0 {
            relabelled += line;
            relabelled.push('\n');
            continue;
        }
        let mut f: Vec<&str> = line.splitn(4, ',').collect();
        let label = match f[2] {
            "noise" => continue,
            "idle" => "rest",
            "proceed" => "come",
            "retreat" => "go",
            _ => "wave",
        };
        f[2] = label;
        relabelled += &f.join(",");
        relabelled.push('\n');
    }
    let custom = d.join("custom.csv");
    std::fs::write(&custom, relabelled).expect("write");
    let train = |seed: &str, out: &Path| {
        ok(hexa(&[
            "--seed",
            seed,
            "gestures",
            "train",
            "--data",
            s(&custom),
            "--out",
            s(out),
        ]))
    };
    let (a, b, c) = (d.join("a.json"), d.join("b.json"), d.join("c.json"));
    let o = train("9", &a);
    assert!(
        stderr(&o).contains("no noise windows in the data; made 400"),
        "{}",
        stderr(&o)
    );
    train("9", &b);
    train("10", &c);
    let read = |p: &Path| std::fs::read(p).expect("model");
    assert!(read(&a) == read(&b), "same seed, different bytes");
    assert!(read(&a) != read(&c), "another seed, the same model");
    let model = String::from_utf8(read(&a)).expect("utf-8");
    assert!(
        model.contains(r#""classes":["come","go","rest","wave"]"#),
        "classes"
    );
    // Classify the same windows: one row per window, the header of SPEC §9.
    let pred = d.join("pred.csv");
    ok(hexa(&[
        "gestures",
        "classify",
        "--model",
        s(&a),
        "--data",
        s(&custom),
        "--out",
        s(&pred),
    ]));
    let rows = std::fs::read_to_string(&pred).expect("pred");
    let mut lines = rows.lines();
    assert_eq!(lines.next(), Some("window,predicted,confidence,human"));
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), 2 * 25 * 4);
    let right = body
        .iter()
        .zip(custom_labels(&custom))
        .filter(|(row, label)| row.split(',').nth(1) == Some(label.as_str()))
        .count();
    assert!(
        right as f64 >= 0.97 * body.len() as f64,
        "{right} of {}",
        body.len()
    );
    std::fs::remove_dir_all(&d).ok();
}

/// The label of each window of a CSV, in order.
fn custom_labels(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut out: Vec<(String, String)> = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.splitn(4, ',').collect();
        if out.last().map(|l| l.0.as_str()) != Some(f[0]) {
            out.push((f[0].to_string(), f[2].to_string()));
        }
    }
    out.into_iter().map(|l| l.1).collect()
}

fn fails_with(o: Output, what: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains(what), "expected `{what}` in: {e}");
    assert!(!e.contains("panicked"), "{e}");
}

/// Wrong header, a truncated window, a bad model (not JSON, another format, weights
/// that do not fit, a number that is not finite), a missing file: exit code 2 and a
/// message that says which file and what is wrong.
#[test]
fn bad_files_exit_2_with_a_message() {
    let d = tempdir("bad");
    let data = d.join("one.csv");
    ok(hexa(&[
        "--seed",
        "3",
        "gestures",
        "synth",
        "--persons",
        "1",
        "--out",
        s(&data),
    ]));
    let text = std::fs::read_to_string(&data).expect("csv");
    let out = d.join("out");

    let header = d.join("header.csv");
    std::fs::write(&header, text.replacen("hip_center_x", "hip_centre_x", 1)).expect("w");
    fails_with(
        hexa(&["gestures", "train", "--data", s(&header), "--out", s(&out)]),
        "wrong header",
    );
    fails_with(
        hexa(&[
            "gestures",
            "classify",
            "--model",
            SHIPPED,
            "--data",
            s(&header),
            "--out",
            s(&out),
        ]),
        "header.csv",
    );

    // The last window loses its last five rows.
    let lines: Vec<&str> = text.lines().collect();
    let truncated = d.join("truncated.csv");
    std::fs::write(&truncated, lines[..lines.len() - 5].join("\n") + "\n").expect("w");
    fails_with(
        hexa(&[
            "gestures",
            "train",
            "--data",
            s(&truncated),
            "--out",
            s(&out),
        ]),
        "25 rows, a window has 30",
    );
    fails_with(
        hexa(&[
            "gestures",
            "classify",
            "--model",
            SHIPPED,
            "--data",
            s(&truncated),
            "--out",
            s(&out),
        ]),
        "truncated.csv",
    );

    let shipped = std::fs::read_to_string(SHIPPED).expect("model");
    let bad_models = [
        (
            "not-json.json",
            "{ this is not json".to_string(),
            "not valid JSON",
        ),
        (
            "format.json",
            shipped.replacen("hexa-gesture-model", "some-other-model", 1),
            "not a gesture model",
        ),
        (
            "version.json",
            shipped.replacen(r#""version":1"#, r#""version":7"#, 1),
            "model version 7",
        ),
        (
            "shape.json",
            shipped.replacen(r#""inputs":180"#, r#""inputs":170"#, 1),
            "inconsistent model",
        ),
        (
            "finite.json",
            // JSON has no infinity: an overflowing number is refused by the parser.
            shipped.replacen(r#""band":["#, r#""band":[1e999,"#, 1),
            "not valid JSON",
        ),
        ("empty.json", String::new(), "not valid JSON"),
    ];
    for (name, body, what) in bad_models {
        let path = d.join(name);
        std::fs::write(&path, body).expect("w");
        fails_with(
            hexa(&[
                "gestures",
                "classify",
                "--model",
                s(&path),
                "--data",
                s(&data),
                "--out",
                s(&out),
            ]),
            what,
        );
        fails_with(
            hexa(&[
                "gestures",
                "classify",
                "--model",
                s(&path),
                "--data",
                s(&data),
                "--out",
                s(&out),
            ]),
            name,
        );
    }
    // The vehicle refuses a bad model before it starts.
    let script = d.join("s.txt");
    std::fs::write(&script, "1 end\n").expect("w");
    fails_with(
        hexa(&[
            "--gesture-model",
            s(&d.join("shape.json")),
            "run",
            "--script",
            s(&script),
            "--out",
            s(&out),
        ]),
        "gesture model",
    );
    fails_with(
        hexa(&[
            "gestures",
            "train",
            "--data",
            s(&d.join("missing.csv")),
            "--out",
            s(&out),
        ]),
        "missing.csv",
    );
    std::fs::remove_dir_all(&d).ok();
}

/// `run --gestures` with the skeleton-noise fault: the run ends on the ground.
#[test]
fn run_with_gestures_and_the_noise_fault_stays_on_the_ground() {
    let d = tempdir("run");
    let script = d.join("s.txt");
    std::fs::write(&script, "1 gesture takeoff_landing\n12 end\n").expect("w");
    let out = d.join("run.csv");
    let o = ok(hexa(&[
        "--seed",
        "4",
        "--fault",
        "skeleton-noise=60",
        "run",
        "--script",
        s(&script),
        "--out",
        s(&out),
    ]));
    assert!(stderr(&o).contains("final mode Ground"), "{}", stderr(&o));
    let o = ok(hexa(&[
        "--seed",
        "4",
        "run",
        "--script",
        s(&script),
        "--out",
        s(&out),
    ]));
    assert!(!stderr(&o).contains("final mode Ground"), "{}", stderr(&o));
    std::fs::remove_dir_all(&d).ok();
}
