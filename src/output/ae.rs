//! The acoustic emission's outputs: the event catalogue (CSV, one row an event), the fragments
//! (CSV, their passing curve) and the AE picture (the hypocentres on the section, coloured by
//! time, beside the stress curve, the AE rate and the b-value against the strain).

use super::frame::Frame;
use super::plot::{Plot, Series, stress_series};
use super::raster::{INK, draw_text};
use super::render::{ColorField, EventColors, RenderOptions, axial_section, default_view, render};
use crate::lab::Rig;
use crate::lab::ae::{AeEvent, stats};
use crate::lab::fragments::passing_curve;
use crate::session::Session;
use image::{Rgb, RgbImage};
use std::io::Write;
use std::path::Path;

/// The header of the event catalogue.
pub const CATALOGUE_HEADER: &str = "event,step,time_s,strain,stress_mpa,x_m,y_m,z_m,cracks,\
tensile_cracks,shear_cracks,duration_steps,energy_j,magnitude,m_xx,m_yy,m_zz,m_xy,m_xz,m_yz,\
scalar_moment_nm,moment_magnitude,isotropic,clvd,double_couple,source_type";

/// Write the catalogue of `events` to `path`.
pub fn write_catalogue(path: &Path, events: &[AeEvent]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "{CATALOGUE_HEADER}")?;
    for (k, e) in events.iter().enumerate() {
        let m = e.moment_tensor;
        let d = e.decomposition;
        writeln!(
            f,
            "{k},{},{:.9e},{:.6e},{:.6},{:.6e},{:.6e},{:.6e},{},{},{},{},{:.6e},{:.4},{:.6e},{:.6e},\
             {:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.4},{:.4},{:.4},{:.4},{}",
            e.step,
            e.time_s,
            e.strain,
            e.stress_mpa,
            e.position.x,
            e.position.y,
            e.position.z,
            e.cracks,
            e.tensile_cracks,
            e.shear_cracks,
            e.duration_steps,
            e.energy_j,
            e.magnitude,
            m[0],
            m[1],
            m[2],
            m[3],
            m[4],
            m[5],
            e.scalar_moment,
            e.moment_magnitude,
            d.isotropic,
            d.clvd,
            d.double_couple,
            e.source_type.label()
        )?;
    }
    f.flush()
}

/// The header of the fragments' CSV.
pub const FRAGMENTS_HEADER: &str =
    "fragment,spheres,mass_kg,mass_share,equivalent_diameter_mm,passing_share";

/// Write the session's fragments now, largest first, with the passing curve (the share of the
/// mass in fragments of each one's equivalent diameter or smaller).
pub fn write_fragments(path: &Path, session: &Session) -> std::io::Result<usize> {
    let f = session.fragments();
    let total: f64 = f.mass.iter().sum();
    let curve = passing_curve(&f, session.specimen.density());
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "{FRAGMENTS_HEADER}")?;
    for k in 0..f.count() {
        // The curve runs from the smallest fragment: fragment k is its entry count−1−k.
        let (d, passing) = curve[f.count() - 1 - k];
        writeln!(
            out,
            "{k},{},{:.6e},{:.6},{:.4},{:.6}",
            f.spheres[k],
            f.mass[k],
            f.mass[k] / total.max(f64::MIN_POSITIVE),
            1e3 * d,
            passing
        )?;
    }
    out.flush()?;
    Ok(f.count())
}

/// Events a point of the sliding b-value rests on, and how far the window moves.
const B_WINDOW: (usize, usize) = (150, 50);

/// The AE picture of a session: the hypocentres over the section (the spheres by fragment),
/// coloured from dark (early) to bright (late), sized by magnitude; beside them the stress
/// curve, the AE rate and the b-value in sliding windows of 150 events, against the strain.
pub fn ae_picture(session: &Session) -> RgbImage {
    let events = session.ae_events();
    let (left_w, right_w, row_h) = (620u32, 880u32, 300u32);
    let height = 3 * row_h;
    let mut img = RgbImage::from_pixel(left_w + right_w, height, Rgb([255, 255, 255]));
    let mut frame = Frame::of(session);
    frame.broken.clear();
    let view = default_view(session.specimen.test());
    let summary_b = stats::b_value(
        &events
            .iter()
            .map(|e| e.moment_magnitude)
            .collect::<Vec<_>>(),
    );
    let section = render(
        &frame,
        &RenderOptions {
            width: left_w,
            // Room under it for the events' time bar.
            height: height - 60,
            view,
            section: Some(axial_section(view)),
            field: ColorField::Fragment,
            events: Some(EventColors::ByTime),
            // The colours that matter are the events': their time bar below, not the field's.
            legend: false,
            caption: vec![
                format!("{}: acoustic emission", session.specimen.name()),
                if events.is_empty() {
                    "no events".to_string()
                } else {
                    format!(
                        "{} events{}, dark early to bright late",
                        events.len(),
                        summary_b.map_or(String::new(), |b| format!(", b = {:.2}", b.b))
                    )
                },
            ],
            ..RenderOptions::default()
        },
    );
    image::imageops::overlay(&mut img, &section, 0, 0);
    time_bar(&mut img, left_w, height, &events);
    let profile = session.specimen.test().profile();
    let stress = stress_series(&session.specimen, session.samples());
    let x_max = stress
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .chain(events.iter().map(|e| 100.0 * e.strain))
        .fold(0.0, f64::max);
    let rate = [Series {
        label: "events per bin",
        points: rate_points(&events, x_max)
            .iter()
            .map(|p| (p[0], p[1]))
            .collect(),
        color: [0.85, 0.35, 0.1],
    }];
    let b = [Series {
        label: "b-value, 150 events a point",
        points: sliding_b(&events).iter().map(|p| (p[0], p[1])).collect(),
        color: [0.15, 0.45, 0.2],
    }];
    let rate_label = rate_axis_label(x_max);
    let rows: [(&str, &str, &[Series]); 3] = [
        ("stress", profile.y_label, &stress),
        ("acoustic emission rate", &rate_label, &rate),
        ("b-value (Aki, moment magnitudes)", "b", &b),
    ];
    for (k, (title, y_label, series)) in rows.into_iter().enumerate() {
        let p = Plot {
            width: right_w,
            height: row_h,
            title,
            x_label: profile.x_label,
            y_label,
            series,
            references: &[],
            x_max: Some(x_max),
        }
        .draw();
        image::imageops::overlay(&mut img, &p, left_w as i64, (k as u32 * row_h) as i64);
    }
    if events.is_empty() {
        draw_text(&mut img, left_w + 90, row_h + 140, "no events", INK, 2);
    }
    img
}

