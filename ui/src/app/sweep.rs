//! The sweep tab: one run per confinement, side by side, and their deviatoric curves (the
//! brittle–ductile transition).

use super::*;

impl LabApp {
    /// Start the confinement sweep: one run per value of `sweep_text`, all at once.
    pub fn start_sweep(&mut self) {
        if !self.base.test().takes_confinement() {
            self.message = format!(
                "{} is a {} test: it takes no confinement; open a UCS or triaxial specimen for the sweep",
                self.base.name(),
                self.base.test().label()
            );
            return;
        }
        let values: Result<Vec<f64>, _> = self
            .sweep_text
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect();
        let values = match values {
            Ok(v) if !v.is_empty() && v.iter().all(|x| x.is_finite() && *x >= 0.0) => v,
            _ => {
                self.message = format!(
                    "sweep confinements: \"{}\" must be non-negative numbers in {} separated by commas",
                    self.sweep_text,
                    self.confinement_unit.label()
                );
                return;
            }
        };
        for old in self.sweep.drain(..) {
            retire(old.run);
        }
        for v in values {
            let mpa = self.to_mpa(v);
            match self.base.with_loading(Some(mpa), None) {
                Ok(spec) => self.sweep.push(SweepRun {
                    label: format!("{v} {}", self.confinement_unit.label()),
                    confinement_mpa: mpa,
                    run: LiveRun::spawn(
                        spec,
                        RunOptions {
                            spheres: Some(self.sweep_spheres),
                            sample_every: Some(50),
                            ..RunOptions::default()
                        },
                        false,
                    ),
                    snapshot: None,
                    peak_mpa: None,
                    localisation: None,
                    b_value: None,
                    largest_event_share: None,
                    thumb: View3d::default(),
                }),
                Err(e) => {
                    self.message = e.to_string();
                    return;
                }
            }
        }
        self.tab = Tab::Sweep;
    }

    /// Runs of the sweep: (label, state, step).
    pub fn sweep_status(&self) -> Vec<(String, RunState, u64)> {
        self.sweep
            .iter()
            .map(|s| {
                (
                    s.label.clone(),
                    s.run.state(),
                    s.snapshot.as_ref().map_or(0, |x| x.step()),
                )
            })
            .collect()
    }

    /// The peak deviatoric stress and the fracture's localisation (the share of the broken
    /// bonds in the densest third of the height) against the confinement, as the runs go, and
    /// under them the acoustic emission's b-value and its largest event's share of the energy.
    fn sweep_measures(&self, ui: &mut egui::Ui, width: f32, height: f32) {
        let unit = self.confinement_unit;
        let series = |f: &dyn Fn(&SweepRun) -> Option<f64>| -> Vec<[f64; 2]> {
            self.sweep
                .iter()
                .filter_map(|s| f(s).map(|v| [unit.from_pa(s.confinement_mpa * 1e6), v]))
                .collect()
        };
        let peak = series(&|s| s.peak_mpa);
        let local = series(&|s| s.localisation.map(|d| 100.0 * d));
        let b = series(&|s| s.b_value);
        let share = series(&|s| s.largest_event_share.map(|v| 100.0 * v));
        let x_label = format!("confinement [{}]", unit.label());
        let charts = [
            (
                "sweep_measures",
                "MPa, %",
                0.5,
                vec![
                    (
                        "peak deviatoric [MPa]",
                        peak,
                        egui::Color32::from_rgb(80, 140, 230),
                    ),
                    (
                        "broken in densest third [%]",
                        local,
                        egui::Color32::from_rgb(230, 110, 70),
                    ),
                ],
            ),
            (
                "sweep_ae",
                "AE",
                0.5,
                vec![
                    ("b-value", b, egui::Color32::from_rgb(60, 150, 80)),
                    (
                        "largest event [% of the energy]",
                        share,
                        egui::Color32::from_rgb(150, 80, 180),
                    ),
                ],
            ),
        ];
        ui.vertical(|ui| {
            for (id, y_label, share_of_height, lines) in charts {
                Plot::new(id)
                    .legend(Legend::default().follow_insertion_order(true))
                    .height(share_of_height * height - 4.0)
                    .width(width)
                    .x_axis_label(x_label.clone())
                    .y_axis_label(y_label)
                    .show(ui, |p| {
                        for (name, pts, colour) in lines {
                            let (a, b) = (PlotPoints::from(pts.clone()), PlotPoints::from(pts));
                            p.line(Line::new(name, a).width(2.0).color(colour));
                            p.points(Points::new("", b).radius(3.5).color(colour));
                        }
                    });
            }
        });
    }

