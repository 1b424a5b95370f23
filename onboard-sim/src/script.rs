//! Scripts for `hexa-sim run` (SPEC §6) and the headless run that plays them.
//!
//! ```text
//! # comment
//! 0.5 send Ct1;
//! 10 target 2.0 0 -1.0 0.5 0 0
//! 20 fault link-drop 3
//! 60 end
//! ```

use std::io::Write;
use std::path::Path;

use nalgebra::Vector3;

use crate::faults::Fault;
use crate::fc::FlightController;
use crate::fixed::Row;
use crate::plant::operator::Gesture;
use crate::vehicle::Vehicle;
use hexa_onboard::gestures::GestureModel;

#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Uplink text, sent as written (the station's implicit heartbeats go alongside).
    Send(String),
    Target {
        position: Vector3<f64>,
        velocity: Vector3<f64>,
    },
    Fault(Fault),
    /// The operator makes this gesture (gestures go on, with the shipped model, at
    /// the first such line).
    Gesture(Gesture),
    End,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    pub t_s: f64,
    pub action: Action,
    pub line_no: usize,
}

/// A script error, reported as `FILE:LINE: message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct ScriptError {
    pub file: String,
    pub line: usize,
    pub message: String,
}

/// Parse a script. Lines must be in time order.
pub fn parse(file: &str, text: &str) -> Result<Vec<Line>, ScriptError> {
    let mut out = Vec::new();
    let mut last_t = 0.0;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let err = |message: String| ScriptError {
            file: file.to_owned(),
            line: line_no,
            message,
        };
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (t_str, rest) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        let t_s: f64 = t_str
            .parse()
            .ok()
            .filter(|t: &f64| t.is_finite() && *t >= 0.0)
            .ok_or_else(|| err(format!("'{t_str}' is not a time in seconds")))?;
        if t_s < last_t {
            return Err(err(format!(
                "time {t_s} s is earlier than the line before ({last_t} s)"
            )));
        }
        last_t = t_s;
        let rest = rest.trim();
        let (verb, args) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
        let args = args.trim();
        let action = match verb {
            "send" => {
                if args.is_empty() {
                    return Err(err("send needs uplink text, e.g. 'send Ct1;'".into()));
                }
                Action::Send(args.to_owned())
            }
            "target" => {
                let nums: Result<Vec<f64>, _> =
                    args.split_whitespace().map(str::parse::<f64>).collect();
                match nums.ok().filter(|n| n.iter().all(|v| v.is_finite())) {
                    Some(n) if n.len() == 3 || n.len() == 6 => {
                        let v = if n.len() == 6 {
                            Vector3::new(n[3], n[4], n[5])
                        } else {
                            Vector3::zeros()
                        };
                        Action::Target {
                            position: Vector3::new(n[0], n[1], n[2]),
                            velocity: v,
                        }
                    }
                    _ => {
                        return Err(err(
                            "target needs <x> <y> <z> [<vx> <vy> <vz>] in metres and m/s".into(),
                        ));
                    }
                }
            }
            "fault" => {
                let (name, value) = args.split_once(char::is_whitespace).unwrap_or((args, ""));
                Action::Fault(Fault::parse(name, value.trim()).map_err(|e| err(e.to_string()))?)
            }
            "gesture" => Action::Gesture(Gesture::from_label(args).ok_or_else(|| {
                err(format!(
                    "gesture needs one of: {}",
                    Gesture::ALL.map(Gesture::label).join(", ")
                ))
            })?),
            "end" => Action::End,
            "" => return Err(err("missing action after the time".into())),
            other => {
                return Err(err(format!(
                    "unknown action '{other}' (send, target, fault, gesture, end)"
                )));
            }
        };
        out.push(Line {
            t_s,
            action,
            line_no,
        });
    }
    Ok(out)
}

pub fn parse_file(path: &Path) -> Result<Vec<Line>, anyhow::Error> {
    let text =
        std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(parse(&path.display().to_string(), &text)?)
}

/// The CSV columns of a run (SPEC §6).
pub const CSV_HEADER: [&str; 24] = [
    "t_s",
    "mode",
    "x_m",
    "y_m",
    "z_m",
    "target_x_m",
    "target_y_m",
    "target_z_m",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
    "est_roll_deg",
    "est_pitch_deg",
    "est_yaw_deg",
    "m1",
    "m2",
    "m3",
    "m4",
    "m5",
    "m6",
    "bat_v",
    "failsafe",
    "distance_setpoint_m",
    "link_lost",
];

/// Longest run without an `end`, s.
pub const DEFAULT_DURATION_S: f64 = 600.0;