/// Under the section: the events' colours from the first event's time to the run's end.
fn time_bar(img: &mut RgbImage, left_w: u32, height: u32, events: &[AeEvent]) {
    let Some(first) = events.first().map(|e| e.strain) else {
        // No event: no colours to explain (the rate's plot says so).
        return;
    };
    let (bar_w, x0, y0) = (left_w / 2, left_w / 4, height - 36);
    for dx in 0..bar_w {
        let t = dx as f64 / (bar_w - 1) as f64;
        super::raster::fill_rect(
            img,
            x0 + dx,
            y0,
            1,
            12,
            super::raster::to_rgb(super::render::sequential(t)),
        );
    }
    draw_text(
        img,
        x0,
        y0 - 14,
        "events: first (dark) to last (bright)",
        INK,
        1,
    );
    draw_text(
        img,
        x0,
        y0 + 16,
        &format!("from {:.3} % strain", 100.0 * first),
        INK,
        1,
    );
}

/// Bins of the strain the AE rate is counted in.
const RATE_BINS: usize = 80;

/// The AE rate's axis label for a strain axis to `x_max` per cent: the bin's width in three
/// decimals, or in three significant digits where it is below 0.001 % (a run of a few steps),
/// and no width where the strain never moved.
fn rate_axis_label(x_max: f64) -> String {
    let bin = x_max / RATE_BINS as f64;
    if bin.is_nan() || bin <= 0.0 {
        "AE rate [events per bin]".to_string()
    } else if bin < 1e-3 {
        format!("AE rate [events per {bin:.2e} % strain]")
    } else {
        format!("AE rate [events per {bin:.3} % strain]")
    }
}

/// The events per bin of the strain, as a stepped line over [0, `x_max`] (per cent).
pub fn rate_points(events: &[AeEvent], x_max: f64) -> Vec<[f64; 2]> {
    if x_max <= 0.0 {
        return Vec::new();
    }
    let width = x_max / RATE_BINS as f64;
    let mut counts = vec![0usize; RATE_BINS];
    for e in events {
        let k = ((100.0 * e.strain / width).floor().max(0.0) as usize).min(RATE_BINS - 1);
        counts[k] += 1;
    }
    counts
        .iter()
        .enumerate()
        .flat_map(|(k, &c)| {
            let (a, b) = (k as f64 * width, (k + 1) as f64 * width);
            [[a, c as f64], [b, c as f64]]
        })
        .collect()
}

/// The b-value of windows of [`B_WINDOW`] events in time, at their mean strain (per cent).
pub fn sliding_b(events: &[AeEvent]) -> Vec<[f64; 2]> {
    let (n, step) = B_WINDOW;
    let mut out = Vec::new();
    let mut start = 0;
    while start + n <= events.len() {
        let w = &events[start..start + n];
        let m: Vec<f64> = w.iter().map(|e| e.moment_magnitude).collect();
        if let Some(b) = stats::b_value(&m) {
            let strain = w.iter().map(|e| 100.0 * e.strain).sum::<f64>() / n as f64;
            out.push([strain, b.b]);
        }
        start += step;
    }
    out
}

/// Bins of the inclination a crack rose counts in (0–90° from the load axis).
const ROSE_BINS: usize = 9;

