//! The same city mission flown over MAVLink instead of in the twin: the link's configuration
//! for the city's frame, and what is done about photos that cannot be judged from telemetry.

use super::judge::conclude;
use super::region::{prepare, vehicle_plan};
use super::summary::CityFlight;
use super::{CityFlyError, CityFlyRequest, Flown, GroundOutdoorFn};
use crate::flight::airframe::{Airframe, CAMERA_DRONE_CRUISE_M_S};
use crate::scene::city::CitySource;
use aerie_agent::flying::executive::{Execution, Executive, ExecutiveConfig, ExecutiveError};
use aerie_agent::flying::vehicle::{VehicleError, VehicleState};
use aerie_agent::geom::P2;
use aerie_agent::outdoor::map::CityMap;

/// As [`fly_city`], flown over MAVLink at `address` (a real drone, or `aerie sitl --osm` on
/// the same extract and take-off point): the autopilot's local origin is the take-off point,
/// the geofence the region up to [`crate::sitl::px4::CITY_CEILING_M`], and the judge reads
/// the telemetry (`truth: "telemetry"`; a collision is not observable that way, so none is
/// counted). Photos go the MAVLink way (MAV_CMD_IMAGE_START_CAPTURE, the image fetched from
/// its URI), judged by their pins or kept, as `photos` says.
pub fn fly_city_mavlink(
    req: &CityFlyRequest,
    ground: GroundOutdoorFn<'_>,
    address: &str,
    photos: MavlinkPhotos,
) -> Result<CityFlight, CityFlyError> {
    use aerie_agent::flying::mavlink::MavlinkVehicle;
    let source = CitySource::read(&req.osm)?;
    let m = prepare(req, &source, ground)?;
    let photographing = photos != MavlinkPhotos::None;
    let (vehicle_plan, photo_targets) =
        vehicle_plan(&m.planner, &m.plan, req.street.cruise_alt_m, photographing);
    let config = city_mavlink_config(&m.city, m.start_en);
    let mut states: Vec<VehicleState> = Vec::new();
    let outcome = (|| -> Result<Execution, ExecutiveError> {
        let mut vehicle = MavlinkVehicle::connect(address, config)
            .map_err(|e| ExecutiveError::Vehicle(VehicleError::Link(e.to_string())))?;
        let first = crate::verbs::fly_mavlink::first_state(&mut vehicle)
            .map_err(ExecutiveError::Vehicle)?;
        states.push(first);
        let executive = Executive::new(ExecutiveConfig::outdoor(CAMERA_DRONE_CRUISE_M_S))
            .with_origin(m.city.frame);
        let mut record = |s: &VehicleState| {
            if states.last().is_none_or(|l| l.time_s != s.time_s) {
                states.push(*s);
            }
        };
        executive.execute(
            &vehicle_plan,
            req.street.cruise_alt_m,
            &mut vehicle,
            &mut record,
        )
    })();
    let buildings = m.city.buildings.len();
    let flown = Flown {
        truth: "telemetry",
        vehicle: format!("mavlink:{address}"),
        states,
        collisions: Vec::new(),
        outcome,
        photo_targets,
        photographing,
        judge_pins: photos == MavlinkPhotos::Judged,
        buildings,
        physics_steps: 0,
    };
    Ok(conclude(req, m, flown))
}

/// A MAVLink autopilot over a city: its local origin is the take-off point `start_en`, its
/// geofence the region up to [`crate::sitl::px4::CITY_CEILING_M`], and waypoints are passed as
/// the camera drone passes them.
pub fn city_mavlink_config(
    city: &CityMap,
    start_en: P2,
) -> aerie_agent::flying::mavlink::MavlinkConfig {
    use aerie_agent::flying::mavlink::{Geofence, MavlinkConfig, PlanFrame};
    let [lo, hi] = city.bounds_en;
    MavlinkConfig {
        frame: PlanFrame {
            local_origin_in_plan_m: [start_en[0], start_en[1], 0.0],
        },
        geofence: Some(Geofence {
            min_m: [lo[0], lo[1], 0.0],
            max_m: hi,
            ceiling_m: crate::sitl::px4::CITY_CEILING_M,
        }),
        waypoint_pass_m: Airframe::camera_drone().waypoint_pass_m,
        ..MavlinkConfig::default()
    }
}

/// What a city flight over MAVLink does about photos.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MavlinkPhotos {
    /// Photograph each landmark and judge each photo by its landmark's pin: for `aerie sitl
    /// --osm --mark ...`, which draws the task's pins in the same tints.
    Judged,
    /// Photograph and keep them, unjudged: a real drone's photos show no pins.
    Kept,
    None,
}
