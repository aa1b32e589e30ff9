//! A range of spheres' state as values: their x, u̇, ω and place at the last contact refresh,
//! the bonds whose first sphere lies there (their histories, forces and torque units), the
//! contact candidates whose first sphere lies there (pairs, constants and histories: a rank of
//! a distributed world holds only the candidates of its own spheres, so the values make the
//! list) and their platen springs. What a rank sends in a synchronisation
//! ([`World::synchronise`]) and what it writes as its piece of a checkpoint
//! ([`World::own_piece_values`], read back by [`World::apply_piece`] on any rank count: issue
//! 38). f64s travel as they are, so a world put back from its values has the same bits.

use super::bond_storage::BondStorage;
use super::distributed::{SPHERE_VALUES, pieces, read_sphere};
use super::pair_list::BondPairs;
use super::{CHUNK, World};
use crate::model::BondStatus;
use crate::solver::boundary::PlatenSpring;
use crate::solver::contacts::{CONTACT_VALUES, ContactRecords};
use crate::solver::{Bonds, Contacts, Particles};
use glam::DVec3;
use std::ops::Range;

/// Per sphere (x, u̇, ω, the place at the last refresh), bond (state, force, torque unit),
/// platen spring; a contact's are [`CONTACT_VALUES`].
const SPHERE_PART_VALUES: usize = SPHERE_VALUES + 3;
const BOND_VALUES: usize = 15;
const SPRING_VALUES: usize = 5;

/// The pairs (sorted by their first sphere) whose first sphere lies in `spheres`.
fn pairs_of(pairs: &[[u32; 2]], spheres: &Range<usize>) -> Range<usize> {
    pairs.partition_point(|p| (p[0] as usize) < spheres.start)
        ..pairs.partition_point(|p| (p[0] as usize) < spheres.end)
}

/// The state of the spheres `own`, their bonds, contacts and platen springs, onto `out`.
pub(super) fn pack(
    p: &Particles,
    b: &Bonds,
    c: &Contacts,
    springs: &[Vec<PlatenSpring>],
    own: Range<usize>,
    out: &mut Vec<f64>,
) {
    pack_into(p, b, c, springs, own, &mut |v| out.extend_from_slice(v));
}

/// [`pack`]'s values given to `emit` a few at a time, in the same order.
fn pack_into(
    p: &Particles,
    b: &Bonds,
    c: &Contacts,
    springs: &[Vec<PlatenSpring>],
    own: Range<usize>,
    emit: &mut impl FnMut(&[f64]),
) {
    for i in own.clone() {
        // x, u̇, ω (what `push_sphere` writes), then the place the contact refresh measures
        // the move from.
        for v in [p.pos[i], p.vel[i], p.omega[i], c.reference(i)] {
            emit(&v.to_array());
        }
    }
    for k in pairs_of(&b.pairs, &own) {
        let s = &b.state[k];
        emit(&s.shear_disp.to_array());
        emit(&[
            s.plastic_compaction,
            s.damage_normal,
            s.damage_shear,
            s.envelope_shift,
            f64::from(s.broken_step),
            f64::from(s.status as u8),
        ]);
        emit(&b.force[k].to_array());
        emit(&b.torque_unit[k].to_array());
    }
    let candidates = pairs_of(&c.pairs, &own);
    emit(&[candidates.len() as f64]);
    for k in candidates {
        c.emit(k, emit);
    }
    for (chunk, part) in pieces(own) {
        // The springs of `own`'s spheres only: after a step a rank's lists hold just its own
        // spheres', but a synchronised world's hold the whole chunk's.
        let first = chunk * CHUNK;
        let mine = |s: &&PlatenSpring| part.contains(&(first + s.index as usize));
        emit(&[springs[chunk].iter().filter(mine).count() as f64]);
        for s in springs[chunk].iter().filter(mine) {
            emit(&[f64::from(s.index), f64::from(s.platen)]);
            emit(&s.shear.to_array());
        }
    }
}

/// This rank's piece of a checkpoint ([`World::own_piece_values`]): [`pack`]'s values serialised
/// as their sequence without being held, made twice as the file is written (its CRC, then the
/// file).
pub struct PieceValues<'a>(&'a World);

