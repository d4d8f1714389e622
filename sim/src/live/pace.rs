//! Keeping the twin's time to the wall clock. The twin steps as fast as the machine allows;
//! live, it must step no faster than real time, and when the machine falls behind (a slow
//! frame, a photo rendered on the CPU) it must not race to catch up, which would make the
//! drone jump: it slips, and counts the slip. The clock is passed in, so the tests run the
//! same loop with no sleeping at all.

use std::time::{Duration, Instant};

/// Where wall-clock time comes from.
pub trait Clock: Send {
    /// Time since the clock started.
    fn elapsed(&self) -> Duration;
    fn sleep(&mut self, d: Duration);
}

/// The machine's monotonic clock.
pub struct WallClock {
    start: Instant,
}

impl WallClock {
    pub fn new() -> Self {
        Self {
            start: Instant::now(),
        }
    }
}

impl Default for WallClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for WallClock {
    fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }
    fn sleep(&mut self, d: Duration) {
        std::thread::sleep(d);
    }
}

/// A clock that never waits: sleeping moves it on at once (headless tests of the live loop).
#[derive(Default)]
pub struct VirtualClock {
    now: Duration,
}

impl Clock for VirtualClock {
    fn elapsed(&self) -> Duration {
        self.now
    }
    fn sleep(&mut self, d: Duration) {
        self.now += d;
    }
}

/// The machine's clock run `rate` times faster: a twin paced to it flies `rate` seconds per
/// wall second, still paced, so whoever drives it (a test sending sticks) keeps up.
pub struct ScaledClock {
    start: Instant,
    rate: f64,
}

impl ScaledClock {
    pub fn new(rate: f64) -> Self {
        assert!(
            rate.is_finite() && rate > 0.0,
            "a clock rate must be positive"
        );
        Self {
            start: Instant::now(),
            rate,
        }
    }
}

impl Clock for ScaledClock {
    fn elapsed(&self) -> Duration {
        self.start.elapsed().mul_f64(self.rate)
    }
    fn sleep(&mut self, d: Duration) {
        std::thread::sleep(d.div_f64(self.rate));
    }
}

/// How far behind the wall clock the twin may fall before it stops trying to catch up.
pub const MAX_LAG: Duration = Duration::from_millis(250);

/// Holds the twin's time to the clock's.
pub struct Pacer {
    clock: Box<dyn Clock>,
    /// Twin time and clock time when they were last put in step.
    origin: Option<(f64, Duration)>,
    slips: u32,
    /// Twin seconds and clock seconds since the pacer started (the real-time factor).
    twin_s: f64,
    start: Option<(f64, Duration)>,
}

impl Pacer {
    pub fn new(clock: Box<dyn Clock>) -> Self {
        Self {
            clock,
            origin: None,
            slips: 0,
            twin_s: 0.0,
            start: None,
        }
    }

    /// Waits until the clock reaches twin time `twin_s` (seconds of the vehicle's clock).
    pub fn pace(&mut self, twin_s: f64) {
        let now = self.clock.elapsed();
        let (t0, w0) = *self.origin.get_or_insert((twin_s, now));
        self.start.get_or_insert((twin_s, now));
        self.twin_s = twin_s;
        let due = w0 + Duration::from_secs_f64((twin_s - t0).max(0.0));
        if due > now {
            self.clock.sleep(due - now);
        } else if now - due > MAX_LAG {
            // Too far behind: carry on from here rather than run the physics flat out.
            self.origin = Some((twin_s, now));
            self.slips += 1;
        }
    }

    /// Times the twin fell more than [`MAX_LAG`] behind and gave the time up.
    pub fn slips(&self) -> u32 {
        self.slips
    }

    /// Twin seconds per clock second since the first `pace` (1.0 is real time).
    pub fn real_time_factor(&self) -> Option<f64> {
        let (t0, w0) = self.start?;
        let wall = (self.clock.elapsed() - w0).as_secs_f64();
        (wall > 0.0).then(|| (self.twin_s - t0) / wall)
    }

    /// The clock's time now.
    pub fn clock_elapsed(&self) -> Duration {
        self.clock.elapsed()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_twin_never_runs_ahead_of_the_clock() {
        let mut p = Pacer::new(Box::new(VirtualClock::default()));
        for i in 0..=100 {
            p.pace(i as f64 * 0.02);
        }
        assert_eq!(p.clock_elapsed(), Duration::from_secs_f64(2.0));
        assert!((p.real_time_factor().unwrap() - 1.0).abs() < 1e-9);
        assert_eq!(p.slips(), 0);
    }

    /// A clock that a slow step moves on by more than the step.
    struct Stalling {
        now: Duration,
    }
    impl Clock for Stalling {
        fn elapsed(&self) -> Duration {
            self.now
        }
        fn sleep(&mut self, d: Duration) {
            self.now += d;
        }
    }

    #[test]
    fn a_stall_is_given_up_as_a_slip_not_raced_back() {
        let mut p = Pacer::new(Box::new(Stalling {
            now: Duration::ZERO,
        }));
        p.pace(0.0);
        // One second of the machine's time passes during a 0.02 s step.
        p.clock = Box::new(Stalling {
            now: Duration::from_secs(1),
        });
        p.pace(0.02);
        assert_eq!(p.slips(), 1);
        // From then on the twin is held to the clock again, from where it slipped.
        p.pace(0.04);
        assert_eq!(p.clock_elapsed(), Duration::from_secs_f64(1.02));
    }
}
