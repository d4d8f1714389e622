//! Judging a city flight from what it recorded: the formula against the flown trace, no
//! footprint of an avoided landmark entered, the collisions, photos and touch-down.

use super::region::{CityMission, NamedShapes};
use super::summary::{CityCollision, CityFlight, CityPhoto, CityRow, CitySummary, Visit};
use super::{CityFlyRequest, Flown, PHOTO_MIN_TINT_SHARE};
use crate::scene::city::tint_share;
use crate::vehicle::SimVehicle;
use aerie_agent::flying::executive::{Execution, ExecutiveError};
use aerie_agent::flying::vehicle::{VehicleError, VehicleState};
use aerie_agent::ltl::{trace, Formula};
use aerie_agent::outdoor::map::CityMap;
use aerie_agent::outdoor::planner::streets::shape_distance;
use aerie_agent::outdoor::planner::Shape;
use std::collections::BTreeSet;

/// The twin's touches of a building from `since_s` on, from ground truth.
pub(crate) fn collisions_of(vehicle: &SimVehicle, since_s: f64) -> Vec<CityCollision> {
    vehicle
        .collisions()
        .iter()
        .filter(|c| c.time_s >= since_s)
        .map(|c| CityCollision {
            t: c.time_s,
            position_m: c.position_m,
            speed_m_s: c.speed_m_s,
            what: vehicle.hazard_name(c.hazard).to_string(),
        })
        .collect()
}

/// Judges a flight from what it recorded and fills the summary.
pub(crate) fn conclude(req: &CityFlyRequest, m: CityMission, flown: Flown) -> CityFlight {
    let CityMission {
        command,
        formula,
        region,
        city,
        plan,
        avoided,
        named,
        marked,
        ..
    } = m;
    let truth = flown.states;
    let trajectory: Vec<CityRow> = truth.iter().map(|s| row(&city, s)).collect();
    let (execution, flight_error) = match flown.outcome {
        Ok(e) => (Some(e), None),
        Err(ExecutiveError::Vehicle(VehicleError::Collision(why))) => {
            (None, Some(format!("collision: {why}")))
        }
        Err(ExecutiveError::Vehicle(e)) => {
            (None, Some(aerie_agent::flying::executive::stop_reason(&e)))
        }
        Err(e) => (None, Some(e.to_string())),
    };
    let judged = judge(
        &formula,
        &named,
        &avoided,
        &truth,
        req.street.visit_distance_m,
    );
    let mut summary = CitySummary {
        osm: req.osm.clone(),
        command,
        truth: flown.truth,
        vehicle: flown.vehicle,
        formula: formula.to_string(),
        planned_formula: plan.plan.planned.to_string(),
        region_center: region.center,
        region_half_size_m: region.half_size_m,
        start_lat_lon: req.from,
        street: req.street,
        buildings: flown.buildings,
        planned_length_m: plan.plan.length_m,
        planned_waypoints: plan
            .plan
            .waypoints_en
            .iter()
            .map(|p| {
                let [lat, lon, _] = city.frame.to_wgs84([p[0], p[1], 0.0]);
                [lat, lon, req.street.cruise_alt_m]
            })
            .collect(),
        steps: execution
            .as_ref()
            .map(|e| e.steps.clone())
            .unwrap_or_default(),
        photos: Vec::new(),
        formula_satisfied: judged.satisfied,
        collisions: flown.collisions,
        landmarks_visited: judged.visits,
        avoided_entered: judged.avoided_entered,
        distance_m: truth
            .windows(2)
            .map(|w| {
                let [a, b] = [w[0].position_m, w[1].position_m];
                ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt()
            })
            .sum(),
        flight_time_s: match (truth.first(), truth.last()) {
            (Some(a), Some(b)) => b.time_s - a.time_s,
            _ => 0.0,
        },
        max_altitude_m: truth.iter().map(|s| s.position_m[2]).fold(0.0, f64::max),
        physics_steps: flown.physics_steps,
        result: Ok(()),
    };
    let mut photos = Vec::new();
    if let Some(e) = &execution {
        for (p, (atom, landmark)) in e.photos.iter().zip(&flown.photo_targets) {
            let at = truth_at(&truth, p.state.time_s);
            let tint = marked.iter().find(|m| &m.name == landmark).map(|m| m.tint);
            let share = tint.map_or(0.0, |t| tint_share(&p.image, t));
            summary.photos.push(CityPhoto {
                atom: atom.clone(),
                landmark: landmark.clone(),
                position_m: at.position_m,
                heading_deg: at.attitude_rad[2].to_degrees(),
                tint_share: share,
                shows_landmark: share >= PHOTO_MIN_TINT_SHARE,
            });
            photos.push(p.image.clone());
        }
    }
    summary.result = verdict(
        &summary,
        execution.as_ref(),
        flight_error,
        flown.photographing,
        flown.judge_pins,
        flown.photo_targets.len(),
    );
    CityFlight {
        summary,
        trajectory,
        photos,
        city,
        plan,
        marked,
        scene: None,
        pins: Vec::new(),
    }
}

