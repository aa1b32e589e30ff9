//! UCS and triaxial tests (§10.1.1, §10.2): a cylinder between two platens, a confining
//! pressure on its lateral skin (the 70 psi heat-shrink jacket of the UCS, the cell pressure
//! of a triaxial), unload–reload cycles where the file gives them (Fig. 25).
//!
//! Stage (a): the confinement rises hydrostatically over 30 elastic transits while the top
//! platen is servo-controlled so that the axial stress follows it; the material is modelled in
//! it as `model.hydrostatic_stage` reads §10.1.1 (the full law, or elastic). Stage (b): the top
//! platen is driven at the file's strain rate (reached over 5 transits), the confinement held;
//! the axial strain is measured from the start of stage (b), and with the "shifted-envelope"
//! reading so is each bond's envelope of Fig. 10.

use super::{LabTest, Rig, RigCore, base_sample, drive_platen, elastic_transit};
use crate::input::{Specimen, TestKind};
use crate::lab::confinement::skin_areas;
use crate::lab::platens::RadialGauge;
use crate::lab::analysis::secant_elastic;
use crate::lab::profile::{AXIAL_STRESS, Curve, TestProfile};
use crate::lab::programme::Stage;
use crate::lab::summary::Summary;
use crate::lab::sample::Sample;
use crate::lab::servo::LateralServo;
use crate::input::PlatenControl;
use crate::model::wall::PlatenShape;
use crate::model::{HydrostaticStage, LawParams};
use crate::solver::{EndView, World};
use glam::DVec3;
use std::f64::consts::PI;

/// A UCS or triaxial rig.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct CompressionRig {
    kind: TestKind,
    core: RigCore,
    gauge: RadialGauge,
    /// The cylinder's height [m].
    height: f64,
    /// Loaded section π·R² [m²].
    section: f64,
    /// Target confining pressure [Pa].
    confinement: f64,
    confinement_area_factor: f64,
    young_modulus: f64,
    /// Duration of the hydrostatic ramp [s].
    ramp_time: f64,
    /// The file's law, put back at the end of an elastic stage (a).
    law: LawParams,
    hydrostatic: HydrostaticStage,
    /// A change of confinement in progress (a branch): (the pressure it started from [Pa], the
    /// time it started [s]); it reaches `confinement` over the hydrostatic ramp's duration.
    retarget: Option<(f64, f64)>,
    /// The platen's servo on the lateral strain (`platen_control = "lateral-strain"`); `None`
    /// drives it at the axial rate.
    servo: Option<LateralServo>,
}

/// The UCS: the axial stress (its jacket pressure is small).
const UCS: TestProfile = TestProfile::axial(&[]);

/// A triaxial: the axial stress with the deviatoric stress against it, and the confinement.
const TRIAXIAL: TestProfile = TestProfile::axial(&[
    Curve {
        key: "deviatoric_stress_mpa",
        label: "deviatoric stress",
        title: "deviatoric",
        color: [0.1, 0.6, 0.3],
        value: |s| s.deviatoric_stress_mpa,
        ..AXIAL_STRESS
    },
    Curve {
        key: "confinement_mpa",
        label: "confinement",
        title: "confinement",
        plotted: false,
        value: |s| s.confinement_mpa,
        ..AXIAL_STRESS
    },
]);

impl LabTest for CompressionRig {
    fn profile_of(kind: TestKind) -> &'static TestProfile {
        if kind == TestKind::Triaxial {
            &TRIAXIAL
        } else {
            &UCS
        }
    }

    fn new(spec: &Specimen, world: &mut World) -> CompressionRig {
        let stage = if spec.confinement() > 0.0 {
            Stage::Hydrostatic
        } else {
            Stage::Loading
        };
        let core = RigCore::new(spec, world, DVec3::Z, [PlatenShape::Flat; 2], stage);
        let env = spec.envelope();
        let mut factor = 0.0;
        if spec.confinement() > 0.0 {
            let transfer = spec.file().loading.confinement_transfer;
            let (skin, f) = skin_areas(world.particles(), &env, transfer);
            // Off the skin +0, as +0 scaled by the factor.
            world.set_confinement_areas(&skin.spheres, &skin.areas, 0.0 * f, DVec3::ZERO);
            factor = f;
        }
        let transit = elastic_transit(spec, core.platens.initial_length());
        let loading = &spec.file().loading;
        let servo = (loading.platen_control == PlatenControl::LateralStrain).then(|| {
            let rate = loading.lateral_strain_rate_per_s.unwrap_or(
                loading.axial_strain_rate_per_s * spec.law().poisson_ratio,
            );
            LateralServo::new(
                rate,
                spec.law().poisson_ratio,
                core.platens.initial_length(),
                transit,
                core.accel_time,
            )
        });
        let mut rig = CompressionRig {
            kind: spec.test(),
            core,
            gauge: RadialGauge::default(),
            height: env.height,
            section: PI * env.radius * env.radius,
            confinement: spec.confinement(),
            confinement_area_factor: factor,
            young_modulus: spec.law().young_modulus,
            ramp_time: 30.0 * transit,
            law: *spec.law(),
            hydrostatic: spec.file().model.hydrostatic_stage,
            retarget: None,
            servo,
        };
        if stage == Stage::Hydrostatic && rig.hydrostatic != HydrostaticStage::Plastic {
            world.set_law(spec.law().elastic());
        }
        rig.set_reference(world);
        rig
    }

}

