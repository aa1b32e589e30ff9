//! Each rank of a distributed world stores only the bonds it evaluates (issue 38).
//!
//! The bonds are some 150 bytes each and five a sphere: four fifths of a world's arrays. A rank
//! evaluates the bonds whose first sphere is its own (its range of the sorted bond list) and
//! those whose second is its own and first a lower rank's (its extras, evaluated on both ranks
//! with the same inputs); every bond a rank's spheres gather is one of these. So while it steps,
//! a rank keeps those alone, *stored* in the bond list's order — the extras, then the own range
//! — so that the stored pairs stay sorted by their first sphere and every pass written for the
//! whole list (the vector bond pass, the pieces' pack) runs over them unchanged, with the same
//! bits (each bond's step reads its pair and its own history only, and a sphere's gather takes
//! its bonds in partner order, which the stored list keeps).
//!
//! The topology — every bond's pair and the spheres' whole bond adjacency (16 bytes a bond) —
//! is rank 0's alone, for the acoustic emission's neighbourhoods; the other ranks hold it only
//! while a world is made for them (its time step and their share are read from it) and between
//! a synchronisation to every rank and the next step. Their contact search leaves out the
//! bonded pairs of their stored bonds. A synchronisation ([`World::synchronise`])
//! stores every bond again — the other ranks' constants and histories gathered, block by block —
//! so that whatever reads the world between steps sees the single process's; the next step
//! drops back to the own bonds, in place (no second copy of the arrays at any time).

use super::World;
use super::distributed::SYNC_BLOCK;
use super::pair_list::{BondPairs, PairList};
use crate::solver::bonds::{Adjacency, Bonds};
use crate::solver::constants::BondConstants;
use std::ops::Range;

/// How a rank stores its bonds.
#[derive(Clone, Debug, Default)]
pub(super) struct BondStorage {
    /// Whether every bond is stored now (after [`World::synchronise`], or before the first step);
    /// else only the rank's extras and own range.
    pub whole: bool,
    /// Every bond's pair while only the rank's are stored (empty while every bond is: the
    /// bonds' own list is then the whole), compressed (`pair_list`).
    pub all_pairs: PairList,
    /// The stored bonds' adjacency of this rank's spheres (entries index the stored list), for
    /// the particle pass's gather.
    pub adjacency: Adjacency,
    /// The rank's own bonds (those whose first sphere is its own): a range of the bond list.
    pub own: Range<usize>,
    /// The rank's extras: the bonds whose second sphere is its own and first a lower rank's,
    /// ascending (all below `own`).
    pub extras: Vec<u32>,
    /// (rank, ranks) it was made for.
    pub built_for: (usize, usize),
    /// Whether this rank holds no topology now (`all_pairs` and the world's whole bond
    /// adjacency dropped): a rank but rank 0 while it stores its own bonds alone.
    pub without_topology: bool,
    /// The digest of every bond's pair ([`crate::solver::digest::pairs_digest`]), which the
    /// ranks compare however much of the topology each holds.
    pub pairs_digest: u64,
}

