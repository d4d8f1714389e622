//! The onboard camera really shows what is under the drone: above each box, that box's colour
//! fills a good share of the frame and beats every other box colour; above bare floor, no box
//! colour does. Needs a Vulkan adapter and fails saying so without one.

use aerie_agent::indoor::world::{Cell, World};
use aerie_sim::flight::controller::BodyState;
use aerie_sim::render::photo::{colour_share, dominant_box, save_png};
use aerie_sim::render::{RenderConfig, Renderer, Shading, View};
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

/// Mean of each RGB channel over the image, 0..255.
fn mean_rgb(image: &aerie_agent::flying::vehicle::Image) -> [f64; 3] {
    let n = (image.width * image.height) as f64;
    let mut sum = [0.0; 3];
    for p in image.pixels() {
        for c in 0..3 {
            sum[c] += p[c] as f64;
        }
    }
    sum.map(|s| s / n)
}

#[test]
fn the_fast_matte_shading_looks_like_bevys_pbr() {
    // The default is our Lambert material; bevy's PBR (which shadows need) must give the same
    // picture of the same pose, to within its highlights (measured: means within 6%).
    let world = World::large_room();
    let pbr_cfg = RenderConfig {
        shading: Shading::Pbr,
        ..RenderConfig::default()
    };
    let mut fast = Renderer::new(&world, RenderConfig::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut pbr = Renderer::new(&world, pbr_cfg).unwrap_or_else(|e| panic!("{e}"));
    for (i, b) in world.boxes.iter().enumerate() {
        let pose = above(&world, Cell::new(b.cell.x, b.cell.y, 0));
        fast.set_pose(&pose);
        pbr.set_pose(&pose);
        let (f, p) = (
            fast.capture(View::Onboard).unwrap(),
            pbr.capture(View::Onboard).unwrap(),
        );
        let (mf, mp) = (mean_rgb(&f), mean_rgb(&p));
        for c in 0..3 {
            assert!(
                (mf[c] - mp[c]).abs() < 0.08 * mp[c].max(20.0),
                "{} box, channel {c}: fast {:.1} vs pbr {:.1}",
                b.colour,
                mf[c],
                mp[c]
            );
        }
        assert_eq!(dominant_box(&world, &p, 0.05).map(|d| d.0), Some(i));
    }
}