impl CompressionRig {
    /// Stage (b) starts: the file's law back after an elastic stage (a), each bond's envelope
    /// shifted by its compaction if so read, strains measured from here.
    fn start_loading(&mut self, world: &mut World) {
        // The gauge and the envelopes read every sphere (on every rank of a distributed run).
        world.synchronise();
        match self.hydrostatic {
            HydrostaticStage::Plastic => {}
            HydrostaticStage::Elastic => world.set_law(self.law),
            HydrostaticStage::ShiftedEnvelope => {
                world.set_law(self.law);
                world.shift_envelopes_to_present_state();
            }
        }
        self.core.programme.enter(Stage::Loading);
        self.set_reference(world);
    }

    /// Measure strains from here on (the start of a stage).
    fn set_reference(&mut self, world: &World) {
        self.core.platens.set_reference(world);
        self.core.stage_start_time = world.time();
        self.gauge = RadialGauge::at_mid_height(world, self.height);
        if let Some(servo) = &mut self.servo {
            servo.set_reference(world);
        }
    }

    fn axial_stress(&self, world: &World) -> f64 {
        self.core.platens.load(world) / self.section
    }
}

impl Rig for CompressionRig {
    fn kind(&self) -> TestKind {
        self.kind
    }

    fn core(&self) -> &RigCore {
        &self.core
    }

    fn confinement_area_factor(&self) -> f64 {
        self.confinement_area_factor
    }

    /// The secant Young modulus and Poisson ratio between 20 % and 50 % of the peak.
    fn summarise(
        &self,
        _: &World,
        _: &EndView,
        samples: &[Sample],
        _: &Specimen,
        summary: &mut Summary,
    ) {
        let (e, nu) = secant_elastic(samples, summary.peak_stress_mpa);
        summary.young_modulus_gpa = e.map(|v| v / 1e9);
        summary.poisson_ratio = nu;
    }

    fn drive(&mut self, world: &mut World) {
        let t = self.core.stage_time(world);
        let stage = self.core.programme.stage();
        let platens = &self.core.platens;
        if stage == Stage::Hydrostatic {
            let target = self.confinement * (t / self.ramp_time).min(1.0);
            world.boundary_mut().set_confining_pressure(target);
            // Servo: close the gap between axial stress and confinement with a time constant
            // of a tenth of the ramp.
            let error = target - self.axial_stress(world);
            let gain = platens.initial_length() / (self.young_modulus * 0.1 * self.ramp_time);
            let speed = platens.speed();
            let v = (gain * error).clamp(-speed, speed);
            platens.drive(world, v);
            if t > self.ramp_time && error.abs() < 0.02 * self.confinement {
                self.start_loading(world);
            }
            return;
        }
        if stage != Stage::Done {
            let pressure = match self.retarget {
                None => self.confinement,
                Some((from, t0)) => {
                    let f = ((world.time() - t0) / self.ramp_time).min(1.0);
                    from + (self.confinement - from) * f
                }
            };
            world.boundary_mut().set_confining_pressure(pressure);
        }
        match &self.servo {
            Some(servo) if stage == Stage::Loading => platens.drive(world, servo.speed()),
            _ => drive_platen(platens, world, stage, t, self.core.accel_time),
        }
    }

    fn reprogramme(&mut self, spec: &Specimen, world: &mut World) {
        self.core.reprogramme(spec, world);
        self.law = *spec.law();
        if spec.confinement() != self.confinement {
            self.retarget = Some((world.boundary().confining_pressure(), world.time()));
            self.confinement = spec.confinement();
        }
    }

    fn measure(&mut self, world: &World) -> Sample {
        let hydrostatic = self.core.programme.stage() == Stage::Hydrostatic;
        let (axial_strain, radial_strain) = if hydrostatic {
            (0.0, 0.0)
        } else {
            (
                self.core.platens.axial_strain(world),
                self.gauge.strain(world),
            )
        };
        let s = base_sample(world, axial_strain, radial_strain, self.axial_stress(world));
        self.core.programme.observe(&s);
        // The servo reads its gauge where every rank sees the whole world: at the samples.
        let t = self.core.stage_time(world);
        if let Some(servo) = &mut self.servo
            && self.core.programme.stage() == Stage::Loading
        {
            servo.update(world, t);
        }
        s
    }
}
