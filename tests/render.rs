//! The software renderer: image size, the section plane, colours that follow the field.

use demlab::model::LawParams;
use demlab::output::frame::Frame;
use demlab::output::render::{
    ColorField, RenderOptions, Section, View, diverging, render, sequential,
};
use demlab::solver::Particles;
use demlab::solver::{SolverSettings, World};
use glam::DVec3;

/// The paper's cement (Tables 2 and 3), as `specimens/cement-ucs.toml` holds it.
fn law() -> LawParams {
    *demlab::input::default_specimen().law()
}

/// Two spheres side by side along x, the left one in front (y < 0).
fn two_spheres() -> World {
    let p = Particles::new(
        vec![
            DVec3::new(-1e-3, -0.5e-3, 0.0),
            DVec3::new(1e-3, 0.5e-3, 0.0),
        ],
        vec![0.9e-3, 0.9e-3],
        vec![false, false],
        1700.0,
    );
    World::new(p, law(), SolverSettings::default())
}

fn opts(field: ColorField, section: Option<Section>) -> RenderOptions {
    RenderOptions {
        width: 400,
        height: 300,
        view: View::Front,
        field,
        section,
        ..RenderOptions::default()
    }
}

#[test]
fn image_has_the_requested_size_and_draws_both_spheres() {
    let w = two_spheres();
    let img = render(&Frame::of_world(&w, 0.64), &opts(ColorField::Damage, None));
    assert_eq!(img.dimensions(), (400, 300));
    let bg = *img.get_pixel(2, 150);
    // The left third and the right third each contain sphere pixels.
    let drawn = |x0: u32, x1: u32| (x0..x1).any(|x| *img.get_pixel(x, 150) != bg);
    assert!(drawn(60, 190) && drawn(210, 340));
}

#[test]
fn the_section_plane_hides_the_half_in_front_of_it() {
    let w = two_spheres();
    let bg = *render(&Frame::of_world(&w, 0.64), &opts(ColorField::Damage, None)).get_pixel(2, 150);
    let cut = Section {
        point: DVec3::ZERO,
        normal: -DVec3::Y,
    };
    let img = render(
        &Frame::of_world(&w, 0.64),
        &opts(ColorField::Damage, Some(cut)),
    );
    let drawn = |x0: u32, x1: u32| (x0..x1).any(|x| *img.get_pixel(x, 150) != bg);
    assert!(!drawn(60, 190), "the front sphere (y < 0) is cut away");
    assert!(drawn(210, 340), "the back sphere stays");
}

#[test]
fn colours_follow_the_displacement_field() {
    let mut w = two_spheres();
    w.particles_mut().pos[0].x -= 1e-4; // left sphere moves −x, right one +x
    w.particles_mut().pos[1].x += 1e-4;
    let img = render(
        &Frame::of_world(&w, 0.64),
        &opts(ColorField::DisplacementX, None),
    );
    // Find the brightest-shaded pixel row through each sphere centre and compare hues.
    let row = 150;
    let left: Vec<_> = (60..190).map(|x| *img.get_pixel(x, row)).collect();
    let right: Vec<_> = (210..340).map(|x| *img.get_pixel(x, row)).collect();
    let blue = left
        .iter()
        .filter(|p| p[2] as i32 > p[0] as i32 + 40)
        .count();
    let red = right
        .iter()
        .filter(|p| p[0] as i32 > p[2] as i32 + 40)
        .count();
    assert!(blue > 20, "negative x-displacement is blue");
    assert!(red > 20, "positive x-displacement is red");
}

#[test]
fn colour_maps_run_between_their_ends() {
    assert!(sequential(0.0)[2] > sequential(0.0)[0] && sequential(1.0)[0] > 0.9);
    let w = diverging(0.0);
    assert!(w.iter().all(|c| *c > 0.9));
    assert!(diverging(-1.0)[2] > 0.5 && diverging(1.0)[0] > 0.6);
}

