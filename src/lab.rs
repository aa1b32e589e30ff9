//! Test rigs of the paper's §10: boundary conditions and measurements around a [`World`].
//!
//! Conventions: the cylinder axis is z; the BTS disc lies in the x–y plane (thickness along z)
//! and is loaded along y, so the splitting opens in x (Fig. 21). Stresses and strains are
//! positive in compression (rock mechanics): axial strain is the platen approach over the
//! initial height, radial strain is −Δρ/ρ0 of the skin spheres near mid-height (negative when
//! the specimen bulges), volumetric strain is ε_a + 2ε_r.

use crate::specimen::{Specimen, TestKind};
use crate::world::{CylinderWall, PlaneWall, World};
use glam::DVec3;
use std::f64::consts::PI;

/// Where in its loading programme a rig is.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Stage {
    /// Stage (a) of §10.1.1: confinement raised hydrostatically, platens servo-controlled.
    Hydrostatic,
    /// Stage (b): top platen driven at constant speed, confinement held.
    Loading,
    /// An unload–reload cycle: the platen backs off until the deviatoric stress falls to the
    /// cycle's target.
    Unloading,
    Done,
}

/// One row of the time series.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Sample {
    pub step: u64,
    pub time_s: f64,
    pub axial_strain: f64,
    pub radial_strain: f64,
    pub volumetric_strain: f64,
    pub axial_stress_mpa: f64,
    pub deviatoric_stress_mpa: f64,
    pub confinement_mpa: f64,
    /// USC: radial stress the wall carries [MPa].
    pub lateral_stress_mpa: f64,
    /// BTS: platen load [N].
    pub bts_load_n: f64,
    /// BTS: σ_t = 2P/(π·D·t) [MPa].
    pub bts_stress_mpa: f64,
    pub broken_tension: usize,
    pub broken_shear: usize,
    /// Frictional contacts in touch between spheres that were never bonded: the contacts a
    /// compaction creates as pores close (§4.3, Eq. 45).
    pub contacts: usize,
}

impl Sample {
    pub const CSV_HEADER: &'static str = "step,time_s,axial_strain,radial_strain,volumetric_strain,\
axial_stress_mpa,deviatoric_stress_mpa,confinement_mpa,lateral_stress_mpa,bts_load_n,\
bts_stress_mpa,broken_tension,broken_shear,contacts";

    pub fn csv_row(&self) -> String {
        format!(
            "{},{:.6e},{:.6e},{:.6e},{:.6e},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{},{}",
            self.step,
            self.time_s,
            self.axial_strain,
            self.radial_strain,
            self.volumetric_strain,
            self.axial_stress_mpa,
            self.deviatoric_stress_mpa,
            self.confinement_mpa,
            self.lateral_stress_mpa,
            self.bts_load_n,
            self.bts_stress_mpa,
            self.broken_tension,
            self.broken_shear,
            self.contacts
        )
    }

    /// The stress the test is about: σ_t for BTS, the axial stress otherwise [MPa].
    /// USC: axial minus lateral stress, the "differential stress" of Fig. 13 [MPa].
    pub fn differential_stress_mpa(&self) -> f64 {
        self.axial_stress_mpa - self.lateral_stress_mpa
    }

    pub fn test_stress_mpa(&self, kind: TestKind) -> f64 {
        if kind == TestKind::Bts {
            self.bts_stress_mpa
        } else {
            self.axial_stress_mpa
        }
    }
}

/// A test rig: platens (index 0 the fixed bottom, 1 the driven top), an optional confining
/// pressure on the skin, an optional cylinder wall (USC).
#[derive(Clone, Debug)]
pub struct Rig {
    pub kind: TestKind,
    pub stage: Stage,
    /// Loading axis: z for cylinders, y for the BTS disc.
    axis: DVec3,
    /// Initial platen gap (height, or diameter for BTS) [m].
    pub initial_length: f64,
    /// Loaded section π·R² (cylinders) [m²].
    pub section: f64,
    pub diameter: f64,
    pub thickness: f64,
    /// Target confining pressure [Pa].
    pub confinement: f64,
    /// Driven platen speed [m/s].
    pub platen_speed: f64,
    /// Duration of the hydrostatic ramp [s].
    ramp_time: f64,
    /// Duration over which the platen accelerates to its speed [s].
    accel_time: f64,
    stage_start_time: f64,
    /// Platen gap and skin radii at the start of stage (b).
    reference_length: f64,
    reference_radial: Vec<(usize, f64)>,
    young_modulus: f64,
    max_axial_strain: f64,
    stop_fraction: f64,
    cycles: Vec<(f64, f64)>,
    next_cycle: usize,
    pub peak_stress_mpa: f64,
    pub strain_at_peak: f64,
    /// Factor by which the skin's π r² areas were scaled to make their sum the lateral area.
    pub confinement_area_factor: f64,
}

