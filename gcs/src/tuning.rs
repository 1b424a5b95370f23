//! The PID tuning assistant's logic: step tests over the link, their metrics from the
//! telemetry store, the thesis's identified loops for comparison, and gain upload with
//! the vehicle's echo as confirmation and one-click revert.

use crate::stepinfo::{StepInfo, TransferFunction, from_samples};
use hexa_protocol::{GainTerm, LoopAxis, TokenId};

use crate::station::Station;

/// One step test and what it measured.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRun {
    pub axis: LoopAxis,
    pub amplitude: f64,
    /// Station time the step was sent, s (for the give-up timeout only).
    pub t_sent: f64,
    pub duration_s: f64,
    /// Vehicle time of the step, s: midway between the last telemetry cycle with the old
    /// reference and the first with the new one. `None` until the reference is seen to move.
    pub t_step: Option<f64>,
    /// `None` until the step is over (or when the response could not be measured).
    pub info: Option<StepInfo>,
    /// Why a finished run has no metrics.
    pub failure: Option<String>,
    pub gains: [Option<f64>; 3],
    /// Response and setpoint in vehicle time since the step (sign: up positive for Z).
    pub response: Vec<[f64; 2]>,
    pub setpoint: Vec<[f64; 2]>,
}

impl StepRun {
    pub fn is_measuring(&self) -> bool {
        self.info.is_none() && self.failure.is_none()
    }
}

/// How long after its end a step's data may take to arrive before the run gives up, s.
pub const GIVE_UP_AFTER_S: f64 = 3.0;
/// Telemetry kept after the step's end for the plot, s.
pub const TAIL_S: f64 = 0.3;

/// The thesis's identified closed loops (SPEC §5; ch. 5) as b/(s² + a1 s + a0).
pub const THESIS_LOOPS: [(&str, Option<LoopAxis>, f64, f64, f64); 5] = [
    ("pitch", Some(LoopAxis::Pitch), 101.0, 6.848, 95.52),
    ("roll", Some(LoopAxis::Roll), 76.26, 13.36, 81.8),
    ("X", Some(LoopAxis::X), 22.92, 1.714, 20.27),
    ("Y", Some(LoopAxis::Y), 2.819, 0.3983, 3.488),
    ("Z", Some(LoopAxis::Z), 33.57, 10.16, 32.58),
];

