//! Tutorial 5 of the SDTlib guide, the short course on TITOP models: the
//! spring-mass element Z (MK_elem), its channel inversions, and three
//! elements closing a loop (MK_elem_cl).
//!
//! The guide builds Z from Simulink blocks and prints its poles under the
//! four boundary conditions (`Z`, `invio(Z,2)`, `inv(Z)`, `invio(Z,1)`), the
//! static gains of two minimal realisations, and the poles of the closed
//! triangle before and after `minreal`. Here Z is a model file
//! (`examples/tutorials/tut05_spring_mass.toml`: one flexible body with one
//! mode, free at P), turned into its TITOP form `[F_C; a_P] -> [a_C; F_P]`
//! by inverting the x channel at P, and the triangle is a model file with a
//! rigid closure (`tut05_closed_chain.toml`). The guide's numerical
//! application is lost; `k = 1` N/m, `m_P = 2` kg, `m_C = 3` kg are the only
//! values that reproduce its prints (TUTORIALS.md 5.1.1).
//!
//! The checks: the guide's three-digit poles, and the exact values
//! (`sqrt(k/m_C)`, the free-free and clamped-clamped closed forms, the
//! transfer matrix of Z at a frequency, the triangle's frequencies from an
//! independent 3-mass eigenvalue problem). sdt's closure is exact: the
//! triangle's two closure poles are exactly zero where the guide's print has
//! 6.2e-9 rad/s.
//!
//! Section 5.1.3 (four elements in an open chain) is not reproduced: its
//! element data and topology are lost, and four copies of Z do not give the
//! guide's frequencies (TUTORIALS.md 5.1.3).
//!
//! Run: `cargo run --release --example tutorial05_spring_mass`

#[path = "tutorials/report.rs"]
mod report;

use std::path::Path;

use nalgebra::{DMatrix, SymmetricEigen};
use num_complex::Complex64;
use report::Report;
use sdt::assembly;
use sdt::linsys::StateSpace;
use sdt::{Error, Result};

/// Spring stiffness (N/m) and the two masses (kg) of Z.
const K: f64 = 1.0;
const M_P: f64 = 2.0;
const M_C: f64 = 3.0;

fn main() {
    report::main_with(run)
}

/// The frequencies (rad/s) of the poles with a positive imaginary part, in
/// increasing order, and the largest magnitude of the other poles.
fn pairs(sys: &StateSpace) -> Result<(Vec<f64>, f64)> {
    let poles = sys.poles()?;
    let mut w: Vec<f64> = poles
        .iter()
        .filter(|p| p.im > 1e-6)
        .map(|p| p.norm())
        .collect();
    w.sort_by(f64::total_cmp);
    let rest = poles
        .iter()
        .filter(|p| p.im.abs() <= 1e-6)
        .map(|p| p.norm())
        .fold(0.0, f64::max);
    Ok((w, rest))
}

/// The single frequency of a system with one pole pair.
fn single_pair(sys: &StateSpace, what: &str) -> Result<f64> {
    match pairs(sys)?.0.as_slice() {
        [w] => Ok(*w),
        other => Err(Error::Numerical {
            context: what.to_string(),
            reason: format!("expected one pole pair, found frequencies {other:?}"),
        }),
    }
}

/// The static gain of `sys` (an integrating channel is an error).
fn static_gain(sys: &StateSpace, what: &str) -> Result<DMatrix<f64>> {
    sys.dcgain()?.matrix().ok_or_else(|| Error::Numerical {
        context: what.to_string(),
        reason: "a channel integrates".to_string(),
    })
}

