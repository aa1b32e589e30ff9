//! A stable hash: what the ranks of a distributed run compare to know they made the same
//! world, and the studies' cache keys.

use std::io::Write;

/// 64-bit FNV-1a as a writer: a hash stable across builds and platforms (std's is not).
pub(crate) struct Fnv1a(pub(crate) u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Write for Fnv1a {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        for b in bytes {
            self.0 = (self.0 ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
        }
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The hash of a bond list's pairs (each as two little-endian `u32`s, in order): the topology
/// every rank of a distributed run compares, held by those that keep no topology.
pub(crate) fn pairs_digest(pairs: &[[u32; 2]]) -> u64 {
    let mut h = Fnv1a::default();
    for &[i, j] in pairs {
        // Writing to the hash cannot fail.
        let _ = h.write_all(&i.to_le_bytes());
        let _ = h.write_all(&j.to_le_bytes());
    }
    h.0
}
