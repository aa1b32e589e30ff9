//! The test rigs of the paper's §10, one file each behind [`Rig`]: they place their walls
//! around a [`World`], drive them step by step through a [`Programme`] and measure a
//! [`Sample`] after each step, and say through their tests' [`TestProfile`]s what the outputs
//! and the window show of them. A new rig is a new file here and one line in the registry
//! (`crate::registry`), which makes [`AnyRig`], [`build`] and [`TestKind::profile`].

use super::platens::Platens;
use super::profile::TestProfile;
use super::programme::{Peak, Programme, Stage};
use super::sample::Sample;
use super::summary::Summary;
use crate::input::{PlatenEnds, Specimen, TestKind};
use crate::model::wall::PlatenShape;
use crate::solver::{EndView, Hold, World};
use glam::DVec3;

/// What every rig does.
pub trait Rig {
    /// The test the rig runs.
    fn kind(&self) -> TestKind;
    /// The platens and the loading programme.
    fn core(&self) -> &RigCore;
    /// Set the walls and the confinement for the next step. It reads the boundary, the
    /// reactions and the time; a stage that reads the spheres or the bonds calls
    /// `world.synchronise()` first (in a distributed run every rank takes the same branch).
    fn drive(&mut self, world: &mut World);
    /// Measure the state after a step and move the programme on. It reads the boundary, the
    /// reactions and what the world gives by ordered reductions (`World::ordered_sum` for a
    /// gauge, `broken_counts`, `contacts_in_touch`): a distributed world is not brought to
    /// every rank for a sample (reading its spheres or bonds directly here panics there).
    fn measure(&mut self, world: &World) -> Sample;
    /// Factor by which the skin's raw areas were scaled to carry the confinement (0: none).
    fn confinement_area_factor(&self) -> f64 {
        0.0
    }
    /// What the test shows: its stress, strain, axes, view and curves.
    fn profile(&self) -> &'static TestProfile {
        self.kind().profile()
    }
    /// Fill in the summary's figures that are the test's own (a secant modulus, a plateau), the
    /// common ones (the peak among them) being there already. `end` is the specimen at the
    /// end ([`EndView`]: the spheres and bonds of a distributed world are read there, not in
    /// `world`, which may hold a rank's own alone; its boundary is current on every rank).
    fn summarise(&self, _: &World, _: &EndView, _: &[Sample], _: &Specimen, _: &mut Summary) {}
    /// Whether [`Rig::summarise`] reads the broken bonds' spheres' positions now
    /// ([`EndView::broken_ends`]), which a distributed run's end state then gathers to rank 0
    /// (the other spheres' positions it never does).
    fn summary_reads_broken_ends(&self) -> bool {
        false
    }
    /// Take over `spec`'s loading from here (a branch of a checkpointed run): its programme
    /// (stop rules, cycles; the peak so far kept) and rate; rigs with a confinement ramp to
    /// the new one.
    fn reprogramme(&mut self, spec: &Specimen, world: &mut World);
    /// Where the loading programme is.
    fn stage(&self) -> Stage {
        self.core().programme.stage()
    }
    /// The loading axis: z for cylinders, y for the Brazilian disc.
    fn axis(&self) -> DVec3 {
        self.core().platens.axis()
    }
    /// The highest test stress on the loading branch so far.
    fn peak(&self) -> Peak {
        self.core().programme.peak()
    }
    fn finished(&self) -> bool {
        self.stage() == Stage::Done
    }
}

/// A rig as the registry builds it: from a specimen around its world, with the profile of each
/// test it runs.
pub trait LabTest: Rig + Sized {
    fn new(spec: &Specimen, world: &mut World) -> Self;
    /// The profile of `kind`, one of the rig's tests.
    fn profile_of(kind: TestKind) -> &'static TestProfile;
}

/// What every rig has: two platens driven along an axis and a loading programme.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RigCore {
    pub platens: Platens,
    pub programme: Programme,
    /// Duration over which the platen accelerates to its speed [s].
    pub accel_time: f64,
    /// Simulated time at the start of the current stage [s].
    pub stage_start_time: f64,
}

impl RigCore {
    /// Platens along `axis` touching the specimen (faces `shapes`), the file's loading
    /// programme from `stage`; with `platen_ends = "fixed"` the spheres within three radii of
    /// either platen held laterally.
    pub fn new(
        spec: &Specimen,
        world: &mut World,
        axis: DVec3,
        shapes: [PlatenShape; 2],
        stage: Stage,
    ) -> RigCore {
        let loading = &spec.file().loading;
        let mut platens = Platens::place(
            world,
            axis,
            loading.platen_friction,
            loading.axial_strain_rate_per_s,
            loading.platen_drive,
            shapes,
        );
        platens.set_reference(world);
        if loading.platen_ends == PlatenEnds::Fixed {
            let (lo, hi) = platens.positions(world);
            let p = world.particles();
            let held = (0..p.len())
                .map(|i| {
                    let (x, r) = (p.pos[i].dot(axis), p.radius[i]);
                    if x - lo <= 3.0 * r || hi - x <= 3.0 * r {
                        Hold::Lateral
                    } else {
                        Hold::Free
                    }
                })
                .collect();
            world.boundary_mut().set_held(held, axis);
        }
        let transit = elastic_transit(spec, platens.initial_length());
        RigCore {
            platens,
            programme: Programme::new(spec.test(), loading, stage),
            accel_time: 5.0 * transit,
            stage_start_time: world.time(),
        }
    }