/// The broken bonds' orientation against the load axis as a rose: for each 10° of the angle
/// between a bond and the axis (0° along it), the share of the bonds at that inclination that
/// broke in tension (red) and in shear (blue), stacked, drawn as wedges either side of the
/// axis (the share corrects the packing's fabric: three times as many bonds lie near 90° as
/// near 0° in an isotropic packing).
pub fn crack_rose(session: &Session) -> RgbImage {
    let (width, height) = (660u32, 420u32);
    let mut img = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    let w = session.world();
    let (p, b) = (w.particles(), w.bonds());
    let axis = session.rig().axis();
    let mut counts = [[0usize; 3]; ROSE_BINS];
    for (k, &[i, j]) in b.pairs.iter().enumerate() {
        let n = (p.pos[j as usize] - p.pos[i as usize]).normalize_or_zero();
        let angle = n.dot(axis).abs().clamp(0.0, 1.0).acos().to_degrees();
        let bin = ((angle / 90.0 * ROSE_BINS as f64) as usize).min(ROSE_BINS - 1);
        counts[bin][0] += 1;
        match b.state[k].status {
            crate::model::BondStatus::BrokenTension => counts[bin][1] += 1,
            crate::model::BondStatus::BrokenShear => counts[bin][2] += 1,
            crate::model::BondStatus::Intact => {}
        }
    }
    let share = |c: &[usize; 3], m: usize| c[m] as f64 / c[0].max(1) as f64;
    let top = counts
        .iter()
        .map(|c| share(c, 1) + share(c, 2))
        .fold(1e-9, f64::max);
    let (cx, cy) = (width as f64 / 2.0, height as f64 - 24.0);
    let radius = cy - 70.0;
    // Rings at a quarter, a half, three quarters and the whole of the largest share.
    for q in 1..=4 {
        let r = radius * q as f64 / 4.0;
        for k in 0..=180 {
            let a = std::f64::consts::PI * k as f64 / 180.0;
            let (x, y) = (cx + r * a.cos(), cy - r * a.sin());
            if x >= 0.0 && y >= 0.0 && (x as u32) < width && (y as u32) < height {
                img.put_pixel(x as u32, y as u32, Rgb([215, 215, 215]));
            }
        }
    }
    for (k, c) in counts.iter().enumerate() {
        let (t, s) = (share(c, 1) / top, share(c, 2) / top);
        for (lo, hi, color) in [(0.0, t, [0.85, 0.15, 0.12]), (t, t + s, [0.15, 0.35, 0.85])] {
            // Either side of the axis (vertical): angle from it, θ, to the left and right.
            for side in [-1.0, 1.0] {
                fill_wedge(
                    &mut img,
                    (cx, cy),
                    (radius * lo, radius * hi),
                    (k as f64 * 10.0, (k + 1) as f64 * 10.0),
                    side,
                    color,
                );
            }
        }
    }
    super::raster::line(&mut img, cx, cy, cx, cy - radius - 10.0, INK);
    draw_text(
        &mut img,
        12,
        10,
        &format!("{}: broken bonds by inclination", session.specimen.name()),
        INK,
        1,
    );
    draw_text(
        &mut img,
        12,
        24,
        "the share of the bonds at each angle to the load axis (up) that broke",
        INK,
        1,
    );
    draw_text(
        &mut img,
        12,
        38,
        &format!(
            "in 10-degree bins; outer ring {:.1} %; red tension, blue shear",
            100.0 * top
        ),
        INK,
        1,
    );
    draw_text(
        &mut img,
        (cx - 40.0) as u32,
        height - 16,
        "0 deg: along",
        INK,
        1,
    );
    draw_text(&mut img, 8, height - 16, "90 deg", INK, 1);
    draw_text(&mut img, width - 56, height - 16, "90 deg", INK, 1);
    img
}

/// A ring sector between radii `r` and angles `deg` from the vertical, to the `side` (−1 left,
/// +1 right) of (cx, cy).
fn fill_wedge(
    img: &mut RgbImage,
    (cx, cy): (f64, f64),
    (r0, r1): (f64, f64),
    (a0, a1): (f64, f64),
    side: f64,
    color: [f64; 3],
) {
    if r1 <= r0 {
        return;
    }
    let (w, h) = img.dimensions();
    let c = super::raster::to_rgb(color);
    let x_range = if side > 0.0 {
        (cx, cx + r1)
    } else {
        (cx - r1, cx)
    };
    for py in (cy - r1).max(0.0) as u32..=(cy.min(h as f64 - 1.0)) as u32 {
        for px in x_range.0.max(0.0) as u32..=(x_range.1.min(w as f64 - 1.0)) as u32 {
            let (dx, dy) = (px as f64 + 0.5 - cx, cy - (py as f64 + 0.5));
            let r = dx.hypot(dy);
            if dy < 0.0 || r < r0 || r > r1 || dx * side < 0.0 {
                continue;
            }
            let from_vertical = dx.abs().atan2(dy).to_degrees();
            if from_vertical >= a0 && from_vertical <= a1 {
                img.put_pixel(px, py, c);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_axis_names_a_bin_width_that_is_not_zero() {
        assert_eq!(rate_axis_label(0.8), "AE rate [events per 0.010 % strain]");
        assert_eq!(
            rate_axis_label(8e-6),
            "AE rate [events per 1.00e-7 % strain]"
        );
        assert_eq!(rate_axis_label(0.0), "AE rate [events per bin]");
    }
}
