//! What a picture draws over the spheres: the acoustic-emission hypocentres, the broken
//! bonds' profile strip beside a cylinder, and the legend of the colour field.

use super::{
    Camera, ColorField, EventColors, INTACT, SHEAR, STRIP, TENSION, diverging, fragment_color,
    sequential,
};
use crate::output::frame::{EventMark, Frame};
use crate::output::raster::{INK, draw_text, fill_rect, to_rgb};
use glam::DVec3;
use image::RgbImage;

/// The hypocentres as discs with a dark rim, their radius growing with the moment magnitude
/// (3 px at the catalogue's smallest, 11 px at its largest), coloured by time or source type,
/// drawn over everything (an AE location plot shows every event of the volume).
pub(super) fn draw_events(
    img: &mut RgbImage,
    events: &[EventMark],
    cam: &Camera,
    colors: EventColors,
) {
    let (w, h) = img.dimensions();
    let (lo, hi) = events
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), e| {
            (a.min(e.magnitude), b.max(e.magnitude))
        });
    let span = (hi - lo).max(1e-6) as f64;
    // The smallest first, so the large events stay on top.
    let mut order: Vec<usize> = (0..events.len()).collect();
    order.sort_by(|&a, &b| events[a].magnitude.total_cmp(&events[b].magnitude));
    for k in order {
        let e = &events[k];
        let p = e.point;
        let (sx, sy, _, _) = cam.project(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
        let rad = 3.0 + 8.0 * (e.magnitude - lo) as f64 / span;
        let color = match colors {
            EventColors::ByTime => sequential(e.time_fraction as f64),
            EventColors::BySource => e.source.color(),
        };
        let Some((x0, x1, y0, y1)) = super::pixel_box(sx, sy, rad, w, h) else {
            continue;
        };
        for py in y0..=y1 {
            for px in x0..=x1 {
                let d2 = (px as f64 + 0.5 - sx).powi(2) + (py as f64 + 0.5 - sy).powi(2);
                if d2 <= rad * rad {
                    let c = if d2 >= (rad - 1.2).max(0.0).powi(2) {
                        [0.1, 0.1, 0.1]
                    } else {
                        color
                    };
                    img.put_pixel(px, py, to_rgb(c));
                }
            }
        }
    }
}

/// The broken bonds' share by tenth of the height, right of the specimen, each bar level with
/// its tenth (the heights of the specimen as made: the frame's initial bounds).
pub(super) fn draw_profile_strip(
    img: &mut RgbImage,
    frame: &Frame,
    cam: &Camera,
    (lo, hi): (DVec3, DVec3),
) {
    let Some(profile) = frame.damage_profile() else {
        return;
    };
    let (w, h) = img.dimensions();
    let centre = 0.5 * (lo + hi);
    // The screen's x of the specimen's right edge: the widest of its bounding box's corners.
    let edge = [lo.x, hi.x]
        .into_iter()
        .flat_map(|x| [lo.y, hi.y].map(|y| cam.project(DVec3::new(x, y, centre.z)).0))
        .fold(f64::NEG_INFINITY, f64::max);
    let x0 = (edge + 24.0).max(0.0) as u32;
    let width = w.saturating_sub(x0 + 70).min(160);
    if width < 20 {
        return;
    }
    let largest = profile.tenths.iter().copied().fold(1e-9, f64::max);
    let screen_y = |z: f64| cam.project(DVec3::new(centre.x, centre.y, z)).1;
    for (k, share) in profile.tenths.iter().enumerate() {
        if *share <= 0.0 {
            continue;
        }
        let z0 = lo.z + (hi.z - lo.z) * k as f64 / 10.0;
        let z1 = lo.z + (hi.z - lo.z) * (k + 1) as f64 / 10.0;
        let (ya, yb) = (screen_y(z0), screen_y(z1));
        let (top, bottom) = (ya.min(yb) + 2.0, ya.max(yb) - 2.0);
        if bottom <= top || top < 0.0 || bottom >= h as f64 {
            continue;
        }
        let length = (share / largest * width as f64).round() as u32;
        fill_rect(
            img,
            x0,
            top as u32,
            length.max(1),
            (bottom - top) as u32,
            to_rgb(STRIP),
        );
        let label = format!("{:.0} %", 100.0 * share);
        let ty = (0.5 * (top + bottom) - 4.0).max(0.0) as u32;
        draw_text(img, x0 + length + 6, ty, &label, INK, 1);
    }
    let top = screen_y(hi.z).min(screen_y(lo.z));
    let header = [
        "broken bonds".to_string(),
        "by tenth".to_string(),
        format!("densest third {:.0} %", 100.0 * profile.localisation),
    ];
    for (k, line) in header.iter().enumerate() {
        let y = (top - 40.0 + 12.0 * k as f64).max(0.0) as u32;
        draw_text(
            img,
            x0.min(w.saturating_sub(8 * line.len() as u32)),
            y,
            line,
            INK,
            1,
        );
    }
}

