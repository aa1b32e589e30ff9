//! A range of spheres' state as values: their x, u̇, ω, the bonds and contacts whose first
//! sphere lies there (their histories, forces and torque units) and their platen springs. What
//! a rank sends in a synchronisation ([`World::synchronise`]) and what it writes as its piece of
//! a checkpoint ([`World::own_piece_values`], read back by [`World::apply_piece`] on any rank count:
//! issue 38). f64s travel as they are, so a world put back from its values has the same bits.

use super::bond_storage::BondStorage;
use super::distributed::{SPHERE_VALUES, pieces, read_sphere};
use super::{CHUNK, World};
use crate::model::BondStatus;
use crate::solver::boundary::PlatenSpring;
use crate::solver::{Bonds, Contacts, Particles};
use glam::DVec3;
use std::ops::Range;

/// Per bond (state, force, torque unit), contact (spring, force, torque unit), platen spring.
const BOND_VALUES: usize = 15;
const CONTACT_VALUES: usize = 9;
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
        // x, u̇, ω: what `push_sphere` writes.
        for v in [p.pos[i], p.vel[i], p.omega[i]] {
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
    for k in pairs_of(&c.pairs, &own) {
        for v in [c.shear[k], c.force[k], c.torque_unit[k]] {
            emit(&v.to_array());
        }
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
/// arrays (the spheres' own x, u̇, ω only if `spheres`); returns where they end. A chunk's
/// platen springs come in sphere order, so the part that starts a chunk starts its list.
///
/// `b` stores every bond, or (`stored`: a rank's storage of its own bonds) those the storage
/// says: the values of a bond it does not store are passed over.
#[allow(clippy::too_many_arguments)]
pub(super) fn unpack(
    p: &mut Particles,
    b: &mut Bonds,
    stored: Option<&BondStorage>,
    c: &mut Contacts,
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
        }
        at += SPHERE_VALUES;
    }
    let bonds = pairs_of(stored.map_or(&b.pairs, |s| &s.all_pairs), &theirs);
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
    for k in pairs_of(&c.pairs, &theirs) {
        let v = &values[at..at + CONTACT_VALUES];
        c.shear[k] = vec3(&v[0..3]);
        c.force[k] = vec3(&v[3..6]);
        c.torque_unit[k] = vec3(&v[6..9]);
        at += CONTACT_VALUES;
    }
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

/// Whether `values` are what [`pack`] writes for the spheres `range` of a world with these
/// bonds and contacts: the same count, with platen springs' counts that make it up (a piece
/// from another checkpoint or another packing is refused, not read out of step).
fn fits(
    bond_pairs: &[[u32; 2]],
    c: &Contacts,
    range: &Range<usize>,
    values: &[f64],
) -> Result<(), String> {
    let fixed = SPHERE_VALUES * range.len()
        + BOND_VALUES * pairs_of(bond_pairs, range).len()
        + CONTACT_VALUES * pairs_of(&c.pairs, range).len();
    let chunks = pieces(range.clone()).count();
    // The springs' counts follow the fixed part: walk them without reading.
    let mut at = fixed;
    for _ in 0..chunks {
        let count = *values
            .get(at)
            .ok_or_else(|| format!("{} values, fewer than its spheres need", values.len()))?;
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
    /// the order of their ranges over a world of the same spheres, bonds and contact pairs
    /// (the manifest's), the world is the writer's, bit for bit, on any rank count. A piece
    /// whose length does not fit this world's bonds and contacts is refused.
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
        let pairs = stored.map_or(&self.bonds.pairs, |s| &s.all_pairs);
        fits(pairs, &self.contacts, &range, values)?;
        unpack(
            &mut self.particles,
            &mut self.bonds,
            stored,
            &mut self.contacts,
            &mut self.boundary.platen_springs,
            range,
            values,
            0,
            true,
        );
        Ok(())
    }
}
