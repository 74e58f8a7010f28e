// A model file that does not exist.
use sdt_macros::sdt_model;

sdt_model!(file = "models/nope.toml");

fn main() {}