impl Rig {
    /// Build the rig of `spec` around `world` and place its walls.
    pub fn new(spec: &Specimen, world: &mut World) -> Rig {
        let kind = spec.test();
        let p = &world.particles;
        let axis = if kind == TestKind::Bts {
            DVec3::Y
        } else {
            DVec3::Z
        };
        let lo = (0..p.len())
            .map(|i| p.pos[i].dot(axis) - p.radius[i])
            .fold(f64::INFINITY, f64::min);
        let hi = (0..p.len())
            .map(|i| p.pos[i].dot(axis) + p.radius[i])
            .fold(f64::NEG_INFINITY, f64::max);
        let friction = spec.file.loading.platen_friction;
        world.planes = vec![
            PlaneWall {
                point: axis * lo,
                normal: axis,
                velocity: DVec3::ZERO,
                friction,
            },
            PlaneWall {
                point: axis * hi,
                normal: -axis,
                velocity: DVec3::ZERO,
                friction,
            },
        ];
        let env = spec.envelope;
        if kind == TestKind::Usc {
            world.cylinder = Some(CylinderWall {
                center: DVec3::ZERO,
                radius: env.radius,
            });
        }
        // Confinement: π r_i² p_c on each skin sphere (§10.1.1), scaled so that the areas add
        // up to the lateral area the pressure acts on; or each sphere's tributary area.
        let mut factor = 0.0;
        if spec.confinement > 0.0 {
            let areas = if spec.file.loading.confinement_transfer == "voronoi" {
                tributary_areas(&p.pos, &p.skin, env.radius, env.height)
            } else {
                (0..p.len())
                    .map(|i| {
                        if p.skin[i] {
                            PI * p.radius[i] * p.radius[i]
                        } else {
                            0.0
                        }
                    })
                    .collect()
            };
            let raw: f64 = areas.iter().sum();
            factor = env.lateral_area() / raw;
            for (slot, a) in world.confinement_area.iter_mut().zip(&areas) {
                *slot = factor * a;
            }
        }
        let initial_length = hi - lo;
        let wave_speed = (spec.law.young_modulus / spec.density).sqrt();
        let transit = initial_length / wave_speed;
        let loading = &spec.file.loading;
        let platen_speed = loading.axial_strain_rate_per_s * initial_length;
        let stage = if spec.confinement > 0.0 {
            Stage::Hydrostatic
        } else {
            Stage::Loading
        };
        let mut rig = Rig {
            kind,
            stage,
            axis,
            initial_length,
            section: PI * env.radius * env.radius,
            diameter: 2.0 * env.radius,
            thickness: env.height,
            confinement: spec.confinement,
            platen_speed,
            ramp_time: 30.0 * transit,
            accel_time: 5.0 * transit,
            stage_start_time: 0.0,
            reference_length: initial_length,
            reference_radial: Vec::new(),
            young_modulus: spec.law.young_modulus,
            max_axial_strain: loading.max_axial_strain,
            stop_fraction: loading.stop_below_peak_fraction,
            cycles: loading
                .cycles
                .iter()
                .map(|c| (c.unload_at_axial_strain, c.unload_to_deviatoric_mpa))
                .collect(),
            next_cycle: 0,
            peak_stress_mpa: 0.0,
            strain_at_peak: 0.0,
            confinement_area_factor: factor,
        };
        rig.set_reference(world);
        rig
    }

    fn set_reference(&mut self, world: &World) {
        self.reference_length = self.platen_gap(world);
        self.stage_start_time = world.time;
        let p = &world.particles;
        let mid = 0.5 * self.thickness;
        self.reference_radial = (0..p.len())
            .filter(|&i| {
                self.kind != TestKind::Bts
                    && p.skin[i]
                    && (p.pos[i].z - mid).abs() < 0.25 * self.thickness
            })
            .map(|i| (i, p.pos[i].truncate().length()))
            .collect();
    }

    fn platen_gap(&self, world: &World) -> f64 {
        (world.planes[1].point - world.planes[0].point).dot(self.axis)
    }

    /// Compressive force on the platens, the mean of both [N].
    fn platen_load(&self, world: &World) -> f64 {
        let r = &world.reactions;
        0.5 * (-r.plane_force[0].dot(self.axis) + r.plane_force[1].dot(self.axis))
    }

