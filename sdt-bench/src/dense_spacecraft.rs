//! Random spacecraft with dense modal couplings, the size the performance
//! targets are quoted for (44 states, 8 inputs, 6 outputs): the layout of
//! the bundled `sc_ten_mode_arrays` (a free rigid hub of uncertain mass
//! `m_hub`, two flexible arrays on revolute drives sharing the angle
//! `theta`, drive stiffness and damping), but each array's ten modes have
//! random, full participation factors (every mode couples with all six
//! rigid directions at `P`) and random frequencies.
//!
//! Positive residual mass by construction: with `D_P = R^T R` the array's
//! rigid mass at `P` (Cholesky) and `X` a random `10 x 6` matrix scaled to
//! a Frobenius norm `rho < 1`, the participation factors `L = X R` give
//! `D_P - L^T L = R^T (I - X^T X) R`, positive definite since
//! `|X|_2 <= |X|_F = rho`. The same seed gives the same text. This file
//! only builds text (no dependency), so that a build script can use it.

/// A small deterministic generator (SplitMix64): the models are reproducible
/// from their seed without a dependency.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[-1, 1)`.
    fn symmetric(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Number of flexible modes per array.
pub const MODES: usize = 10;

/// Panel mass (kg), inertia at its centre of mass (kg m^2) and centre of
/// mass in the panel frame (m): the bundled model's panel.
const MASS: f64 = 18.0;
const INERTIA: [f64; 3] = [18.37635, 6.00135, 24.375];
const COM: [f64; 3] = [0.0, 1.75, 0.0];

/// Fraction of the Frobenius norm bound `|X|_F < 1` used: the residual
/// mass keeps at least `1 - RHO^2` of the rigid mass in every direction.
const RHO: f64 = 0.9;

/// Model name of the spacecraft with seed `seed`.
pub fn name(seed: u64) -> String {
    format!("dense_spacecraft_{seed}")
}

/// The rigid mass matrix of the panel at `P` (the panel frame's origin),
/// `[m I, -m [c]x; m [c]x, J_c - m [c]x [c]x]`, rows and columns
/// `[translation; rotation]`.
fn rigid_mass_at_p() -> [[f64; 6]; 6] {
    let c = COM;
    let cx = [[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]];
    let mut d = [[0.0; 6]; 6];
    for i in 0..3 {
        d[i][i] = MASS;
        for j in 0..3 {
            d[i][3 + j] = -MASS * cx[i][j];
            d[3 + i][j] = MASS * cx[i][j];
            let cxcx: f64 = (0..3).map(|k| cx[i][k] * cx[k][j]).sum();
            d[3 + i][3 + j] = if i == j { INERTIA[i] } else { 0.0 } - MASS * cxcx;
        }
    }
    d
}

/// Upper Cholesky factor `R` with `D = R^T R` of a symmetric positive
/// definite 6 x 6 matrix.
fn cholesky_upper(d: &[[f64; 6]; 6]) -> [[f64; 6]; 6] {
    let mut r = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in i..6 {
            let s: f64 = d[i][j] - (0..i).map(|k| r[k][i] * r[k][j]).sum::<f64>();
            r[i][j] = if i == j { s.sqrt() } else { s / r[i][i] };
        }
    }
    r
}

/// Ten modes of one array: frequencies (rad/s, sorted) and participation
/// factors at `P` (kg^(1/2), kg^(1/2) m), with a positive residual mass.
fn modes(rng: &mut SplitMix) -> Vec<(f64, [f64; 6])> {
    let r = cholesky_upper(&rigid_mass_at_p());
    let mut x = [[0.0; 6]; MODES];
    for row in &mut x {
        for v in row.iter_mut() {
            *v = rng.symmetric();
        }
    }
    let frobenius = x.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    // Log-uniform frequencies between 0.5 and 25 Hz.
    let mut omegas: Vec<f64> = (0..MODES)
        .map(|_| 2.0 * std::f64::consts::PI * 0.5 * 50f64.powf(rng.unit()))
        .collect();
    omegas.sort_by(f64::total_cmp);
    omegas
        .into_iter()
        .zip(&x)
        .map(|(omega, row)| {
            let mut l = [0.0; 6];
            for (j, lj) in l.iter_mut().enumerate() {
                *lj = (0..6).map(|k| RHO / frobenius * row[k] * r[k][j]).sum();
            }
            (omega, l)
        })
        .collect()
}

