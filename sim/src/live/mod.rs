//! The twin, live: stepped in real time on its own thread while something else (the desktop
//! app, a test) drives it with sticks, buttons and missions. Everything here runs without a
//! window, so the tests run it headless on a clock that never sleeps.
//! - [`pace`]: holding the twin's time to a clock, slipping rather than racing when behind;
//! - [`direct`]: sticks and keys to a moving setpoint (direct control), dead zones;
//! - [`input`]: bevy's keyboard and gamepads to the pilot's sticks and buttons;
//! - [`twin`]: the thread, its orders and events, and the hand-over between the pilot and
//!   the executive;
//! - [`missions`]: a spoken command and hand-placed markers as missions, judged from ground
//!   truth;
//! - [`city`]: one region of an OSM city, and the same two kinds of mission over it (a
//!   grounded formula, waypoint pins).

pub mod city;
pub mod direct;
pub mod input;
pub mod missions;
pub mod pace;
pub mod twin;

pub use direct::{DirectConfig, DirectPilot, Keys, Stick, Sticks};
pub use pace::{Clock, Pacer, ScaledClock, VirtualClock, WallClock};
pub use twin::{Event, Flying, Live, LiveConfig, LiveTwin, LiveVehicle, Mission, Mode, Order};