/// Play `script` headless, as fast as the CPU allows, with an implicit station that
/// sends a checksummed heartbeat at 10 Hz; write one CSV row per 10 ms to `out`
/// (buffer it: a row is one `write_all`).
pub fn run<W: Write, F: FlightController>(
    vehicle: &mut Vehicle<F>,
    script: &[Line],
    mut out: W,
) -> anyhow::Result<RunSummary> {
    let mut row = Row::new();
    for (i, name) in CSV_HEADER.iter().enumerate() {
        if i > 0 {
            row.push_byte(b',');
        }
        row.push_bytes(name.as_bytes());
    }
    row.push_byte(b'\n');
    out.write_all(row.as_bytes())?;
    let end_s = end_time(script);
    let mut next = 0;
    let mut hb_seq: i32 = 0;
    let mut hb = Vec::new();
    let mut summary = RunSummary::default();
    let mut sink = Vec::new();
    let mut step: u64 = 0;
    loop {
        let t = vehicle.now().as_secs_f64();
        while let Some(line) = script.get(next).filter(|l| l.t_s <= t + 1e-9) {
            match &line.action {
                Action::Send(text) => vehicle.receive(text.as_bytes()),
                Action::Target { position, velocity } => vehicle.set_target(*position, *velocity),
                Action::Fault(f) => vehicle.apply_fault(*f),
                Action::Gesture(g) => {
                    if !vehicle.perform_gesture(*g) {
                        vehicle.enable_gestures(GestureModel::shipped()?);
                        vehicle.perform_gesture(*g);
                    }
                }
                Action::End => {}
            }
            next += 1;
        }
        if t >= end_s - 1e-9 {
            break;
        }
        if step.is_multiple_of(100) {
            hb.clear();
            hexa_protocol::push_token(
                &mut hb,
                hexa_protocol::Link::Uplink,
                hexa_protocol::TokenId::Heartbeat,
                hb_seq,
                true,
            )?;
            hb_seq = hb_seq.wrapping_add(1).max(0);
            vehicle.receive(&hb);
        }
        if step.is_multiple_of(10) {
            row.clear();
            write_row(&mut row, vehicle);
            out.write_all(row.as_bytes())?;
            summary.rows += 1;
        }
        vehicle.step();
        if let Some(why) = vehicle.fc().failure() {
            anyhow::bail!("the flight controller stopped at t = {t:.3} s: {why}");
        }
        vehicle.take_transmitted(&mut sink);
        summary.downlink_bytes += sink.len() as u64;
        sink.clear();
        step += 1;
    }
    out.flush()?;
    summary.duration_s = vehicle.now().as_secs_f64();
    summary.max_impact_mps = vehicle.plant().max_impact_mps;
    Ok(summary)
}

/// Where a script's target path first leaves a room (the box `room_min`…`room_max`,
/// NED, m, floor at z = 0) by more than the target's radius would let it stay inside:
/// the time and the position. The target starts at `start`, at rest, and moves as the
/// `target` lines say (each a position and a velocity from its time on) until `end_s`,
/// sampled every 0.05 s.
pub fn target_leaves_room(
    script: &[Line],
    start: Vector3<f64>,
    room_min: [f64; 3],
    room_max: [f64; 3],
    radius_m: f64,
    end_s: f64,
) -> Option<(f64, Vector3<f64>)> {
    let inside = |p: &Vector3<f64>| {
        (0..3).all(|k| p[k] >= room_min[k] + radius_m && p[k] <= room_max[k] - radius_m)
    };
    let (mut from_t, mut from_p, mut vel) = (0.0, start, Vector3::zeros());
    let mut lines = script.iter().filter_map(|l| match &l.action {
        Action::Target { position, velocity } => Some((l.t_s, *position, *velocity)),
        _ => None,
    });
    let mut next = lines.next();
    let steps = (end_s.max(0.0) / 0.05).ceil() as u64;
    for k in 0..=steps {
        let t = (k as f64 * 0.05).min(end_s);
        while let Some((tl, p, v)) = next.filter(|n| n.0 <= t + 1e-9) {
            (from_t, from_p, vel) = (tl, p, v);
            next = lines.next();
        }
        let p = from_p + vel * (t - from_t);
        if !inside(&p) {
            return Some((t, p));
        }
    }
    None
}

/// The time a script ends: its `end` line, or the default duration.
pub fn end_time(script: &[Line]) -> f64 {
    script
        .iter()
        .find(|l| l.action == Action::End)
        .map_or(DEFAULT_DURATION_S, |l| l.t_s)
}

/// What a run did, for the command line's last line.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunSummary {
    pub rows: u64,
    pub duration_s: f64,
    pub downlink_bytes: u64,
    pub max_impact_mps: f64,
}

/// One CSV row of `v`, with its newline. Numbers only, so nothing needs quoting.
/// Decimals per column as `format!("{:.N}")` gave them (see `fixed`).
fn write_row<F: FlightController>(row: &mut Row, v: &Vehicle<F>) {
    let t = v.truth();
    let fc = v.report();
    let real = |row: &mut Row, x: f64, decimals: usize| {
        row.push_fixed(x, decimals);
        row.push_byte(b',');
    };
    let integer = |row: &mut Row, n: u64| {
        row.push_integer(n);
        row.push_byte(b',');
    };
    real(row, t.time.as_secs_f64(), 3);
    integer(row, u64::from(fc.state as u8));
    for x in [t.position, t.target].iter().flat_map(|p| p.iter()) {
        real(row, *x, 4);
    }
    for x in t.attitude_deg.iter().chain(&fc.attitude_deg) {
        real(row, *x, 4);
    }
    for p in v.pwm() {
        integer(row, u64::from(p));
    }
    real(row, t.pack_volts, 3);
    integer(row, u64::from(fc.failsafe.0));
    real(row, fc.distance_setpoint_m, 2);
    let link_lost = fc.failsafe.contains(hexa_protocol::Failsafe::LINK_LOST);
    row.push_bytes(if link_lost { b"1\n" } else { b"0\n" });
}
