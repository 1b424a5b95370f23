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
///
/// Exactly holds where the shipped model was built: x86-64 Linux with glibc, as CI runs.
/// The people's motions, the normal draws and the training call the platform's maths
/// library (`exp`, `sin`, `ln`…), which may round a last bit differently elsewhere
/// (macOS, musl, Windows) and so draw a different, equally good model. There the test
/// says so and checks the model loads and is the same size instead.
#[test]
fn the_shipped_model_is_rebuilt_byte_for_byte_by_its_command() {
    let d = tempdir("rebuild");
    let data = d.join("train.csv");
    let model = d.join("model.json");
    ok(hexa(&[
        "gestures",
        "synth",
        "--persons",
        "40",
        "--out",
        s(&data),
        "--seed",
        "1",
    ]));
    let started = std::time::Instant::now();
    let o = ok(hexa(&[
        "gestures",
        "train",
        "--data",
        s(&data),
        "--out",
        s(&model),
        "--seed",
        "1",
    ]));
    let took = started.elapsed().as_secs_f64();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("5-fold cross-validation, 600 points"), "{out}");
    assert!(out.contains("σ = 1.6 torso lengths, λ = 1e-4"), "{out}");
    assert!(out.contains("6000 gesture and 1000 noise windows"), "{out}");
    assert!(took < 300.0, "train took {took:.0} s");
    let built = std::fs::read(&model).expect("model written");
    let shipped = std::fs::read(SHIPPED).expect("shipped model");
    if cfg!(all(
        target_arch = "x86_64",
        target_os = "linux",
        target_env = "gnu"
    )) {
        assert!(
            built == shipped,
            "the shipped model is not what its command builds"
        );
    } else {
        eprintln!(
            "the shipped model's bytes hold on x86-64 Linux glibc, where it was built; \
             here only its shape is compared"
        );
        let load = |p: &std::path::Path| {
            hexa_sim::onboard::gestures::GestureModel::load(p).expect("a model that loads")
        };
        let (a, b) = (load(&model), load(std::path::Path::new(SHIPPED)));
        assert_eq!(a.kernel.centres.len(), b.kernel.centres.len());
        assert_eq!(a.network.classes, b.network.classes);
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `persons` synthetic people of `seed` (`gestures synth`), the flight classes renamed
/// and the noise windows left out, to `out`.
fn relabelled_people(dir: &Path, seed: &str, persons: &str, out: &Path) {
    let data = dir.join(format!("synth-{seed}.csv"));
    ok(hexa(&[
        "gestures",
        "synth",
        "--persons",
        persons,
        "--out",
        s(&data),
        "--seed",
        seed,
    ]));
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
            "other" => "else",
            _ => "wave",
        };
        f[2] = label;
        relabelled += &f.join(",");
        relabelled.push('\n');
    }
    std::fs::write(out, relabelled).expect("write");
}

/// Same data and seed: the same model bytes; another seed: another model. Labels are
/// anything, and without noise windows `train` makes its own. Trained under those labels
/// on as many people as the shipped model (40, docs/GESTURES.md), the model recognises
/// people of another seed, whom it never saw, as the shipped one must (≥ 97 %).
#[test]
fn same_seed_same_bytes_and_any_label_set() {
    let d = tempdir("labels");
    let custom = d.join("custom.csv");
    relabelled_people(&d, "5", "2", &custom);
    let train_on = |data: &Path, seed: &str, out: &Path| {
        ok(hexa(&[
            "gestures",
            "train",
            "--data",
            s(data),
            "--out",
            s(out),
            "--seed",
            seed,
        ]))
    };
    let train = |seed: &str, out: &Path| train_on(&custom, seed, out);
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
        model.contains(r#""classes":["come","else","go","rest","wave"]"#),
        "classes"
    );
    // Trained on 40 people under those labels, it classifies windows of two other
    // people (another seed): one row per window, the header of SPEC §9.
    let forty = d.join("forty.csv");
    relabelled_people(&d, "5", "40", &forty);
    let model = d.join("forty.json");
    train_on(&forty, "9", &model);
    let unseen = d.join("unseen.csv");
    relabelled_people(&d, "6", "2", &unseen);
    let pred = d.join("pred.csv");
    ok(hexa(&[
        "gestures",
        "classify",
        "--model",
        s(&model),
        "--data",
        s(&unseen),
        "--out",
        s(&pred),
    ]));
    let rows = std::fs::read_to_string(&pred).expect("pred");
    let mut lines = rows.lines();
    assert_eq!(lines.next(), Some("window,predicted,confidence,human"));
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), 2 * (25 * 4 + 50));
    let right = body
        .iter()
        .zip(custom_labels(&unseen))
        .filter(|(row, label)| row.split(',').nth(1) == Some(label.as_str()))
        .count();
    println!("{right} of {} windows of unseen people right", body.len());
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
        "gestures",
        "synth",
        "--persons",
        "1",
        "--out",
        s(&data),
        "--seed",
        "3",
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
            shipped.replacen(r#""version":2"#, r#""version":7"#, 1),
            "model version 7",
        ),
        (
            "shape.json",
            shipped.replacen(r#""inputs":270"#, r#""inputs":170"#, 1),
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
            "run",
            "--script",
            s(&script),
            "--out",
            s(&out),
            "--gesture-model",
            s(&d.join("shape.json")),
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
        "run",
        "--script",
        s(&script),
        "--out",
        s(&out),
        "--seed",
        "4",
        "--fault",
        "skeleton-noise=60",
    ]));
    assert!(stderr(&o).contains("final mode Ground"), "{}", stderr(&o));
    let o = ok(hexa(&[
        "run",
        "--script",
        s(&script),
        "--out",
        s(&out),
        "--seed",
        "4",
    ]));
    assert!(!stderr(&o).contains("final mode Ground"), "{}", stderr(&o));
    std::fs::remove_dir_all(&d).ok();
}

