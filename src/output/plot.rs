//! Line plots (PNG): the stress–strain curve of a test with the paper's reference values.

use super::curves::{CurveGroup, curves};
use super::raster::{INK, draw_text, fill_rect, line, to_rgb};
use crate::input::{Quantity, Specimen};
use crate::lab::Sample;
use image::{Rgb, RgbImage};

/// A series for [`plot`].
pub struct Series<'a> {
    pub label: &'a str,
    pub points: Vec<(f64, f64)>,
    pub color: [f64; 3],
}

/// A line plot with axes, ticks, labels, a legend and reference points (drawn as rings).
pub fn plot(
    width: u32,
    height: u32,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    references: &[(&str, f64, f64)],
) -> RgbImage {
    let mut img = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    let (l, r, t, b) = (70.0, 20.0, 40.0, 50.0);
    let (pw, ph) = (width as f64 - l - r, height as f64 - t - b);
    let mut xmax: f64 = 0.0;
    let mut ymax: f64 = 0.0;
    let mut ymin: f64 = 0.0;
    for s in series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                xmax = xmax.max(x);
                ymax = ymax.max(y);
                ymin = ymin.min(y);
            }
        }
    }
    for &(_, x, y) in references {
        xmax = xmax.max(x);
        ymax = ymax.max(y);
    }
    let xmax = nice_ceiling(xmax.max(1e-12));
    // Headroom above the data for the legend (top right), so no curve runs under it.
    let legend_px = 14.0 * series.len() as f64 + 14.0;
    let headroom = (ph / (ph - legend_px).max(0.5 * ph)).max(1.0);
    let ymax = nice_ceiling((ymin + (ymax - ymin) * headroom).max(1e-12));
    let ymin = if ymin < 0.0 {
        -nice_ceiling(-ymin)
    } else {
        0.0
    };
    let to_px = |x: f64, y: f64| (l + x / xmax * pw, t + (ymax - y) / (ymax - ymin) * ph);
    let grey = Rgb([225, 225, 225]);
    for k in 0..=5 {
        let gx = l + pw * k as f64 / 5.0;
        let gy = t + ph * k as f64 / 5.0;
        line(&mut img, gx, t, gx, t + ph, grey);
        line(&mut img, l, gy, l + pw, gy, grey);
        let xv = xmax * k as f64 / 5.0;
        let yv = ymax - (ymax - ymin) * k as f64 / 5.0;
        let xs = format_tick(xv, xmax / 5.0);
        draw_text(
            &mut img,
            (gx - 4.0 * xs.len() as f64) as u32,
            (t + ph + 6.0) as u32,
            &xs,
            INK,
            1,
        );
        let ys = format_tick(yv, (ymax - ymin) / 5.0);
        draw_text(
            &mut img,
            (l - 6.0 - 8.0 * ys.len() as f64).max(0.0) as u32,
            (gy - 4.0) as u32,
            &ys,
            INK,
            1,
        );
    }
    line(&mut img, l, t, l, t + ph, INK);
    line(&mut img, l, t + ph, l + pw, t + ph, INK);
    if ymin < 0.0 {
        let (_, y0) = to_px(0.0, 0.0);
        line(&mut img, l, y0, l + pw, y0, INK);
    }
    for s in series {
        let c = to_rgb(s.color);
        for pair in s.points.windows(2) {
            let (a, b2) = (to_px(pair[0].0, pair[0].1), to_px(pair[1].0, pair[1].1));
            line(&mut img, a.0, a.1, b2.0, b2.1, c);
            line(&mut img, a.0, a.1 + 1.0, b2.0, b2.1 + 1.0, c);
        }
    }
    for &(label, x, y) in references {
        let (px, py) = to_px(x, y);
        for k in 0..64 {
            let a = k as f64 / 64.0 * std::f64::consts::TAU;
            for rr in [5.0, 6.0] {
                let (qx, qy) = (px + rr * a.cos(), py + rr * a.sin());
                if qx >= 0.0 && qy >= 0.0 && (qx as u32) < width && (qy as u32) < height {
                    img.put_pixel(qx as u32, qy as u32, INK);
                }
            }
        }
        draw_text(
            &mut img,
            (px + 10.0) as u32,
            (py - 4.0).max(0.0) as u32,
            label,
            INK,
            1,
        );
    }
    draw_text(&mut img, l as u32, 12, title, INK, 2);
    draw_text(
        &mut img,
        (l + pw / 2.0 - 4.0 * x_label.len() as f64) as u32,
        height - 18,
        x_label,
        INK,
        1,
    );
    draw_text(&mut img, 4, (t - 14.0) as u32, y_label, INK, 1);
    let mut ly = t + 8.0;
    for s in series {
        let x = l + pw - 8.0 * s.label.len() as f64 - 30.0;
        fill_rect(&mut img, x as u32, ly as u32 + 3, 18, 3, to_rgb(s.color));
        draw_text(&mut img, x as u32 + 24, ly as u32, s.label, INK, 1);
        ly += 14.0;
    }
    img
}

