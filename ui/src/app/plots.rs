//! The test tab's plots: the status line, the stress–strain and strain curves, Fig. 11's
//! orientation study live.

use super::*;

impl LabApp {
    pub(super) fn status_bar(&self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let state = match self.state() {
                Some(RunState::Preparing) => "packing and creating bonds…".to_string(),
                Some(RunState::Failed(m)) => format!("failed: {m}"),
                Some(s) => format!("{s:?}").to_lowercase(),
                None => "no run".into(),
            };
            ui.strong(format!("{} · {state}", self.run_spec.name()));
            if let Some(s) = &self.snapshot {
                let kind = self.run_spec.test();
                let (bt, bs) = s.frame.broken_counts();
                if let Some(last) = s.samples.last() {
                    ui.label(format!(
                        "step {} · strain {:.3} % · {} {:.2} MPa · broken {bt} tension / {bs} shear",
                        s.step(),
                        100.0 * kind.profile().strain_of(last),
                        kind.profile().stress_symbol,
                        kind.profile().stress_mpa(last),
                    ));
                } else {
                    ui.label(format!("step {}", s.step()));
                }
                ui.label(&s.setup);
                if let Some(n) = &s.notice {
                    ui.label(n);
                }
            }
            ui.label(format!(
                "{:.0} fps · render {:.0} ms",
                self.fps, self.view3d.last_render_ms
            ));
        });
    }

    pub(super) fn curve_plot(&self, ui: &mut egui::Ui) {
        let kind = self.run_spec.test();
        let samples: &[Sample] = self.snapshot.as_ref().map_or(&[], |s| &s.samples);
        let profile = kind.profile();
        let pct = |s: &Sample| 100.0 * profile.strain_of(s);
        let stress = |s: &Sample| profile.stress_mpa(s);
        let height = ui.available_height();
        ui.label(egui::RichText::new("stress–strain").strong());
        Plot::new("stress-strain")
            .legend(Legend::default())
            .x_grid_spacer(strain_grid())
            .x_axis_formatter(strain_label)
            .height(0.40 * height)
            .x_axis_label(profile.x_title)
            .y_axis_label("stress [MPa]")
            .show(ui, |p| {
                let pts = |f: &dyn Fn(&Sample) -> f64| -> PlotPoints<'static> {
                    samples.iter().map(|s| [pct(s), f(s)]).collect()
                };
                for (k, c) in plotted(kind, CurveGroup::Stress).into_iter().enumerate() {
                    let line = Line::new(c.title, pts(&c.value));
                    // The test's own stress first, drawn heavier.
                    p.line(if k == 0 { line.width(2.0) } else { line });
                }
                if let Some(peak) = samples
                    .iter()
                    .max_by(|a, b| stress(a).total_cmp(&stress(b)))
                    && stress(peak) > 0.0
                {
                    p.points(
                        Points::new(
                            format!("peak {:.2} MPa", stress(peak)),
                            vec![[pct(peak), stress(peak)]],
                        )
                        .radius(5.0),
                    );
                }
                if let Some(r) = self.run_spec.reference(Quantity::PeakStressMpa) {
                    if let Some(e) = r.experiment {
                        p.hline(HLine::new(format!("experiment {e} MPa"), e));
                    }
                    if let Some(d) = r.paper_dem {
                        p.hline(HLine::new(format!("paper's DEM {d} MPa"), d));
                    }
                }
            });
        if profile.axial {
            ui.label(egui::RichText::new("radial and volumetric strain").strong());
            Plot::new("strains")
                .legend(Legend::default())
                .height(0.19 * height)
                .x_grid_spacer(strain_grid())
                .x_axis_formatter(strain_label)
                .x_axis_formatter(strain_label)
                .x_axis_label("axial strain [%]")
                .y_axis_label("strain [%]")
                .show(ui, |p| {
                    let pts = |f: &dyn Fn(&Sample) -> f64| -> PlotPoints<'static> {
                        samples.iter().map(|s| [pct(s), 100.0 * f(s)]).collect()
                    };
                    for c in plotted(kind, CurveGroup::Strain) {
                        p.line(Line::new(c.title, pts(&c.value)));
                    }
                });
        }
        self.ae_plot(ui, 0.17 * height);
        self.orientation_plot(ui, kind);
    }

    /// The acoustic emission live: its rate (events per bin of the strain) and its b-value
    /// (sliding windows of 150 events) against the strain, as the lab's AE system shows them
    /// beside the load.
    pub(super) fn ae_plot(&self, ui: &mut egui::Ui, height: f32) {
        let Some(s) = self.snapshot.as_ref() else {
            return;
        };
        let events = &s.ae_events;
        let profile = self.run_spec.test().profile();
        let x_max = s
            .samples
            .iter()
            .map(|v| 100.0 * profile.strain_of(v))
            .chain(events.iter().map(|e| 100.0 * e.strain))
            .fold(0.0, f64::max);
        let rate = demlab::output::ae::rate_points(events, x_max);
        let top = rate.iter().map(|p| p[1]).fold(1.0, f64::max);
        let b = demlab::output::ae::sliding_b(events);
        ui.label(
            egui::RichText::new(format!(
                "acoustic emission: {} events · rate orange, b-value green (b = 2 at {top:.0})",
                events.len()
            ))
            .strong(),
        );
        Plot::new("acoustic-emission")
            .height(height)
            .x_grid_spacer(strain_grid())
            .x_axis_formatter(strain_label)
            .x_axis_label(profile.x_title)
            .y_axis_label("events per bin")
            .show(ui, |p| {
                p.line(
                    Line::new("AE rate", PlotPoints::from(rate))
                        .color(egui::Color32::from_rgb(220, 110, 40)),
                );
                // b (about 0.5–2) drawn on the rate's scale: b × top/2 reaches the top at b = 2.
                let scaled: Vec<[f64; 2]> = b.iter().map(|q| [q[0], q[1] * top / 2.0]).collect();
                p.line(
                    Line::new("b-value (scaled)", PlotPoints::from(scaled))
                        .width(2.0)
                        .color(egui::Color32::from_rgb(40, 150, 70)),
                );
            });
    }

    /// Fig. 11 live: the mean normal and shear interface stress of the bonds in 10° bins of
    /// inclination to the loading axis (90° = along it), and the paper's r for the bin nearest
    /// the axis.
    pub(super) fn orientation_plot(&self, ui: &mut egui::Ui, kind: TestKind) {
        let Some(s) = self.snapshot.as_ref() else {
            return;
        };
        let bins = &s.orientation;
        let axial = s
            .samples
            .last()
            .map_or(0.0, |x| kind.profile().stress_mpa(x));
        let mut title =
            "bond stresses by inclination (Fig. 11): normal red, shear blue".to_string();
        if let Some(r) = axial_ratio(bins, axial)
            && kind.profile().axial
        {
            title += &format!(" · r = {r:.2} at 80–90° (paper 0.55–0.65)");
        }
        ui.label(egui::RichText::new(title).strong());
        let bar = |f: fn(&demlab::lab::OrientationBin) -> f64, offset: f64| -> Vec<Bar> {
            bins.iter()
                .map(|b| Bar::new(b.inclination_deg + offset, f(b)).width(4.0))
                .collect()
        };
        // No legend box (it would hide bars in this small plot): the title names the colours.
        Plot::new("orientation")
            .x_axis_label("inclination of the bond normal to the load [°] (90 = along it)")
            .y_axis_label("stress [MPa]")
            .include_x(-5.0)
            .include_x(95.0)
            .show(ui, |p| {
                p.bar_chart(
                    BarChart::new("normal (compression +)", bar(|b| b.normal_stress_mpa, -2.0))
                        .color(egui::Color32::from_rgb(220, 80, 70)),
                );
                p.bar_chart(
                    BarChart::new("shear", bar(|b| b.shear_stress_mpa, 2.0))
                        .color(egui::Color32::from_rgb(80, 130, 230)),
                );
            });
    }
}

/// Grid of the strain axes, in steps of 0.04, 0.2, 1 %: egui_plot's default decades leave
/// strains below 1 % unlabelled.
pub(super) fn strain_grid() -> impl Fn(egui_plot::GridInput) -> Vec<egui_plot::GridMark> {
    log_grid_spacer(5)
}

/// A strain tick with the decimals its grid step needs (egui_plot's default gives "0.0, 0.0,
/// 0.1, 0.1" for a tension test's 0.12 %).
pub(super) fn strain_label(
    mark: egui_plot::GridMark,
    _range: &std::ops::RangeInclusive<f64>,
) -> String {
    let decimals = (-mark.step_size.log10()).ceil().max(0.0) as usize;
    format!("{:.decimals$}", mark.value)
}
