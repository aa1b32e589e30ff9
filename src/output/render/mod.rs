//! A small software renderer for crack patterns (PNG, no GPU).
//!
//! Spheres are drawn as shaded discs with a depth buffer (orthographic or perspective
//! camera, preset or orbiting), optionally cut open by a section plane (as Fig. 18), coloured
//! by a field with a legend bar (damage, x-displacement as Fig. 21, broken-bond mode as
//! Fig. 17, axial stress), with broken bonds marked on top and a caption. It draws a
//! [`Frame`], so the command line, the recorder and the desktop lab share it. Deterministic
//! and single-threaded: a 42,000-sphere frame at 1024² takes a few tens of milliseconds.

mod marks;

use super::frame::{FailureMode, Frame, v3};
use super::raster::{INK, draw_text, to_rgb};
use glam::DVec3;
use image::{Rgb, RgbImage};

/// What the colour of a sphere shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorField {
    /// Mean bond damage of the sphere, 0 to 1 (broken bonds count 1).
    #[default]
    Damage,
    /// Displacement along x from the start [m], diverging map symmetric about 0 (Fig. 21).
    DisplacementX,
    /// Displacement along y [m], diverging.
    DisplacementY,
    /// Displacement along z (the loading axis of cylinders) [m], diverging.
    DisplacementZ,
    /// Displacement magnitude [m].
    Displacement,
    /// Failure mode of the sphere's broken bonds: intact grey, tension red, shear blue,
    /// both purple (Fig. 17).
    BrokenMode,
    /// Compressive axial stress of the sphere from its bond forces [MPa], diverging.
    AxialStress,
    /// The fragment the intact bonds hold the sphere in: the largest grey, the others in turn
    /// through ten colours.
    Fragment,
}

impl ColorField {
    /// Every field, in the order a menu lists them.
    pub const ALL: [ColorField; 8] = [
        ColorField::Damage,
        ColorField::DisplacementX,
        ColorField::DisplacementY,
        ColorField::DisplacementZ,
        ColorField::Displacement,
        ColorField::BrokenMode,
        ColorField::AxialStress,
        ColorField::Fragment,
    ];

    pub fn parse(s: &str) -> Result<ColorField, String> {
        match s {
            "damage" => Ok(ColorField::Damage),
            "dispx" | "displacement-x" => Ok(ColorField::DisplacementX),
            "dispy" | "displacement-y" => Ok(ColorField::DisplacementY),
            "dispz" | "displacement-z" => Ok(ColorField::DisplacementZ),
            "disp" | "displacement" => Ok(ColorField::Displacement),
            "mode" | "broken-mode" => Ok(ColorField::BrokenMode),
            "stress" | "axial-stress" => Ok(ColorField::AxialStress),
            "fragment" => Ok(ColorField::Fragment),
            _ => Err(format!(
                "{s}: must be damage, displacement-x, displacement-y, displacement-z, \
                 displacement, broken-mode, axial-stress or fragment"
            )),
        }
    }

    /// The name `parse` reads, for file names and menus.
    pub fn key(self) -> &'static str {
        match self {
            ColorField::Damage => "damage",
            ColorField::DisplacementX => "displacement-x",
            ColorField::DisplacementY => "displacement-y",
            ColorField::DisplacementZ => "displacement-z",
            ColorField::Displacement => "displacement",
            ColorField::BrokenMode => "broken-mode",
            ColorField::AxialStress => "axial-stress",
            ColorField::Fragment => "fragment",
        }
    }

    /// The legend's title.
    pub fn title(self) -> &'static str {
        match self {
            ColorField::Damage => "bond damage",
            ColorField::DisplacementX => "x-displacement [mm]",
            ColorField::DisplacementY => "y-displacement [mm]",
            ColorField::DisplacementZ => "z-displacement [mm]",
            ColorField::Displacement => "displacement [mm]",
            ColorField::BrokenMode => "broken bonds: tension / shear",
            ColorField::AxialStress => "axial stress, compression + [MPa]",
            ColorField::Fragment => "fragments (the largest grey)",
        }
    }
}

