//! The lab tests demlab knows, one entry a rig, as a LAMMPS style registers itself with one
//! macro line: the rig (its file in `lab::rigs` and its type) and, for each test it runs, the
//! keyword a specimen file's `test` takes with its aliases, the label reports use, the
//! envelope the packer fills, whether it takes a confining pressure, and the reference
//! quantities (besides the peak) it measures.
//!
//! [`lab_tests!`] hands the list to a macro of the caller's (an X-macro), so each layer makes
//! what it needs of it without naming the other: `input::schema` makes `TestKind` (the
//! keywords, labels, shapes and quantities), `lab::rigs` the rig list `AnyRig`, its
//! constructor and each test's profile. A new lab test is its rig file, its specimen files
//! and one line here. Append new rigs at the end: a rig's place in the list is its tag in a
//! checkpoint.

macro_rules! lab_tests {
    ($then:ident) => {
        $then! {
            Compression(compression::CompressionRig) {
                /// Uniaxial compressive strength: platens, optional jacket pressure (§10.1.1).
                Ucs "ucs" ["UCS"] "UCS" Cylinder confinement: true [YoungModulusGpa, PoissonRatio],
                /// Hydrostatic confinement, then axial loading at constant confinement (§10.1.1).
                Triaxial "triaxial" [] "triaxial" Cylinder confinement: true [YoungModulusGpa, PoissonRatio],
            };
            UniaxialStrain(uniaxial_strain::UniaxialStrainRig) {
                /// Uniaxial strain compaction: a rigid smooth wall prevents radial strain (§10.1.2).
                Usc "usc" ["USC"] "USC" Cylinder confinement: false [YoungModulusGpa, PoissonRatio, UscPlateauMpa],
            };
            Brazilian(brazilian::BrazilianRig) {
                /// Brazilian tensile strength: a disc loaded across a diameter (§10.1.3).
                Bts "bts" ["BTS"] "BTS" Disc confinement: false [],
            };
            DirectTension(direct_tension::DirectTensionRig) {
                /// Direct tension: a cylinder pulled apart by platens glued to its ends (ISRM).
                DirectTension "direct-tension" ["dtt"] "direct tension" Cylinder confinement: false [YoungModulusGpa, PoissonRatio],
                /// Compression between glued platens: the ends neither slide nor turn (a bonded-particle benchmark's loading).
                GluedCompression "glued-compression" [] "glued-ends compression" Cylinder confinement: false [YoungModulusGpa, PoissonRatio],
            };
        }
    };
}
pub(crate) use lab_tests;
