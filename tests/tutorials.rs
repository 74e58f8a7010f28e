//! The guide's tutorials (`examples/tutorialNN_<topic>.rs`, model files in
//! `examples/tutorials/`), run and checked: each example's `run()` returns
//! the report it prints, and every check in it (the guide's printed digits
//! within half a unit of the last digit, or an exact value within a stated
//! tolerance) must hold.
//!
//! The tutorials assemble models of up to 108 states and sweep parameter
//! boxes: they run in the release profile,
//! `cargo test --release --test tutorials` (CI does), and are ignored in
//! the debug profile of `cargo test --workspace`.

// Every example includes the report module by path, so this crate holds
// one copy of it per tutorial.
#![allow(clippy::duplicate_mod)]

/// One test per tutorial: includes the example as a module and asserts its
/// report.
macro_rules! tutorial {
    ($name:ident, $file:literal) => {
        #[allow(dead_code)]
        #[path = $file]
        mod $name;

        #[test]
        #[cfg_attr(
            debug_assertions,
            ignore = "release profile: cargo test --release --test tutorials"
        )]
        fn $name() {
            let report = match $name::run() {
                Ok(report) => report,
                Err(e) => panic!("{}: {e}", stringify!($name)),
            };
            assert!(report.checks().count() > 0, "{report}");
            assert!(report.failures().is_empty(), "{report}");
        }
    };
}

tutorial!(
    tutorial01_introduction,
    "../examples/tutorial01_introduction.rs"
);
tutorial!(
    tutorial02_two_arrays,
    "../examples/tutorial02_two_arrays.rs"
);
tutorial!(tutorial03_robust, "../examples/tutorial03_robust.rs");
tutorial!(
    tutorial04_nastran_arrays,
    "../examples/tutorial04_nastran_arrays.rs"
);
tutorial!(
    tutorial05_spring_mass,
    "../examples/tutorial05_spring_mass.rs"
);
tutorial!(
    tutorial06_chaser_arm,
    "../examples/tutorial06_chaser_arm.rs"
);
tutorial!(
    tutorial07_clamped_plate,
    "../examples/tutorial07_clamped_plate.rs"
);
tutorial!(
    tutorial08_plate_arrays,
    "../examples/tutorial08_plate_arrays.rs"
);
tutorial!(
    tutorial09_three_panels,
    "../examples/tutorial09_three_panels.rs"
);
tutorial!(tutorial10_wheels, "../examples/tutorial10_wheels.rs");
tutorial!(tutorial11_four_bars, "../examples/tutorial11_four_bars.rs");
tutorial!(
    tutorial12_simulation,
    "../examples/tutorial12_simulation.rs"
);
