//! A distributed run's ParaView files in pieces (issue 38): each rank writes the layers of its
//! own spheres and bonds, rank 0 the parallel PolyData file (`.pvtp`) that names the pieces, as
//! LAMMPS' and LIGGGHTS' VTK dumps do, so no rank writes (or needs) the whole specimen.

use super::{Array, PolyData};
use crate::solver::World;
use std::ops::Range;
use std::path::Path;

/// What one file of a frame holds: the whole world in one process; in a distributed run the
/// rank's own spheres and its own bonds (those whose first sphere is its own), each bond in
/// exactly one piece. The acoustic-emission events and the walls are rank 0's piece.
#[derive(Clone, Debug)]
pub(super) struct Part {
    pub(super) rank: usize,
    pub(super) ranks: usize,
    pub(super) spheres: Range<usize>,
    pub(super) bonds: Range<usize>,
}

impl Part {
    pub(super) fn of(world: &World) -> Part {
        let (rank, ranks) = world.rank();
        Part {
            rank,
            ranks,
            spheres: world.owned_spheres(),
            bonds: world.owned_bonds(),
        }
    }
}

/// The `<PDataArray>` line of an array, as VTK's parallel readers expect it declared.
fn declare(a: &Array) -> String {
    let comps = if a.components > 1 {
        format!(" NumberOfComponents=\"{}\"", a.components)
    } else {
        String::new()
    };
    format!(
        "<PDataArray type=\"{}\" Name=\"{}\"{comps}/>\n",
        a.kind, a.name
    )
}

/// Write `path`, the parallel PolyData of the `pieces` (file names beside it), declaring the
/// arrays of `data` (every piece has the same arrays).
pub(super) fn write_parallel(
    data: &PolyData,
    path: &Path,
    pieces: &[String],
) -> std::io::Result<()> {
    let mut xml = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PPolyData\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PPolyData GhostLevel=\"0\">\n",
    );
    xml += "<PPointData>\n";
    for a in &data.point_data {
        xml += &declare(a);
    }
    xml += "</PPointData>\n<PCellData>\n";
    for a in &data.cell_data {
        xml += &declare(a);
    }
    xml += "</PCellData>\n<PPoints>\n<PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n</PPoints>\n";
    for p in pieces {
        xml += &format!("<Piece Source=\"{p}\"/>\n");
    }
    xml += "</PPolyData>\n</VTKFile>\n";
    // Written aside and renamed, so a reader never sees half a file.
    let tmp = path.with_extension("pvtp.tmp");
    std::fs::write(&tmp, xml)?;
    std::fs::rename(tmp, path)
}