/// Which way the camera looks at the specimen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum View {
    /// Looking along +y at the x–z plane (cylinders: side view).
    Front,
    /// Looking along −z at the x–y plane (discs: face view).
    Top,
    /// From the front, 30° above, rotated 30° about the axis.
    Oblique,
    /// Orbiting: `yaw_deg` about the z axis from the front, `pitch_deg` above the x–y plane
    /// (clamped to ±89°); the picture fits the specimen's bounding sphere, so the scale stays
    /// put while the camera turns.
    Orbit { yaw_deg: f64, pitch_deg: f64 },
}

impl View {
    pub fn parse(s: &str) -> Result<View, String> {
        match s {
            "front" => Ok(View::Front),
            "top" => Ok(View::Top),
            "oblique" => Ok(View::Oblique),
            _ => Err(format!("{s}: must be front, top or oblique")),
        }
    }

    /// Camera axes: right, up and forward (into the picture).
    fn axes(self) -> (DVec3, DVec3, DVec3) {
        let orbit = |yaw: f64, pitch: f64| {
            let (yaw, pitch) = (yaw.to_radians(), pitch.clamp(-89.0, 89.0).to_radians());
            let fwd = DVec3::new(
                yaw.sin() * pitch.cos(),
                yaw.cos() * pitch.cos(),
                -pitch.sin(),
            );
            let right = fwd.cross(DVec3::Z).normalize();
            (right, right.cross(fwd), fwd)
        };
        match self {
            View::Front => (DVec3::X, DVec3::Z, DVec3::Y),
            View::Top => (DVec3::X, DVec3::Y, -DVec3::Z),
            View::Oblique => orbit(30.0, 30.0),
            View::Orbit { yaw_deg, pitch_deg } => orbit(yaw_deg, pitch_deg),
        }
    }
}

/// A half-space to cut away: particles with `(x − point)·normal > 0` are hidden.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    pub point: DVec3,
    pub normal: DVec3,
}

#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    pub view: View,
    /// `None`: orthographic; `Some(f)`: perspective with the eye f specimen-sizes away.
    pub perspective: Option<f64>,
    /// 1 fits the specimen; 2 shows it twice as large.
    pub zoom: f64,
    /// Shift of the picture centre in fractions of the specimen size (right, up).
    pub pan: [f64; 2],
    pub section: Option<Section>,
    pub field: ColorField,
    /// Mark broken bonds at their contact points.
    pub show_broken: bool,
    /// Draw the legend bar.
    pub legend: bool,
    /// Outline the platens (squares in their planes, drawn over the spheres).
    pub show_platens: bool,
    /// Lines of text at the top.
    pub caption: Vec<String>,
    /// Beside a front view of a cylinder: the share of the broken bonds in each tenth of its
    /// height as bars level with the tenths, and the densest third's share (issue 27's measure,
    /// `Frame::damage_profile`). Nothing for a disc, a tilted view or under ten broken bonds.
    pub profile_strip: bool,
    /// Mark the acoustic-emission hypocentres (all of them, seen through the specimen as an AE
    /// location plot projects them), sized by magnitude, coloured so.
    pub events: Option<EventColors>,
}

/// How the hypocentres are coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventColors {
    /// By when the event began, dark (early) to bright (late).
    ByTime,
    /// By source type: tensile red, shear blue, implosive green, mixed amber.
    BySource,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 1024,
            height: 1024,
            view: View::Front,
            perspective: None,
            zoom: 1.0,
            pan: [0.0, 0.0],
            section: None,
            field: ColorField::Damage,
            show_broken: false,
            legend: true,
            show_platens: true,
            caption: Vec::new(),
            profile_strip: false,
            events: None,
        }
    }
}

