//! The checked-in generated Rust of every bundled model
//! (`generated/rust/NAME.rs`), one module each. Not part of `common` (the
//! modules take a while to compile): a test that wants them declares
//! `#[path = "common/bundled.rs"] mod bundled;`.
#![allow(clippy::all, unused)]

macro_rules! bundled {
    ($($name:ident),*) => {
        $(
            pub mod $name {
                include!(concat!("../../generated/rust/", stringify!($name), ".rs"));
            }
        )*
    };
}

bundled!(
    chaser_arm,
    four_bar,
    four_bar_flexible,
    four_bar_free,
    sc_nastran_rod,
    sc_ten_mode_arrays,
    sc_two_arrays,
    two_link_flexible_arm,
    wheel_platform
);
