//! What `aerie sitl` tells its ground station, from the twin's state: PX4's heartbeat, and
//! LOCAL_POSITION_NED, ATTITUDE, GLOBAL_POSITION_INT (fast), SYS_STATUS and EXTENDED_SYS_STATE
//! (slow). The ENU -> NED swap is the agent's (`aerie_agent::flying::mavlink::frames`), done once.

use super::px4::{Px4Twin, HOME_AMSL_M};
use aerie_agent::flying::mavlink::frames::{ned_from_enu, ned_yaw_from_enu};
use aerie_agent::flying::vehicle::Vehicle;
use mavlink::dialects::ardupilotmega::{
    MavAutopilot, MavLandedState, MavMessage, MavModeFlag, MavState, MavSysStatusSensor, MavType,
    MavVtolState, ATTITUDE_DATA, EXTENDED_SYS_STATE_DATA, GLOBAL_POSITION_INT_DATA, HEARTBEAT_DATA,
    LOCAL_POSITION_NED_DATA, SYS_STATUS_DATA,
};

/// Home: PX4 SITL's default (Zurich), so tools that draw a map have somewhere to put it.
const HOME_LAT_DEG: f64 = 47.397_742;
const HOME_LON_DEG: f64 = 8.545_594;
const METRES_PER_DEGREE: f64 = 111_111.0;
/// A 4S pack: full at 16.8 V, empty at 14.0 V.
const FULL_V: f64 = 16.8;
const EMPTY_V: f64 = 14.0;

pub fn heartbeat(twin: &Px4Twin) -> MavMessage {
    let armed = twin.vehicle.state().is_ok_and(|s| s.armed);
    let mut base_mode = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
    if armed {
        base_mode |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: twin.custom_mode,
        mavtype: MavType::MAV_TYPE_QUADROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_PX4,
        base_mode,
        system_status: if armed {
            MavState::MAV_STATE_ACTIVE
        } else {
            MavState::MAV_STATE_STANDBY
        },
        mavlink_version: 3,
    })
}

pub fn fast(twin: &Px4Twin, now_s: f64) -> Vec<MavMessage> {
    let Ok(s) = twin.vehicle.state() else {
        return Vec::new();
    };
    let time_boot_ms = (now_s * 1000.0) as u32;
    let p = twin.frame.ned_from_plan(s.position_m);
    let v = ned_from_enu(s.velocity_m_s);
    let [roll, pitch, yaw] = s.attitude_rad;
    // Indoors a fixed home (PX4 SITL's Zurich default); outdoors the take-off point.
    let [home_lat, home_lon] = twin
        .site
        .home_lat_lon()
        .unwrap_or([HOME_LAT_DEG, HOME_LON_DEG]);
    let lat = home_lat + p[0] / METRES_PER_DEGREE;
    let lon = home_lon + p[1] / (METRES_PER_DEGREE * home_lat.to_radians().cos());
    let yaw_ned = ned_yaw_from_enu(yaw);
    vec![
        MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
            time_boot_ms,
            x: p[0] as f32,
            y: p[1] as f32,
            z: p[2] as f32,
            vx: v[0] as f32,
            vy: v[1] as f32,
            vz: v[2] as f32,
        }),
        MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms,
            roll: roll as f32,
            pitch: -pitch as f32,
            yaw: yaw_ned as f32,
            ..Default::default()
        }),
        MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
            time_boot_ms,
            lat: (lat * 1e7) as i32,
            lon: (lon * 1e7) as i32,
            alt: ((HOME_AMSL_M - p[2]) * 1000.0) as i32,
            relative_alt: (-p[2] * 1000.0) as i32,
            vx: (v[0] * 100.0) as i16,
            vy: (v[1] * 100.0) as i16,
            vz: (v[2] * 100.0) as i16,
            hdg: (yaw_ned.to_degrees().rem_euclid(360.0) * 100.0) as u16,
        }),
    ]
}

pub fn slow(twin: &Px4Twin) -> Vec<MavMessage> {
    let on_ground = twin.vehicle.state().map_or(true, |s| s.on_ground);
    let battery_sensor = MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_BATTERY;
    vec![
        MavMessage::SYS_STATUS(SYS_STATUS_DATA {
            onboard_control_sensors_present: battery_sensor,
            onboard_control_sensors_enabled: battery_sensor,
            onboard_control_sensors_health: battery_sensor,
            voltage_battery: ((EMPTY_V + (FULL_V - EMPTY_V) * twin.battery) * 1000.0) as u16,
            current_battery: -1,
            battery_remaining: (twin.battery * 100.0).round() as i8,
            ..Default::default()
        }),
        MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA {
            vtol_state: MavVtolState::MAV_VTOL_STATE_MC,
            landed_state: if on_ground {
                MavLandedState::MAV_LANDED_STATE_ON_GROUND
            } else {
                MavLandedState::MAV_LANDED_STATE_IN_AIR
            },
        }),
    ]
}