/// The model description (TOML) of the spacecraft with seed `seed`.
pub fn toml(seed: u64) -> String {
    let mut rng = SplitMix(seed);
    let mut s = format!(
        "# Random spacecraft (seed {seed}): the layout of sc_ten_mode_arrays with\n\
         # dense, random participation factors and a positive residual mass.\n\
         name = \"{}\"\n\n\
         [params.theta]\nnominal = 0.0\nrange = [-3.141592653589793, 3.141592653589793]\nangle = true\n\n\
         [params.m_hub]\nnominal = 1000.0\npercent = 20\n\n\
         [bodies.hub]\nkind = \"rigid\"\nmass = \"m_hub\"\n\
         inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]]\ncom = [0, 0, 0]\n\
         points = {{ A1 = [0, 1, 0], A2 = [0, -1, 0], B = [0, 0, 0] }}\n\n",
        name(seed)
    );
    for array in ["sa1", "sa2"] {
        s += &format!(
            "[bodies.{array}]\nkind = \"flexible\"\nmass = {MASS:?}\n\
             inertia = [[{:?}, 0, 0], [0, {:?}, 0], [0, 0, {:?}]]\n\
             com = [{:?}, {:?}, {:?}]\npoints = {{ P = [0, 0, 0] }}\ndamping = 0.003\nmodes = [\n",
            INERTIA[0], INERTIA[1], INERTIA[2], COM[0], COM[1], COM[2]
        );
        for (omega, l) in modes(&mut rng) {
            s += &format!(
                "  {{ omega = {omega:?}, participation = [{:?}, {:?}, {:?}, {:?}, {:?}, {:?}] }},\n",
                l[0], l[1], l[2], l[3], l[4], l[5]
            );
        }
        s += "]\n\n";
    }
    s += "[joints.sadm1]\nkind = \"revolute\"\nparent = \"hub.A1\"\nchild = \"sa1.P\"\n\
          axis = [0, 1, 0]\nangle = \"theta\"\nmechanism = { stiffness = 1000, damping = 50 }\n\n\
          [joints.sadm2]\nkind = \"revolute\"\nparent = \"hub.A2\"\nchild = \"sa2.P\"\n\
          orientation = [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]\naxis = [0, -1, 0]\nangle = \"theta\"\n\
          mechanism = { stiffness = 1000, damping = 50 }\n\n\
          [base]\nbody = \"hub\"\npoint = \"B\"\nfree = true\n\n\
          [[inputs]]\nname = \"W_B\"\nwrench = \"hub.B\"\n\n\
          [[inputs]]\nname = \"Cm1\"\ntorque = \"sadm1\"\n\n\
          [[inputs]]\nname = \"Cm2\"\ntorque = \"sadm2\"\n\n\
          [[outputs]]\nname = \"Xdd_B\"\naccel = \"hub.B\"\n";
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The residual mass `D_P - L^T L` of each array is positive definite,
    /// with `x^T (D_P - L^T L) x >= (1 - RHO^2) x^T D_P x` for random `x`
    /// (the construction's bound), and the model has the target size.
    #[test]
    fn residual_mass_is_positive_and_size_is_44_8_6() {
        let d = rigid_mass_at_p();
        let mut rng = SplitMix(7);
        let l = modes(&mut rng);
        let quad = |m: &dyn Fn(usize, usize) -> f64, x: &[f64; 6]| -> f64 {
            (0..6)
                .map(|i| (0..6).map(|j| x[i] * m(i, j) * x[j]).sum::<f64>())
                .sum()
        };
        for _ in 0..100 {
            let x: [f64; 6] = std::array::from_fn(|_| rng.symmetric());
            let rigid = quad(&|i, j| d[i][j], &x);
            let residual = quad(
                &|i, j| d[i][j] - l.iter().map(|(_, v)| v[i] * v[j]).sum::<f64>(),
                &x,
            );
            assert!(
                residual >= (1.0 - RHO * RHO) * rigid * (1.0 - 1e-12),
                "{residual} {rigid}"
            );
        }
        // Dense: every participation factor is nonzero.
        assert!(l.iter().all(|(_, li)| li.iter().all(|v| *v != 0.0)));
        let spec = sdt_core::spec::ModelSpec::from_toml(&toml(7), "dense.toml").unwrap();
        let model =
            sdt_core::assembly::build(&spec, "dense.toml", std::path::Path::new(".")).unwrap();
        let sys = model.lft.eval(&[("theta", 0.7)]).unwrap();
        assert_eq!((sys.nx(), sys.nu(), sys.ny()), (44, 8, 6));
    }
}
