//! Per-chunk scratch shared by the phases of the step: the fixed particle ranges (chunks)
//! of the material blocks, each with its private P2G buffer, its sums and the material
//! phase's start-of-step copies. Allocated once, reused every step.

use crate::solver::balance::Partial;
use crate::solver::grid::NodeRec;
use crate::solver::particles::Particles;

/// A fixed particle range of one material block, with its private scatter buffer.
#[derive(Clone, Debug, Default)]
pub struct Chunk {
    /// First particle.
    pub start: usize,
    /// One past the last particle.
    pub end: usize,
    /// Material block index.
    pub block: usize,
    /// Velocity field.
    pub field: usize,
    /// First linear node index of the buffer.
    pub lo: usize,
    /// One past the last linear node index (lo == hi: nothing to add).
    pub hi: usize,
    /// Mass, momentum, force per node of [lo, hi).
    pub acc: Vec<NodeRec>,
    /// Sums of this chunk's particles, filled by the later phases of the step.
    pub partial: Partial,
    /// First particle eroded in this chunk this step, with the library's message.
    pub eroded_note: Option<(usize, String)>,
    /// Start-of-step copy of the chunk's state (materials with damage), for retries.
    pub scratch_state: Vec<f64>,
    /// Start-of-step copy of the chunk's stresses (materials with damage), for retries.
    pub scratch_stress: Vec<[f64; 6]>,
}

/// Cuts every material block into chunks of at most `size` particles.
pub fn make_chunks(particles: &Particles, size: usize) -> Vec<Chunk> {
    let mut chunks = Vec::new();
    for (b, blk) in particles.blocks.iter().enumerate() {
        let mut s = blk.start;
        while s < blk.end {
            let e = (s + size).min(blk.end);
            chunks.push(Chunk {
                start: s,
                end: e,
                block: b,
                field: blk.field,
                ..Chunk::default()
            });
            s = e;
        }
    }
    chunks
}

/// Default chunk size: about 64 chunks, between 256 and 16384 particles each.
pub fn default_chunk_size(n: usize) -> usize {
    (n / 64).clamp(256, 16384)
}
