//! The flight drawn: the room from above with the flown path (`map.png`) and the localiser's
//! error over time (`localisation.png`); `write_outputs` writes every file of a flight.

use super::summary::Flight;
use crate::verbs::output::{write_csv, write_photos_and_summary, FlightOutputError};
use aerie_agent::indoor::picture::{self as indoor_picture, IndoorFlightView};
use aerie_agent::indoor::world::World;
use aerie_agent::io::Outputs;
use aerie_agent::picture::{self, Canvas};
use std::path::Path;

/// The flight seen from above (`map.png`): rooms, boxes, the plan, the path flown (ground
/// truth), the localiser's estimate when it flew on one, and the photo spots.
pub fn map_picture(world: &World, flight: &Flight) -> Canvas {
    let s = &flight.summary;
    let flown: Vec<[f64; 3]> = flight.trajectory.iter().map(|r| [r.x, r.y, r.z]).collect();
    let estimated: Vec<[f64; 3]> = flight.estimates.iter().map(|e| [e.x, e.y, e.z]).collect();
    let photos: Vec<[f64; 3]> = s.photos.iter().map(|p| p.position_m).collect();
    indoor_picture::draw(&IndoorFlightView {
        world,
        planned: &s.planned_cells,
        flown_m: &flown,
        estimated_m: &estimated,
        photos_m: &photos,
        command: &s.command,
        result: &s.result_line(),
    })
}

/// The localiser's horizontal error against ground truth and its own spread over the flight,
/// in centimetres (`localisation.png`).
pub fn localisation_picture(flight: &Flight) -> Canvas {
    let truth = &flight.trajectory;
    let error: Vec<(f64, f64)> = flight
        .estimates
        .iter()
        .filter_map(|e| {
            let after = truth.partition_point(|r| r.t <= e.t + 1e-9);
            let r = truth.get(after.checked_sub(1)?)?;
            Some((e.t, 100.0 * (e.x - r.x).hypot(e.y - r.y)))
        })
        .collect();
    let spread: Vec<(f64, f64)> = flight
        .estimates
        .iter()
        .map(|e| (e.t, 100.0 * e.spread_m))
        .collect();
    picture::series::draw(
        "Localisation: error against ground truth and spread",
        "cm",
        &[
            picture::series::Series {
                label: "Horizontal error",
                colour: [230, 0, 230],
                points: &error,
            },
            picture::series::Series {
                label: "Spread (1 σ)",
                colour: [0, 150, 255],
                points: &spread,
            },
        ],
        50.0,
    )
}

/// Writes `trajectory.csv`, `summary.json`, `photo-N.png` and `map.png` into `dir` (and, when
/// the flight flew on an estimate, `estimate.csv` and `localisation.png`), each atomically and
/// never over an input.
pub fn write_outputs(
    world: &World,
    flight: &Flight,
    dir: &Path,
    outputs: &Outputs,
) -> Result<(), FlightOutputError> {
    write_csv(&dir.join("trajectory.csv"), &flight.trajectory, outputs)?;
    write_photos_and_summary(
        dir,
        &flight.photos,
        &flight.summary,
        &flight.summary.result_line(),
        outputs,
    )?;
    map_picture(world, flight).save_png(&dir.join("map.png"), outputs)?;
    if !flight.estimates.is_empty() {
        write_csv(&dir.join("estimate.csv"), &flight.estimates, outputs)?;
        localisation_picture(flight).save_png(&dir.join("localisation.png"), outputs)?;
    }
    Ok(())
}