thread_local! {
    /// Whether a world serialised on this thread now writes its bonds empty.
    static WITHOUT_BONDS: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Run `f` with every world serialised on this thread writing its bonds empty (but their E0):
/// what a distributed checkpoint's manifest holds, as its pieces carry the bonds
/// ([`crate::session::pieces`]; the reader makes them anew, [`World::replace_bonds`]). Without
/// it a manifest written from a rank made whole held every bond's arrays a second time.
pub fn without_bonds<T>(f: impl FnOnce() -> T) -> T {
    struct Reset;
    impl Drop for Reset {
        fn drop(&mut self) {
            WITHOUT_BONDS.with(|w| w.set(false));
        }
    }
    WITHOUT_BONDS.with(|w| w.set(true));
    let _reset = Reset;
    f()
}

/// The bonds as a world serialises them: whole, or empty inside [`without_bonds`].
pub(super) fn serialize_bonds<S: serde::Serializer>(b: &Bonds, s: S) -> Result<S::Ok, S::Error> {
    use serde::Serialize;
    if WITHOUT_BONDS.with(|w| w.get()) {
        Bonds::new(Vec::new(), Vec::new(), b.young_modulus()).serialize(s)
    } else {
        b.serialize(s)
    }
}

impl BondStorage {
    /// The storage of rank `rank` of `ranks` for the bonds `pairs` (the whole list) of `n`
    /// spheres: its own bonds, its extras and the stored list's adjacency (none for a single
    /// rank, which stores every bond), holding its own bonds only (`whole` false) and no
    /// topology yet (`all_pairs` empty: the caller moves the list in once it has read it).
    pub fn for_rank(pairs: &[[u32; 2]], n: usize, rank: usize, ranks: usize) -> BondStorage {
        let bounds = super::distributed::rank_bounds(n, ranks);
        let firsts = super::distributed::first_index_at_or_above(pairs, &bounds);
        let mut storage = BondStorage {
            whole: false,
            all_pairs: PairList::default(),
            adjacency: Adjacency::default(),
            own: firsts[rank]..firsts[rank + 1],
            extras: super::distributed::extras(pairs, &(bounds[rank]..bounds[rank + 1])),
            built_for: (rank, ranks),
            without_topology: false,
            pairs_digest: crate::solver::digest::pairs_digest(pairs),
        };
        if ranks > 1 {
            let stored: Vec<[u32; 2]> = storage.stored().map(|b| pairs[b]).collect();
            storage.adjacency = Adjacency::of_pairs(n, &stored);
        }
        storage
    }

    /// The bonds stored while the rank's own alone are, as indices of the whole list, in the
    /// order they are stored: the extras, then the own range.
    pub fn stored(&self) -> impl Iterator<Item = usize> + '_ {
        self.extras
            .iter()
            .map(|&g| g as usize)
            .chain(self.own.clone())
    }

    /// How many of the whole list's first bonds the stored list begins with (its own range from
    /// the list's first bond, with no extras: rank 0's), which the topology then leaves out
    /// ([`PairList::compress_after`]).
    pub fn stored_prefix(&self) -> usize {
        if self.extras.is_empty() && self.own.start == 0 {
            self.own.end
        } else {
            0
        }
    }

    /// Where bond `b` of the whole list is stored while the rank's own alone are; `None` if it
    /// is not.
    pub fn stored_index(&self, b: usize) -> Option<usize> {
        if self.own.contains(&b) {
            Some(self.extras.len() + b - self.own.start)
        } else {
            self.extras.binary_search(&(b as u32)).ok()
        }
    }
}

/// Keep the entries of `v` at `extras` (ascending), then those at `own`, at the front, in that
/// order, and free the rest. Nothing for an empty `v` (the arrays a law does not use).
fn keep_stored<T: Copy>(v: &mut Vec<T>, extras: &[u32], own: &Range<usize>) {
    if v.is_empty() {
        return;
    }
    // Extra k moves down to k from extras[k] ≥ k: the later extras' places lie above.
    for (k, &g) in extras.iter().enumerate() {
        v[k] = v[g as usize];
    }
    // The extras are below the own range, so there are at most own.start of them.
    let e = extras.len();
    v.copy_within(own.clone(), e);
    v.truncate(e + own.len());
    v.shrink_to_fit();
}

/// The inverse of [`keep_stored`]: the stored entries back at their places in a vector of
/// `len` (the others hold leftovers the synchronisation overwrites).
fn restore_places<T: Copy>(v: &mut Vec<T>, extras: &[u32], own: &Range<usize>, len: usize) {
    if v.is_empty() {
        return;
    }
    let e = extras.len();
    v.resize(len, v[0]);
    v.copy_within(e..e + own.len(), own.start);
    // From the last: extra k goes up to extras[k] ≥ k, above every earlier extra's place.
    for k in (0..e).rev() {
        v[extras[k] as usize] = v[k];
    }
}