/// Z in TITOP form, inputs `[F_C; a_P]`, outputs `[a_C; F_P]`, from the
/// free-floating model of the file.
fn element_z(dir: &Path) -> Result<(StateSpace, StateSpace)> {
    let free = assembly::load(&dir.join("tut05_spring_mass.toml"))?
        .lft
        .nominal()?;
    let inputs = [free.input_index("F_C(x)")?, free.input_index("W_P(1)")?];
    let outputs = [free.output_index("a_C(1)")?, free.output_index("Xdd_P(1)")?];
    // [F_C; W_P] -> [a_C; a_P]: the element free at both ends.
    let free_free = free.select(&inputs, &outputs)?;
    // Inverting the x channel at P prescribes a_P; its output is then the
    // wrench W_P applied on Z at P, and F_P (applied by Z on the outside)
    // is -W_P.
    let sign = StateSpace::gain(DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]))?;
    let z = free_free.invio(&[1])?.series(&sign)?;
    Ok((z, free_free))
}

/// The guide's derived transfer matrix of Z at `s = j w`.
fn z_closed_form(w: f64) -> [Complex64; 4] {
    let s2 = Complex64::new(-w * w, 0.0);
    let wc2 = K / M_C;
    let q = Complex64::new(wc2, 0.0) / (s2 + wc2);
    [s2 / (M_C * (s2 + wc2)), q, q, -M_P - M_C * q]
}

