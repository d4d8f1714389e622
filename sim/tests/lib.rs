//! The twin's flight tests, fly's judge, the `aerie` CLI's refusals, `aerie sitl`, and `aerie
//! fly` over MAVLink, the live twin indoors and over a city: one binary, one module per
//! concern. Only `swap` renders (its photo).

mod city;
mod cli;
mod flight;
mod fly_mavlink;
mod judge;
mod live;
mod live_city;
mod pilot_input;
mod sitl;
mod swap;

/// Flights against a MAVLink peer keep wall-clock time (heartbeats, the offboard stream); run
/// them one at a time so that they do not starve each other of the CPU.
fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    ONE.lock().unwrap_or_else(|p| p.into_inner())
}
