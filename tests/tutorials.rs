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

tutorial!(tutorial02, "../examples/tutorial02_two_arrays.rs");
tutorial!(tutorial03, "../examples/tutorial03_robust.rs");
tutorial!(tutorial06, "../examples/tutorial06_chaser_arm.rs");
tutorial!(tutorial12, "../examples/tutorial12_simulation.rs");