const BACKGROUND: Rgb<u8> = Rgb([250, 250, 247]);
const PLATEN: Rgb<u8> = Rgb([90, 90, 90]);
const TENSION: [f64; 3] = [0.85, 0.15, 0.1];
const SHEAR: [f64; 3] = [0.1, 0.35, 0.9];
const INTACT: [f64; 3] = [0.78, 0.78, 0.76];
/// The bars of the profile strip.
const STRIP: [f64; 3] = [0.72, 0.52, 0.2];

/// The marker colour of a failure mode (tension red, shear blue), as RGB bytes.
pub fn mode_color(mode: FailureMode) -> [u8; 3] {
    to_rgb(match mode {
        FailureMode::Tension => TENSION,
        FailureMode::Shear => SHEAR,
    })
    .0
}

/// A perceptually ordered map from 0 to 1 (dark blue → teal → yellow, viridis-like).
pub fn sequential(t: f64) -> [f64; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [0.27, 0.00, 0.33],
        [0.23, 0.32, 0.55],
        [0.13, 0.57, 0.55],
        [0.37, 0.79, 0.38],
        [0.99, 0.91, 0.14],
    ];
    lerp_stops(&STOPS, t)
}

/// A diverging map from −1 (blue) through 0 (white) to +1 (red).
pub fn diverging(t: f64) -> [f64; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [0.02, 0.19, 0.58],
        [0.45, 0.68, 0.88],
        [0.97, 0.97, 0.97],
        [0.94, 0.54, 0.40],
        [0.70, 0.02, 0.15],
    ];
    lerp_stops(&STOPS, 0.5 * (t + 1.0))
}

fn lerp_stops(stops: &[[f64; 3]], t: f64) -> [f64; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (stops.len() - 1) as f64;
    let k = (x as usize).min(stops.len() - 2);
    let w = x - k as f64;
    let (a, b) = (stops[k], stops[k + 1]);
    [
        a[0] + w * (b[0] - a[0]),
        a[1] + w * (b[1] - a[1]),
        a[2] + w * (b[2] - a[2]),
    ]
}

struct Camera {
    right: DVec3,
    up: DVec3,
    forward: DVec3,
    center: DVec3,
    scale: f64,
    eye_distance: Option<f64>,
    cx: f64,
    cy: f64,
}

impl Camera {
    /// Screen position, depth (larger is farther) and the projected size of unit length.
    fn project(&self, p: DVec3) -> (f64, f64, f64, f64) {
        let q = p - self.center;
        let depth = q.dot(self.forward);
        let k = match self.eye_distance {
            Some(e) => e / (e + depth).max(1e-3 * e),
            None => 1.0,
        };
        let s = self.scale * k;
        (
            self.cx + q.dot(self.right) * s,
            self.cy - q.dot(self.up) * s,
            depth,
            s,
        )
    }
}

/// Per-sphere colours of a field, and the range the legend shows.
pub fn field_colors(frame: &Frame, field: ColorField) -> (Vec<[f64; 3]>, f64, f64) {
    let diverging_of = |v: Vec<f64>, unit: f64| {
        let m = v.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-12);
        (
            v.iter().map(|x| diverging(x / m)).collect(),
            -m * unit,
            m * unit,
        )
    };
    let component = |k: usize| frame.displacement.iter().map(|u| u[k] as f64).collect();
    match field {
        ColorField::Damage => (
            frame.damage.iter().map(|v| sequential(*v as f64)).collect(),
            0.0,
            1.0,
        ),
        ColorField::DisplacementX => diverging_of(component(0), 1e3),
        ColorField::DisplacementY => diverging_of(component(1), 1e3),
        ColorField::DisplacementZ => diverging_of(component(2), 1e3),
        ColorField::Displacement => {
            let u: Vec<f64> = frame
                .displacement
                .iter()
                .map(|u| (u[0] as f64).hypot(u[1] as f64).hypot(u[2] as f64))
                .collect();
            let m = u.iter().fold(0.0f64, |a, v| a.max(*v)).max(1e-12);
            (u.iter().map(|v| sequential(v / m)).collect(), 0.0, m * 1e3)
        }
        ColorField::AxialStress => diverging_of(
            frame.axial_stress_mpa.iter().map(|v| *v as f64).collect(),
            1.0,
        ),
        ColorField::BrokenMode => {
            let c = frame
                .broken_per_sphere()
                .into_iter()
                .map(|[t, s]| match (t > 0, s > 0) {
                    (true, true) => [0.55, 0.2, 0.65],
                    (true, false) => TENSION,
                    (false, true) => SHEAR,
                    (false, false) => INTACT,
                })
                .collect();
            (c, 0.0, 1.0)
        }
        ColorField::Fragment => (
            (0..frame.len())
                .map(|i| fragment_color(frame.fragment.get(i).copied().unwrap_or(0)))
                .collect(),
            0.0,
            1.0,
        ),
    }
}