/// A recording of one held-out person: idle, then one stroke each of take off/land,
/// proceed and retreat with idle between, then an everyday motion; and the spans of the
/// three strokes.
fn recording(path: &Path, pitch_deg: f64) -> Vec<(&'static str, f64, f64)> {
    use hexa_sim::plant::operator::{
        self, CameraPose, CameraView, Everyday, Gesture, Motion, Person, Tracker,
    };
    use nalgebra::{UnitQuaternion, Vector3};
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2105);
    let person = Person::random(&mut rng);
    let idle = || (Motion::Gesture(Gesture::Idle), 3.0);
    let flight = [Gesture::TakeoffLanding, Gesture::Proceed, Gesture::Retreat];
    let mut acts = vec![idle()];
    let mut spans = Vec::new();
    let mut t = 3.0;
    for g in flight {
        let d = person.tempo.stroke(g, 0).duration_s();
        acts.extend([(Motion::Gesture(g), d), idle()]);
        spans.push((g.label(), t, t + d));
        t += d + 3.0;
    }
    acts.extend([(Motion::Everyday(Everyday::HandsOnHead), 6.0), idle()]);
    let mut tracker = Tracker::new(&mut rng, person.jitter_scale);
    // The sensor pitched by `pitch_deg` (nose up positive) as the recording is made.
    let level = CameraPose {
        position: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
    };
    let camera = CameraView::Vehicle {
        reference: level,
        now: CameraPose {
            attitude: UnitQuaternion::from_euler_angles(0.0, pitch_deg.to_radians(), 0.0),
            ..level
        },
    };
    let frames = operator::session(&mut rng, &person, &acts, &camera, &mut tracker);
    let file = std::fs::File::create(path).expect("create");
    hexa_sim::skeleton_recording::write(file, &frames).expect("write");
    spans
}

/// `gestures stream` on a generated recording: it fires what was performed, each once,
/// within the stroke or half a second after it, and nothing for the idle spells or the
/// everyday motion; to stdout without `--out`, the same rows.
#[test]
fn stream_fires_what_was_performed_at_the_right_time() {
    let d = tempdir("stream");
    let rec = d.join("session.csv");
    let spans = recording(&rec, 0.0);
    let events = d.join("events.csv");
    let o = ok(hexa(&[
        "gestures",
        "stream",
        "--data",
        s(&rec),
        "--out",
        s(&events),
    ]));
    assert!(stderr(&o).contains("3 inputs fired"), "{}", stderr(&o));
    let text = std::fs::read_to_string(&events).expect("events");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t_s,input,confidence"));
    let rows: Vec<(f64, String, f64)> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().expect("t"),
                f[1].to_string(),
                f[2].parse().expect("p"),
            )
        })
        .collect();
    assert_eq!(rows.len(), spans.len(), "{text}");
    for ((t, input, p), (want, from, to)) in rows.iter().zip(&spans) {
        assert_eq!(input, want, "{text}");
        assert!(*t >= *from && *t <= *to + 0.5, "{input} at {t}: {text}");
        let min = hexa_sim::onboard::gestures::recogniser::MIN_CONFIDENCE;
        assert!(*p >= min && *p <= 1.0, "{text}");
    }
    let o = ok(hexa(&["gestures", "stream", "--data", s(&rec)]));
    assert_eq!(String::from_utf8_lossy(&o.stdout), text);
    // The same session recorded from a sensor pitched 10° nose down, and stream told
    // so: it levels the frames and fires the same inputs. The classifiers read the
    // body's own axes, so the tilt would not fool them either way: the frames the
    // stream levels are checked themselves below.
    let tilted = d.join("tilted.csv");
    recording(&tilted, -10.0);
    assert_levelled_like_the_level_recording(&rec, &tilted, [0.0, -10.0]);
    let o = ok(hexa(&[
        "gestures",
        "stream",
        "--data",
        s(&tilted),
        "--sensor-pitch-deg",
        "-10",
    ]));
    let again: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap_or("").to_string())
        .collect();
    assert_eq!(again, ["takeoff_landing", "proceed", "retreat"]);
    std::fs::remove_dir_all(&d).ok();
}

