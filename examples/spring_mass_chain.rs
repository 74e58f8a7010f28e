//! A chain of spring-mass TITOP elements (BLOCKS.md section 5), built with
//! the LFT algebra and analysed end to end: parameter occurrences before and
//! after reduction, clamped and free-free modes checked against an
//! independent eigenvalue computation, the effect of an uncertain stiffness,
//! the static gain with its integrators, and a frequency response.
//!
//! Each element has a mass `m_P` at its parent point `P`, a spring `k` with
//! damper `c`, and a mass `m_C` at its child point `C`. Port order for
//! chaining: inputs `[a_P; F_C]`, outputs `[F_P; a_C]`.
//!
//! Run: `cargo run --release --example spring_mass_chain`

use nalgebra::{DMatrix, SymmetricEigen};
use sdt::lft::{Lft, Parameter, Range};
use sdt::Result;

const ELEMENTS: usize = 5;
const M_P: f64 = 2.0; // kg
const DAMPING: f64 = 0.02; // N s/m

/// One element: rows `[d', d'', F_P, a_C]`, columns `[d, d', a_P, F_C]`
/// (`d` = spring elongation). With the spring force `s = k d + c d'`:
/// `d'' = (F_C - s) / m_C - a_P`, `a_C = (F_C - s) / m_C`, `F_P = s - m_P a_P`,
/// written `M0 + L S` with `S = [s; F_C]` (k once) and
/// `L = [e1 + e3] (1/m_C) [-1, 1] + [e2, 0]` (m_C once).
fn element(k: &Lft, m_c: &Lft) -> Result<Lft> {
    let m0 = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -M_P, 0.0, 0.0, 0.0, 0.0, 0.0,
        ],
    );
    let select_d = Lft::constant(DMatrix::from_row_slice(
        2,
        4,
        &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ))?;
    let rest = Lft::constant(DMatrix::from_row_slice(
        2,
        4,
        &[0.0, DAMPING, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    ))?;
    let s = (k * select_d + rest).build()?; // [k d + c d'; F_C]
    let rows = Lft::constant(DMatrix::from_column_slice(4, 1, &[0.0, 1.0, 0.0, 1.0]))?;
    let signs = Lft::constant(DMatrix::from_row_slice(1, 2, &[-1.0, 1.0]))?;
    let spring_row = Lft::constant(DMatrix::from_row_slice(
        4,
        2,
        &[0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    ))?;
    let l = (rows * (1.0 / m_c) * signs + spring_row).build()?;
    let abcd = (Lft::constant(m0)? + l * s).build()?;
    Lft::with_states(&abcd, 2)
}

/// Frequencies (rad/s) of the chain's modes from `K x = w^2 M x`, computed directly.
fn chain_frequencies(k: f64, m_c: f64, free: bool) -> Vec<f64> {
    // Node masses: node 0 is the base (free-free only), node j has m_C (+ m_P of the next element).
    let nodes = ELEMENTS + 1;
    let mut mass = vec![m_c + M_P; nodes];
    mass[0] = M_P;
    mass[ELEMENTS] = m_c;
    let mut stiffness = DMatrix::<f64>::zeros(nodes, nodes);
    for e in 0..ELEMENTS {
        stiffness[(e, e)] += k;
        stiffness[(e + 1, e + 1)] += k;
        stiffness[(e, e + 1)] -= k;
        stiffness[(e + 1, e)] -= k;
    }
    // Clamped: node 0 is fixed. Free-free: all nodes, but the rigid-body
    // mode (w = 0) does not appear in TITOP models, whose states are the
    // spring elongations: the rigid motion is the static gain instead.
    let first = if free { 0 } else { 1 };
    let n = nodes - first;
    // Symmetric form M^-1/2 K M^-1/2.
    let sym: DMatrix<f64> = DMatrix::from_fn(n, n, |i, j| {
        stiffness[(i + first, j + first)] / (mass[i + first] * mass[j + first]).sqrt()
    });
    let mut w: Vec<f64> = SymmetricEigen::new(sym)
        .eigenvalues
        .iter()
        .map(|l: &f64| l.max(0.0).sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    if free {
        w.remove(0);
    }
    w
}

fn main() -> Result<()> {
    let k = Parameter::new("k", 1000.0, Range::Percent(10.0))?; // N/m
    let m_c = Parameter::new("m_c", 3.0, Range::Interval(2.5, 4.0))?; // kg
    let (lk, lm) = (Lft::parameter(&k), Lft::parameter(&m_c));

    let one = element(&lk, &lm)?;
    let mut chain = one.clone();
    for _ in 1..ELEMENTS {
        // a_C of the chain drives a_P of the next element; its F_P loads F_C of the chain.
        chain = chain.star(&one, 1, 1)?;
    }
    // Inputs [a_P(base); F_C(tip)], outputs [F_P(base); a_C(tip)].
    chain = chain.renamed(
        vec!["a_base".into(), "F_tip".into()],
        vec!["F_base".into(), "a_tip".into()],
    )?;
    println!(
        "spring-mass chain: {} elements, {} states, {} inputs, {} outputs",
        ELEMENTS,
        chain.nx(),
        chain.nu(),
        chain.ny()
    );

    let reduced = chain.reduce(None)?;
    println!("\nparameter occurrences (before -> after reduction):");
    for b in &reduced.blocks {
        println!("  {:4} {:3} -> {}", b.name, b.before, b.after);
    }
    let chain = reduced.model;

    // Clamped base: a_base = 0 is an input, the tip is free.
    let clamped = chain.nominal()?;
    let free = chain.invio(&[0])?.nominal()?;
    for (label, sys, is_free) in [
        ("clamped-free", &clamped, false),
        ("free-free", &free, true),
    ] {
        let reference = chain_frequencies(k.nominal(), m_c.nominal(), is_free);
        let poles = sys.damp()?;
        let wn: Vec<f64> = poles.iter().filter(|p| p.im >= 0.0).map(|p| p.wn).collect();
        println!("\n{label} modes (rad/s): model vs independent K/M eigenvalues");
        for (w, r) in wn.iter().zip(&reference) {
            println!(
                "  {w:10.5}   {r:10.5}   (relative difference {:.1e})",
                if *r > 1e-9 {
                    (w - r).abs() / r
                } else {
                    (w - r).abs()
                }
            );
        }
    }

    println!("\nfirst clamped mode over the stiffness range:");
    for kv in [k.lo(), k.nominal(), k.hi()] {
        let sys = chain.eval(&[("k", kv)])?;
        let first = sys
            .damp()?
            .iter()
            .map(|p| p.wn)
            .fold(f64::INFINITY, f64::min);
        println!(
            "  k = {kv:7.1} N/m: {first:.5} rad/s (analytic {:.5})",
            chain_frequencies(kv, m_c.nominal(), false)[0]
        );
    }

    // Rigid-body checks: the static gains are the rigid chain's.
    let total_mass = ELEMENTS as f64 * (M_P + m_c.nominal());
    let clamped_gain = clamped.dcgain()?;
    let free_gain = free.dcgain()?;
    let show = |g: Option<f64>| g.map_or("integrator".to_string(), |g| format!("{g:+.12}"));
    println!("\nstatic gains (rigid chain, total mass {total_mass} kg):");
    println!(
        "  clamped F_base / a_base = {} kg   (expected -{total_mass})",
        show(clamped_gain.gain[0][0])
    );
    println!(
        "  free    a_tip / F_tip   = {} 1/kg (expected +1/{total_mass} = {:+.12})",
        show(free_gain.gain[1][1]),
        1.0 / total_mass
    );
    println!(
        "  free    a_base / F_base = {} 1/kg (F_base is applied by the chain on its parent)",
        show(free_gain.gain[0][0])
    );

    let w = sdt::linsys::logspace(1.0, 100.0, 5)?;
    let fr = clamped.select(&[1], &[1])?.freqresp(&w)?;
    println!("\ntip compliance |a_tip / F_tip| (clamped base):");
    for (wk, g) in w.iter().zip(&fr.response) {
        println!("  w = {wk:8.3} rad/s: {:10.4e} 1/kg", g[(0, 0)].norm());
    }
    Ok(())
}