/// The colour of fragment `k` (0 the largest): grey, then ten distinct colours in turn.
pub fn fragment_color(k: u32) -> [f64; 3] {
    const CYCLE: [[f64; 3]; 10] = [
        [0.90, 0.35, 0.10],
        [0.15, 0.45, 0.85],
        [0.20, 0.65, 0.30],
        [0.75, 0.20, 0.55],
        [0.95, 0.75, 0.15],
        [0.10, 0.70, 0.75],
        [0.55, 0.35, 0.15],
        [0.55, 0.55, 0.95],
        [0.85, 0.45, 0.60],
        [0.45, 0.60, 0.10],
    ];
    if k == 0 {
        INTACT
    } else {
        CYCLE[(k as usize - 1) % CYCLE.len()]
    }
}

/// Render a frame: the spheres (cut by the section, if any), the broken bonds' markers, the
/// hypocentres, the platens, the profile strip, the caption and the legend.
pub fn render(frame: &Frame, opts: &RenderOptions) -> RgbImage {
    let (w, h) = (opts.width.max(64), opts.height.max(64));
    let mut img = RgbImage::from_pixel(w, h, BACKGROUND);
    if frame.is_empty() {
        return img;
    }
    let fit = Fit::of(frame, opts, w, h);
    let (colors, lo_v, hi_v) = field_colors(frame, opts.field);
    let mut depth = vec![f64::INFINITY; (w * h) as usize];
    let visible = |x: DVec3| match opts.section {
        Some(s) => (x - s.point).dot(s.normal) <= 0.0,
        None => true,
    };
    draw_spheres(&mut img, &mut depth, frame, &colors, &fit.cam, &visible);
    if opts.show_broken {
        draw_broken(&mut img, &depth, frame, &fit.cam, &visible);
    }
    if let Some(colors) = opts.events {
        marks::draw_events(&mut img, &frame.events, &fit.cam, colors);
    }
    if opts.show_platens {
        draw_platens(&mut img, &depth, frame, &fit);
    }
    let (_, up, _) = opts.view.axes();
    if opts.profile_strip && opts.perspective.is_none() && up.z.abs() > 0.999 {
        marks::draw_profile_strip(&mut img, frame, &fit.cam, (fit.lo, fit.hi));
    }
    // Large type when the longest line fits, small otherwise.
    let longest = opts
        .caption
        .iter()
        .map(|l| l.chars().count())
        .max()
        .unwrap_or(0) as u32;
    let scale = if 16 * longest + 24 <= w { 2 } else { 1 };
    for (k, line) in opts.caption.iter().enumerate() {
        draw_text(&mut img, 12, 10 + 8 * scale * k as u32, line, INK, scale);
    }
    if opts.legend {
        marks::draw_legend(&mut img, opts.field, lo_v, hi_v);
    }
    img
}

/// The camera that fits the specimen as made into the picture, and that box.
struct Fit {
    cam: Camera,
    lo: DVec3,
    hi: DVec3,
}