/// The frames of `tilted` as `gestures stream` levels them, told the sensor's roll and
/// pitch: in every window the torso axis is within 1° of the one the level sensor saw of
/// the same session (`level`), as recorded at least 9° from it. A rotation of 10° about
/// the sensor's x axis turns a direction square to it by 10°; the torso leans sideways by
/// a few degrees at most, which takes off well under 0.1°, and a sign error doubles it.
fn assert_levelled_like_the_level_recording(level: &Path, tilted: &Path, roll_pitch_deg: [f64; 2]) {
    use hexa_sim::hal::{SkeletonFrame, joint};
    use hexa_sim::onboard::gestures::features::WINDOW;
    let read = |p: &Path| {
        hexa_sim::skeleton_recording::read(std::fs::File::open(p).expect("recording"))
            .expect("a recording")
    };
    let (level, tilted) = (read(level), read(tilted));
    assert_eq!(level.len(), tilted.len());
    let levelled: Vec<(f64, SkeletonFrame)> =
        hexa_sim::gesture_stream::levelled(&tilted, roll_pitch_deg).collect();
    let axis = |frames: &[(f64, SkeletonFrame)]| {
        frames
            .iter()
            .map(|(_, f)| {
                let at = |k: usize| nalgebra::Vector3::from(f.joints[k].map(f64::from));
                at(joint::SHOULDER_CENTER) - at(joint::HIP_CENTER)
            })
            .sum::<nalgebra::Vector3<f64>>()
    };
    let (mut worst_levelled, mut least_raw) = (0f64, f64::INFINITY);
    for ((l, t), v) in level
        .chunks(WINDOW)
        .zip(tilted.chunks(WINDOW))
        .zip(levelled.chunks(WINDOW))
    {
        let seen_level = axis(l);
        worst_levelled = worst_levelled.max(axis(v).angle(&seen_level).to_degrees());
        least_raw = least_raw.min(axis(t).angle(&seen_level).to_degrees());
    }
    println!(
        "torso axis against the level recording's, per window: levelled at most \
         {worst_levelled:.3}°, as recorded at least {least_raw:.2}°"
    );
    assert!(
        worst_levelled < 1.0,
        "levelled torso {worst_levelled:.2}° off"
    );
    assert!(
        least_raw > 9.0,
        "the tilt reached the frames: {least_raw:.2}°"
    );
}