impl World {
    /// The bonds' pairs (fixed at creation: any rank, any time).
    pub fn bond_pairs(&self) -> BondPairs<'_> {
        self.all_bond_pairs()
    }

    /// Bond `b`'s constants (fixed at creation: any time; on a rank of a distributed world that
    /// stores only its own bonds, one of those, else it panics).
    pub fn bond_geom(&self, b: usize) -> crate::model::BondGeom {
        let k = self.stored_bond(b).unwrap_or_else(|| {
            panic!("bond {b} is another rank's: its constants are not stored on this one")
        });
        self.bonds.geom(k)
    }

    /// Whether every bond's pair is held here: always but on a rank other than 0 of a
    /// distributed world (or one made for it) that stores its own bonds alone.
    pub fn holds_topology(&self) -> bool {
        self.bond_storage().is_none_or(|s| !s.without_topology)
    }

    /// Whether every bond is stored here (always in one process; on a rank of a distributed
    /// world, between a synchronisation and the next step).
    pub fn stores_every_bond(&self) -> bool {
        self.own_storage().is_none()
    }

    /// Bytes held by the bond arrays stored here, the topology beside them and the
    /// adjacencies (capacity).
    pub fn bond_memory_bytes(&self) -> usize {
        fn cap<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        let b = &self.bonds;
        let storage = self.bond_storage().map_or(0, |s| {
            s.all_pairs.memory_bytes() + s.adjacency.memory_bytes()
        });
        cap(&b.pairs)
            + cap(&b.constants)
            + cap(&b.state)
            + cap(&b.force)
            + cap(&b.torque_unit)
            + cap(&b.couple)
            + cap(&b.history)
            + self.bond_adjacency.memory_bytes()
            + storage
    }

    /// The sphere arrays as stored, for measuring them (a distributed world's other ranks'
    /// entries may be out of date: [`World::particles`] reads them current).
    pub(crate) fn stored_particles(&self) -> &crate::solver::Particles {
        &self.particles
    }

    /// The contacts as stored (see [`World::stored_particles`]).
    pub(crate) fn stored_contacts(&self) -> &crate::solver::Contacts {
        &self.contacts
    }

    /// The pairs and constants (d0, Ā, C_n) of the bonds this rank owns, in order: what its
    /// piece of a checkpoint carries of them ([`crate::session::pieces`]), readable after any
    /// step. In one process, every bond's.
    pub fn own_bond_topology(&self) -> (Vec<[u32; 2]>, Vec<[f64; 3]>) {
        let own = self.own_bonds_stored();
        let b = &self.bonds;
        let constants = b.constants[own.clone()]
            .iter()
            .map(|c| [c.d0, c.area, c.cn])
            .collect();
        (b.pairs[own].to_vec(), constants)
    }

    /// Make the bonds anew from every bond's pair, in the bond list's order, and the constants
    /// (d0, Ā, C_n) of those stored — every bond's, or with `part` = (rank, ranks) those that
    /// rank evaluates (its extras, then its own: [`World::new_for_rank`]'s storage) — with no
    /// history yet (the pieces of a checkpoint bring it, [`World::apply_piece`]). Refused unless
    /// they are this world's bonds: as many as its adjacency holds, sorted pairs of its spheres,
    /// a constant for each bond stored.
    pub fn replace_bonds(
        &mut self,
        pairs: Vec<[u32; 2]>,
        constants: Vec<[f64; 3]>,
        part: Option<(usize, usize)>,
    ) -> Result<(), String> {
        let n = self.particles.len();
        // A world that held its adjacency says how many bonds it has (a manifest written by
        // a rank that stored its own bonds alone holds none: its pieces' pairs, checked below,
        // are the list).
        let expected = self.bond_adjacency.entry_count() / 2;
        if self.bond_adjacency.is_built() && pairs.len() != expected {
            return Err(format!(
                "its pieces hold {} bonds where the world has {expected}",
                pairs.len()
            ));
        }
        if let Some(k) = (0..pairs.len()).find(|&k| {
            let [i, j] = pairs[k];
            i >= j || j as usize >= n || (k > 0 && pairs[k - 1] >= pairs[k])
        }) {
            return Err(format!(
                "its bond {k} ({:?}) is not a sorted pair of its {n} spheres",
                pairs[k]
            ));
        }
        let (stored_pairs, storage) = match part {
            Some((rank, ranks)) if ranks > 1 => {
                let storage = BondStorage::for_rank(&pairs, n, rank, ranks);
                let stored: Vec<[u32; 2]> = storage.stored().map(|b| pairs[b]).collect();
                (stored, Some(Box::new(storage)))
            }
            _ => (Vec::new(), None),
        };
        let stored_count = if storage.is_some() {
            stored_pairs.len()
        } else {
            pairs.len()
        };
        if constants.len() != stored_count {
            return Err(format!(
                "{} bonds' constants where {stored_count} are stored",
                constants.len()
            ));
        }
        let constants = constants
            .into_iter()
            .map(|[d0, area, cn]| BondConstants { d0, area, cn })
            .collect();
        let young = self.bonds.young_modulus();
        // A rank that stores its own bonds steps over their adjacency (its storage's).
        self.bond_adjacency = if storage.is_some() {
            Adjacency::default()
        } else {
            Adjacency::of_pairs(n, &pairs)
        };
        match storage {
            Some(mut storage) => {
                self.bonds = Bonds::new(stored_pairs, constants, young);
                storage.all_pairs = PairList::compress_after(pairs, n, storage.stored_prefix());
                self.pending_storage = Some(storage);
            }
            None => {
                self.bonds = Bonds::new(pairs, constants, young);
                self.pending_storage = None;
            }
        }
        Ok(())
    }

    /// Stream into `out` what every rank of a freshly made distributed world holds alike (the
    /// spheres, the digest of every bond's pair, walls, law, settings and clock): the ranks
    /// compare its hash to know they made the same world. Not the bond arrays, which a rank
    /// made by [`World::new_for_rank`] holds for its own bonds only, nor the contacts, which it
    /// holds for its own spheres (both follow from the spheres, the pairs and the settings).
    /// `false` if an encoding failed.
    pub fn fingerprint_into(&self, out: &mut impl std::io::Write) -> bool {
        let pairs = self.bond_storage().map_or_else(
            || crate::solver::digest::pairs_digest(&self.bonds.pairs),
            |s| s.pairs_digest,
        );
        // Not the initial positions nor the inertias, which a rank keeps for its own spheres
        // alone from its world's making (`fixed_spheres`; rank 0 every initial position): in a
        // world just made they are the positions and 2/5·m·r² of the spheres streamed here.
        let p = &self.particles;
        let spheres = (&p.pos, &p.vel, &p.omega, &p.radius, &p.mass, &p.skin);
        let mut ok = postcard::to_io(&spheres, &mut *out).is_ok();
        ok &= postcard::to_io(&p.orientation, &mut *out).is_ok();
        ok &= postcard::to_io(&pairs, &mut *out).is_ok();
        // The boundary but its confinement areas, which a world made for a rank keeps for its
        // own spheres alone from the start (`fixed_spheres`): they follow from the positions
        // and skin flags streamed here and the specimen's file, as the inertias do.
        let b = &self.boundary;
        let boundary = (
            &b.planes,
            &b.platen_springs,
            &b.cylinder,
            b.confinement_center,
            b.confining_pressure,
            &b.held,
            b.hold_axis,
        );
        ok &= postcard::to_io(&boundary, &mut *out).is_ok();
        ok &= postcard::to_io(&self.law, &mut *out).is_ok();
        ok &= postcard::to_io(&self.settings, &mut *out).is_ok();
        ok &= postcard::to_io(&(self.dt, self.time, self.step_count), &mut *out).is_ok();
        ok &= postcard::to_io(&self.bond_law, &mut *out).is_ok();
        ok
    }

    /// How this rank stores its bonds (none in one process): after [`World::distribute`] its
    /// partition's, before it that of a world made for a rank ([`World::new_for_rank`]).
    pub(super) fn bond_storage(&self) -> Option<&BondStorage> {
        match self.partition.as_deref() {
            Some(p) => Some(&p.storage),
            None => self.pending_storage.as_deref(),
        }
    }

    /// The storage if it holds the rank's bonds only.
    fn own_storage(&self) -> Option<&BondStorage> {
        self.bond_storage().filter(|s| !s.whole)
    }

    /// The bonds a contact refresh leaves out, as their pairs and adjacency: on a rank of a
    /// distributed world that stores its own bonds alone, or a world made for one
    /// ([`World::new_for_rank`]), those (every bond that touches its spheres, so every bonded
    /// pair its search can keep, as each kept pair has a sphere of its own); else every bond.
    pub(super) fn bonds_for_search(&self) -> (&[[u32; 2]], &Adjacency) {
        match self.bond_storage() {
            Some(s) if !s.whole => (&self.bonds.pairs, &s.adjacency),
            // One process, or every bond stored: the bonds' own list is the whole.
            _ => (&self.bonds.pairs, &self.bond_adjacency),
        }
    }

    /// The spheres whose candidates a contact refresh keeps: a distributed world's own, a
    /// world's made for a rank and not yet distributed (its stored bonds, which
    /// [`World::bonds_for_search`] gives, are every bond of its spheres, not of the others'),
    /// else every sphere.
    pub(super) fn searched_own_spheres(&self) -> Range<usize> {
        let n = self.particles.len();
        match (self.partition.as_deref(), self.rank_stored_for()) {
            (Some(part), _) => part.owned(),
            (None, Some((rank, ranks))) => {
                let bounds = super::distributed::rank_bounds(n, ranks);
                bounds[rank]..bounds[rank + 1]
            }
            _ => 0..n,
        }
    }

    /// (rank, ranks) of a distributed world, or of a world made for a rank and not yet
    /// distributed; `None` in one process.
    pub(super) fn rank_stored_for(&self) -> Option<(usize, usize)> {
        match (self.partition.as_deref(), self.pending_storage.as_deref()) {
            (Some(part), _) => Some((part.rank(), part.ranks())),
            (None, Some(s)) if !s.whole => Some(s.built_for),
            _ => None,
        }
    }

    /// Every bond's pair: the bonds' own list, or the topology rank 0 keeps beside its own
    /// (the other ranks of a distributed world hold none while they store their own bonds:
    /// reading it there panics, a programming error, as reading a stale world does).
    pub(super) fn all_bond_pairs(&self) -> BondPairs<'_> {
        match self.own_storage() {
            Some(s) => {
                assert!(
                    !s.without_topology,
                    "every bond's pair was read on rank {} of a distributed world, which holds \
                     its own bonds' alone (rank 0 keeps the topology)",
                    s.built_for.0
                );
                BondPairs::Split {
                    head: &self.bonds.pairs[..s.all_pairs.skip()],
                    tail: &s.all_pairs,
                }
            }
            None => BondPairs::List(&self.bonds.pairs),
        }
    }

    /// On a rank of a distributed world that stores its own bonds alone (issue 38), drop the
    /// whole bond adjacency (44 B a sphere), and on a rank but rank 0 every bond's pair too
    /// (40 B more). Nothing there reads them between synchronisations: its steps gather its
    /// stored bonds, its contact search leaves out the bonded pairs of its stored bonds
    /// (every pair it keeps has a sphere of its own), and the acoustic emission's
    /// neighbourhoods are rank 0's (the others are told the watched bonds), found from the
    /// pairs rank 0 keeps ([`crate::lab::ae::neighbourhood`]). [`World::synchronise`] makes
    /// them again where it makes a rank whole.
    pub(super) fn drop_topology(&mut self) {
        let Some(part) = self.partition.as_deref_mut() else {
            return;
        };
        let (rank, ranks) = (part.rank(), part.ranks());
        let st = &mut part.storage;
        if ranks == 1 || st.whole {
            return;
        }
        self.bond_adjacency = Adjacency::default();
        if rank != 0 && !st.without_topology {
            st.all_pairs = PairList::default();
            st.without_topology = true;
        }
    }

    /// Whether the whole bond adjacency ([`World::bonds_of`]) is held here: in one process
    /// and on a rank made whole, not on a rank of a distributed world that stores its own
    /// bonds alone.
    pub fn holds_bond_adjacency(&self) -> bool {
        self.bond_adjacency.is_built()
    }

    /// Every bond's pair from their owners, in rank order (the bond list's), and the whole
    /// adjacency made of them: the topology back on every rank for a synchronisation to every
    /// rank. A collective whenever every rank is made whole (rank 0, which kept its own,
    /// receives them too); `store_every_bond`'s first part.
    fn gather_topology(&mut self) {
        let own = self.own_bonds_stored();
        let Some(part) = self.partition.as_deref_mut() else {
            return;
        };
        let mine: Vec<f64> = self.bonds.pairs[own]
            .iter()
            .flat_map(|&[i, j]| [f64::from(i), f64::from(j)])
            .collect();
        let mut all = Vec::new();
        part.gather_into(&mine, &mut all);
        let st = &mut part.storage;
        if !st.without_topology {
            return;
        }
        let n = self.particles.len();
        let pairs: Vec<[u32; 2]> = all
            .chunks_exact(2)
            .map(|v| [v[0] as u32, v[1] as u32])
            .collect();
        self.bond_adjacency = Adjacency::of_pairs(n, &pairs);
        st.all_pairs = PairList::compress(pairs, n);
        st.without_topology = false;
    }

    /// The stored indices of the bonds this rank owns (its range of the bond list).
    pub(super) fn own_bonds_stored(&self) -> Range<usize> {
        match self.bond_storage() {
            None => 0..self.bonds.len(),
            Some(s) if s.whole => s.own.clone(),
            Some(s) => s.extras.len()..self.bonds.len(),
        }
    }

    /// Where bond `b` (an index of the whole bond list) is stored here; `None` if it is not.
    pub(super) fn stored_bond(&self, b: usize) -> Option<usize> {
        match self.own_storage() {
            Some(s) => s.stored_index(b),
            None => (b < self.bonds.len()).then_some(b),
        }
    }

    /// The index in the whole bond list of the stored bond `k`.
    pub(super) fn whole_bond(&self, k: usize) -> u32 {
        match self.own_storage() {
            Some(s) => match s.extras.get(k) {
                Some(&g) => g,
                None => (s.own.start + k - s.extras.len()) as u32,
            },
            None => k as u32,
        }
    }

    /// Store this rank's bonds only (the first step after a synchronisation or the
    /// distribution): each array compacted in place, the whole pairs kept as the topology.
    pub(super) fn store_own_bonds(&mut self) {
        let n = self.particles.len();
        let Some(part) = self.partition.as_deref_mut() else {
            return;
        };
        // One rank stores every bond anyway: no second copy of the pairs.
        if !part.storage.whole || part.ranks() == 1 {
            return;
        }
        let root = part.rank() == 0;
        let st = &mut part.storage;
        let b = &mut self.bonds;
        let pairs: Vec<[u32; 2]> = st.stored().map(|g| b.pairs[g]).collect();
        let whole = std::mem::replace(&mut b.pairs, pairs);
        // Rank 0 keeps the topology; the others drop it (`drop_topology`, below).
        st.all_pairs = if root {
            PairList::compress_after(whole, n, st.stored_prefix())
        } else {
            PairList::default()
        };
        let (own, extras) = (&st.own, &st.extras[..]);
        keep_stored(&mut b.constants, extras, own);
        keep_stored(&mut b.state, extras, own);
        keep_stored(&mut b.force, extras, own);
        keep_stored(&mut b.torque_unit, extras, own);
        keep_stored(&mut b.couple, extras, own);
        keep_stored(&mut b.history, extras, own);
        part.storage.whole = false;
        self.drop_topology();
    }

    /// Store every bond again (a synchronisation's first part) on every rank (`everyone`) or
    /// on rank 0 alone: the stored entries back at their places, the pairs from the
    /// topology, the other ranks' constants gathered block by block (the histories and forces
    /// come with the synchronisation's blocks after this). A rank that does not keep them
    /// sends its own constants only (to rank 0 alone, when only it keeps them).
    pub(super) fn store_every_bond(&mut self, everyone: bool) {
        let Some(part) = self.partition.as_deref_mut() else {
            return;
        };
        if part.storage.whole {
            return;
        }
        if everyone {
            self.gather_topology();
        }
        let Some(part) = self.partition.as_deref_mut() else {
            return;
        };
        let keep = everyone || part.rank() == 0;
        let b = &mut self.bonds;
        let st = &mut part.storage;
        let (own, e) = (st.own.clone(), st.extras.len());
        // Where this rank's own bond g is stored while the constants travel: at g − shift.
        let shift = if keep {
            let tail = std::mem::take(&mut st.all_pairs);
            b.pairs = tail.expand(&b.pairs[..tail.skip()]);
            let len = b.pairs.len();
            let extras = &st.extras[..];
            restore_places(&mut b.constants, extras, &own, len);
            restore_places(&mut b.state, extras, &own, len);
            restore_places(&mut b.force, extras, &own, len);
            restore_places(&mut b.torque_unit, extras, &own, len);
            restore_places(&mut b.couple, extras, &own, len);
            restore_places(&mut b.history, extras, &own, len);
            st.whole = true;
            0
        } else {
            own.start - e
        };
        // The constants of the bonds whose first sphere lies in each block, from their owners.
        let n = self.particles.len();
        let (mut mine, mut all) = (Vec::new(), Vec::new());
        for lo in (0..n).step_by(SYNC_BLOCK) {
            let block = lo..(lo + SYNC_BLOCK).min(n);
            // The bonds whose first sphere is one of rank r's in the block: of the whole list
            // where it is kept, else of the own bonds (stored from `own.start - shift` on,
            // sorted by first sphere: a rank without the topology finds its own there).
            let (pairs, base) = if keep {
                (&b.pairs[..], 0)
            } else {
                (&b.pairs[own.start - shift..], own.start)
            };
            let first = |x: usize| base + pairs.partition_point(|q| (q[0] as usize) < x);
            let ranks = if keep {
                0..part.ranks()
            } else {
                part.rank()..part.rank() + 1
            };
            let ranges: Vec<Range<usize>> = ranks
                .map(|r| {
                    let s = part.owned_by(r);
                    let (lo, hi) = (s.start.max(block.start), s.end.min(block.end));
                    first(lo)..first(hi.max(lo))
                })
                .collect();
            // Within the own range (an empty one where the block misses this rank's spheres).
            let clamp = |k: usize| k.clamp(own.start, own.end);
            let mine_at = if keep { part.rank() } else { 0 };
            let ours = clamp(ranges[mine_at].start)..clamp(ranges[mine_at].end);
            mine.clear();
            for c in &b.constants[ours.start - shift..ours.end - shift] {
                mine.extend_from_slice(&[c.d0, c.area, c.cn]);
            }
            if everyone {
                part.gather_into(&mine, &mut all);
            } else {
                part.gather_into_root(&mine, &mut all);
            }
            if !keep {
                continue;
            }
            let mut at = 0;
            for range in ranges {
                for c in &mut b.constants[range] {
                    *c = BondConstants {
                        d0: all[at],
                        area: all[at + 1],
                        cn: all[at + 2],
                    };
                    at += 3;
                }
            }
        }
        // Whole again: its steps and readers gather over every bond (rank 0 kept the pairs
        // alone; the others' came with the topology).
        if keep && !self.bond_adjacency.is_built() {
            self.bond_adjacency = Adjacency::of_pairs(n, &self.bonds.pairs);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stored_entries_go_back_to_their_places() {
        let whole: Vec<u32> = (0..20).map(|k| 100 + k).collect();
        let extras = [1u32, 4, 5, 9];
        let own = 12..17;
        let mut v = whole.clone();
        keep_stored(&mut v, &extras, &own);
        assert_eq!(v, [101, 104, 105, 109, 112, 113, 114, 115, 116]);
        restore_places(&mut v, &extras, &own, whole.len());
        for &g in extras.iter().chain(&[12, 13, 14, 15, 16]) {
            assert_eq!(v[g as usize], whole[g as usize], "bond {g}");
        }
        // Without extras, and an own range at the start.
        let mut w = whole.clone();
        keep_stored(&mut w, &[], &(0..3));
        assert_eq!(w, [100, 101, 102]);
        restore_places(&mut w, &[], &(0..3), 20);
        assert_eq!(&w[..3], &whole[..3]);
    }
}
