//! The bundled two-link flexible arm (`examples/models/two_link_flexible_arm.toml`):
//! a free 200 kg hub carrying two aluminium tubes in series, modelled as
//! beams, on spring-loaded shoulder (about z) and elbow (about the first
//! link's y) joints whose angles are parameters. Prints the model's size,
//! its modes (natural frequency in rad/s and damping ratio) in two
//! configurations, and the static check: with the joints locked by their
//! springs, the hub's acceleration per unit force is the inverse of the
//! composite rigid mass.
//!
//! Run: `cargo run --release --example flexible_arm`

use std::path::Path;

use sdt::assembly;
use sdt::Result;

fn main() -> Result<()> {
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models/two_link_flexible_arm.toml");
    let model = assembly::load(&file)?;
    let lft = &model.lft;
    println!(
        "model `{}`: {} states, {} inputs, {} outputs",
        model.name,
        lft.nx(),
        lft.nu(),
        lft.ny()
    );
    for p in &model.parameters {
        println!(
            "  {:3} nominal {:6.3} rad, range [{:6.3}, {:6.3}], {} occurrences",
            p.name(),
            p.nominal(),
            p.lo(),
            p.hi(),
            model.occurrences(p.name())
        );
    }

    // Stretched (the elbow straight, the arm in the hub's plane) and folded
    // (the elbow at 2.3 rad, the second link back over the first, out of
    // the plane).
    for (label, q1, q2) in [("stretched", 0.0, 0.0), ("folded   ", -1.2, 2.3)] {
        let sys = lft.eval(&[("q1", q1), ("q2", q2)])?;
        println!("\n{label} (q1 = {q1:5.2} rad, q2 = {q2:5.2} rad): wn (rad/s), damping ratio");
        for p in sys.damp()?.iter().filter(|p| p.im >= 0.0) {
            match p.zeta {
                Some(z) => println!("  {:10.3}  {:.4}", p.wn, z),
                None => println!("  {:10.3}  (at the origin)", p.wn),
            }
        }
        let gain = sys.remove_slow_modes(1e-3)?.system.dcgain()?;
        let ax = gain.gain[0][0].unwrap_or(f64::NAN);
        println!("  static gain W_B(x) -> Xdd_B(x) (the (1, 1) entry of the inverse composite rigid mass): {ax:.6e} m/s^2 per N");
    }
    Ok(())
}