#[test]
fn an_orbit_camera_sees_the_back_sphere_in_front_after_half_a_turn() {
    // Front view: the left sphere (x < 0) is nearer. Turned 180° about z, the camera looks
    // from behind: the right sphere is nearer and appears on the left.
    let mut w = two_spheres();
    w.particles_mut().pos[0].x -= 1e-4;
    w.particles_mut().pos[1].x += 1e-4;
    let frame = Frame::of_world(&w, 0.64);
    let o = |yaw: f64| RenderOptions {
        view: View::Orbit {
            yaw_deg: yaw,
            pitch_deg: 0.0,
        },
        ..opts(ColorField::DisplacementX, None)
    };
    let reds_left = |img: &image::RgbImage| {
        (0..200)
            .filter(|&x| {
                let p = img.get_pixel(x, 150);
                p[0] as i32 > p[2] as i32 + 40
            })
            .count()
    };
    let front = render(&frame, &o(0.0));
    let back = render(&frame, &o(180.0));
    assert_eq!(
        reds_left(&front),
        0,
        "from the front the +x (red) sphere is on the right"
    );
    assert!(reds_left(&back) > 20, "from behind it is on the left");
}

#[test]
fn a_frame_survives_its_json_round_trip_and_bad_frames_are_refused() {
    let mut w = two_spheres();
    w.particles_mut().pos[1].x += 1e-4;
    let frame = Frame::of_world(&w, 0.64);
    let dir = std::env::temp_dir().join(format!("demlab-frame-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("f.json");
    std::fs::write(&path, serde_json::to_string(&frame).unwrap()).unwrap();
    let back = Frame::load(&path).unwrap();
    assert_eq!(back.positions, frame.positions);
    assert_eq!(back.displacement, frame.displacement);
    let mut bad = frame.clone();
    bad.damage.pop();
    std::fs::write(&path, serde_json::to_string(&bad).unwrap()).unwrap();
    let err = Frame::load(&path).unwrap_err();
    assert!(err.contains("damage") && err.contains("f.json"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The profile strip beside a front section: bars level with the tenths that hold the broken
/// bonds, none level with the intact ones, nothing without the option.
#[test]
fn the_profile_strip_draws_a_bar_level_with_each_broken_tenth() {
    // A column of 40 spheres along z, 1 mm apart; bonds broken between the top eight.
    let n = 40;
    let p = Particles::new(
        (0..n)
            .map(|k| DVec3::new(0.0, 0.0, 1e-3 * k as f64))
            .collect(),
        vec![0.5e-3; n],
        vec![false; n],
        1700.0,
    );
    let w = World::new(p, law(), SolverSettings::default());
    let mut frame = Frame::of_world(&w, 0.64);
    frame.test = Some(demlab::input::TestKind::Ucs);
    frame.broken = (32..n as u32 - 1)
        .flat_map(|k| {
            // Two per pair: ten broken bonds at least, as a profile needs.
            [0.0f32, 0.1].map(|dz| demlab::output::frame::BrokenBond {
                pair: [k, k + 1],
                point: [0.0, 0.0, 1e-3 * (k as f32 + 0.5 + dz)],
                mode: demlab::output::frame::FailureMode::Tension,
            })
        })
        .collect();
    let profile = frame.damage_profile().expect("a cylinder's broken column");
    assert!(profile.tenths[8] + profile.tenths[9] > 0.99, "{profile:?}");
    let section = Some(demlab::output::render::axial_section(View::Front));
    let base = RenderOptions {
        width: 600,
        height: 800,
        view: View::Front,
        section,
        legend: false,
        show_platens: false,
        ..RenderOptions::default()
    };
    let strip = RenderOptions {
        profile_strip: true,
        ..base.clone()
    };
    let (with, without) = (render(&frame, &strip), render(&frame, &base));
    // Pixels that differ right of the column, by row: the top tenths' rows only (and the
    // strip's heading above the column).
    let (w_px, h_px) = with.dimensions();
    let changed_rows: Vec<u32> = (0..h_px)
        .filter(|&y| (w_px / 2 + 40..w_px).any(|x| with.get_pixel(x, y) != without.get_pixel(x, y)))
        .collect();
    assert!(!changed_rows.is_empty(), "no strip drawn");
    let lowest = *changed_rows.last().unwrap();
    // The column spans rows of about 40 mm; its top fifth (the broken tenths) ends about
    // 20 % of the way down it, far above its middle.
    assert!(lowest < h_px / 2, "a bar reaches row {lowest} of {h_px}");
}
