//! Recordings: crash-safe, a damaged tail never costs a complete record; export.

use hexa_gcs::recording::{Direction, Record, Recorder, Recording, Tail};

fn sample_file(dir: &std::path::Path) -> (std::path::PathBuf, Vec<Record>) {
    let path = dir.join("sample.hexarec");
    let mut r = Recorder::create(&path).expect("create");
    let mut records = Vec::new();
    for k in 0..20 {
        let (dir, bytes) = if k % 3 == 0 {
            (Direction::Tx, format!("Hb{k};").into_bytes())
        } else {
            (
                Direction::Rx,
                format!("[tm{k}][ex{}][fm2]", k * 10).into_bytes(),
            )
        };
        let t = f64::from(k) * 0.05;
        r.write(dir, t, &bytes);
        records.push(Record { dir, t, bytes });
    }
    r.finish();
    (path, records)
}

fn temp() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "hexa-gcs-rec-{}-{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0)
    ));
    std::fs::create_dir_all(&d).expect("temp");
    d
}

#[test]
fn written_records_read_back() {
    let dir = temp();
    let (path, records) = sample_file(&dir);
    let rec = Recording::open(&path).expect("open");
    assert_eq!(rec.tail, Tail::Clean);
    assert_eq!(rec.records, records);
}

#[test]
fn a_cut_anywhere_in_the_last_record_keeps_every_complete_one() {
    let dir = temp();
    let (path, records) = sample_file(&dir);
    let data = std::fs::read(&path).expect("read");
    let last_len = 17 + records.last().map_or(0, |r| r.bytes.len());
    let last_start = data.len() - last_len;
    for cut in last_start..data.len() {
        let rec = Recording::parse(&data[..cut]).expect("magic intact");
        assert_eq!(rec.records, records[..records.len() - 1], "cut at {cut}");
        if cut == last_start {
            assert_eq!(rec.tail, Tail::Clean);
        } else {
            assert_eq!(
                rec.tail,
                Tail::Truncated {
                    bytes: cut - last_start
                }
            );
        }
    }
    // Cut anywhere at all: never a panic, always a prefix of what was written.
    for cut in 0..data.len() {
        if let Some(rec) = Recording::parse(&data[..cut]) {
            assert_eq!(rec.records[..], records[..rec.records.len()]);
        }
    }
}

#[test]
fn a_damaged_record_stops_reading_with_a_report() {
    let dir = temp();
    let (path, records) = sample_file(&dir);
    let mut data = std::fs::read(&path).expect("read");
    let n = data.len();
    data[n - 8] ^= 0x40; // inside the last record's payload
    let rec = Recording::parse(&data).expect("magic");
    assert_eq!(rec.records, records[..records.len() - 1]);
    assert!(matches!(rec.tail, Tail::Damaged { .. }));
    assert!(Recording::parse(b"not a recording").is_none());
    let bad = dir.join("bad.hexarec");
    std::fs::write(&bad, b"PK\x03\x04 zip file").expect("write");
    let err = Recording::open(&bad).expect_err("not a recording");
    assert!(err.to_string().contains("not a Hexa recording"));
}

#[test]
fn export_header_and_rows_follow_the_dictionary() {
    let dir = temp();
    let (path, _) = sample_file(&dir);
    let rec = Recording::open(&path).expect("open");
    let mut out = Vec::new();
    let rows = hexa_gcs::export::write_csv(&mut rec.records.iter(), &mut out).expect("export");
    let text = String::from_utf8(out).expect("utf-8");
    let header: Vec<&str> = text.lines().next().expect("header").split(',').collect();
    let expected: Vec<String> = std::iter::once("t_s".to_owned())
        .chain(
            hexa_protocol::TokenId::on(hexa_protocol::Link::Downlink).map(|id| {
                let e = id.entry();
                if e.unit.ascii().is_empty() {
                    e.name.to_owned()
                } else {
                    format!("{}_{}", e.name, e.unit.ascii())
                }
            }),
        )
        .collect();
    assert_eq!(header, expected);
    assert!(header.contains(&"est_roll_deg") && header.contains(&"flight_mode"));
    // One row per tm: the 13 rx records each start a cycle.
    assert_eq!(rows, 13);
    let second: Vec<&str> = text.lines().nth(2).expect("row").split(',').collect();
    let roll = header
        .iter()
        .position(|h| *h == "est_roll_deg")
        .expect("column");
    assert_eq!(second[roll], "0.20", "[ex20] is 0.20° (wire unit 0.01°)");
}
