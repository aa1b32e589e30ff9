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
    Plot {
        width,
        height,
        title,
        x_label,
        y_label,
        series,
        references,
        x_max: None,
    }
    .draw()
}

/// A line plot's content and size ([`plot`] with every option).
pub struct Plot<'a> {
    pub width: u32,
    pub height: u32,
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Series<'a>],
    /// (label, x, y) points drawn as rings.
    pub references: &'a [(&'a str, f64, f64)],
    /// The x axis reaches at least this far (plots stacked over one x axis share it).
    pub x_max: Option<f64>,
}

/// The plot area's margins: left, right, top, bottom [px].
const MARGINS: (f64, f64, f64, f64) = (70.0, 20.0, 40.0, 50.0);

impl Plot<'_> {
    pub fn draw(&self) -> RgbImage {
        let (width, height) = (self.width, self.height);
        let mut img = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
        let (l, r, t, b) = MARGINS;
        let (pw, ph) = (width as f64 - l - r, height as f64 - t - b);
        let (xmax, ymin, ymax) = self.data_range();
        // Headroom above the data for the legend (top right), so no curve runs under it.
        let legend_px = 14.0 * self.series.len() as f64 + 14.0;
        let headroom = (ph / (ph - legend_px).max(0.5 * ph)).max(1.0);
        let x_axis = Axis::nice(0.0, xmax, TICKS);
        let y_axis = Axis::nice(ymin, ymin + (ymax - ymin) * headroom, TICKS);
        let frame = PlotFrame {
            l,
            t,
            pw,
            ph,
            x: x_axis,
            y: y_axis,
        };
        frame.draw_grid(&mut img);
        for s in self.series {
            let c = to_rgb(s.color);
            for pair in s.points.windows(2) {
                let (a, b2) = (
                    frame.to_px(pair[0].0, pair[0].1),
                    frame.to_px(pair[1].0, pair[1].1),
                );
                line(&mut img, a.0, a.1, b2.0, b2.1, c);
                line(&mut img, a.0, a.1 + 1.0, b2.0, b2.1 + 1.0, c);
            }
        }
        for &(label, x, y) in self.references {
            draw_ring(&mut img, frame.to_px(x, y), label);
        }
        draw_text(&mut img, l as u32, 12, self.title, INK, 2);
        draw_text(
            &mut img,
            (l + pw / 2.0 - 4.0 * self.x_label.len() as f64) as u32,
            height - 18,
            self.x_label,
            INK,
            1,
        );
        draw_text(&mut img, 4, (t - 14.0) as u32, self.y_label, INK, 1);
        let mut ly = t + 8.0;
        for s in self.series {
            let x = l + pw - 8.0 * s.label.len() as f64 - 30.0;
            fill_rect(&mut img, x as u32, ly as u32 + 3, 18, 3, to_rgb(s.color));
            draw_text(&mut img, x as u32 + 24, ly as u32, s.label, INK, 1);
            ly += 14.0;
        }
        img
    }

    /// The data's largest x, and its y range with 0 in it.
    fn data_range(&self) -> (f64, f64, f64) {
        let mut xmax: f64 = self.x_max.unwrap_or(0.0);
        let (mut ymin, mut ymax): (f64, f64) = (0.0, 0.0);
        let points = self.series.iter().flat_map(|s| s.points.iter().copied());
        let refs = self.references.iter().map(|&(_, x, y)| (x, y));
        for (x, y) in points.chain(refs) {
            if x.is_finite() && y.is_finite() {
                xmax = xmax.max(x);
                ymax = ymax.max(y);
                ymin = ymin.min(y);
            }
        }
        (xmax, ymin, ymax)
    }
}

/// The plot area on the picture and its axes.
struct PlotFrame {
    l: f64,
    t: f64,
    pw: f64,
    ph: f64,
    x: Axis,
    y: Axis,
}

impl PlotFrame {
    fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.l + x / self.x.hi * self.pw,
            self.t + (self.y.hi - y) / (self.y.hi - self.y.lo) * self.ph,
        )
    }

    /// The grid at the ticks with their labels, the axes, and the zero line of a y axis that
    /// goes below zero.
    fn draw_grid(&self, img: &mut RgbImage) {
        let (l, t, pw, ph) = (self.l, self.t, self.pw, self.ph);
        let grey = Rgb([225, 225, 225]);
        for xv in self.x.ticks() {
            let (gx, _) = self.to_px(xv, 0.0);
            line(img, gx, t, gx, t + ph, grey);
            let xs = format_tick(xv, self.x.step);
            draw_text(
                img,
                (gx - 4.0 * xs.len() as f64).max(0.0) as u32,
                (t + ph + 6.0) as u32,
                &xs,
                INK,
                1,
            );
        }
        for yv in self.y.ticks() {
            let (_, gy) = self.to_px(0.0, yv);
            line(img, l, gy, l + pw, gy, grey);
            let ys = format_tick(yv, self.y.step);
            draw_text(
                img,
                (l - 6.0 - 8.0 * ys.len() as f64).max(0.0) as u32,
                (gy - 4.0) as u32,
                &ys,
                INK,
                1,
            );
        }
        line(img, l, t, l, t + ph, INK);
        line(img, l, t + ph, l + pw, t + ph, INK);
        if self.y.lo < 0.0 {
            let (_, y0) = self.to_px(0.0, 0.0);
            line(img, l, y0, l + pw, y0, INK);
        }
    }
}

