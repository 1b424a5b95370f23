//! How often the window may redraw. On a GPU a frame of this window costs a millisecond
//! or two; on a CPU rasterizer (Mesa llvmpipe on a VM, or a laptop without GPU drivers)
//! it was measured at 100–200 ms of CPU, so 30 Hz would take every core of the machine
//! the link, the core thread and the embedded vehicle share. [`DrawBudget`] watches the
//! process's CPU time and stretches the redraw period until the station stays within
//! [`CPU_BUDGET_CORES`]; it shortens it again, down to the focused rate, when drawing
//! gets cheap. No duty of the station depends on it: they run on the core thread.

/// What the whole station process may use, in cores, averaged over a few seconds.
pub const CPU_BUDGET_CORES: f64 = 0.8;
/// The longest redraw period the budget will choose while the window is visible, s.
pub const LONGEST_PERIOD_S: f64 = 1.0;
/// How often the budget looks at the CPU time, s.
const SAMPLE_EVERY_S: f64 = 2.0;

/// CPU seconds the process has used (user + system, all threads), if the platform
/// tells: the process CPU clock, as the benches read theirs.
pub fn process_cpu_seconds() -> Option<f64> {
    #[cfg(unix)]
    {
        use nix::time::{ClockId, clock_gettime};
        let t = clock_gettime(ClockId::CLOCK_PROCESS_CPUTIME_ID).ok()?;
        Some(t.tv_sec() as f64 + t.tv_nsec() as f64 * 1e-9)
    }
    #[cfg(not(unix))]
    {
        None
    }
}

#[derive(Debug, Clone)]
pub struct DrawBudget {
    /// The redraw period chosen now, s.
    period_s: f64,
    /// The shortest period allowed (the focused rate), s.
    shortest_s: f64,
    last: Option<(f64, f64)>,
    /// Cores the process used over the last sample.
    pub used_cores: Option<f64>,
}

impl DrawBudget {
    pub fn new(shortest_s: f64) -> DrawBudget {
        DrawBudget {
            period_s: shortest_s,
            shortest_s,
            last: None,
            used_cores: None,
        }
    }

    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Called every frame at `now` (wall seconds); asks `cpu_s` for the process's CPU
    /// seconds only every [`SAMPLE_EVERY_S`].
    pub fn observe(&mut self, now: f64, cpu_s: impl FnOnce() -> Option<f64>) {
        if self.last.is_some_and(|(t0, _)| now - t0 < SAMPLE_EVERY_S) {
            return;
        }
        let Some(cpu) = cpu_s() else {
            return;
        };
        let Some((t0, c0)) = self.last.replace((now, cpu)) else {
            return;
        };
        let dt = now - t0;
        let used = ((cpu - c0) / dt).max(0.0);
        self.used_cores = Some(used);
        if used > CPU_BUDGET_CORES {
            // Drawing dominates the process: scale the period with the overshoot.
            self.period_s *= (used / CPU_BUDGET_CORES).min(4.0);
        } else if used < 0.6 * CPU_BUDGET_CORES {
            self.period_s *= 0.8;
        }
        self.period_s = self.period_s.clamp(self.shortest_s, LONGEST_PERIOD_S);
    }
}

/// Frames actually drawn, for the log (`RUST_LOG=hexa_gcs=debug`).
#[derive(Debug, Default)]
pub struct FrameMeter {
    frames: u32,
    since: Option<f64>,
}

impl FrameMeter {
    pub fn frame(&mut self, now: f64, budget: &DrawBudget) {
        let since = *self.since.get_or_insert(now);
        self.frames += 1;
        if now - since >= 10.0 {
            log::debug!(
                "window: {:.1} frames/s over {:.0} s; redraw period {:.3} s; process {}",
                f64::from(self.frames) / (now - since),
                now - since,
                budget.period_s(),
                budget
                    .used_cores
                    .map_or("?".to_owned(), |c| format!("{c:.2} cores")),
            );
            self.frames = 0;
            self.since = Some(now);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_expensive_window_slows_down_and_a_cheap_one_returns_to_its_rate() {
        let mut b = DrawBudget::new(1.0 / 30.0);
        let mut cpu = 0.0;
        let mut t = 0.0;
        // Drawing at 1.5 cores: the period grows until the process fits the budget.
        for _ in 0..10 {
            t += 2.0;
            cpu += 2.0 * 1.5;
            b.observe(t, || Some(cpu));
        }
        assert!(b.period_s() > 1.5 / 30.0, "{}", b.period_s());
        assert!(b.period_s() <= LONGEST_PERIOD_S);
        // Cheap again (0.1 core): back to 30 Hz, never faster.
        for _ in 0..40 {
            t += 2.0;
            cpu += 2.0 * 0.1;
            b.observe(t, || Some(cpu));
        }
        assert!((b.period_s() - 1.0 / 30.0).abs() < 1e-12);
        // Within budget: left alone.
        let before = b.period_s();
        t += 2.0;
        cpu += 2.0 * 0.7;
        b.observe(t, || Some(cpu));
        assert_eq!(b.period_s(), before);
    }

    #[test]
    fn the_cpu_time_is_read_only_when_a_sample_is_due() {
        let mut b = DrawBudget::new(0.05);
        let mut reads = 0;
        for k in 0..100 {
            // A frame every 50 ms for 5 s.
            b.observe(f64::from(k) * 0.05, || {
                reads += 1;
                Some(0.0)
            });
        }
        assert_eq!(reads, 3, "at 0, 2 and 4 s");
    }

    #[test]
    fn no_cpu_reading_changes_nothing() {
        let mut b = DrawBudget::new(0.05);
        b.observe(10.0, || None);
        b.observe(20.0, || None);
        assert_eq!(b.period_s(), 0.05);
    }

    #[test]
    fn this_process_has_a_cpu_time_that_counts_its_work() {
        if cfg!(unix) {
            let a = process_cpu_seconds().expect("the process CPU clock");
            let mut x = 0u64;
            for k in 0..50_000_000u64 {
                x = x.wrapping_add(k * k);
            }
            std::hint::black_box(x);
            let b = process_cpu_seconds().expect("the process CPU clock");
            // Tens of ms of work on any machine; the clock counts in ns, not ticks.
            assert!(b > a, "{a} → {b}");
        }
    }
}
