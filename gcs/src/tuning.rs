//! The PID tuning assistant's logic: step tests over the link, their metrics from the
//! telemetry store, the thesis's identified loops for comparison, and gain upload with
//! the vehicle's echo as confirmation and one-click revert.

use hexa_protocol::{GainTerm, LoopAxis, TokenId};
use hexa_sim::stepinfo::{StepInfo, TransferFunction, from_samples};

use crate::station::Station;

/// One step test and what it measured.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRun {
    pub axis: LoopAxis,
    pub amplitude: f64,
    pub t_start: f64,
    pub duration_s: f64,
    /// `None` until the step is over (or when the response could not be measured).
    pub info: Option<StepInfo>,
    pub gains: [Option<f64>; 3],
}

/// The thesis's identified closed loops (SPEC §5; ch. 5) as b/(s² + a1 s + a0).
pub const THESIS_LOOPS: [(&str, Option<LoopAxis>, f64, f64, f64); 5] = [
    ("pitch", Some(LoopAxis::Pitch), 101.0, 6.848, 95.52),
    ("roll", Some(LoopAxis::Roll), 76.26, 13.36, 81.8),
    ("X", Some(LoopAxis::X), 22.92, 1.714, 20.27),
    ("Y", Some(LoopAxis::Y), 2.819, 0.3983, 3.488),
    ("Z", Some(LoopAxis::Z), 33.57, 10.16, 32.58),
];

/// The thesis's metrics for a loop, computed from its identified transfer function.
pub fn thesis_metrics(axis: LoopAxis) -> Option<StepInfo> {
    let (_, _, b, a1, a0) = THESIS_LOOPS.iter().find(|l| l.1 == Some(axis))?;
    TransferFunction::new(&[*b], &[1.0, *a1, *a0])
        .ok()?
        .step_info()
        .ok()
}

pub fn axis_label(a: LoopAxis) -> &'static str {
    match a {
        LoopAxis::Roll => "roll",
        LoopAxis::Pitch => "pitch",
        LoopAxis::Yaw => "yaw",
        LoopAxis::X => "x (north)",
        LoopAxis::Y => "y (east)",
        LoopAxis::Z => "height",
    }
}

/// The step token, the measured response and its setpoint for a loop.
pub fn tokens(a: LoopAxis) -> (TokenId, TokenId, TokenId) {
    match a {
        LoopAxis::Roll => (TokenId::StepRoll, TokenId::EstRoll, TokenId::RefRoll),
        LoopAxis::Pitch => (TokenId::StepPitch, TokenId::EstPitch, TokenId::RefPitch),
        LoopAxis::Yaw => (TokenId::StepYaw, TokenId::EstYaw, TokenId::RefYaw),
        LoopAxis::X => (TokenId::StepX, TokenId::PosX, TokenId::SetX),
        LoopAxis::Y => (TokenId::StepY, TokenId::PosY, TokenId::SetY),
        // Height up = −z; the response is measured on −pz against −qz.
        LoopAxis::Z => (TokenId::StepZ, TokenId::PosZ, TokenId::SetZ),
    }
}

#[derive(Debug, Clone)]
pub struct Tuning {
    pub axis: LoopAxis,
    /// Degrees for attitude loops, metres for position.
    pub amplitude: f64,
    pub duration_s: f64,
    pub runs: Vec<StepRun>,
    /// Gains being edited (physical), per term.
    pub edit: [f64; 3],
    /// What was in effect before the last upload, to revert to.
    pub previous: Option<(LoopAxis, [f64; 3])>,
    /// The last upload, waiting for the echo.
    pub uploaded: Option<(LoopAxis, [f64; 3])>,
}

impl Default for Tuning {
    fn default() -> Tuning {
        Tuning {
            axis: LoopAxis::Pitch,
            amplitude: 3.0,
            duration_s: 1.0,
            runs: Vec::new(),
            edit: [0.0; 3],
            previous: None,
            uploaded: None,
        }
    }
}

const TERMS: [GainTerm; 3] = [GainTerm::P, GainTerm::I, GainTerm::D];

