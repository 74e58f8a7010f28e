//! Flagship example: the MODEL_FORMAT.md spacecraft (a hub with two rotating
//! flexible solar arrays sharing one angle, and an uncertain hub mass), from
//! its model file to the analyses a control engineer runs on it.
//!
//! Run: `cargo run --release --example spacecraft`

use std::path::Path;

use sdt::assembly;
use sdt::Result;

const PI: f64 = std::f64::consts::PI;

fn main() -> Result<()> {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models/sc_two_arrays.toml");
    let model = assembly::load(&file)?;
    let lft = &model.lft;
    println!(
        "model `{}`: {} states, {} inputs, {} outputs",
        model.name,
        lft.nx(),
        lft.nu(),
        lft.ny()
    );
    println!("  inputs:  {}", lft.inputs().join(", "));
    println!("  outputs: {}", lft.outputs().join(", "));
    println!("  LFT: Delta of size {}", lft.delta_size());
    for p in &model.parameters {
        println!(
            "    {:6} nominal {:8.3}, range [{:8.3}, {:8.3}], {} occurrences",
            p.name(),
            p.nominal(),
            p.lo(),
            p.hi(),
            model.occurrences(p.name())
        );
    }

    println!("\nflexible modes (rad/s, damping ratio) against the array angle:");
    for theta in [0.0, PI / 4.0, PI / 2.0] {
        let sys = lft.eval(&[("theta", theta)])?;
        let modes: Vec<String> = sys
            .damp()?
            .iter()
            .filter(|p| p.im > 0.0)
            .filter_map(|p| Some(format!("{:.3} ({:.4})", p.wn, p.zeta?)))
            .collect();
        println!("  theta = {:5.3} rad: {}", theta, modes.join("  "));
    }

    // The rigid-body check: the static gain from the base wrench is the inverse of the composite mass.
    println!("\nstatic gain W_B -> Xdd_B (diagonal; the inverse rigid mass and inertias):");
    for (label, m_hub) in [("nominal hub", 1000.0), ("light hub  ", 800.0)] {
        let g = lft.eval(&[("m_hub", m_hub)])?.dcgain()?;
        let diag: Vec<String> = (0..6)
            .map(|i| format!("{:.6e}", g.gain[i][i].unwrap_or(f64::NAN)))
            .collect();
        println!(
            "  {label}: {}   (1 / total mass = {:.6e})",
            diag.join(" "),
            1.0 / (m_hub + 36.0)
        );
    }

    // Worst case over the angle: the largest peak of the roll channel.
    let w = sdt::linsys::logspace(1.0, 50.0, 400)?;
    let mut worst = (0.0, 0.0, 0.0);
    for k in 0..=24 {
        let theta = -PI + k as f64 * PI / 12.0;
        let fr = lft
            .eval(&[("theta", theta)])?
            .select(&[3], &[3])?
            .freqresp(&w)?;
        for (wk, g) in w.iter().zip(&fr.response) {
            if g[(0, 0)].norm() > worst.0 {
                worst = (g[(0, 0)].norm(), theta, *wk);
            }
        }
    }
    println!("\nroll channel Xdd_B(4) / W_B(4): largest gain {:.4e} 1/(kg m^2) at theta = {:.3} rad, w = {:.3} rad/s", worst.0, worst.1, worst.2);

    let nominal = lft.nominal()?;
    let reduced = nominal.minreal(None)?;
    let removed: Vec<String> = reduced
        .removed_poles
        .iter()
        .map(|p| format!("{:.4}{:+.4}j", p.re, p.im))
        .collect();
    println!(
        "minimal realisation at the nominal: {} states ({} removed: {})",
        reduced.system.nx(),
        reduced.removed,
        removed.join(", ")
    );
    Ok(())
}
