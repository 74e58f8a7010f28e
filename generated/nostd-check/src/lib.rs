//! Builds the checked-in generated Rust (`generated/rust/`) in a
//! `#![no_std]` library: the generated code needs only `core` and the
//! `no_std` runtime crate `sdt-runtime`, under its own name.
#![no_std]

macro_rules! model {
    ($name:ident, $file:literal) => {
        #[allow(clippy::all, unused)]
        pub mod $name {
            include!($file);
        }
    };
}

model!(chaser_arm, "../../rust/chaser_arm.rs");
model!(four_bar, "../../rust/four_bar.rs");
model!(four_bar_flexible, "../../rust/four_bar_flexible.rs");
model!(four_bar_free, "../../rust/four_bar_free.rs");
model!(sc_ten_mode_arrays, "../../rust/sc_ten_mode_arrays.rs");
model!(sc_two_arrays, "../../rust/sc_two_arrays.rs");
model!(sc_two_arrays_f32, "../../rust/sc_two_arrays_f32.rs");
model!(two_link_flexible_arm, "../../rust/two_link_flexible_arm.rs");
model!(wheel_platform, "../../rust/wheel_platform.rs");

use sdt_runtime::{Complex64, GeneratedModel, Status};

/// Something to keep: the spacecraft's response at one frequency, and its status.
pub fn spacecraft_response(theta: f64, w: f64) -> ([[Complex64; 8]; 6], Status) {
    let p = sc_two_arrays::Params {
        theta,
        ..sc_two_arrays::Params::nominal()
    };
    sc_two_arrays::ScTwoArrays::freq_response(&p, w)
}
