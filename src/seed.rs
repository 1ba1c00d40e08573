//! Derived seeds: one generator per work item (an image row, a cloud, a repeat, a plane search),
//! so results do not depend on the thread count or the order work is done in.
//!
//! Every random choice of the library draws from `derive_path(seed, &[stream, index, …])`: the
//! user's `--seed`, then a [`Stream`] naming what the numbers are for, then the indices of the
//! work item. Distinct paths give unrelated generators, so one position's plane search never
//! reuses another's random stream.

/// What a derived seed is for: the first element of every derivation path, so streams of
/// different purposes cannot collide.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// The TCP measurement of session position k: `[Tcp, k]`.
    Tcp = 0x7c9_0001,
    /// The plane search j of a TCP measurement: `[.., Plane, j]`.
    Plane = 0x7c9_0002,
    /// Subsampling of a spacing estimate: `[.., Spacing]`.
    Spacing = 0x7c9_0003,
    /// The coarse hole search: `[.., Hole]`.
    Hole = 0x7c9_0004,
    /// The calibration's bootstrap.
    Bootstrap = 0x7c9_0005,
    /// The study's subset sampling: `[Study, k, chunk]`.
    Study = 0x7c9_0006,
    /// Repeat r of ring cloud k: `[Ring, k, r]`.
    Ring = 0x7c9_0007,
    /// A simulated session's set-up (scanner_to_base, the part's poses): `[SimLayout]`.
    SimLayout = 0x7c9_0008,
    /// The scan of simulated position k: `[SimScan, k]`.
    SimScan = 0x7c9_0009,
    /// Image row j of a simulated scan: `[.., SimRow, j]`.
    SimRow = 0x7c9_000a,
    /// The second camera of a simulated scan: `[.., SimCamera]`.
    SimCamera = 0x7c9_000b,
    /// What the export software does to simulated position k (shuffle): `[SimExport, k]`.
    SimExport = 0x7c9_000c,
    /// The demo's ring session, beside its flange session: `[SimRing]`.
    SimRing = 0x7c9_000d,
    /// The hand-eye bootstrap of method k: `[HandEye, k]`.
    HandEye = 0x7c9_000e,
    /// The sample points of the face's noise correlation: `[.., Smoothing]`.
    Smoothing = 0x7c9_000f,
}

/// SplitMix64 of `seed` and `stream`: a well-mixed seed for the work item `stream`.
pub fn derive(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of the work item at `path` under `seed`: [`derive()`] applied along the path.
pub fn derive_path(seed: u64, path: &[u64]) -> u64 {
    path.iter().fold(seed, |s, &i| derive(s, i))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_do_not_collide() {
        let mut seen = std::collections::HashSet::new();
        for seed in 0..4u64 {
            for stream in [Stream::Tcp, Stream::Ring, Stream::Study] {
                for a in 0..50u64 {
                    for b in 0..50u64 {
                        assert!(seen.insert(derive_path(seed, &[stream as u64, a, b])));
                    }
                }
            }
        }
    }
}