impl serde::Serialize for PieceValues<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let w = self.0;
        let own = w.owned_spheres();
        let (p, b, c, springs) = (
            &w.particles,
            &w.bonds,
            &w.contacts,
            &w.boundary.platen_springs,
        );
        let mut count = 0;
        pack_into(p, b, c, springs, own.clone(), &mut |v| count += v.len());
        let mut seq = s.serialize_seq(Some(count))?;
        let mut failed = None;
        pack_into(p, b, c, springs, own, &mut |v| {
            for x in v {
                if failed.is_none()
                    && let Err(e) = seq.serialize_element(x)
                {
                    failed = Some(e);
                }
            }
        });
        match failed {
            Some(e) => Err(e),
            None => seq.end(),
        }
    }
}

/// The values [`pack`] wrote for the spheres `theirs`, read from `values` at `at` into the
/// arrays (the spheres' own x, u̇, ω and refresh places only if `spheres`) and the contact
/// candidates onto `incoming`; returns where they end. A chunk's platen springs come in sphere
/// order, so the part that starts a chunk starts its list.
///
/// `b` stores every bond, or (`stored`: a rank's storage of its own bonds) those the storage
/// says: the values of a bond it does not store are passed over.
#[allow(clippy::too_many_arguments)]
pub(super) fn unpack(
    p: &mut Particles,
    b: &mut Bonds,
    stored: Option<&BondStorage>,
    ref_pos: &mut [DVec3],
    incoming: &mut ContactRecords,
    springs: &mut [Vec<PlatenSpring>],
    theirs: Range<usize>,
    values: &[f64],
    mut at: usize,
    spheres: bool,
) -> usize {
    let vec3 = |v: &[f64]| DVec3::new(v[0], v[1], v[2]);
    for i in theirs.clone() {
        if spheres {
            read_sphere(&values[at..at + SPHERE_VALUES], p, i);
            ref_pos[i] = vec3(&values[at + SPHERE_VALUES..at + SPHERE_PART_VALUES]);
        }
        at += SPHERE_PART_VALUES;
    }
    let bonds = stored.map_or(BondPairs::List(&b.pairs), |s| BondPairs::Split {
        head: &b.pairs[..s.all_pairs.skip()],
        tail: &s.all_pairs,
    });
    let bonds = bonds.of_spheres(&theirs);
    for g in bonds {
        let k = match stored {
            None => Some(g),
            Some(s) => s.stored_index(g),
        };
        let Some(k) = k else {
            at += BOND_VALUES;
            continue;
        };
        let v = &values[at..at + BOND_VALUES];
        let s = &mut b.state[k];
        s.shear_disp = vec3(&v[0..3]);
        s.plastic_compaction = v[3];
        s.damage_normal = v[4];
        s.damage_shear = v[5];
        s.envelope_shift = v[6];
        s.broken_step = v[7] as u32;
        s.status = match v[8] as u8 {
            1 => BondStatus::BrokenTension,
            2 => BondStatus::BrokenShear,
            _ => BondStatus::Intact,
        };
        b.force[k] = vec3(&v[9..12]);
        b.torque_unit[k] = vec3(&v[12..15]);
        at += BOND_VALUES;
    }
    let candidates = values[at] as usize;
    at += 1;
    for v in values[at..at + CONTACT_VALUES * candidates].chunks_exact(CONTACT_VALUES) {
        incoming.push(v);
    }
    at += CONTACT_VALUES * candidates;
    for (chunk, piece) in pieces(theirs) {
        let count = values[at] as usize;
        at += 1;
        let list = &mut springs[chunk];
        if piece.start == chunk * CHUNK {
            list.clear();
        }
        for s in values[at..at + SPRING_VALUES * count].chunks_exact(SPRING_VALUES) {
            list.push(PlatenSpring {
                index: s[0] as u32,
                platen: s[1] as u32,
                shear: vec3(&s[2..5]),
            });
        }
        at += SPRING_VALUES * count;
    }
    at
}