/// Colour swatches with their labels from `y0` down, in centred rows that fit the picture's
/// width (a narrow section, as a sweep's, takes two rows rather than labels drawn over each
/// other).
fn draw_swatches(img: &mut RgbImage, items: &[(&str, [f64; 3])], y0: u32) {
    const SWATCH: u32 = 16;
    const GAP: u32 = 14;
    // The font is 8 pixels a character at scale 1.
    let width = |label: &str| SWATCH + 6 + 8 * label.len() as u32;
    let room = img.width().saturating_sub(8);
    // Rows of (items, width), filled in turn while they fit.
    let mut rows: Vec<(Vec<usize>, u32)> = Vec::new();
    for (k, (label, _)) in items.iter().enumerate() {
        let w = width(label);
        match rows.last_mut() {
            Some((row, used)) if *used + GAP + w <= room => {
                row.push(k);
                *used += GAP + w;
            }
            _ => rows.push((vec![k], w)),
        }
    }
    for (r, (row, total)) in rows.iter().enumerate() {
        let mut x = img.width().saturating_sub(*total) / 2;
        let y = y0 + 16 * r as u32;
        for &k in row {
            let (label, c) = items[k];
            fill_rect(img, x, y, SWATCH, 12, to_rgb(c));
            draw_text(img, x + SWATCH + 6, y + 2, label, INK, 1);
            x += width(label) + GAP;
        }
    }
}

pub(super) fn draw_legend(img: &mut RgbImage, field: ColorField, lo: f64, hi: f64) {
    let (w, h) = img.dimensions();
    let bar_w = (w as f64 * 0.5) as u32;
    let x0 = (w - bar_w) / 2;
    let y0 = h - 46;
    match field {
        ColorField::Fragment => {
            let items = [
                ("largest", fragment_color(0)),
                ("2nd", fragment_color(1)),
                ("3rd", fragment_color(2)),
                ("4th", fragment_color(3)),
            ];
            draw_swatches(img, &items, y0);
        }
        ColorField::BrokenMode => {
            draw_swatches(
                img,
                &[("intact", INTACT), ("tension", TENSION), ("shear", SHEAR)],
                y0,
            );
        }
        _ => {
            for dx in 0..bar_w {
                let t = dx as f64 / (bar_w - 1) as f64;
                let c = match field {
                    ColorField::DisplacementX
                    | ColorField::DisplacementY
                    | ColorField::DisplacementZ
                    | ColorField::AxialStress => diverging(2.0 * t - 1.0),
                    _ => sequential(t),
                };
                fill_rect(img, x0 + dx, y0, 1, 12, to_rgb(c));
            }
            let fmt = |v: f64| {
                if v.abs() >= 0.01 || v == 0.0 {
                    format!("{v:.3}")
                } else {
                    format!("{v:.2e}")
                }
            };
            draw_text(img, x0, y0 + 16, &fmt(lo), INK, 1);
            let hs = fmt(hi);
            draw_text(img, x0 + bar_w - 8 * hs.len() as u32, y0 + 16, &hs, INK, 1);
        }
    }
    let title = field.title();
    draw_text(
        img,
        w.saturating_sub(8 * title.len() as u32) / 2,
        y0 - 14,
        title,
        INK,
        1,
    );
}
