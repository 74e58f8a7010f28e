//! Compile-fail checks of `sdt_model!`: one case per kind of mistake, each
//! `.stderr` reviewed by hand (the message is clear and points at the right
//! tokens). Only compile-fail cases, so that trybuild checks (does not
//! build) the dependencies; the model that compiles is in `model.rs`.

#[test]
fn ui() {
    trybuild::TestCases::new().compile_fail("tests/ui/*.rs");
}