/// A reference point: a ring with its label to the right.
fn draw_ring(img: &mut RgbImage, (px, py): (f64, f64), label: &str) {
    let (width, height) = img.dimensions();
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
        img,
        (px + 10.0) as u32,
        (py - 4.0).max(0.0) as u32,
        label,
        INK,
        1,
    );
}

/// Ticks an axis aims at (four to eight come out).
const TICKS: usize = 5;

/// An axis with round ticks: every multiple of `step` from `lo` to `hi`, `step` 1, 2 or 5 ×
/// 10^k (Heckbert's "nice numbers", Graphics Gems, 1990: what plotting libraries draw), and
/// the range widened to the ticks around the data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub step: f64,
}

impl Axis {
    /// The axis over [`lo`, `hi`] with about `ticks` intervals (an empty or degenerate range
    /// becomes [0, 1]-like around it).
    pub fn nice(lo: f64, hi: f64, ticks: usize) -> Axis {
        let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() && lo != 0.0 {
            (lo.min(0.0), lo.max(0.0))
        } else {
            (0.0, 1.0)
        };
        let step = nice_step((hi - lo) / ticks.max(1) as f64);
        // A hair's tolerance, so a value on a tick does not open another interval.
        let eps = 1e-9 * step;
        Axis {
            lo: ((lo + eps) / step).floor() * step,
            hi: ((hi - eps) / step).ceil() * step,
            step,
        }
    }

    /// The tick values, from `lo` to `hi`.
    pub fn ticks(&self) -> impl Iterator<Item = f64> + '_ {
        let n = ((self.hi - self.lo) / self.step).round() as i64;
        (0..=n).map(move |k| {
            let v = self.lo + k as f64 * self.step;
            // -0.0 and 1e-17 print as 0.
            if v.abs() < 1e-9 * self.step { 0.0 } else { v }
        })
    }
}

/// The round number (1, 2 or 5 × 10^k) closest to `raw` on a log scale: the tick step for
/// intervals of about `raw`.
fn nice_step(raw: f64) -> f64 {
    let raw = raw.max(f64::MIN_POSITIVE);
    let e = 10f64.powf(raw.log10().floor());
    let f = raw / e;
    let m = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        10.0
    };
    m * e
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
    let series = stress_series(specimen, samples);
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

/// The stress curves of [`curves`] a test plots, against its strain in per cent, over the
/// loading (strain above 0).
pub fn stress_series(specimen: &Specimen, samples: &[Sample]) -> Vec<Series<'static>> {
    let kind = specimen.test();
    let profile = kind.profile();
    let loading: Vec<&Sample> = samples
        .iter()
        .filter(|s| profile.strain_of(s) > 0.0)
        .collect();
    let pct = |s: &Sample| 100.0 * profile.strain_of(s);
    curves(kind)
        .into_iter()
        .filter(|c| c.group == CurveGroup::Stress && c.plotted)
        .map(|c| Series {
            label: c.label,
            points: loading.iter().map(|s| (pct(s), (c.value)(s))).collect(),
            color: c.color,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{Axis, format_tick};

    #[test]
    fn axes_tick_at_one_two_or_five_times_a_power_of_ten() {
        let ticks = |a: Axis| a.ticks().collect::<Vec<f64>>();
        // The sweep's confinement and share axes, the direct tension's stress.
        let a = Axis::nice(0.0, 4000.0, 5);
        assert_eq!(ticks(a), vec![0.0, 1000.0, 2000.0, 3000.0, 4000.0]);
        let a = Axis::nice(0.0, 77.0, 5);
        assert_eq!((a.lo, a.hi, a.step), (0.0, 80.0, 20.0));
        let a = Axis::nice(-1.9, 5.4, 5);
        assert_eq!((a.lo, a.hi, a.step), (-2.0, 6.0, 1.0));
        assert_eq!(ticks(a).len(), 9);
        let a = Axis::nice(0.0, 0.127, 5);
        assert_eq!((a.lo, a.step), (0.0, 0.02));
        assert!((a.hi - 0.14).abs() < 1e-12, "{a:?}");
        // Every step is 1, 2 or 5 times a power of ten.
        for hi in [0.003, 0.7, 3.3, 17.0, 23.6, 48.0, 144.6, 999.0] {
            let s = Axis::nice(0.0, hi, 5).step;
            let m = s / 10f64.powf(s.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|k| (m - k).abs() < 1e-9),
                "{hi}: {s}"
            );
            let n = Axis::nice(0.0, hi, 5).ticks().count();
            assert!((4..=9).contains(&n), "{hi}: {n} ticks");
        }
        // A degenerate range still gives an axis.
        assert!(Axis::nice(0.0, 0.0, 5).hi > 0.0);
    }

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