impl Fit {
    fn of(frame: &Frame, opts: &RenderOptions, w: u32, h: u32) -> Fit {
        let (right, up, forward) = opts.view.axes();
        // Fit the initial configuration (so a sequence of frames keeps its scale).
        let (lo, hi) = (v3(frame.initial_bounds[0]), v3(frame.initial_bounds[1]));
        let center = 0.5 * (lo + hi);
        let extent = hi - lo;
        let size = extent.length();
        let (sw, sh) = if matches!(opts.view, View::Orbit { .. }) {
            (size, size)
        } else {
            let (mut sw, mut sh): (f64, f64) = (0.0, 0.0);
            for k in 0..8 {
                let c = DVec3::new(
                    if k & 1 == 0 { -0.5 } else { 0.5 },
                    if k & 2 == 0 { -0.5 } else { 0.5 },
                    if k & 4 == 0 { -0.5 } else { 0.5 },
                ) * extent;
                sw = sw.max(2.0 * c.dot(right).abs());
                sh = sh.max(2.0 * c.dot(up).abs());
            }
            (sw, sh)
        };
        let top_margin = 16.0 * opts.caption.len() as f64 + 24.0;
        let bottom_margin = if opts.legend { 70.0 } else { 12.0 };
        let avail_w = w as f64 * 0.92;
        let avail_h = (h as f64 - top_margin - bottom_margin).max(16.0);
        let zoom = if opts.zoom.is_finite() && opts.zoom > 0.0 {
            opts.zoom
        } else {
            1.0
        };
        let cam = Camera {
            right,
            up,
            forward,
            center: center - size * (opts.pan[0] * right + opts.pan[1] * up),
            scale: zoom * (avail_w / sw.max(1e-12)).min(avail_h / sh.max(1e-12)),
            eye_distance: opts.perspective.map(|f| f * size),
            cx: w as f64 * 0.5,
            cy: top_margin + avail_h * 0.5,
        };
        Fit { cam, lo, hi }
    }
}

/// The pixels of a disc of radius `rad` about (`sx`, `sy`) inside the picture: its box.
fn pixel_box(sx: f64, sy: f64, rad: f64, w: u32, h: u32) -> Option<(u32, u32, u32, u32)> {
    if sx + rad < 0.0 || sy + rad < 0.0 || sx - rad > w as f64 || sy - rad > h as f64 {
        return None;
    }
    Some((
        (sx - rad).floor().max(0.0) as u32,
        (sx + rad).ceil().min(w as f64 - 1.0) as u32,
        (sy - rad).floor().max(0.0) as u32,
        (sy + rad).ceil().min(h as f64 - 1.0) as u32,
    ))
}

/// The visible spheres as shaded discs, nearest first through the depth buffer.
fn draw_spheres(
    img: &mut RgbImage,
    depth: &mut [f64],
    frame: &Frame,
    colors: &[[f64; 3]],
    cam: &Camera,
    visible: &impl Fn(DVec3) -> bool,
) {
    let (w, h) = img.dimensions();
    for ((&x, &radius), &c) in frame.positions.iter().zip(&frame.radii).zip(colors) {
        let (x, radius) = (v3(x), radius as f64);
        if !visible(x) {
            continue;
        }
        let (sx, sy, d, s) = cam.project(x);
        let rad = radius * s;
        let Some((x0, x1, y0, y1)) = pixel_box(sx, sy, rad, w, h) else {
            continue;
        };
        for py in y0..=y1 {
            for px in x0..=x1 {
                let dx = (px as f64 + 0.5 - sx) / rad;
                let dy = (py as f64 + 0.5 - sy) / rad;
                let q = dx * dx + dy * dy;
                if q > 1.0 {
                    continue;
                }
                let nz = (1.0 - q).sqrt();
                let z = d - radius * nz;
                let k = (py * w + px) as usize;
                if z < depth[k] {
                    depth[k] = z;
                    // Light from the upper left, in front.
                    let lambert =
                        (0.45 * nz + 0.35 * (-dx * 0.5 - dy * 0.5 + 0.7).max(0.0)).min(1.0);
                    let shade = 0.35 + 0.65 * lambert;
                    img.put_pixel(px, py, to_rgb([c[0] * shade, c[1] * shade, c[2] * shade]));
                }
            }
        }
    }
}

