//! A distributed world's contact refresh over its own spheres and a halo (issue 38).
//!
//! The single process searches every sphere for unbonded pairs closer than r_i + r_j + skin
//! (§4.3). A rank needs only the pairs that touch its own spheres, and a partner of such a
//! pair lies within the search's largest reach, 2 r_max + skin, of one of them, so within
//! that reach of the box around them. Each rank tells every rank its box (six values, one
//! gather) and sends each rank the spheres of its own inside that rank's box grown by the
//! reach — their index and x, u̇, ω, as the step's ghost exchange sends a ghost
//! ([`Exchange::all_to_all_values`]) — then searches its own spheres and those it received.
//! This is the halo of LAMMPS' `comm` and Kratos' MPI search: what crosses is the pieces'
//! surface plus the reach, not the specimen (until this, every rank gathered every sphere
//! and searched them all).
//!
//! The pairs found are the single process's that touch the rank's spheres, in its order: the
//! distance test reads the same positions and radii (the owners' bits), the local indices
//! ascend with the global ones, and a pair is kept only if a sphere of it is the rank's own
//! (two halo spheres may be close to each other through a sphere the rank did not receive).
//! A fragment that flies away stretches its owner's box, which then draws a larger halo:
//! never a wrong pair, only more traffic (a box a sphere at a time would bound it; the lab's
//! specimens strain a few per cent, and the boxes of Morton pieces stay compact).

use super::{SPHERE_VALUES, push_sphere, read_sphere};
use crate::solver::Particles;
use glam::DVec3;

/// Values a halo sphere travels as: its index, then x, u̇, ω.
const HALO_VALUES: usize = 1 + SPHERE_VALUES;

impl super::Partition {
    /// Send the spheres of this rank within `reach` of each other rank's box to that rank, and
    /// read those the others send here into `p`; returns the spheres to search, ascending: the
    /// halo of lower ranks, this rank's own, the halo of higher ranks.
    pub(in crate::solver::world) fn exchange_halo(
        &mut self,
        p: &mut Particles,
        reach: f64,
    ) -> Vec<u32> {
        let own = self.owned();
        let ranks = self.bounds.len() - 1;
        let (lo, hi) = own.clone().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), i| (lo.min(p.pos[i]), hi.max(p.pos[i])),
        );
        let mine = [lo.x, lo.y, lo.z, hi.x, hi.y, hi.z];
        let mut boxes = Vec::with_capacity(6 * ranks);
        self.gather_into(&mine, &mut boxes);
        // Grown a little more than the reach: a sphere too many costs a message's bytes, one
        // too few a pair.
        let grow = DVec3::splat(reach * (1.0 + 1e-9));
        let mut send = Vec::new();
        let mut send_counts = vec![0usize; ranks];
        for (r, count) in send_counts.iter_mut().enumerate() {
            if r == self.rank {
                continue;
            }
            let b = &boxes[6 * r..6 * r + 6];
            let (blo, bhi) = (
                DVec3::new(b[0], b[1], b[2]) - grow,
                DVec3::new(b[3], b[4], b[5]) + grow,
            );
            let before = send.len();
            for i in own.clone() {
                let x = p.pos[i];
                if x.cmpge(blo).all() && x.cmple(bhi).all() {
                    send.push(i as f64);
                    push_sphere(&mut send, p, i);
                }
            }
            *count = send.len() - before;
        }
        // How many values each rank sends here: one value to each rank first.
        let ones = vec![1; ranks];
        let counts_out: Vec<f64> = send_counts.iter().map(|&c| c as f64).collect();
        let mut counts_in = vec![0.0; ranks];
        self.exchange
            .all_to_all_values(&counts_out, &ones, &mut counts_in, &ones);
        let recv_counts: Vec<usize> = counts_in.iter().map(|&c| c as usize).collect();
        let mut recv = vec![0.0; recv_counts.iter().sum()];
        self.exchange
            .all_to_all_values(&send, &send_counts, &mut recv, &recv_counts);
        self.traffic.sync_bytes_sent += 8 * send.len() as u64;
        self.traffic.refresh_halo_spheres += (recv.len() / HALO_VALUES) as u64;
        self.traffic.refreshes += 1;
        let mut spheres = Vec::with_capacity(own.len() + recv.len() / HALO_VALUES);
        let mut at = 0;
        for (r, &count) in recv_counts.iter().enumerate() {
            if r == self.rank {
                spheres.extend(own.start as u32..own.end as u32);
            }
            for v in recv[at..at + count].chunks_exact(HALO_VALUES) {
                let i = v[0] as usize;
                read_sphere(&v[1..], p, i);
                spheres.push(i as u32);
            }
            at += count;
        }
        spheres
    }
}
