//! A plan as GeoJSON: the flight as a LineString (`[lon, lat, alt]`) plus the landmarks it
//! visits, for any map viewer.

use super::OutdoorPlan;
use crate::flying::plan::Plan;
use crate::outdoor::map::{export, CityMap};
use serde_json::{json, Value};

/// `plan` must be the [`OutdoorPlan::to_wgs84_plan`] of `result`, and `city` the map the
/// planner's scene came from (landmark indices are shared).
pub fn plan_geojson(city: &CityMap, result: &OutdoorPlan, plan: &Plan, partition: &str) -> Value {
    let coords: Vec<Value> = plan
        .waypoints()
        .map(|[lat, lon, alt]| json!([lon, lat, alt]))
        .collect();
    let mut features = vec![json!({
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": coords},
        "properties": {
            "role": "flight",
            "formula": result.formula.to_string(),
            "length_m": result.length_m,
            "partition": partition,
            "cells": result.cells.len(),
            "loop_from_waypoint": result.loop_waypoint,
        },
    })];
    for (atom, hits) in &result.visited {
        for &(l, step) in hits {
            let mut f = export::landmark_feature(&city.landmarks[l]);
            f["properties"]["role"] = json!("visited");
            f["properties"]["atom"] = json!(atom);
            f["properties"]["first_cell_step"] = json!(step);
            features.push(f);
        }
    }
    json!({
        "type": "FeatureCollection",
        "attribution": "© OpenStreetMap contributors, ODbL",
        "features": features,
    })
}