    fn axial_stress(&self, world: &World) -> f64 {
        self.platen_load(world) / self.section
    }

    /// Set the walls and the confinement for the next step.
    pub fn drive(&mut self, world: &mut World) {
        let t = world.time - self.stage_start_time;
        match self.stage {
            Stage::Hydrostatic => {
                let target = self.confinement * (t / self.ramp_time).min(1.0);
                world.confining_pressure = target;
                // Servo: close the gap between axial stress and confinement with a time
                // constant of a tenth of the ramp.
                let error = target - self.axial_stress(world);
                let gain = self.initial_length / (self.young_modulus * 0.1 * self.ramp_time);
                let v = (gain * error).clamp(-self.platen_speed, self.platen_speed);
                world.planes[1].velocity = -v * self.axis;
                if t > self.ramp_time && error.abs() < 0.02 * self.confinement {
                    self.stage = Stage::Loading;
                    self.set_reference(world);
                }
            }
            Stage::Loading => {
                world.confining_pressure = self.confinement;
                let ramp = (t / self.accel_time).min(1.0);
                world.planes[1].velocity = -self.platen_speed * ramp * self.axis;
            }
            Stage::Unloading => {
                world.confining_pressure = self.confinement;
                world.planes[1].velocity = self.platen_speed * self.axis;
            }
            Stage::Done => {
                world.planes[1].velocity = DVec3::ZERO;
            }
        }
    }

    /// Measure the state after a step, and advance the programme.
    pub fn measure(&mut self, world: &World) -> Sample {
        let load = self.platen_load(world);
        let gap = self.platen_gap(world);
        let axial_strain = if self.stage == Stage::Hydrostatic {
            0.0
        } else {
            (self.reference_length - gap) / self.initial_length
        };
        let p = &world.particles;
        let radial_strain = if self.reference_radial.is_empty() || self.stage == Stage::Hydrostatic
        {
            0.0
        } else {
            let sum: f64 = self
                .reference_radial
                .iter()
                .map(|&(i, r0)| (p.pos[i].truncate().length() - r0) / r0)
                .sum();
            -sum / self.reference_radial.len() as f64
        };
        let (bt, bs) = world.bonds.broken_counts();
        let axial_stress = load / self.section;
        let mut s = Sample {
            step: world.step_count,
            time_s: world.time,
            axial_strain,
            radial_strain,
            volumetric_strain: axial_strain + 2.0 * radial_strain,
            axial_stress_mpa: axial_stress / 1e6,
            deviatoric_stress_mpa: (axial_stress - world.confining_pressure) / 1e6,
            confinement_mpa: world.confining_pressure / 1e6,
            broken_tension: bt,
            broken_shear: bs,
            contacts: world.touching_contacts(),
            ..Sample::default()
        };
        if let Some(cyl) = world.cylinder {
            s.lateral_stress_mpa =
                world.reactions.cylinder_radial / (2.0 * PI * cyl.radius * gap) / 1e6;
        }
        if self.kind == TestKind::Bts {
            s.bts_load_n = load;
            s.bts_stress_mpa = 2.0 * load / (PI * self.diameter * self.thickness) / 1e6;
            s.axial_stress_mpa = 0.0;
            s.deviatoric_stress_mpa = 0.0;
        }
        self.advance(&s);
        s
    }

    fn advance(&mut self, s: &Sample) {
        let stress = s.test_stress_mpa(self.kind);
        if matches!(self.stage, Stage::Loading) && stress > self.peak_stress_mpa {
            self.peak_stress_mpa = stress;
            self.strain_at_peak = s.axial_strain;
        }
        match self.stage {
            Stage::Loading => {
                let past_peak = self.cycles.is_empty()
                    && self.peak_stress_mpa > 0.0
                    && stress < self.stop_fraction * self.peak_stress_mpa
                    && s.axial_strain > 1.2 * self.strain_at_peak;
                if s.axial_strain >= self.max_axial_strain || past_peak {
                    self.stage = Stage::Done;
                } else if let Some(&(at, _)) = self.cycles.get(self.next_cycle)
                    && s.axial_strain >= at
                {
                    self.stage = Stage::Unloading;
                }
            }
            Stage::Unloading => {
                let (_, to) = self.cycles[self.next_cycle];
                if s.deviatoric_stress_mpa <= to {
                    self.next_cycle += 1;
                    self.stage = Stage::Loading;
                }
            }
            Stage::Hydrostatic | Stage::Done => {}
        }
    }

