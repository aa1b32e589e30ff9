//! Checkpoints in pieces (issue 38): under `mpirun` each rank writes its own part of the world
//! — its spheres, the bonds and contacts whose first sphere is its own (the bonds' pairs and
//! constants too, as a rank stores its own bonds only), their spheres' inertias, skin flags,
//! confinement areas and holds (every rank keeps its own alone), their platen springs
//! ([`World::own_piece_values`]) — to `<checkpoint>.<rank>`, and rank 0 the manifest at the
//! checkpoint's own path: the session's state as rank 0 holds it (rig, samples, acoustic
//! emission, the other ranks' spheres out of date) and the pieces' names and ranges. No rank
//! gathers the world to write it, as LAMMPS' `write_restart` with one file a processor and a base
//! file does.
//!
//! [`read`] takes the manifest, reads every piece and puts it back in rank order
//! ([`World::apply_piece`]): the session is whole, the writer's bit for bit, and resumes on any
//! rank count (re-partitioned as it is distributed again) or in one process. Every piece holds
//! the manifest's id (rank 0's clock when it was written, agreed by every rank) and step: a piece
//! left by another checkpoint of the same name is refused with its file named. Each file has the
//! checkpoint's header (magic, version, length, CRC-32) and is written aside and renamed into
//! place; the manifest comes last, once every rank has its piece in place.

use super::checkpoint::{self, CheckpointError};
use super::{Session, SessionState};
use crate::solver::{SPHERE_CONSTANT_VALUES, SphereConstants, World};
use std::path::{Path, PathBuf};

/// A manifest's magic (a whole checkpoint's is `DEMLABCK`).
pub(super) const MANIFEST_MAGIC: &[u8; 8] = b"DEMLABCM";
const PIECE_MAGIC: &[u8; 8] = b"DEMLABCP";

#[derive(serde::Serialize)]
struct ManifestRef<'a> {
    demlab_version: &'a str,
    specimen_origin: &'a str,
    specimen_text: &'a str,
    id: u64,
    pieces: Vec<PieceRef>,
    state: &'a SessionState,
}

#[derive(serde::Deserialize)]
struct Manifest {
    demlab_version: String,
    specimen_origin: String,
    specimen_text: String,
    id: u64,
    pieces: Vec<PieceRef>,
    state: SessionState,
}

/// A piece as the manifest names it: its file (beside the manifest) and its spheres.
#[derive(serde::Serialize, serde::Deserialize)]
struct PieceRef {
    file: String,
    spheres: [u64; 2],
}

/// What a piece begins with: enough to check it and to read its bonds (the histories, which
/// come after, are not decoded by a reader of the bonds alone).
#[derive(serde::Serialize, serde::Deserialize)]
struct PieceHead {
    id: u64,
    step: u64,
    rank: u32,
    ranks: u32,
    spheres: [u64; 2],
    /// The pairs of the bonds whose first sphere is one of the piece's, and their constants
    /// (d0, Ā, C_n): a rank stores only its own bonds' while it steps, so the manifest's copy
    /// of the world has none, and the pieces in rank order are the bond list.
    bond_pairs: Vec<[u32; 2]>,
    bond_constants: Vec<[f64; 3]>,
    /// The piece's spheres' inertias, skin flags, confinement areas and holds
    /// ([`World::own_sphere_constants`]): every rank keeps its own alone, rank 0 too.
    sphere_constants: Vec<f64>,
}

/// A piece as a rank writes it: its head, then its values streamed from the world.
#[derive(serde::Serialize)]
struct PieceOut<'a> {
    head: PieceHead,
    values: crate::solver::PieceValues<'a>,
}

/// A piece: its head, then its values (postcard writes a struct's fields in order, nested or
/// not, so the head is the piece's first bytes).
#[derive(serde::Serialize, serde::Deserialize)]
struct Piece {
    head: PieceHead,
    values: Vec<f64>,
}

/// Rank `rank`'s piece of the checkpoint at `path`: `<path>.<rank>`.
fn piece_path(path: &Path, rank: usize) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{rank}"));
    path.with_file_name(name)
}

fn name_of(path: &Path) -> String {
    path.file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned()
}