    pub(super) fn sweep_panel(&mut self, ui: &mut egui::Ui) {
        if self.sweep.is_empty() {
            ui.label("Set the confinements on the left and press Run sweep.");
            return;
        }
        let kind = self.base.test();
        ui.label(
            egui::RichText::new(format!(
                "{}: deviatoric stress against axial strain at growing confinement",
                self.base.name()
            ))
            .strong(),
        );
        let height = ui.available_height();
        let width = ui.available_width();
        ui.horizontal(|ui| {
            Plot::new("sweep")
                // Confinements in the order of the sweep, not sorted as text ("500" after "4000").
                .legend(Legend::default().follow_insertion_order(true))
                .x_grid_spacer(strain_grid())
                .x_axis_formatter(strain_label)
                .height(0.5 * height)
                .width(0.62 * width)
                .x_axis_label("axial strain [%]")
                .y_axis_label("deviatoric stress [MPa]")
                .show(ui, |p| {
                    for s in &self.sweep {
                        let pts: PlotPoints = s
                            .snapshot
                            .as_ref()
                            .map(|x| {
                                x.samples
                                    .iter()
                                    .filter(|v| v.axial_strain > 0.0)
                                    .map(|v| {
                                        [
                                            100.0 * v.axial_strain,
                                            kind.profile().stress_mpa(v) - s.confinement_mpa,
                                        ]
                                    })
                                    .collect()
                            })
                            .unwrap_or_default();
                        p.line(Line::new(s.label.clone(), pts).width(2.0));
                    }
                });
            self.sweep_measures(ui, 0.36 * width, 0.5 * height);
        });
        ui.small(
            "Sections through the axis, coloured by bond damage; broken bonds red (tension) and blue (shear).",
        );
        let n = self.sweep.len().max(1) as f32;
        let w = (ui.available_width() / n - 8.0).max(60.0);
        let h = ui.available_height().max(60.0);
        ui.horizontal(|ui| {
            for s in &mut self.sweep {
                ui.vertical(|ui| {
                    let peak = s.peak_mpa;
                    let local = s.localisation.map_or(String::new(), |d| {
                        format!(" · densest third {:.0} %", 100.0 * d)
                    });
                    ui.label(format!(
                        "{} · peak {}{local} · {}",
                        s.label,
                        peak.map_or("-".into(), |p| format!("{p:.1} MPa")),
                        match s.run.state() {
                            RunState::Failed(_) => "failed".to_string(),
                            st => format!("{st:?}").to_lowercase(),
                        }
                    ));
                    if let Some(snap) = &s.snapshot {
                        let mut settings = ViewSettings {
                            yaw_deg: 0.0,
                            pitch_deg: 0.0,
                            field: ColorField::Damage,
                            show_broken: true,
                            // The thumbnails show the damage; the hypocentres would cover it.
                            show_events: false,
                            section: true,
                            // The orbit camera fits the bounding sphere; a tall thumbnail
                            // of a 1:2 cylinder can show it larger.
                            zoom: ((h - 24.0) / w).clamp(1.0, 2.0) as f64,
                            annotate: false,
                            ..ViewSettings::default()
                        };
                        ui.allocate_ui(egui::vec2(w, h - 24.0), |ui| {
                            s.thumb.show(ui, snap, &mut settings);
                        });
                    }
                });
            }
        });
    }
}
