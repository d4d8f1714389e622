//! The one plan type both planners return and the executive consumes: waypoints in a named
//! frame plus discrete actions.

use serde::{Deserialize, Serialize};

/// The frame a plan's positions are expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Frame {
    /// Indoor room frame: metres from the grid's floor corner, x right, y forward, z up.
    Room,
    /// Local east-north-up metres around a map origin.
    LocalEnu,
    /// Latitude and longitude in degrees, altitude in metres above the take-off point.
    Wgs84,
}

/// One thing for the vehicle to do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum PlanStep {
    /// Fly to a position (in the plan's frame) and settle there.
    GoTo { position: [f64; 3] },
    /// Take a photo with the downward camera.
    TakePhoto,
    /// Hold the current position for a while.
    Hold { seconds: f64 },
    /// Turn on the spot by this many degrees; positive turns left (counter-clockwise seen
    /// from above).
    Yaw { degrees: f64 },
    /// Turn on the spot to face a heading: degrees counter-clockwise from the frame's +x
    /// (east in ENU), e.g. to point the forward camera at a landmark.
    Face { heading_deg: f64 },
    /// Land where the vehicle is. A later step that flies takes off again first.
    Land,
    /// Take off again after a landing (a mission starts by taking off anyway).
    TakeOff,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub frame: Frame,
    pub steps: Vec<PlanStep>,
}

impl Plan {
    pub fn waypoints(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.steps.iter().filter_map(|s| match s {
            PlanStep::GoTo { position } => Some(*position),
            _ => None,
        })
    }

    pub fn photo_count(&self) -> usize {
        self.steps
            .iter()
            .filter(|s| matches!(s, PlanStep::TakePhoto))
            .count()
    }
}
