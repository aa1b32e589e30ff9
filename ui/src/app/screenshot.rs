//! Screenshots and exports: the window saved as PNG once its runs settle (`--screenshot`),
//! the view and the plot exported on request.

use super::*;

impl LabApp {
    /// Whether the `--screenshot` moment has come.
    pub(super) fn ready_for_screenshot(&self) -> bool {
        let k = self.launch.run_steps.unwrap_or(u64::MAX);
        let done = |state: &RunState, step: u64| {
            matches!(state, RunState::Finished | RunState::Failed(_)) || step >= k
        };
        match self.tab {
            Tab::Test => match (&self.run, &self.snapshot) {
                (Some(r), Some(s)) => {
                    let st = r.state();
                    (st != RunState::Running && done(&st, s.step()))
                        || matches!(st, RunState::Failed(_))
                }
                (Some(r), None) => matches!(r.state(), RunState::Failed(_)),
                _ => true,
            },
            Tab::Sweep => {
                !self.sweep.is_empty()
                    && self
                        .sweep
                        .iter()
                        .all(|s| done(&s.run.state(), s.snapshot.as_ref().map_or(0, |x| x.step())))
            }
        }
    }

    pub(super) fn handle_screenshot(&mut self, ctx: &egui::Context) {
        let Some(path) = self.launch.screenshot.clone() else {
            return;
        };
        match self.shot {
            Shot::Settling(u32::MAX) if self.ready_for_screenshot() => {
                // The sweep runs stop on their own; hold the finished ones still.
                for s in &self.sweep {
                    s.run.send(Command::Pause);
                }
                self.shot = Shot::Settling(5);
            }
            Shot::Settling(n) if n != u32::MAX => {
                self.shot = if n == 0 {
                    ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(
                        egui::UserData::default(),
                    ));
                    Shot::Requested
                } else {
                    Shot::Settling(n - 1)
                };
            }
            Shot::Requested => {
                let image = ctx.input(|i| {
                    i.raw.events.iter().find_map(|e| match e {
                        egui::Event::Screenshot { image, .. } => Some(image.clone()),
                        _ => None,
                    })
                });
                if let Some(image) = image {
                    let [w, h] = image.size;
                    let saved =
                        image::RgbaImage::from_raw(w as u32, h as u32, image.as_raw().to_vec())
                            .map(|img| img.save(&path));
                    let (n, secs) = self.running_frames;
                    if n > 0 {
                        eprintln!(
                            "{n} frames in {secs:.1} s while the solver ran: {:.1} frames per second, last render {:.1} ms",
                            n as f64 / secs,
                            self.view3d.last_render_ms
                        );
                    }
                    match saved {
                        Some(Ok(())) => eprintln!("saved the screenshot to {}", path.display()),
                        Some(Err(e)) => eprintln!("cannot write {}: {e}", path.display()),
                        None => eprintln!("the screenshot had no pixels"),
                    }
                    self.shot = Shot::Done;
                    ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                }
            }
            _ => {}
        }
    }

    pub(super) fn export_view(&mut self) {
        let Some(s) = &self.snapshot else { return };
        let path = PathBuf::from(format!(
            "demlab-out/{}-view-{:08}.png",
            self.run_spec.name(),
            s.step()
        ));
        let img = render(&s.frame, &self.view.render_options(&s.frame, [1200, 1200]));
        self.message = save_png(&path, &img);
    }

    pub(super) fn export_plot(&mut self) {
        let Some(s) = &self.snapshot else { return };
        let path = PathBuf::from(format!(
            "demlab-out/{}-curve-{:08}.png",
            self.run_spec.name(),
            s.step()
        ));
        let img = curve_plot(&self.run_spec, &s.samples, 900, 600);
        self.message = save_png(&path, &img);
    }
}

pub(super) fn save_png(path: &Path, img: &image::RgbImage) -> String {
    if let Some(dir) = path.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    match img.save(path) {
        Ok(()) => format!("wrote {}", path.display()),
        Err(e) => format!("cannot write {}: {e}", path.display()),
    }
}