    /// Loading axis: z for cylinders, y for the BTS disc.
    pub fn axis(&self) -> DVec3 {
        self.axis
    }

    pub fn finished(&self) -> bool {
        self.stage == Stage::Done
    }
}

/// End figures of a test (issue fields; BTS: the peak is σ_t).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Summary {
    pub specimen: String,
    pub test: String,
    pub peak_stress_mpa: f64,
    pub strain_at_peak: f64,
    pub young_modulus_gpa: Option<f64>,
    pub poisson_ratio: Option<f64>,
    pub broken_bonds_tension: usize,
    pub broken_bonds_shear: usize,
    pub bonds: usize,
    pub spheres: usize,
    pub steps: u64,
    pub dt_s: f64,
    pub wall_s: f64,
    pub alpha: f64,
    /// How α was set: "Eq. 22", "fixed …" or "calibrated on E0".
    pub alpha_mode: String,
    pub porosity: f64,
    pub coordination: f64,
    pub confinement_mpa: f64,
    pub confinement_area_factor: f64,
    pub finished: bool,
    pub stopped_reason: Option<String>,
}

/// One inclination bin of the bond orientation study: the interface stresses that the paper's
/// Fig. 11 plots against the angle of the contact normal (§9).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct OrientationBin {
    /// Bin centre: angle between the bond normal and the plane normal to the loading axis [°]
    /// (0 across the load, 90 along it).
    pub inclination_deg: f64,
    /// Bonds in the bin (intact and broken: a broken bond still carries compression).
    pub bonds: usize,
    /// Mean normal stress F_n/Ā (Eq. 20) over the bin, compression positive [MPa].
    pub normal_stress_mpa: f64,
    /// Mean shear stress |F_s|/Ā (Eq. 31) over the bin [MPa].
    pub shear_stress_mpa: f64,
}

/// Mean interface stresses of the bonds binned by inclination to the loading axis in
/// `bins` equal bins over 0–90° (the micro–macro study of §9, Fig. 11). Divided by the
/// specimen's axial stress, the normal stress of the bins near 90° is the paper's ratio
/// r = σ_nc/σ_a, which it found to be 0.55–0.65 in its UCS and triaxial tests on cement.
/// Summed in bond order on one thread: the same for any thread count.
pub fn orientation_study(world: &World, axis: DVec3, bins: usize) -> Vec<OrientationBin> {
    let bins = bins.max(1);
    let width = 90.0 / bins as f64;
    let mut out: Vec<OrientationBin> = (0..bins)
        .map(|k| OrientationBin {
            inclination_deg: (k as f64 + 0.5) * width,
            ..OrientationBin::default()
        })
        .collect();
    let pos = &world.particles.pos;
    let b = &world.bonds;
    for (k, &[i, j]) in b.pairs.iter().enumerate() {
        let d = pos[j as usize] - pos[i as usize];
        let len = d.length();
        if len == 0.0 {
            continue;
        }
        let n = d / len;
        let inclination = n.dot(axis).abs().min(1.0).asin().to_degrees();
        let bin = ((inclination / width) as usize).min(bins - 1);
        let f = b.force[k];
        // The force on i is f_n·n + f_s with f_n > 0 in tension (law.rs conventions).
        let normal = f.dot(n);
        let area = b.geom[k].area;
        let o = &mut out[bin];
        o.bonds += 1;
        o.normal_stress_mpa += -normal / area / 1e6;
        o.shear_stress_mpa += (f - normal * n).length() / area / 1e6;
    }
    for o in &mut out {
        if o.bonds > 0 {
            o.normal_stress_mpa /= o.bonds as f64;
            o.shear_stress_mpa /= o.bonds as f64;
        }
    }
    out
}