    /// `spec`'s loading programme and rate from now on, in the stage the rig is in (a finished
    /// test loads on), with the peak so far.
    pub fn reprogramme(&mut self, spec: &Specimen, world: &World) {
        let stage = match self.programme.stage() {
            Stage::Done => Stage::Loading,
            s => s,
        };
        let peak = self.programme.peak();
        self.programme = Programme::new(spec.test(), &spec.file().loading, stage);
        self.programme.set_peak(peak);
        self.platens
            .set_strain_rate(spec.file().loading.axial_strain_rate_per_s);
        if stage == Stage::Loading {
            // Accelerate from rest again: the platens may have stopped.
            self.stage_start_time = world.time();
        }
    }

    /// Time since the stage started [s].
    pub fn stage_time(&self, world: &World) -> f64 {
        world.time() - self.stage_start_time
    }

    /// Drive the platens for the stage, with no confining pressure (the stage must not be
    /// the hydrostatic one, which is the compression rig's own).
    pub fn drive_unconfined(&self, world: &mut World) {
        let stage = self.programme.stage();
        if stage != Stage::Done {
            world.boundary_mut().set_confining_pressure(0.0);
        }
        drive_platen(
            &self.platens,
            world,
            stage,
            self.stage_time(world),
            self.accel_time,
        );
    }
}

/// Makes [`AnyRig`], [`build`] and [`TestKind::profile`] from the registry's list.
macro_rules! any_rig {
    ($( $variant:ident($module:ident::$ty:ident) {
        $( $(#[$doc:meta])* $kind:ident $keyword:literal [$($alias:literal),*] $label:literal
           $shape:ident confinement: $confinable:literal [$($quantity:ident),*] ),+ $(,)?
    } );+ $(;)?) => {
        $(pub mod $module; pub use $module::$ty;)+

        /// Every rig, as one value (what a session holds and a checkpoint saves).
        #[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
        pub enum AnyRig {
            $($variant($ty)),+
        }

        impl Rig for AnyRig {
            fn kind(&self) -> TestKind {
                match self { $(AnyRig::$variant(r) => r.kind()),+ }
            }
            fn core(&self) -> &RigCore {
                match self { $(AnyRig::$variant(r) => r.core()),+ }
            }
            fn drive(&mut self, world: &mut World) {
                match self { $(AnyRig::$variant(r) => r.drive(world)),+ }
            }
            fn measure(&mut self, world: &World) -> Sample {
                match self { $(AnyRig::$variant(r) => r.measure(world)),+ }
            }
            fn confinement_area_factor(&self) -> f64 {
                match self { $(AnyRig::$variant(r) => r.confinement_area_factor()),+ }
            }
            fn summarise(
                &self, world: &World, end: &EndView, samples: &[Sample], spec: &Specimen,
                summary: &mut Summary,
            ) {
                match self {
                    $(AnyRig::$variant(r) => r.summarise(world, end, samples, spec, summary)),+
                }
            }
            fn summary_reads_broken_ends(&self) -> bool {
                match self { $(AnyRig::$variant(r) => r.summary_reads_broken_ends()),+ }
            }
            fn reprogramme(&mut self, spec: &Specimen, world: &mut World) {
                match self { $(AnyRig::$variant(r) => r.reprogramme(spec, world)),+ }
            }
        }

        /// The rig of `spec`'s test, placed around `world`.
        pub fn build(spec: &Specimen, world: &mut World) -> AnyRig {
            match spec.test() {
                $( $(TestKind::$kind)|+ => AnyRig::$variant(<$ty as LabTest>::new(spec, world)), )+
            }
        }

        impl TestKind {
            /// What the test shows: its rig's profile of it.
            pub fn profile(self) -> &'static TestProfile {
                match self {
                    $( $(TestKind::$kind)|+ => <$ty as LabTest>::profile_of(self), )+
                }
            }
        }
    };
}

crate::registry::lab_tests!(any_rig);

/// The time an elastic wave takes to cross `length` of the specimen [s]: the rigs ramp their
/// loads over multiples of it, so that the loading stays quasi-static.
fn elastic_transit(spec: &Specimen, length: f64) -> f64 {
    let wave_speed = (spec.law().young_modulus / spec.density()).sqrt();
    length / wave_speed
}

/// The platens' motion in a stage: accelerate to the loading speed over `accel_time`, back
/// off at that speed to unload, stand still when done. The hydrostatic stage is the rig's own.
fn drive_platen(platens: &Platens, world: &mut World, stage: Stage, t: f64, accel_time: f64) {
    match stage {
        Stage::Loading => {
            let ramp = (t / accel_time).min(1.0);
            platens.drive(world, platens.speed() * ramp);
        }
        Stage::Unloading => platens.drive(world, -platens.speed()),
        Stage::Done => platens.stop(world),
        Stage::Hydrostatic => {}
    }
}

/// The sample every rig shares: step, time, strains, axial and deviatoric stress against the
/// confining pressure, broken bonds, contacts.
fn base_sample(world: &World, axial_strain: f64, radial_strain: f64, axial_stress: f64) -> Sample {
    // Counts and walls only: what a distributed world gives at a sample without synchronising.
    let (bt, bs) = world.broken_counts();
    let pressure = world.boundary().confining_pressure();
    Sample {
        step: world.step_count(),
        time_s: world.time(),
        axial_strain,
        radial_strain,
        volumetric_strain: axial_strain + 2.0 * radial_strain,
        axial_stress_mpa: axial_stress / 1e6,
        deviatoric_stress_mpa: (axial_stress - pressure) / 1e6,
        confinement_mpa: pressure / 1e6,
        broken_tension: bt,
        broken_shear: bs,
        contacts: world.contacts_in_touch(),
        ..Sample::default()
    }
}
