//! The two platens of a rig and the gauges on the specimen: where the platens are placed,
//! how far apart they are, the load they carry, and the radial strain at mid-height.

use crate::input::PlatenDrive;
use crate::model::wall::PlatenShape;
use crate::solver::{PlaneWall, World};
use glam::DVec3;

/// Two rigid platens facing each other along `axis`: index 0 the bottom one, index 1 the top
/// one; the top one driven, or both at half the speed.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Platens {
    /// Loading axis: z for cylinders, y for the Brazilian disc.
    axis: DVec3,
    /// Initial gap (the specimen's height, or the disc's diameter) [m].
    initial_length: f64,
    /// Gap at the start of the current stage [m]: the axial strain is measured from here.
    reference_length: f64,
    /// Loading speed: the rate at which the gap closes [m/s].
    speed: f64,
    drive: PlatenDrive,
}

impl Platens {
    /// Place the platens (faces `shapes`: bottom, top) touching the outermost spheres along
    /// `axis`, with sphere–platen friction `friction`, to close the gap at `strain_rate` × the
    /// initial gap.
    pub fn place(
        world: &mut World,
        axis: DVec3,
        friction: f64,
        strain_rate: f64,
        drive: PlatenDrive,
        shapes: [PlatenShape; 2],
    ) -> Platens {
        let p = world.particles();
        let lo = (0..p.len())
            .map(|i| p.pos[i].dot(axis) - p.radius[i])
            .fold(f64::INFINITY, f64::min);
        let hi = (0..p.len())
            .map(|i| p.pos[i].dot(axis) + p.radius[i])
            .fold(f64::NEG_INFINITY, f64::max);
        world.boundary_mut().set_platens(vec![
            PlaneWall {
                point: axis * lo,
                normal: axis,
                velocity: DVec3::ZERO,
                friction,
                shape: shapes[0],
            },
            PlaneWall {
                point: axis * hi,
                normal: -axis,
                velocity: DVec3::ZERO,
                friction,
                shape: shapes[1],
            },
        ]);
        let initial_length = hi - lo;
        Platens {
            axis,
            initial_length,
            reference_length: initial_length,
            speed: strain_rate * initial_length,
            drive,
        }
    }

    pub fn axis(&self) -> DVec3 {
        self.axis
    }

    pub fn initial_length(&self) -> f64 {
        self.initial_length
    }

    /// The loading speed: the rate at which the gap closes [m/s].
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Close the gap at `strain_rate` × the initial gap from now on.
    pub fn set_strain_rate(&mut self, strain_rate: f64) {
        self.speed = strain_rate * self.initial_length;
    }

    /// Where the platens are along the axis now: (bottom, top) [m].
    pub fn positions(&self, world: &World) -> (f64, f64) {
        let planes = world.boundary().platens();
        (
            planes[0].point.dot(self.axis),
            planes[1].point.dot(self.axis),
        )
    }

    /// The platens' distance now [m].
    pub fn gap(&self, world: &World) -> f64 {
        let planes = world.boundary().platens();
        (planes[1].point - planes[0].point).dot(self.axis)
    }

    /// Measure the axial strain from the gap now on.
    pub fn set_reference(&mut self, world: &World) {
        self.reference_length = self.gap(world);
    }

    /// The platen approach since the reference over the initial gap.
    pub fn axial_strain(&self, world: &World) -> f64 {
        (self.reference_length - self.gap(world)) / self.initial_length
    }

    /// Compressive force on the platens, the mean of both [N].
    pub fn load(&self, world: &World) -> f64 {
        let r = world.reactions();
        0.5 * (-r.plane_force[0].dot(self.axis) + r.plane_force[1].dot(self.axis))
    }

    /// Close the gap at `approach` [m/s] (negative: open it): the top platen alone, or both at
    /// half the speed.
    pub fn drive(&self, world: &mut World, approach: f64) {
        let b = world.boundary_mut();
        match self.drive {
            PlatenDrive::Top => b.set_platen_velocity(1, -approach * self.axis),
            PlatenDrive::Symmetric => {
                let half = 0.5 * approach;
                b.set_platen_velocity(0, half * self.axis);
                b.set_platen_velocity(1, -half * self.axis);
            }
        }
    }

    /// Hold both platens still.
    pub fn stop(&self, world: &mut World) {
        let b = world.boundary_mut();
        b.set_platen_velocity(0, DVec3::ZERO);
        b.set_platen_velocity(1, DVec3::ZERO);
    }
}

/// The radial strain of the lateral skin spheres in the middle half of the height, measured
/// from their radii at the start of the loading stage: −Δρ/ρ0 (negative when the specimen
/// bulges).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RadialGauge {
    /// (sphere, radius from the axis at the reference).
    spheres: Vec<(usize, f64)>,
}

impl RadialGauge {
    /// Skin spheres within a quarter of `height` from mid-height, at their radii now.
    pub fn at_mid_height(world: &World, height: f64) -> RadialGauge {
        let mid = 0.5 * height;
        RadialGauge::of_skin(world, |z| (z - mid).abs() < 0.25 * height)
    }

    /// Every skin sphere, at its radius now: the whole lateral surface's mean.
    pub fn over_skin(world: &World) -> RadialGauge {
        RadialGauge::of_skin(world, |_| true)
    }

    /// The skin spheres whose height `keep` takes, at their radii now.
    fn of_skin(world: &World, keep: impl Fn(f64) -> bool) -> RadialGauge {
        let p = world.particles();
        RadialGauge {
            spheres: (0..p.len())
                .filter(|&i| p.skin[i] && keep(p.pos[i].z))
                .map(|i| (i, p.pos[i].truncate().length()))
                .collect(),
        }
    }

    /// −mean(Δρ/ρ0); 0 without gauge spheres. An ordered reduction: a distributed world's
    /// ranks each read their own spheres (World::ordered_sum).
    pub fn strain(&self, world: &World) -> f64 {
        if self.spheres.is_empty() {
            return 0.0;
        }
        let g = &self.spheres;
        let sum = world.ordered_sum(
            g.len(),
            |k| g[k].0,
            |k, x| (x.truncate().length() - g[k].1) / g[k].1,
        );
        -sum / self.spheres.len() as f64
    }
}