/// The frequencies (rad/s) of three masses on a triangle of unit springs,
/// the rigid mode left out: `K x = w^2 M x` solved as the symmetric
/// problem `M^-1/2 K M^-1/2`.
fn triangle_frequencies(masses: [f64; 3]) -> Vec<f64> {
    let k = DMatrix::from_row_slice(3, 3, &[2.0, -1.0, -1.0, -1.0, 2.0, -1.0, -1.0, -1.0, 2.0]) * K;
    let s = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        3,
        masses.iter().map(|m| 1.0 / m.sqrt()),
    ));
    let eig = SymmetricEigen::new(&s * k * &s);
    let mut w: Vec<f64> = eig
        .eigenvalues
        .iter()
        .filter(|l| **l > 1e-9)
        .map(|l| l.sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// Tutorial 5: the element, its inversions, and the closed triangle.
pub fn run() -> Result<Report> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/tutorials");
    let mut r = Report::new("Tutorial 5 - short course on TITOP models: the spring-mass element");
    r.text(format!(
        "data: k = {K} N/m, m_P = {M_P} kg, m_C = {M_C} kg (the guide's are lost; these reproduce its prints)"
    ));

    // 5.1.1: Z itself, against the guide's derived transfer matrix.
    let (z, free_free) = element_z(&dir)?;
    r.text(format!(
        "Z: {} states, inputs {:?}, outputs [a_C, F_P]",
        z.nx(),
        z.inputs()
    ));
    let w = 0.4;
    let g = z.freqresp(&[w])?.response[0].clone();
    let want = z_closed_form(w);
    let err = (0..4)
        .map(|k| (g[(k / 2, k % 2)] - want[k]).norm())
        .fold(0.0, f64::max);
    r.exact(
        "Z(j 0.4) against the closed form, largest entry error",
        err,
        0.0,
        1e-12,
        "Z(s) of TUTORIALS.md 5.1.1",
    );

    // 5.1.2: the four boundary conditions.
    r.text("poles under the four boundary conditions (rad/s):");
    let clamped_free = single_pair(&z, "Z")?;
    r.guide("Z (clamped P, free C)", clamped_free, "0.577");
    r.exact(
        "Z (clamped P, free C)",
        clamped_free,
        (K / M_C).sqrt(),
        1e-12,
        "sqrt(k/m_C)",
    );
    let z2 = z.invio(&[1])?;
    let free_free_w = single_pair(&z2, "invio(Z,2)")?;
    r.guide("invio(Z,2) (free P, free C)", free_free_w, "0.913");
    r.exact(
        "invio(Z,2) (free P, free C)",
        free_free_w,
        (K * (1.0 / M_P + 1.0 / M_C)).sqrt(),
        1e-12,
        "sqrt(k (1/m_P + 1/m_C))",
    );
    r.exact(
        "invio(Z,2) equals the file's free-free model (largest pole difference)",
        (free_free_w - single_pair(&free_free, "free-free")?).abs(),
        0.0,
        1e-12,
        "two routes to one model",
    );
    let zinv = z.invio(&[0, 1])?;
    let free_clamped = single_pair(&zinv, "inv(Z)")?;
    r.guide("inv(Z) (free P, clamped C)", free_clamped, "0.707");
    r.exact(
        "inv(Z) (free P, clamped C)",
        free_clamped,
        (K / M_P).sqrt(),
        1e-12,
        "sqrt(k/m_P)",
    );
    let z1 = z.invio(&[0])?;
    let (w1, rest1) = pairs(&z1)?;
    r.count(
        "invio(Z,1) (clamped P, clamped C): pole pairs",
        w1.len(),
        0,
        "a double integrator",
    );
    r.exact(
        "invio(Z,1): largest pole magnitude",
        rest1,
        0.0,
        1e-7,
        "poles 0, 0 (a Jordan block: computed to sqrt(eps |A|))",
    );

    // The two minimal realisations of the double integrator.
    let both = StateSpace::gain(DMatrix::from_row_slice(2, 1, &[1.0, 1.0]))?.series(&z1)?;
    let m = both.minreal(None)?;
    r.count(
        "minreal(invio(Z,1)*[1;1]): states removed",
        m.removed,
        2,
        "the guide",
    );
    let g = static_gain(&m.system, "minreal(invio(Z,1)*[1;1])")?;
    r.exact(
        "  static gain F_C / u (a_C = a_P = u)",
        g[0],
        M_C,
        1e-12,
        "m_C (guide: 3)",
    );
    r.exact(
        "  static gain F_P / u",
        g[1],
        -M_P,
        1e-12,
        "-m_P (guide: -2)",
    );
    let diff = z1.series(&StateSpace::gain(DMatrix::from_row_slice(
        1,
        2,
        &[1.0, -1.0],
    ))?)?;
    let m = diff.minreal(None)?;
    r.count(
        "minreal([1 -1]*invio(Z,1)): states removed",
        m.removed,
        2,
        "the guide",
    );
    let g = static_gain(&m.system, "minreal([1 -1]*invio(Z,1))")?;
    r.exact("  static gain per a_C", g[0], M_C, 1e-12, "m_C (guide: 3)");
    r.exact("  static gain per a_P", g[1], M_P, 1e-12, "m_P (guide: 2)");

    // 5.1.4: the closed triangle.
    let triangle = assembly::load(&dir.join("tut05_closed_chain.toml"))?;
    let u = StateSpace::gain(DMatrix::from_row_slice(2, 1, &[1.0, -1.0]))?;
    let g = u.series(&triangle.lft.nominal()?.select(&[0, 1], &[0])?)?;
    r.count(
        "closed triangle: states",
        g.nx(),
        6,
        "the guide (3 elements x 2)",
    );
    let (w, rest) = pairs(&g)?;
    let exact = triangle_frequencies([M_P + M_P, M_C + M_P, M_C + M_C]);
    r.count("  pole pairs away from zero", w.len(), 2, "the guide");
    r.exact(
        "  closure poles: largest magnitude (guide 6.17e-9)",
        rest,
        0.0,
        1e-9,
        "exactly zero for an exact closure",
    );
    for (k, (wk, printed)) in w.iter().zip(["0.738", "0.830"]).enumerate() {
        r.guide(format!("  frequency {}", k + 1), *wk, printed);
        r.exact(
            format!("  frequency {}", k + 1),
            *wk,
            exact.get(k).copied().unwrap_or(f64::NAN),
            1e-12,
            "masses 4, 5, 6 kg on a triangle of 1 N/m springs",
        );
    }
    let m = g.minreal(None)?;
    r.count("  minreal: states removed", m.removed, 2, "the guide");
    let (w, _) = pairs(&m.system)?;
    r.count(
        "  minreal: pole pairs left",
        w.len(),
        2,
        "0.738 and 0.830 rad/s",
    );
    Ok(r)
}