/// Write `session`'s checkpoint at `path` as a manifest and one piece a rank: a collective,
/// every rank of the distributed world calls it at the same step (in one process it writes one
/// piece and the manifest). Returns the bytes this rank wrote. A rank that fails says why; the
/// others say which rank failed, and no manifest is written.
pub fn write(path: &Path, session: &Session) -> Result<u64, CheckpointError> {
    let world = session.world();
    let (rank, ranks) = world.rank();
    let clock = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(1, |d| d.as_nanos() as u64);
    let id = world.max_over_ranks(if rank == 0 { clock } else { 0 });
    let own = world.owned_spheres();
    let (bond_pairs, bond_constants) = world.own_bond_topology();
    let piece = PieceOut {
        head: PieceHead {
            id,
            step: world.step_count(),
            rank: rank as u32,
            ranks: ranks as u32,
            spheres: [own.start as u64, own.end as u64],
            bond_pairs,
            bond_constants,
            sphere_constants: world.own_sphere_constants(),
        },
        values: world.own_piece_values(),
    };
    let mine = checkpoint::write_streamed(&piece_path(path, rank), PIECE_MAGIC, &piece);
    agree(world, path, rank, mine.is_err())?;
    let mut written = mine?;
    if rank == 0 {
        let pieces = (0..ranks)
            .map(|r| {
                let s = world.spheres_of_rank(r);
                PieceRef {
                    file: name_of(&piece_path(path, r)),
                    spheres: [s.start as u64, s.end as u64],
                }
            })
            .collect();
        let manifest = ManifestRef {
            demlab_version: env!("CARGO_PKG_VERSION"),
            specimen_origin: session.specimen.origin(),
            specimen_text: session.specimen.text(),
            id,
            pieces,
            state: session.state(),
        };
        // The bonds are the pieces' (each rank's own): the manifest holds none of them.
        let result = crate::solver::without_bonds(|| {
            checkpoint::write_streamed(path, MANIFEST_MAGIC, &manifest)
        });
        agree(world, path, 0, result.is_err())?;
        written += result?;
    } else {
        agree(world, path, 0, false)?;
    }
    Ok(written)
}

/// Whether every rank succeeded (a collective): `Ok` if none failed, this rank's own error left
/// to the caller, another rank's named.
fn agree(world: &World, path: &Path, rank: usize, failed: bool) -> Result<(), CheckpointError> {
    // The lowest failing rank: every rank sends ranks − rank if it failed.
    let (_, ranks) = world.rank();
    let worst = world.max_over_ranks(if failed { (ranks - rank) as u64 } else { 0 });
    if worst == 0 || failed {
        return Ok(());
    }
    Err(CheckpointError::OtherRank {
        path: path.display().to_string(),
        rank: ranks - worst as usize,
    })
}

