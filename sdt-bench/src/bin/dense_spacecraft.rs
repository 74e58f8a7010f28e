//! Prints the model description (TOML) of the random dense spacecraft
//! (`sdt_bench::dense_spacecraft`) of a seed:
//!
//!     cargo run -p sdt-bench --bin dense_spacecraft -- 7 > dense_7.toml

fn main() {
    let arg = std::env::args().nth(1).unwrap_or_else(|| "1".to_string());
    match arg.parse::<u64>() {
        Ok(seed) => print!("{}", sdt_bench::dense_spacecraft::toml(seed)),
        Err(e) => {
            eprintln!("error: seed `{arg}`: {e} (an unsigned integer)");
            std::process::exit(2);
        }
    }
}