/// Secant modulus and Poisson ratio between 20 % and 50 % of the peak on the loading branch
/// before the peak. Returns (E [Pa], ν).
pub fn secant_elastic(samples: &[Sample], kind: TestKind, peak: f64) -> (Option<f64>, Option<f64>) {
    if kind == TestKind::Bts || peak <= 0.0 {
        return (None, None);
    }
    let loading: Vec<&Sample> = samples.iter().filter(|s| s.axial_strain > 0.0).collect();
    let at = |level: f64| -> Option<(f64, f64)> {
        let mut prev: Option<&Sample> = None;
        for s in &loading {
            if s.deviatoric_stress_mpa >= level {
                let (e0, r0, q0) = match prev {
                    Some(p) => (p.axial_strain, p.radial_strain, p.deviatoric_stress_mpa),
                    None => (0.0, 0.0, 0.0),
                };
                let w = if s.deviatoric_stress_mpa > q0 {
                    (level - q0) / (s.deviatoric_stress_mpa - q0)
                } else {
                    1.0
                };
                return Some((
                    e0 + w * (s.axial_strain - e0),
                    r0 + w * (s.radial_strain - r0),
                ));
            }
            prev = Some(s);
        }
        None
    };
    let q_peak = loading
        .iter()
        .map(|s| s.deviatoric_stress_mpa)
        .fold(0.0, f64::max);
    let (lo, hi) = (0.2 * q_peak, 0.5 * q_peak);
    match (at(lo), at(hi)) {
        (Some((ea, ra)), Some((eb, rb))) if eb > ea => {
            let e = (hi - lo) * 1e6 / (eb - ea);
            let nu = -(rb - ra) / (eb - ea);
            (Some(e), Some(nu))
        }
        _ => (None, None),
    }
}

/// Tributary area of each skin sphere on the lateral surface of a cylinder (radius `radius`,
/// height `height`, axis z through the origin): the surface, unrolled to (R·θ, z), is sampled
/// on a fine grid and every sample is given to the nearest skin sphere centre (a discrete
/// Voronoi tessellation, periodic in θ). Non-skin spheres get 0. The areas add up to the
/// lateral area to the grid's resolution.
pub fn tributary_areas(pos: &[DVec3], skin: &[bool], radius: f64, height: f64) -> Vec<f64> {
    let circumference = 2.0 * PI * radius;
    let skin_ids: Vec<usize> = (0..pos.len()).filter(|&i| skin[i]).collect();
    let mut areas = vec![0.0; pos.len()];
    if skin_ids.is_empty() {
        return areas;
    }
    // Unrolled coordinates of the skin centres.
    let uv: Vec<(f64, f64)> = skin_ids
        .iter()
        .map(|&i| {
            let theta = pos[i].y.atan2(pos[i].x).rem_euclid(2.0 * PI);
            (theta * radius, pos[i].z)
        })
        .collect();
    // A bucket grid over the unrolled surface with about one centre per bucket.
    let nb = (skin_ids.len() as f64).sqrt().max(1.0);
    let bu = ((nb * (circumference / height).sqrt()).ceil() as usize).max(1);
    let bv = ((nb * (height / circumference).sqrt()).ceil() as usize).max(1);
    let (du, dv) = (circumference / bu as f64, height / bv as f64);
    let mut buckets = vec![Vec::new(); bu * bv];
    for (k, &(u, v)) in uv.iter().enumerate() {
        let a = ((u / du) as usize).min(bu - 1);
        let b = ((v / dv).max(0.0) as usize).min(bv - 1);
        buckets[b * bu + a].push(k);
    }
    // Samples: about 64 per skin sphere.
    let (nu, nv) = ((8 * bu).max(64), (8 * bv).max(32));
    let cell_area = circumference / nu as f64 * (height / nv as f64);
    for iv in 0..nv {
        let v = (iv as f64 + 0.5) * height / nv as f64;
        for iu in 0..nu {
            let u = (iu as f64 + 0.5) * circumference / nu as f64;
            let (a0, b0) = (
                ((u / du) as usize).min(bu - 1),
                ((v / dv) as usize).min(bv - 1),
            );
            let mut best = (f64::INFINITY, usize::MAX);
            // Search rings of buckets until the nearest found is closer than the ring.
            for ring in 0..=bu.max(bv) {
                for db in -(ring as i64)..=(ring as i64) {
                    for da in -(ring as i64)..=(ring as i64) {
                        if db.unsigned_abs().max(da.unsigned_abs()) as usize != ring {
                            continue;
                        }
                        let b = b0 as i64 + db;
                        if b < 0 || b >= bv as i64 {
                            continue;
                        }
                        let a = (a0 as i64 + da).rem_euclid(bu as i64) as usize;
                        for &k in &buckets[b as usize * bu + a] {
                            let mut dx = (uv[k].0 - u).abs();
                            dx = dx.min(circumference - dx);
                            let d2 = dx * dx + (uv[k].1 - v) * (uv[k].1 - v);
                            if d2 < best.0 || (d2 == best.0 && k < best.1) {
                                best = (d2, k);
                            }
                        }
                    }
                }
                let reach = ring as f64 * du.min(dv);
                if best.1 != usize::MAX && best.0.sqrt() <= reach {
                    break;
                }
            }
            if best.1 != usize::MAX {
                areas[skin_ids[best.1]] += cell_area;
            }
        }
    }
    areas
}