/// Read the checkpoint whose manifest is `bytes` (read from `path`) and its pieces beside it;
/// with `part` = (rank, ranks), the world as that rank of a distributed run stores it (every
/// bond's pair, the bonds it evaluates alone: [`World::new_for_rank`]), to be distributed over
/// an exchange of that rank and count. The pieces are read one at a time, twice (their bonds'
/// pairs first, then their histories), so no rank holds them all at once.
pub(super) fn read(
    path: &Path,
    bytes: &[u8],
    part: Option<(usize, usize)>,
) -> Result<checkpoint::Checkpoint, CheckpointError> {
    let name = path.display().to_string();
    let payload = checkpoint::unframe(bytes, MANIFEST_MAGIC, &name)?;
    let mut manifest: Manifest = checkpoint::decode(payload, &name)?;
    let step = manifest.state.step();
    let ranks = manifest.pieces.len();
    // The pieces tile the spheres in order, so every sphere is put back once.
    let spheres = manifest.state.world.sphere_count() as u64;
    let mut next = 0;
    for p in &manifest.pieces {
        if p.spheres[0] != next || p.spheres[1] < p.spheres[0] {
            return Err(CheckpointError::Decode {
                path: name,
                message: format!("its pieces do not cover the spheres in order (at sphere {next})"),
            });
        }
        next = p.spheres[1];
    }
    if next != spheres {
        return Err(CheckpointError::Decode {
            path: name,
            message: format!("its pieces cover {next} of its {spheres} spheres"),
        });
    }
    // A piece's file, checked against the manifest (its id, step, rank and spheres).
    let check = |r: usize, head: &PieceHead| {
        let (id, at, of, its) = (head.id, head.step, (head.rank, head.ranks), head.spheres);
        let p = &manifest.pieces[r];
        let piece_name = path.with_file_name(&p.file).display().to_string();
        let refuse = |message: String| CheckpointError::Decode {
            path: piece_name.clone(),
            message,
        };
        if id != manifest.id || at != step {
            return Err(refuse(format!(
                "a piece of another checkpoint (step {at}, the manifest {name} is at step {step})"
            )));
        }
        if of.0 as usize != r || of.1 as usize != ranks || its != p.spheres {
            return Err(refuse(format!(
                "rank {} of {} with spheres {its:?}, where the manifest names rank {r} of {ranks} \
                 with {:?}",
                of.0, of.1, p.spheres
            )));
        }
        Ok(piece_name)
    };
    let file = |r: usize| path.with_file_name(&manifest.pieces[r].file);
    // The bond list is the pieces' bonds in rank order (each piece's are those of its spheres);
    // a rank keeps the constants of the bonds it stores only.
    let decode_error = |path: &str| {
        let path = path.to_string();
        move |message| CheckpointError::Decode { path, message }
    };
    let mut bonds = BondList::new(spheres as usize, part);
    let mut sphere_constants = SphereConstants::default();
    for r in 0..ranks {
        let p: PieceHead = checkpoint::read_streamed(&file(r), PIECE_MAGIC)?;
        let piece_name = check(r, &p)?;
        bonds
            .extend(&p.bond_pairs, &p.bond_constants)
            .map_err(decode_error(&piece_name))?;
        let count = (p.spheres[1] - p.spheres[0]) as usize;
        if p.sphere_constants.len() != SPHERE_CONSTANT_VALUES * count {
            return Err(decode_error(&piece_name)(format!(
                "{} values of its {count} spheres' constants",
                p.sphere_constants.len()
            )));
        }
        sphere_constants
            .extend(&p.sphere_constants)
            .map_err(decode_error(&piece_name))?;
    }
    let (pairs, constants) = bonds.into_parts();
    let world = &mut manifest.state.world;
    world
        .replace_bonds(pairs, constants, part)
        .map_err(decode_error(&name))?;
    world
        .set_sphere_constants(sphere_constants)
        .map_err(decode_error(&name))?;
    for r in 0..ranks {
        let piece: Piece = checkpoint::read_streamed(&file(r), PIECE_MAGIC)?;
        let piece_name = check(r, &piece.head)?;
        let range = piece.head.spheres[0] as usize..piece.head.spheres[1] as usize;
        world
            .apply_piece(range, &piece.values)
            .map_err(decode_error(&piece_name))?;
    }
    Ok(checkpoint::Checkpoint {
        demlab_version: manifest.demlab_version,
        specimen_origin: manifest.specimen_origin,
        specimen_text: manifest.specimen_text,
        state: manifest.state,
    })
}

/// Every bond's pair, in order, and the constants of those a rank stores (all of them for a
/// whole world), gathered piece by piece.
struct BondList {
    /// The spheres of the rank the world is read for (all of them for a whole world).
    own: std::ops::Range<usize>,
    pairs: Vec<[u32; 2]>,
    constants: Vec<[f64; 3]>,
}

impl BondList {
    fn new(spheres: usize, part: Option<(usize, usize)>) -> BondList {
        let own = part.map_or(0..spheres, |(rank, ranks)| {
            spheres * rank / ranks..spheres * (rank + 1) / ranks
        });
        BondList {
            own,
            pairs: Vec::new(),
            constants: Vec::new(),
        }
    }

    fn extend(&mut self, pairs: &[[u32; 2]], constants: &[[f64; 3]]) -> Result<(), String> {
        if pairs.len() != constants.len() {
            return Err(format!(
                "{} bonds with {} constants",
                pairs.len(),
                constants.len()
            ));
        }
        for (&[i, j], &c) in pairs.iter().zip(constants) {
            // The rank's own bonds (first sphere its own) and its extras (second its own, first
            // below): the bonds it evaluates, in the list's order.
            let (i, j) = (i as usize, j as usize);
            if self.own.contains(&i) || (self.own.contains(&j) && i < self.own.start) {
                self.constants.push(c);
            }
        }
        self.pairs.extend_from_slice(pairs);
        Ok(())
    }

    fn into_parts(self) -> (Vec<[u32; 2]>, Vec<[f64; 3]>) {
        (self.pairs, self.constants)
    }
}
