//! The onboard camera really shows what is under the drone: above each box, that box's colour
//! fills a good share of the frame and beats every other box colour; above bare floor, no box
//! colour does. Needs a Vulkan adapter and fails saying so without one.

use aerie_agent::world::{Cell, World};
use aerie_sim::controller::BodyState;
use aerie_sim::photo::{colour_share, dominant_box, save_png};
use aerie_sim::render::{RenderConfig, Renderer, View};
use rapier3d::glamx::{DQuat, DVec3};

fn above(world: &World, cell: Cell) -> BodyState {
    BodyState {
        position_m: DVec3::from_array(world.cell_centre_m(cell)),
        velocity_m_s: DVec3::ZERO,
        attitude: DQuat::IDENTITY,
        angular_velocity_rad_s: DVec3::ZERO,
    }
}

#[test]
fn a_photo_above_a_box_shows_that_box_and_bare_floor_shows_none() {
    let world = World::large_room();
    let mut r = Renderer::new(&world, RenderConfig::default()).unwrap_or_else(|e| panic!("{e}"));
    let out = std::env::temp_dir().join("aerie-photos-test");
    std::fs::create_dir_all(&out).unwrap();
    for (i, b) in world.boxes.iter().enumerate() {
        r.set_pose(&above(&world, Cell::new(b.cell.x, b.cell.y, 0)));
        let photo = r.capture(View::Onboard).unwrap();
        save_png(&photo, &out.join(format!("{}.png", b.colour))).unwrap();
        assert_eq!((photo.width, photo.height), (320, 240));
        let share = colour_share(&photo, &b.colour);
        assert!(
            share > 0.2,
            "{} box covers only {share:.3} of its photo",
            b.colour
        );
        assert_eq!(dominant_box(&world, &photo, 0.05).map(|d| d.0), Some(i));
    }
    // The cell next to the start has no box under it.
    let bare = Cell::new(1, 0, 0);
    assert!(world.box_below(bare).is_none());
    r.set_pose(&above(&world, bare));
    let photo = r.capture(View::Onboard).unwrap();
    save_png(&photo, &out.join("bare.png")).unwrap();
    assert_eq!(dominant_box(&world, &photo, 0.02), None);
    for (view, name) in [(View::Chase, "chase"), (View::Forward, "forward")] {
        let image = r.capture(view).unwrap();
        save_png(&image, &out.join(format!("{name}.png"))).unwrap();
        // Any view of the room shows texture and walls, never one flat colour.
        let first = image.pixel(0, 0);
        assert!(
            image.pixels().any(|p| p != first),
            "the {name} view is blank"
        );
    }
}