impl Tuning {
    /// The gains the vehicle reports for a loop.
    pub fn reported_gains(station: &Station, axis: LoopAxis) -> [Option<f64>; 3] {
        TERMS.map(|t| station.store.latest_physical(TokenId::gain(t, axis)))
    }

    /// Start a step test now (duration first, then the step).
    pub fn run_step(&mut self, station: &mut Station) -> Result<(), String> {
        let (step, _, _) = tokens(self.axis);
        let e = step.entry();
        let wire = e.from_physical(self.amplitude).ok_or_else(|| {
            format!(
                "amplitude outside {} … {}",
                e.to_physical(e.min),
                e.to_physical(e.max)
            )
        })?;
        let d = TokenId::StepDuration
            .entry()
            .from_physical(self.duration_s)
            .ok_or("duration outside 0.2 … 10 s")?;
        station
            .send(TokenId::StepDuration, d)
            .map_err(|e| e.to_string())?;
        station.send(step, wire).map_err(|e| e.to_string())?;
        self.runs.push(StepRun {
            axis: self.axis,
            amplitude: self.amplitude,
            t_start: station.clock.now(),
            duration_s: self.duration_s,
            info: None,
            gains: Self::reported_gains(station, self.axis),
        });
        Ok(())
    }

    /// Measure finished runs from the store (call every frame).
    pub fn update(&mut self, station: &Station, now: f64) {
        for run in self.runs.iter_mut().filter(|r| r.info.is_none()) {
            if now < run.t_start + run.duration_s + 0.3 {
                continue;
            }
            let (_, response, _) = tokens(run.axis);
            let (t, y) = window(
                station,
                response,
                run.t_start - 0.2,
                run.t_start + run.duration_s,
            );
            let sign = if run.axis == LoopAxis::Z { -1.0 } else { 1.0 };
            let y: Vec<f64> = y.iter().map(|v| v * sign).collect();
            run.info = from_samples(&t, &y, run.t_start).ok();
        }
    }

    /// The last two measured runs of the selected loop (newest first).
    pub fn last_two(&self) -> (Option<&StepRun>, Option<&StepRun>) {
        let mut it = self
            .runs
            .iter()
            .rev()
            .filter(|r| r.axis == self.axis && r.info.is_some());
        (it.next(), it.next())
    }

    /// Upload the edited gains; the current ones are kept for revert.
    pub fn upload(&mut self, station: &mut Station) -> Result<(), String> {
        let now = Self::reported_gains(station, self.axis);
        if let [Some(p), Some(i), Some(d)] = now {
            self.previous = Some((self.axis, [p, i, d]));
        }
        send_gains(station, self.axis, self.edit)?;
        self.uploaded = Some((self.axis, self.edit));
        Ok(())
    }

    pub fn revert(&mut self, station: &mut Station) -> Result<(), String> {
        let (axis, gains) = self.previous.ok_or("nothing to revert to")?;
        send_gains(station, axis, gains)?;
        self.uploaded = Some((axis, gains));
        self.edit = gains;
        Ok(())
    }

    /// The vehicle's echo matches the last upload.
    pub fn confirmed(&self, station: &Station) -> Option<bool> {
        let (axis, g) = self.uploaded?;
        let now = Self::reported_gains(station, axis);
        Some(
            now.iter()
                .zip(g)
                .all(|(r, want)| r.is_some_and(|r| (r - want).abs() < 0.0005)),
        )
    }
}

fn send_gains(station: &mut Station, axis: LoopAxis, gains: [f64; 3]) -> Result<(), String> {
    for (term, value) in TERMS.iter().zip(gains) {
        let id = TokenId::gain(*term, axis);
        let wire = id
            .entry()
            .from_physical(value)
            .ok_or_else(|| format!("{} out of range", id.entry().name))?;
        station.send(id, wire).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Samples of a series in [a, b].
pub fn window(station: &Station, id: TokenId, a: f64, b: f64) -> (Vec<f64>, Vec<f64>) {
    station
        .store
        .series(id)
        .iter()
        .filter(|(t, _)| *t >= a && *t <= b)
        .map(|(t, v)| (t, f64::from(v)))
        .unzip()
}
