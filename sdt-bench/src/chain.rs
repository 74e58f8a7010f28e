//! The benchmark chain: a free rigid hub carrying a chain of `n` flexible
//! panels, each hung from the previous one's tip by a revolute joint held
//! at a constant fold angle by a hinge mechanism (spring and damper).
//!
//! * panel `k` (`p{k}`): two-port flexible body (root `P`, tip `C`), two
//!   modes; the first modal frequency is the parameter `w{k}` (2
//!   occurrences), the second a constant;
//! * joint `j{k}`: revolute about `x`, constant angle, mechanism with the
//!   hinge stiffness parameter `k_h` shared by every joint (1 occurrence
//!   per joint) and a constant damping;
//! * inputs: the wrench on the hub at `B` (6), the torques of the root and
//!   tip hinges (`j0`, `j{n-1}`); outputs: the hub acceleration at `B` (6).
//!
//! So `nx = 6 n` (2 modes and 1 hinge per panel), `nu = 8`, `ny = 6`, and
//! `3 n` occurrences in `n + 1` parameters. This file only builds text (it
//! is shared with the build script).

/// The chain lengths the benchmarks cover.
pub const SIZES: [usize; 5] = [2, 4, 8, 16, 32];

/// Model name of the chain of `n` panels (`chain_8` and so on).
pub fn name(n: usize) -> String {
    format!("chain_{n}")
}

/// Nominal first modal frequency of panel `k` (rad/s).
fn w_nominal(k: usize) -> f64 {
    2.0 + 0.125 * k as f64
}

/// The model description (TOML) of the chain of `n >= 2` panels.
pub fn toml(n: usize) -> String {
    panels(n, false)
}

/// The star of `n >= 2` panels (`star_{n}`): the same panels, joints,
/// parameters, inputs and outputs as the chain, each panel hung directly
/// from the hub, at its point `A{k}` = `[0.1 k, 0.6, 0]` m (the assembly
/// benchmark's flexible star).
pub fn star_toml(n: usize) -> String {
    panels(n, true)
}

fn panels(n: usize, star: bool) -> String {
    assert!(n >= 2, "the chain needs a root and a tip hinge");
    let name = if star { format!("star_{n}") } else { name(n) };
    let mut s = format!("name = \"{name}\"\n\n");
    s += "[params.k_h]\nnominal = 40.0\npercent = 20\n\n";
    for k in 0..n {
        s += &format!(
            "[params.w{k}]\nnominal = {:?}\npercent = 10\n\n",
            w_nominal(k)
        );
    }
    let hub_points = if star {
        (0..n)
            .map(|k| format!(", A{k} = [{:?}, 0.6, 0]", 0.1 * k as f64))
            .collect::<String>()
    } else {
        ", A = [0, 0.6, 0]".to_string()
    };
    s += &format!(
        "[bodies.hub]\nkind = \"rigid\"\nmass = 200\n\
         inertia = [[30, 0, 0], [0, 25, 0], [0, 0, 35]]\ncom = [0, 0, 0]\n\
         points = {{ B = [0, 0, 0]{hub_points} }}\n\n"
    );
    for k in 0..n {
        s += &format!(
            "[bodies.p{k}]\nkind = \"flexible\"\nmass = 4\n\
             inertia = [[0.4, 0, 0], [0, 0.05, 0], [0, 0, 0.4]]\ncom = [0, 0.5, 0]\n\
             points = {{ P = [0, 0, 0], C = [0, 1, 0] }}\ndamping = 0.005\nmodes = [\n  \
             {{ omega = \"w{k}\", participation = [0, 0, 0.9, 0.7, 0, 0], shapes = {{ C = [0, 0, 0.3, 0.2, 0, 0] }} }},\n  \
             {{ omega = {w2:?}, participation = [0.8, 0, 0, 0, 0, -0.6], shapes = {{ C = [0.25, 0, 0, 0, 0, -0.2] }} }},\n]\n\n",
            w2 = 3.0 * w_nominal(k)
        );
        let parent = if star {
            format!("hub.A{k}")
        } else if k == 0 {
            "hub.A".to_string()
        } else {
            format!("p{}.C", k - 1)
        };
        s += &format!(
            "[joints.j{k}]\nkind = \"revolute\"\nparent = \"{parent}\"\nchild = \"p{k}.P\"\n\
             axis = [1, 0, 0]\nangle = 0.1\nmechanism = {{ stiffness = \"k_h\", damping = 0.5 }}\n\n"
        );
    }
    s += "[base]\nbody = \"hub\"\npoint = \"B\"\nfree = true\n\n\
          [[inputs]]\nname = \"W_B\"\nwrench = \"hub.B\"\n\n\
          [[inputs]]\nname = \"Cm_root\"\ntorque = \"j0\"\n\n";
    s += &format!("[[inputs]]\nname = \"Cm_tip\"\ntorque = \"j{}\"\n\n", n - 1);
    s += "[[outputs]]\nname = \"Xdd_B\"\naccel = \"hub.B\"\n";
    s
}

/// A parameter point inside the ranges, in declaration order (`k_h`, then
/// `w0..w{n-1}`): every value a few percent off its nominal.
pub fn point(n: usize) -> Vec<(String, f64)> {
    let mut v = vec![("k_h".to_string(), 0.9 * 40.0)];
    for k in 0..n {
        let f = if k % 2 == 0 { 1.04 } else { 0.97 };
        v.push((format!("w{k}"), f * w_nominal(k)));
    }
    v
}