pub(super) struct Judged {
    satisfied: bool,
    visits: Vec<Visit>,
    avoided_entered: Vec<String>,
}

/// The ground-truth verdict on the formula: the trajectory read as a trace of the atoms whose
/// landmarks it is within the visit distance of (consecutive equal steps merged: the
/// formulas the language side writes have no `X`, so the trace checker reads them the same
/// without the stutter), and the avoided footprints entered.
pub(super) fn judge(
    formula: &Formula,
    named: &NamedShapes,
    avoided: &BTreeSet<String>,
    truth: &[VehicleState],
    visit_m: f64,
) -> Judged {
    let mut trace: Vec<trace::Step> = Vec::new();
    let mut visits: Vec<Visit> = Vec::new();
    let mut avoided_entered: Vec<String> = Vec::new();
    for s in truth {
        let p = [s.position_m[0], s.position_m[1]];
        let mut step = trace::Step::new();
        for (atom, shapes) in named {
            if let Some((name, _)) = shapes
                .iter()
                .find(|(_, sh)| shape_distance(p, sh) <= visit_m)
            {
                step.insert(atom.clone());
                if !avoided.contains(atom) && !visits.iter().any(|v| &v.atom == atom) {
                    visits.push(Visit {
                        atom: atom.clone(),
                        landmark: name.clone(),
                        t: s.time_s,
                    });
                }
            }
            if avoided.contains(atom) {
                for (name, sh) in shapes {
                    let inside = match sh {
                        Shape::Area(_) => shape_distance(p, sh) == 0.0,
                        // A point or a line has no footprint: passing over it is entering.
                        _ => shape_distance(p, sh) <= 2.5,
                    };
                    if inside && !avoided_entered.contains(name) {
                        avoided_entered.push(name.clone());
                    }
                }
            }
        }
        if trace.last() != Some(&step) {
            trace.push(step);
        }
    }
    let satisfied = !trace.is_empty() && trace::satisfies(formula, &trace);
    Judged {
        satisfied,
        visits,
        avoided_entered,
    }
}

pub(super) fn verdict(
    s: &CitySummary,
    execution: Option<&Execution>,
    flight_error: Option<String>,
    photographing: bool,
    judge_pins: bool,
    photos_planned: usize,
) -> Result<(), String> {
    if let Some(c) = s.collisions.first() {
        return Err(format!(
            "collision with {} at {:.1?} m ({:.1} m/s, t = {:.2} s)",
            c.what, c.position_m, c.speed_m_s, c.t
        ));
    }
    if let Some(why) = flight_error {
        return Err(why);
    }
    let e = execution.expect("a flight without an error has an execution");
    if let Some(f) = &e.failure {
        return Err(format!(
            "{} {:?} at t = {:.2} s, at {:.1?}",
            f.what, f.status, f.ended_s, f.position_m
        ));
    }
    if !s.avoided_entered.is_empty() {
        return Err(format!(
            "entered {}, which the command avoids",
            s.avoided_entered.join(", ")
        ));
    }
    if !s.formula_satisfied {
        return Err(format!(
            "the flown trajectory does not satisfy {}",
            s.formula
        ));
    }
    if !e.final_state.on_ground {
        return Err(format!(
            "did not touch down: still in the air at {:.1?}",
            e.final_state.position_m
        ));
    }
    if photographing && s.photos.len() != photos_planned {
        return Err(format!(
            "took {} photo(s), the plan has {photos_planned}",
            s.photos.len()
        ));
    }
    let unseen = s.photos.iter().enumerate().find(|(_, p)| !p.shows_landmark);
    if let (true, Some((i, p))) = (judge_pins, unseen) {
        return Err(format!(
            "photo {i} does not show {} (its tint covers {:.4} of it, under {PHOTO_MIN_TINT_SHARE})",
            p.landmark, p.tint_share
        ));
    }
    Ok(())
}

pub(super) fn truth_at(truth: &[VehicleState], time_s: f64) -> VehicleState {
    let after = truth.partition_point(|s| s.time_s <= time_s + 1e-9);
    truth[after.saturating_sub(1)]
}

pub(super) fn row(city: &CityMap, s: &VehicleState) -> CityRow {
    let [x, y, z] = s.position_m;
    let [lat, lon, _] = city.frame.to_wgs84([x, y, 0.0]);
    let [roll, pitch, yaw] = s.attitude_rad;
    CityRow {
        t: s.time_s,
        lat,
        lon,
        alt_m: z,
        x_m: x,
        y_m: y,
        z_m: z,
        roll,
        pitch,
        yaw,
    }
}
