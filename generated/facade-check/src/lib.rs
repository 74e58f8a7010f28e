//! CODEGEN.md's rule for a crate that depends on the facade `sdt` alone
//! (no `sdt-core`, no `sdt-runtime` in its Cargo.toml): it compiles the
//! output of `sdt_model!` (no runtime option: the facade's macro names
//! `sdt::runtime`) and an included `sdt codegen --lang rust --runtime
//! ::sdt::runtime` module (`four_bar.rs`, kept up to date by the test below).

sdt::sdt_model!(file = "../../examples/models/four_bar.toml");

/// `sdt codegen examples/models/four_bar.toml --lang rust --runtime ::sdt::runtime`.
#[allow(clippy::all, unused)]
pub mod included {
    include!("four_bar.rs");
}

use sdt::runtime::{Complex64, GeneratedModel, Status};

/// The response of both modules at one frequency (rad/s), and the statuses.
pub fn both(
    w: f64,
) -> (
    [[Complex64; four_bar::NU]; four_bar::NY],
    [[Complex64; four_bar::NU]; four_bar::NY],
    Status,
) {
    let (a, sa) = four_bar::FourBar::freq_response(&four_bar::Params::nominal(), w);
    let (b, sb) = included::FourBar::freq_response(&included::Params::nominal(), w);
    (a, b, sa | sb)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    /// The included file is what `sdt codegen --runtime ::sdt::runtime`
    /// writes today (`SDT_BLESS=1` rewrites it), and both modules agree.
    #[test]
    fn included_module_is_current_and_agrees_with_the_macro() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let model = sdt::assembly::load(&root.join("examples/models/four_bar.toml")).unwrap();
        let code = sdt::codegen::rust_with_runtime(&model, "::sdt::runtime").unwrap();
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/four_bar.rs");
        if std::env::var_os("SDT_BLESS").is_some() {
            std::fs::write(&file, &code).unwrap();
        }
        assert_eq!(
            std::fs::read_to_string(&file).unwrap(),
            code,
            "rerun with SDT_BLESS=1"
        );
        let (a, b, status) = super::both(1.5);
        assert!(status.is_ok(), "{status}");
        assert_eq!(a, b);
    }
}