/// The broken bonds' markers at their contact points (tension red, shear blue), showing
/// through at most a sphere radius of what is in front.
fn draw_broken(
    img: &mut RgbImage,
    depth: &[f64],
    frame: &Frame,
    cam: &Camera,
    visible: &impl Fn(DVec3) -> bool,
) {
    let (w, h) = img.dimensions();
    for b in &frame.broken {
        let c = v3(b.point);
        if !visible(c) {
            continue;
        }
        let [i, j] = b.pair;
        let ri = frame.radii[i as usize] as f64;
        let rj = frame.radii[j as usize] as f64;
        let (sx, sy, d, s) = cam.project(c);
        let color = match b.mode {
            FailureMode::Tension => TENSION,
            FailureMode::Shear => SHEAR,
        };
        let rad = (0.35 * ri.min(rj) * s).max(1.5);
        let Some((x0, x1, y0, y1)) = pixel_box(sx, sy, rad, w, h) else {
            continue;
        };
        for py in y0..=y1 {
            for px in x0..=x1 {
                let dx = px as f64 + 0.5 - sx;
                let dy = py as f64 + 0.5 - sy;
                let k = (py * w + px) as usize;
                if dx * dx + dy * dy <= rad * rad && d - 1.5 * ri <= depth[k] {
                    img.put_pixel(px, py, to_rgb(color));
                }
            }
        }
    }
}

/// The platens' outlines: squares in their planes, sampled in 3D and depth-tested so the
/// specimen hides the far edges.
fn draw_platens(img: &mut RgbImage, depth: &[f64], frame: &Frame, fit: &Fit) {
    let (w, h) = img.dimensions();
    let extent = fit.hi - fit.lo;
    let center = 0.5 * (fit.lo + fit.hi);
    let half = 0.6 * (extent.x.max(extent.y));
    let cam = &fit.cam;
    for pl in &frame.platens {
        let corners = pl.square(center, half);
        for k in 0..4 {
            let (p0, p1) = (corners[k], corners[(k + 1) % 4]);
            let (x0, y0, _, _) = cam.project(p0);
            let (x1, y1, _, _) = cam.project(p1);
            let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).clamp(1, 8192);
            for i in 0..=n {
                let (sx, sy, d, _) = cam.project(p0.lerp(p1, i as f64 / n as f64));
                for dy in [0.0, 1.0] {
                    let (px, py) = (sx.floor(), (sy + dy - 0.5).floor());
                    if px < 0.0 || py < 0.0 || px >= w as f64 || py >= h as f64 {
                        continue;
                    }
                    let idx = (py as u32 * w + px as u32) as usize;
                    if d <= depth[idx] {
                        img.put_pixel(px as u32, py as u32, PLATEN);
                    }
                }
            }
        }
    }
}

/// The default view of a specimen (its profile's): discs face-on, cylinders from the side.
pub fn default_view(kind: crate::input::TestKind) -> View {
    if kind.profile().face_on {
        View::Top
    } else {
        View::Front
    }
}

/// The section through the axis that Fig. 18 shows: the half nearer the camera removed.
pub fn axial_section(view: View) -> Section {
    match view {
        View::Top => Section {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        },
        // A plane through the axis facing the camera.
        _ => {
            let (_, _, fwd) = view.axes();
            let n = DVec3::new(fwd.x, fwd.y, 0.0);
            Section {
                point: DVec3::ZERO,
                normal: -n.try_normalize().unwrap_or(DVec3::Y),
            }
        }
    }
}
