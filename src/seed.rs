//! Derived seeds: one generator per work item (an image row, a cloud, a repeat), so results do
//! not depend on the thread count or the order work is done in.

/// SplitMix64 of `seed` and `stream`: a well-mixed seed for the work item `stream`.
pub fn derive(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}
