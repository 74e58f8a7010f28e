//! The seeds of the dense spacecraft (`dense_spacecraft`) whose generated
//! Rust the build script writes with the feature `dense`, for the timing
//! program `freq_timing` (and `scripts/python_control_compare.py --dense`).

/// Seeds with generated Rust in `freq_timing`.
pub const DENSE_SEEDS: [u64; 3] = [1, 2, 3];