fn nice_ceiling(v: f64) -> f64 {
    let e = 10f64.powf(v.log10().floor());
    for m in [1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0] {
        if m * e >= v * 0.999 {
            return m * e;
        }
    }
    10.0 * e
}

/// A tick label with as many decimals as the tick step needs (0.02 steps: "0.04", not
/// "0.0400"), trailing zeros dropped.
fn format_tick(v: f64, step: f64) -> String {
    if v.abs() < 1e-9 * step.abs().max(f64::MIN_POSITIVE) {
        return "0".into();
    }
    if step.abs() < 1e-4 {
        return format!("{v:.1e}");
    }
    let decimals = if step >= 1.0 {
        // 2.5 or 1.5 steps need one decimal; whole steps none.
        usize::from((step - step.round()).abs() > 1e-9)
    } else {
        (-step.log10()).ceil() as usize + 1
    };
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The stress–strain curve of a session as a plot, with the paper's reference values.
pub fn session_curve(session: &crate::session::Session, width: u32, height: u32) -> RgbImage {
    curve_plot(&session.specimen, session.samples(), width, height)
}

/// The stress–strain curve of `samples` of a test on `specimen` as a plot (the stress curves
/// of [`curves`] that the test plots), with the paper's reference values at the strain of the
/// peak.
pub fn curve_plot(specimen: &Specimen, samples: &[Sample], width: u32, height: u32) -> RgbImage {
    let kind = specimen.test();
    let profile = kind.profile();
    let loading: Vec<&Sample> = samples
        .iter()
        .filter(|s| profile.strain_of(s) > 0.0)
        .collect();
    let pct = |s: &Sample| 100.0 * profile.strain_of(s);
    let series: Vec<Series> = curves(kind)
        .into_iter()
        .filter(|c| c.group == CurveGroup::Stress && c.plotted)
        .map(|c| Series {
            label: c.label,
            points: loading.iter().map(|s| (pct(s), (c.value)(s))).collect(),
            color: c.color,
        })
        .collect();
    let mut refs = Vec::new();
    let peak_strain = 100.0
        * samples
            .iter()
            .max_by(|a, b| profile.stress_mpa(a).total_cmp(&profile.stress_mpa(b)))
            .map_or(0.0, |s| profile.strain_of(s));
    if let Some(r) = specimen.reference(Quantity::PeakStressMpa) {
        if let Some(e) = r.experiment {
            refs.push(("experiment", peak_strain, e));
        }
        if let Some(d) = r.paper_dem {
            refs.push(("paper DEM", peak_strain, d));
        }
    }
    let title = format!("{} ({})", specimen.name(), kind.label());
    plot(
        width,
        height,
        &title,
        profile.x_label,
        profile.y_label,
        &series,
        &refs,
    )
}

#[cfg(test)]
mod tests {
    use super::format_tick;

    #[test]
    fn tick_labels_carry_the_decimals_their_step_needs() {
        assert_eq!(format_tick(-0.08, 0.02), "-0.08");
        assert_eq!(format_tick(0.032, 0.016), "0.032");
        assert_eq!(format_tick(0.0, 0.02), "0");
        assert_eq!(format_tick(12.0, 3.0), "12");
        assert_eq!(format_tick(7.5, 2.5), "7.5");
        assert_eq!(format_tick(150.0, 30.0), "150");
        assert_eq!(format_tick(0.3, 0.1), "0.3");
        assert_eq!(format_tick(3e-5, 1e-5), "3.0e-5");
        // A value off zero by rounding in the tick arithmetic is drawn as zero.
        assert_eq!(format_tick(1e-17, 0.02), "0");
    }
}