/// `gestures stream --explain`: one row per judged window, every 10 frames from the
/// first full window, each with the human verdict, the class, its confidence and what
/// the debounce decided and why; the rows that fire an input are exactly the events of
/// the plain run, with the same times, and a run counts up to the fire.
#[test]
fn stream_explain_says_why_each_window_did_or_did_not_fire() {
    use hexa_sim::onboard::gestures::recogniser::{CONSECUTIVE, MIN_CONFIDENCE, STRIDE};
    let d = tempdir("explain");
    let rec = d.join("session.csv");
    recording(&rec, 0.0);
    let plain = ok(hexa(&["gestures", "stream", "--data", s(&rec)]));
    let o = ok(hexa(&[
        "gestures",
        "stream",
        "--data",
        s(&rec),
        "--explain",
    ]));
    assert!(stderr(&o).contains("3 inputs fired"), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .expect("header")
        .iter()
        .map(str::to_string)
        .collect();
    assert_eq!(
        header,
        [
            "t_s",
            "human",
            "human_frames",
            "class",
            "confidence",
            "decision",
            "input",
            "reason"
        ]
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("row")).collect();
    // A verdict every STRIDE frames once a window is in.
    use hexa_sim::hal::SKELETON_RATE_HZ;
    use hexa_sim::onboard::gestures::features::WINDOW;
    let frames = std::fs::read_to_string(&rec).expect("rec").lines().count() - 1;
    assert_eq!(rows.len(), (frames - WINDOW) / STRIDE + 1, "{text}");
    let t = |r: &csv::StringRecord| r[0].parse::<f64>().expect("t");
    for w in rows.windows(2) {
        assert!((t(&w[1]) - t(&w[0]) - STRIDE as f64 / SKELETON_RATE_HZ).abs() < 0.01);
    }
    let fired: Vec<String> = rows
        .iter()
        .filter(|r| !r[6].is_empty())
        .map(|r| format!("{},{},{}", &r[0], &r[6], &r[4]))
        .collect();
    let events: Vec<String> = String::from_utf8_lossy(&plain.stdout)
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect();
    assert_eq!(fired, events);
    for (i, r) in rows.iter().enumerate() {
        if !r[6].is_empty() {
            assert_eq!(&r[5], "fire");
            assert!(r[7].contains("fires: input"), "{:?}", r);
            // The windows before it counted the run up, same class, confident — then,
            // for a stroke whose shape the frames did not show yet, waited for it.
            let waited = rows[..i]
                .iter()
                .rev()
                .take_while(|b| &b[5] == "not_its_shape")
                .count();
            let start = i - waited + 1 - CONSECUTIVE;
            for (k, before) in rows[start..i - waited].iter().enumerate() {
                assert_eq!(&before[5], "run", "{before:?}");
                assert_eq!(&before[3], &r[3]);
                assert!(before[7].starts_with(&format!("{} of {CONSECUTIVE}", k + 1)));
            }
            for b in &rows[i - waited..i] {
                assert_eq!(&b[3], &r[3], "{b:?}");
            }
        }
        assert!(
            [
                "not_human",
                "unsure",
                "run",
                "fire",
                "latched",
                "not_its_shape"
            ]
            .contains(&&r[5])
        );
        let confidence: f64 = r[4].parse().expect("p");
        if &r[5] == "unsure" {
            let below = format!("below {MIN_CONFIDENCE:.2}");
            assert!(
                confidence < MIN_CONFIDENCE && r[7].contains(&below),
                "{r:?}"
            );
        }
    }
    // The idle between gestures re-arms, and says so; a gesture held on is latched.
    assert!(
        rows.iter()
            .any(|r| &r[5] == "fire" && &r[3] == "idle" && r[7].contains("re-arms"))
    );
    assert!(rows.iter().any(|r| &r[5] == "latched"));
    std::fs::remove_dir_all(&d).ok();
}

/// Bad input to `gestures stream`: exit 2 and a message naming the file and what is
/// wrong — a missing file, a skeleton-window CSV instead of a recording, frames out of
/// time order, a value that is not a number, a truncated last row, a header alone, frames
/// at 15 Hz, a bad model, a tilt out of range.
#[test]
fn stream_bad_files_exit_2_with_a_message() {
    let d = tempdir("stream-bad");
    let rec = d.join("session.csv");
    recording(&rec, 0.0);
    let good = std::fs::read_to_string(&rec).expect("rec");
    let lines: Vec<&str> = good.lines().collect();
    let stream = |path: &Path| hexa(&["gestures", "stream", "--data", s(path)]);
    fails_with(stream(&d.join("missing.csv")), "cannot open");
    let windows = d.join("windows.csv");
    ok(hexa(&[
        "gestures",
        "synth",
        "--persons",
        "1",
        "--out",
        s(&windows),
    ]));
    fails_with(stream(&windows), "wrong header");
    let bad_value = {
        let mut f: Vec<&str> = lines[5].split(',').collect();
        f[7] = "abc";
        let mut all: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        all[5] = f.join(",");
        all.join("\n")
    };
    let cases = [
        (
            "order.csv",
            [lines[0], lines[2], lines[1]].join("\n"),
            "not after the row before",
        ),
        ("nan.csv", bad_value, "is not a number"),
        (
            "cut.csv",
            good[..good.len() - 40].to_string(),
            "fields, expected 61",
        ),
        ("header.csv", lines[0].to_string(), "no skeleton frame"),
    ];
    for (name, body, what) in cases {
        let path = d.join(name);
        std::fs::write(&path, body).expect("w");
        fails_with(stream(&path), what);
        fails_with(stream(&path), name);
    }
    let model = d.join("model.json");
    std::fs::write(&model, "{}").expect("w");
    fails_with(
        hexa(&[
            "gestures",
            "stream",
            "--data",
            s(&rec),
            "--model",
            s(&model),
        ]),
        "model.json",
    );
    let slow = d.join("slow.csv");
    let halved: Vec<String> = lines
        .iter()
        .enumerate()
        .map(|(i, l)| match (i, l.split_once(',')) {
            (0, _) | (_, None) => l.to_string(),
            (_, Some((t, rest))) => {
                format!("{},{rest}", 2.0 * t.parse::<f64>().expect("t"))
            }
        })
        .collect();
    std::fs::write(&slow, halved.join("\n")).expect("w");
    fails_with(stream(&slow), "15.0 Hz");
    let o = hexa(&[
        "gestures",
        "stream",
        "--data",
        s(&rec),
        "--sensor-pitch-deg",
        "75",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("outside -60 … 60°"), "{}", stderr(&o));
    std::fs::remove_dir_all(&d).ok();
}
