//! The 3D view: demlab's software renderer drawn into an egui texture, with orbit, zoom, pan
//! and a section plane. Rendering happens only when the frame or the camera changed.

use demlab::output::frame::Frame;
use demlab::output::render::{ColorField, EventColors, RenderOptions, Section, View, render};
use demlab::session::live::Snapshot;
use eframe::egui;
use glam::DVec3;
use std::sync::Arc;

/// What the user set up for the 3D view.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewSettings {
    /// Degrees about the specimen axis from the front.
    pub yaw_deg: f64,
    /// Degrees above the horizontal plane.
    pub pitch_deg: f64,
    pub zoom: f64,
    /// Picture centre shift in fractions of the specimen size.
    pub pan: [f64; 2],
    pub field: ColorField,
    pub show_broken: bool,
    /// Mark the acoustic-emission hypocentres, coloured by source type (tensile red, shear
    /// blue, as the broken bonds are; implosive green, mixed amber).
    pub show_events: bool,
    pub show_platens: bool,
    /// Cut the specimen by a plane through its axis, facing the camera (Fig. 18).
    pub section: bool,
    /// Where the cut is, as a fraction of the specimen radius from the axis (−1 to 1).
    pub section_offset: f64,
    pub perspective: bool,
    /// Draw the caption and the legend bar (thumbnails leave them out).
    pub annotate: bool,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            yaw_deg: 20.0,
            pitch_deg: 15.0,
            zoom: 1.0,
            pan: [0.0, 0.0],
            field: ColorField::Damage,
            show_broken: true,
            show_events: true,
            show_platens: true,
            section: false,
            section_offset: 0.0,
            perspective: false,
            annotate: true,
        }
    }
}

impl ViewSettings {
    /// The same view looking at a disc face-on (BTS) or a cylinder from the side.
    pub fn facing(disc: bool) -> ViewSettings {
        ViewSettings {
            pitch_deg: if disc { 89.0 } else { 15.0 },
            yaw_deg: if disc { 0.0 } else { 20.0 },
            ..ViewSettings::default()
        }
    }

    /// The renderer's options for a picture of `size` pixels.
    pub fn render_options(&self, frame: &Frame, size: [u32; 2]) -> RenderOptions {
        let view = View::Orbit {
            yaw_deg: self.yaw_deg,
            pitch_deg: self.pitch_deg,
        };
        let section = self.section.then(|| {
            // A vertical plane through the axis whose normal points at the camera.
            let yaw = self.yaw_deg.to_radians();
            let toward_camera = -DVec3::new(yaw.sin(), yaw.cos(), 0.0);
            let center = frame.center();
            let [lo, hi] = frame.initial_bounds;
            let radius = 0.5 * (hi[0] - lo[0]) as f64;
            Section {
                point: center + toward_camera * (self.section_offset * radius),
                normal: toward_camera,
            }
        });
        RenderOptions {
            width: size[0],
            height: size[1],
            view,
            perspective: self.perspective.then_some(3.0),
            zoom: self.zoom,
            pan: self.pan,
            section,
            field: self.field,
            show_broken: self.show_broken,
            legend: self.annotate,
            show_platens: self.show_platens,
            // Where it broke, beside a front view of a broken cylinder.
            profile_strip: self.annotate,
            events: self.show_events.then_some(EventColors::BySource),
            caption: if self.annotate {
                frame.caption.clone()
            } else {
                Vec::new()
            },
        }
    }
}

/// The 3D view's texture and what it was drawn from.
#[derive(Default)]
pub struct View3d {
    texture: Option<egui::TextureHandle>,
    /// The snapshot, settings and size of the picture on the texture (the snapshot is kept
    /// alive so that its address identifies it).
    drawn: Option<(Arc<Snapshot>, ViewSettings, [u32; 2])>,
    /// Milliseconds the last render took.
    pub last_render_ms: f64,
    pub renders: u64,
}

impl View3d {
    /// Draw the snapshot's frame filling the available space; drag orbits, right-drag (or
    /// shift-drag) pans, the wheel zooms, a double click resets zoom and pan.
    pub fn show(
        &mut self,
        ui: &mut egui::Ui,
        snapshot: &Arc<Snapshot>,
        settings: &mut ViewSettings,
    ) -> egui::Response {
        let frame = &snapshot.frame;
        let avail = ui.available_size().max(egui::vec2(64.0, 64.0));
        let (rect, response) = ui.allocate_exact_size(avail, egui::Sense::click_and_drag());
        let shift = ui.input(|i| i.modifiers.shift);
        if response.dragged_by(egui::PointerButton::Secondary)
            || (response.dragged_by(egui::PointerButton::Primary) && shift)
        {
            let d = response.drag_delta();
            let s = 1.0 / (settings.zoom * rect.height().max(1.0) as f64);
            settings.pan[0] -= d.x as f64 * s;
            settings.pan[1] += d.y as f64 * s;
        } else if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            settings.yaw_deg = (settings.yaw_deg - 0.4 * d.x as f64).rem_euclid(360.0);
            settings.pitch_deg = (settings.pitch_deg + 0.4 * d.y as f64).clamp(-89.0, 89.0);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                settings.zoom = (settings.zoom * (1.0 + 0.002 * scroll as f64)).clamp(0.2, 20.0);
            }
        }
        if response.double_clicked() {
            settings.zoom = 1.0;
            settings.pan = [0.0, 0.0];
        }
        let ppp = ui.ctx().pixels_per_point();
        let size = [
            ((rect.width() * ppp) as u32).clamp(64, 4096),
            ((rect.height() * ppp) as u32).clamp(64, 4096),
        ];
        let stale = match &self.drawn {
            Some((f, s, sz)) => !Arc::ptr_eq(f, snapshot) || s != settings || *sz != size,
            None => true,
        };
        if stale {
            let t0 = std::time::Instant::now();
            let img = render(frame, &settings.render_options(frame, size));
            let color = egui::ColorImage::from_rgb([size[0] as usize, size[1] as usize], &img);
            match &mut self.texture {
                Some(t) => t.set(color, egui::TextureOptions::LINEAR),
                None => {
                    self.texture = Some(ui.ctx().load_texture(
                        "specimen-view",
                        color,
                        egui::TextureOptions::LINEAR,
                    ))
                }
            }
            self.drawn = Some((snapshot.clone(), settings.clone(), size));
            self.last_render_ms = t0.elapsed().as_secs_f64() * 1e3;
            self.renders += 1;
        }
        if let Some(t) = &self.texture {
            egui::Image::from_texture(t).paint_at(ui, rect);
        }
        response
    }
}
