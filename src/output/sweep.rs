//! The picture of a confinement sweep: each run's section side by side, and below them the
//! strength and the fracture's localisation against the confinement (the brittle–ductile
//! transition in one PNG, for `demlab sweep`).

use super::plot::{Series, plot};
use super::raster::{INK, draw_text};
use image::{Rgb, RgbImage};

/// One run of a sweep, as its picture shows it.
pub struct SweepPanel {
    /// "500 psi".
    pub label: String,
    /// The section of the run's end state.
    pub section: RgbImage,
    /// The confinement in the unit of the labels.
    pub confinement: f64,
    pub peak_stress_mpa: f64,
    /// The summary's `damage_localisation`.
    pub localisation: Option<f64>,
}

/// The sections in a row over two plots (peak stress, localisation against confinement).
/// `unit` names the confinement's unit on the plots' axes.
pub fn sweep_picture(title: &str, unit: &str, panels: &[SweepPanel]) -> RgbImage {
    let (cell_w, cell_h) = panels.iter().fold((1, 1), |(w, h), p| {
        (w.max(p.section.width()), h.max(p.section.height()))
    });
    let n = panels.len().max(1) as u32;
    let width = (cell_w * n).max(1000);
    let (title_h, label_h, plot_h) = (34, 40, 380);
    let height = title_h + cell_h + label_h + plot_h;
    let mut img = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    draw_text(&mut img, 12, 10, title, INK, 2);
    let x0 = (width - cell_w * n) / 2;
    for (k, p) in panels.iter().enumerate() {
        let x = x0 + k as u32 * cell_w;
        image::imageops::overlay(&mut img, &p.section, x as i64, title_h as i64);
        let y = title_h + cell_h + 6;
        draw_text(&mut img, x + 8, y, &p.label, INK, 2);
        let local = p
            .localisation
            .map_or("-".into(), |v| format!("{:.0} %", 100.0 * v));
        let line = format!("peak {:.1} MPa, densest third {local}", p.peak_stress_mpa);
        draw_text(&mut img, x + 8, y + 20, &line, INK, 1);
    }
    let half = width / 2;
    let strength = [Series {
        label: "peak axial stress",
        points: panels
            .iter()
            .map(|p| (p.confinement, p.peak_stress_mpa))
            .collect(),
        color: [0.12, 0.35, 0.75],
    }];
    let local = [Series {
        label: "broken bonds there (33 % = spread evenly)",
        points: panels
            .iter()
            .filter_map(|p| p.localisation.map(|v| (p.confinement, 100.0 * v)))
            .collect(),
        color: [0.80, 0.25, 0.15],
    }];
    let x_label = format!("confinement [{unit}]");
    let left = plot(
        half,
        plot_h,
        "strength",
        &x_label,
        "peak axial stress [MPa]",
        &strength,
        &[],
    );
    let right = plot(
        width - half,
        plot_h,
        "densest third of the height",
        &x_label,
        "share of broken bonds [%]",
        &local,
        &[],
    );
    let y = (title_h + cell_h + label_h) as i64;
    image::imageops::overlay(&mut img, &left, 0, y);
    image::imageops::overlay(&mut img, &right, half as i64, y);
    img
}
