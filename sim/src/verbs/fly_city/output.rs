//! The flown trace as GeoJSON (`flown.geojson`, for any map viewer), and `write_outputs`, which
//! writes every file of a city flight.

use super::summary::CityFlight;
use crate::verbs::output::{write_csv, write_photos_and_summary, FlightOutputError};
use aerie_agent::io::Outputs;
use aerie_agent::outdoor::picture::{draw, OutdoorPlanView};
use std::collections::BTreeSet;
use std::path::Path;

/// `flown.geojson`: the flown LineString, the planned one and the landmarks the formula
/// names, in `[lon, lat]` as GeoJSON wants.
pub fn flown_geojson(flight: &CityFlight) -> serde_json::Value {
    let city = &flight.city;
    let line = |pts: Vec<[f64; 2]>| serde_json::json!({"type": "LineString", "coordinates": pts});
    let flown: Vec<[f64; 2]> = flight
        .trajectory
        .iter()
        .step_by(10)
        .map(|r| [r.lon, r.lat])
        .collect();
    let planned: Vec<[f64; 2]> = flight
        .summary
        .planned_waypoints
        .iter()
        .map(|w| [w[1], w[0]])
        .collect();
    let mut features = vec![
        serde_json::json!({"type": "Feature", "geometry": line(flown),
            "properties": {"role": "flown", "result": flight.summary.result_line()}}),
        serde_json::json!({"type": "Feature", "geometry": line(planned),
            "properties": {"role": "planned", "formula": flight.summary.formula}}),
    ];
    for m in &flight.marked {
        if let Some(l) = city.landmarks.iter().find(|l| l.name == m.name) {
            let mut f = aerie_agent::outdoor::map::export::landmark_feature(l);
            f["properties"]["role"] = serde_json::json!(if m.avoided { "avoided" } else { "goal" });
            f["properties"]["atom"] = serde_json::json!(m.atom);
            features.push(f);
        }
    }
    serde_json::json!({"type": "FeatureCollection", "features": features,
        "attribution": aerie_agent::outdoor::picture::ATTRIBUTION})
}

/// Writes `trajectory.csv`, `flown.geojson`, `summary.json`, `photo-N.png` and `map.png`,
/// each atomically and never over an input.
pub fn write_outputs(
    flight: &CityFlight,
    dir: &Path,
    outputs: &Outputs,
) -> Result<(), FlightOutputError> {
    write_csv(&dir.join("trajectory.csv"), &flight.trajectory, outputs)?;
    outputs.write(
        &dir.join("flown.geojson"),
        (serde_json::to_string_pretty(&flown_geojson(flight))? + "\n").as_bytes(),
    )?;
    write_photos_and_summary(
        dir,
        &flight.photos,
        &flight.summary,
        &flight.summary.result_line(),
        outputs,
    )?;
    let index_of = |name: &str| flight.city.landmarks.iter().position(|l| l.name == name);
    let avoided: BTreeSet<usize> = flight
        .marked
        .iter()
        .filter(|m| m.avoided)
        .filter_map(|m| index_of(&m.name))
        .collect();
    let visited: BTreeSet<usize> = flight
        .summary
        .landmarks_visited
        .iter()
        .filter_map(|v| index_of(&v.landmark))
        .collect();
    let planned: Vec<[f64; 2]> = flight.plan.plan.waypoints_en.clone();
    let flown: Vec<[f64; 2]> = flight.trajectory.iter().map(|r| [r.x_m, r.y_m]).collect();
    let title = format!(
        "{}   {}",
        flight.summary.formula,
        flight.summary.result_line()
    );
    draw(&OutdoorPlanView {
        city: &flight.city,
        path_en: &planned,
        flown_en: &flown,
        avoided: &avoided,
        visited: &visited,
        title: &title,
    })
    .save_png(&dir.join("map.png"), outputs)?;
    Ok(())
}