/// The thesis's metrics for a loop, computed from its identified transfer function
/// once per run: the exact step response is thousands of matrix products, and computed
/// every frame it held the Tuning tab to 5 frames/s on a software rasterizer.
pub fn thesis_metrics(axis: LoopAxis) -> Option<StepInfo> {
    static METRICS: std::sync::OnceLock<Vec<(LoopAxis, Option<StepInfo>)>> =
        std::sync::OnceLock::new();
    METRICS
        .get_or_init(|| {
            THESIS_LOOPS
                .iter()
                .filter_map(|&(_, axis, b, a1, a0)| {
                    let info = TransferFunction::new(&[b], &[1.0, a1, a0])
                        .ok()
                        .and_then(|tf| tf.step_info().ok());
                    axis.map(|a| (a, info))
                })
                .collect()
        })
        .iter()
        .find(|(a, _)| *a == axis)
        .and_then(|(_, info)| *info)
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

/// Unit of a loop's amplitude and response.
pub fn axis_unit(a: LoopAxis) -> &'static str {
    match a {
        LoopAxis::Roll | LoopAxis::Pitch | LoopAxis::Yaw => "°",
        LoopAxis::X | LoopAxis::Y | LoopAxis::Z => "m",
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
    /// Gains being edited (physical), per term, for the loop `edit_axis`.
    pub edit: [f64; 3],
    /// The loop whose gains `edit` holds: filled from the vehicle's report when a loop is
    /// selected, so an upload never sends zeros or another loop's gains. `None` until the
    /// vehicle has reported the selected loop's gains.
    pub edit_axis: Option<LoopAxis>,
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
            edit_axis: None,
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
        if self.runs.last().is_some_and(StepRun::is_measuring) {
            return Err("a step is still being measured".into());
        }
        let (step, response, setpoint) = tokens(self.axis);
        let e = step.entry();
        let wire = e.from_physical(self.amplitude).ok_or_else(|| {
            format!(
                "amplitude outside {} … {}",
                e.to_physical(e.min),
                e.to_physical(e.max)
            )
        })?;
        if wire == 0 {
            return Err("a step of zero amplitude measures nothing".into());
        }
        let d = TokenId::StepDuration
            .entry()
            .from_physical(self.duration_s)
            .ok_or("duration outside 0.2 … 10 s")?;
        station
            .send(TokenId::StepDuration, d)
            .map_err(|e| e.to_string())?;
        station.send(step, wire).map_err(|e| e.to_string())?;
        // Telemetry is decoded on this thread in `tick`, so nothing the step caused can
        // have been taken in before this.
        station.start_capture(&[response, setpoint, TokenId::StepRunning]);
        self.runs.push(StepRun {
            axis: self.axis,
            amplitude: self.amplitude,
            t_sent: station.clock.now(),
            duration_s: self.duration_s,
            t_step: None,
            info: None,
            failure: None,
            gains: Self::reported_gains(station, self.axis),
            response: Vec::new(),
            setpoint: Vec::new(),
        });
        Ok(())
    }

    /// Fill the editor with the vehicle's gains of the selected loop.
    pub fn load_reported(&mut self, station: &Station) -> bool {
        if let [Some(p), Some(i), Some(d)] = Self::reported_gains(station, self.axis) {
            self.edit = [p, i, d];
            self.edit_axis = Some(self.axis);
            true
        } else {
            false
        }
    }

    /// Follow the running step in the vehicle's clock; measure it once the telemetry
    /// has passed its end (call every frame; `now` is station time). Also loads the
    /// editor when another loop was selected.
    pub fn update(&mut self, station: &mut Station, now: f64) {
        if self.edit_axis != Some(self.axis) {
            self.load_reported(station);
        }
        let Some(run) = self.runs.last_mut().filter(|r| r.is_measuring()) else {
            return;
        };
        let Some(capture) = station.capture() else {
            run.failure = Some("the link closed during the step".into());
            return;
        };
        let (_, response, setpoint) = tokens(run.axis);
        let sign = if run.axis == LoopAxis::Z { -1.0 } else { 1.0 };
        let refs = capture.series(setpoint);
        let resp = capture.series(response);
        run.t_step = step_instant(
            &capture.series(TokenId::StepRunning),
            &refs,
            run.axis,
            run.amplitude,
        );
        let relative = |s: &[(f64, f64)], t0: f64| -> Vec<[f64; 2]> {
            s.iter().map(|(t, v)| [t - t0, v * sign]).collect()
        };
        let t0 = run
            .t_step
            .unwrap_or_else(|| resp.first().map_or(0.0, |s| s.0));
        run.response = relative(&resp, t0);
        run.setpoint = relative(&refs, t0);
        let end = run.t_step.map(|t| t + run.duration_s);
        if let (Some(t0), Some(end)) = (run.t_step, end)
            && station.vehicle_clock().is_some_and(|v| v >= end + TAIL_S)
        {
            let (t, y): (Vec<f64>, Vec<f64>) = resp
                .iter()
                .filter(|(t, _)| *t <= end)
                .map(|(t, v)| (*t, v * sign))
                .unzip();
            match from_samples(&t, &y, t0) {
                Ok(info) => run.info = Some(info),
                Err(e) => run.failure = Some(format!("the response could not be measured: {e}")),
            }
            station.stop_capture();
        } else if now > run.t_sent + run.duration_s + GIVE_UP_AFTER_S {
            run.failure = Some(if run.t_step.is_some() {
                "the telemetry stopped before the step ended".into()
            } else {
                "the vehicle did not apply the step (a rejection is in the console)".into()
            });
            station.stop_capture();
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
        if self.edit_axis != Some(self.axis) {
            return Err(format!(
                "the vehicle has not reported the {} gains yet",
                axis_label(self.axis)
            ));
        }
        if !self.edit.iter().all(|g| g.is_finite() && *g >= 0.0) {
            return Err("gains must be finite and not negative".into());
        }
        if self.edit[0] <= 0.0 {
            return Err("P = 0 leaves the loop without control: refused".into());
        }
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
        self.axis = axis;
        self.edit = gains;
        self.edit_axis = Some(axis);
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

/// When the step began, in vehicle time: midway between the last cycle without it and
/// the first with it. A vehicle that reports `sr` (step running) says exactly which cycle
/// that was. For one that does not, the step is the first jump of the reference by at
/// least half the amplitude in the step's direction; the outer loop's own movement of
/// the reference between two cycles is usually smaller, but not always (a jittery
/// position loop), which is why `sr` exists.
pub fn step_instant(
    running: &[(f64, f64)],
    reference: &[(f64, f64)],
    axis: LoopAxis,
    amplitude: f64,
) -> Option<f64> {
    let code = f64::from(axis.code());
    let mid = |w: &[(f64, f64)]| 0.5 * (w[0].0 + w[1].0);
    if !running.is_empty() {
        return running
            .windows(2)
            .find(|w| w[0].1 != code && w[1].1 == code)
            .map(mid);
    }
    // Height steps are up positive; the setpoint `qz` is down positive.
    let direction = if axis == LoopAxis::Z {
        -amplitude
    } else {
        amplitude
    };
    reference
        .windows(2)
        .find(|w| (w[1].1 - w[0].1) * direction.signum() >= 0.5 * amplitude.abs())
        .map(mid)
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
