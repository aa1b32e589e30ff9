//! Rows of pictures: a confinement sweep's sections side by side over the strength and the
//! fracture's localisation against the confinement (the brittle–ductile transition in one PNG,
//! for `demlab sweep`), and a run's sections at chosen strains (Fig. 18's sequence).

use super::plot::{Series, plot};
use super::raster::{INK, draw_text};
use image::{Rgb, RgbImage};

/// One run of a sweep, as its picture shows it.
pub struct SweepPanel {
    /// "500 psi".
    pub label: String,
    /// The section of the run's end state.
    pub section: RgbImage,
    /// The acoustic-emission hypocentres on the same section (the spheres by fragment).
    pub hypocentres: RgbImage,
    /// The confinement in the unit of the labels.
    pub confinement: f64,
    pub peak_stress_mpa: f64,
    /// The summary's `damage_localisation`.
    pub localisation: Option<f64>,
    /// The acoustic emission's b-value and its largest event's share of the energy.
    pub b_value: Option<f64>,
    pub largest_event_share: Option<f64>,
}

/// One picture of a row: its label (large) and a line under it (small).
pub struct Cell<'a> {
    pub label: &'a str,
    pub line: &'a str,
    pub image: &'a RgbImage,
}

/// Height of a row's labels under its pictures [px].
const LABEL_H: u32 = 40;
/// Height of the title over a row [px].
const TITLE_H: u32 = 34;

/// Pictures side by side under a title, each labelled: a sweep's sections, Fig. 18's sequence.
/// At least `min_width` wide (centred).
pub fn image_row(title: &str, cells: &[Cell], min_width: u32) -> RgbImage {
    let (cell_w, cell_h) = cells.iter().fold((1, 1), |(w, h), c| {
        (w.max(c.image.width()), h.max(c.image.height()))
    });
    let n = cells.len().max(1) as u32;
    let width = (cell_w * n).max(min_width);
    let mut img = RgbImage::from_pixel(width, TITLE_H + cell_h + LABEL_H, Rgb([255, 255, 255]));
    draw_text(&mut img, 12, 10, title, INK, 2);
    let x0 = (width - cell_w * n) / 2;
    for (k, c) in cells.iter().enumerate() {
        let x = x0 + k as u32 * cell_w;
        image::imageops::overlay(&mut img, c.image, x as i64, TITLE_H as i64);
        let y = TITLE_H + cell_h + 6;
        draw_text(&mut img, x + 8, y, c.label, INK, 2);
        draw_text(&mut img, x + 8, y + 20, c.line, INK, 1);
    }
    img
}

/// The sections in a row over two plots (peak stress, localisation against confinement).
/// `unit` names the confinement's unit on the plots' axes.
pub fn sweep_picture(title: &str, unit: &str, panels: &[SweepPanel]) -> RgbImage {
    let lines: Vec<String> = panels
        .iter()
        .map(|p| {
            let local = p
                .localisation
                .map_or("-".into(), |v| format!("{:.0} %", 100.0 * v));
            format!("peak {:.1} MPa, densest third {local}", p.peak_stress_mpa)
        })
        .collect();
    let cells: Vec<Cell> = panels
        .iter()
        .zip(&lines)
        .map(|(p, line)| Cell {
            label: &p.label,
            line,
            image: &p.section,
        })
        .collect();
    let row = image_row(title, &cells, 1000);
    let events: Vec<String> = panels
        .iter()
        .map(|p| {
            p.b_value.map_or("too few events for b".into(), |b| {
                format!(
                    "b = {b:.2}, largest event {:.1} %",
                    100.0 * p.largest_event_share.unwrap_or(0.0)
                )
            })
        })
        .collect();
    let event_cells: Vec<Cell> = panels
        .iter()
        .zip(&events)
        .map(|(p, line)| Cell {
            label: &p.label,
            line,
            image: &p.hypocentres,
        })
        .collect();
    let ae_row = image_row(
        "acoustic emission: the hypocentres, dark early to bright late, sized by magnitude",
        &event_cells,
        1000,
    );
    let (width, plot_h) = (row.width().max(ae_row.width()), 320);
    let top = row.height() + ae_row.height();
    let mut img = RgbImage::from_pixel(width, top + 2 * plot_h, Rgb([255, 255, 255]));
    image::imageops::overlay(&mut img, &row, 0, 0);
    image::imageops::overlay(&mut img, &ae_row, 0, row.height() as i64);
    let line = |label: &'static str, color, value: fn(&SweepPanel) -> Option<f64>| Series {
        label,
        points: panels
            .iter()
            .filter_map(|p| value(p).map(|v| (p.confinement, v)))
            .collect(),
        color,
    };
    let x_label = format!("confinement [{unit}]");
    let charts = [
        (
            "strength",
            "peak axial stress [MPa]",
            line("peak axial stress", [0.12, 0.35, 0.75], |p| {
                Some(p.peak_stress_mpa)
            }),
        ),
        (
            "densest third of the height",
            "share of broken bonds [%]",
            line(
                "broken bonds there (33 % = spread evenly)",
                [0.80, 0.25, 0.15],
                |p| p.localisation.map(|v| 100.0 * v),
            ),
        ),
        (
            "acoustic emission: b-value",
            "b (Aki, moment magnitudes)",
            line("b-value", [0.15, 0.5, 0.25], |p| p.b_value),
        ),
        (
            "acoustic emission: largest event",
            "share of the energy [%]",
            line("largest event's share", [0.6, 0.3, 0.7], |p| {
                p.largest_event_share.map(|v| 100.0 * v)
            }),
        ),
    ];
    let half = width / 2;
    for (k, (title, y_label, series)) in charts.into_iter().enumerate() {
        let (col, r) = ((k % 2) as u32, (k / 2) as u32);
        let w = if col == 0 { half } else { width - half };
        let chart = plot(w, plot_h, title, &x_label, y_label, &[series], &[]);
        let y = (top + r * plot_h) as i64;
        image::imageops::overlay(&mut img, &chart, (col * half) as i64, y);
    }
    img
}