/// Whether `values` are what [`pack`] writes for the spheres `range` of a world of `n` spheres
/// with these bonds: the same count, with contact candidates whose pairs are of the range's
/// spheres in order and platen springs' counts that make it up (a piece from another
/// checkpoint or another packing is refused, not read out of step).
fn fits(
    bond_pairs: BondPairs,
    n: usize,
    range: &Range<usize>,
    values: &[f64],
) -> Result<(), String> {
    let short = || format!("{} values, fewer than its spheres need", values.len());
    let mut at =
        SPHERE_PART_VALUES * range.len() + BOND_VALUES * bond_pairs.of_spheres(range).len();
    let candidates = *values.get(at).ok_or_else(short)?;
    if !(0.0..=(values.len() / CONTACT_VALUES) as f64).contains(&candidates) {
        return Err(format!("{candidates} contact candidates"));
    }
    at += 1;
    let end = at + CONTACT_VALUES * candidates as usize;
    let mut last = [range.start as f64, -1.0];
    for v in values
        .get(at..end)
        .ok_or_else(short)?
        .chunks_exact(CONTACT_VALUES)
    {
        let pair = [v[0], v[1]];
        let first_here = (range.start as f64..range.end as f64).contains(&pair[0]);
        if !(first_here && pair[0] < pair[1] && pair[1] < n as f64 && pair > last) {
            return Err(format!(
                "a contact candidate {pair:?} out of order or not of the spheres {}..{}",
                range.start, range.end
            ));
        }
        last = pair;
    }
    at = end;
    // The springs' counts follow: walk them without reading.
    for _ in 0..pieces(range.clone()).count() {
        let count = *values.get(at).ok_or_else(short)?;
        if !(0.0..=CHUNK as f64).contains(&count) {
            return Err(format!("a chunk with {count} platen springs"));
        }
        at += 1 + SPRING_VALUES * count as usize;
    }
    if at == values.len() {
        Ok(())
    } else {
        Err(format!(
            "{} values where the spheres {}..{} of this world need {at}",
            values.len(),
            range.start,
            range.end
        ))
    }
}

impl World {
    /// This rank's part of the world as values (its spheres, the bonds and contacts whose first
    /// sphere is its own, their platen springs): its piece of a checkpoint, current after any
    /// step without a synchronisation (in one process, the whole world), as a serialisable
    /// sequence that holds none of them.
    pub fn own_piece_values(&self) -> PieceValues<'_> {
        PieceValues(self)
    }

    /// Put back a piece written by [`World::own_piece_values`] for the spheres `range`: applied in
    /// the order of their ranges over a world of the same spheres and bonds (the manifest's),
    /// the world is the writer's, bit for bit, on any rank count: the piece's contact candidates
    /// take the place of the world's whose first sphere is in `range`, so the pieces make the
    /// list (a rank holds its own spheres' alone). A piece whose length does not fit this
    /// world's bonds, or whose candidates are not of its spheres in order, is refused.
    pub fn apply_piece(&mut self, range: Range<usize>, values: &[f64]) -> Result<(), String> {
        if range.end > self.particles.len() || range.start > range.end {
            return Err(format!(
                "spheres {}..{} in a world of {}",
                range.start,
                range.end,
                self.particles.len()
            ));
        }
        // A world read for a rank stores its own bonds only: every bond's pair beside them.
        let stored = self.pending_storage.as_deref().filter(|s| !s.whole);
        let pairs = stored.map_or(BondPairs::List(&self.bonds.pairs), |s| BondPairs::Split {
            head: &self.bonds.pairs[..s.all_pairs.skip()],
            tail: &s.all_pairs,
        });
        let n = self.particles.len();
        fits(pairs, n, &range, values)?;
        let mut incoming = ContactRecords::default();
        unpack(
            &mut self.particles,
            &mut self.bonds,
            stored,
            self.contacts.references_of_every_sphere(n),
            &mut incoming,
            &mut self.boundary.platen_springs,
            range.clone(),
            values,
            0,
            true,
        );
        // The piece's candidates in place of the manifest's for its spheres (the manifest's
        // copy holds its writer's, rank 0's, alone).
        let replaced = pairs_of(&self.contacts.pairs, &range);
        self.contacts.splice(replaced, incoming, n);
        Ok(())
    }
}
