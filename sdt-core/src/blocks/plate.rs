//! The Kirchhoff-Love rectangular plate superelement (SUPERELEMENTS.md
//! sections 1 and 3).
//!
//! A uniform plate `[0, a] x [0, b] x [-t/2, t/2]` in its frame (origin at a
//! corner, `z` normal). Its in-plane motion `(x, y, rz)` is rigid; its
//! out-of-plane motion `(z, rx, ry)` is Kirchhoff-Love bending with the
//! rotary inertia of the thickness. The free bending model (the 18-monomial
//! Ritz field of section 3.3, or a Bogner-Fox-Schmit mesh, section 3.4) is
//! clamped at the parent port `P` (or on a rigid root edge through `P`) and
//! reduced to clamped modes by the reduction shared with the beam
//! ([`super::superelement`]); the result is the data of the flexible N-port
//! body ([`super::flexible::flexible_body`]).

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::block_error;
use super::flexible::FlexibleBodyData;
use super::superelement::{
    body_data, cluster_split, reduce, FeModel, ModalDamping, Reduced, RigidData,
};
use crate::error::Result;
use crate::kinematics::{rigid_model, tau};

/// Finest mesh accepted in each direction. The clamped modes come from a
/// dense eigensolver, `O(d^3)` in the `d = 4 (nx + 1)(ny + 1)` coordinates
/// (1156 at 16 x 16).
pub const MAX_MESH: usize = 16;

/// Number of modes of the reference superelement (section 3.3).
pub const REFERENCE_MODES: usize = 18;

/// The flexible directions `(z, rx, ry)` and their components in
/// `[x y z rx ry rz]`: `theta_x = w_y`, `theta_y = -w_x` are right-handed,
/// so no sign changes (section 3.5).
const DIRECTIONS: [(usize, f64); 3] = [(2, 1.0), (3, 1.0), (4, 1.0)];

/// An edge of the plate, for a rigid root fitting (section 3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Edge {
    /// `x = 0`.
    X0,
    /// `x = length`.
    X1,
    /// `y = 0`.
    Y0,
    /// `y = width`.
    Y1,
}

impl Edge {
    /// The model-file spelling: `"x0"`, `"x1"`, `"y0"`, `"y1"`.
    pub fn name(self) -> &'static str {
        match self {
            Edge::X0 => "x0",
            Edge::X1 => "x1",
            Edge::Y0 => "y0",
            Edge::Y1 => "y1",
        }
    }
}

/// The data of a uniform rectangular plate (SUPERELEMENTS.md section 3.1),
/// SI units; points are `[x, y]` in the plate frame, m.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateData {
    /// Length `a` along `x`, m (> 0).
    pub length: f64,
    /// Width `b` along `y`, m (> 0).
    pub width: f64,
    /// Thickness `t`, m (> 0).
    pub thickness: f64,
    /// Density `rho`, kg/m^3 (> 0).
    pub density: f64,
    /// Young's modulus `E`, Pa (> 0).
    pub young: f64,
    /// Poisson's ratio `nu` (dimensionless, in `(-1, 0.5]`).
    pub poisson: f64,
    /// Damping ratios of the kept modes.
    pub damping: ModalDamping,
    /// The parent port `P`, m (on the plate; a mesh node with `mesh`).
    pub parent: [f64; 2],
    /// The child ports in declaration order: name and point, m.
    pub children: Vec<(String, [f64; 2])>,
    /// `[nx, ny]` Bogner-Fox-Schmit rectangles (1 to [`MAX_MESH`] each);
    /// `None` takes the 18-mode reference superelement.
    pub mesh: Option<[usize; 2]>,
    /// A rigid root fitting: every coordinate of that edge's nodes follows
    /// `P`, which must lie on it (mesh only).
    pub clamped_edge: Option<Edge>,
    /// Number of kept modes; `None` keeps all.
    pub modes: Option<usize>,
}

impl PlateData {
    /// Checks the data of plate `block` (the errors [`plate_body_data`]
    /// lists, but for the mode count and the reduction) and returns the
    /// checked numbers.
    fn validate(&self, block: &str) -> Result<Plate> {
        let data = self;
        let positive = |key: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(x)
            } else {
                Err(block_error(
                    block,
                    format!("{key} = {x}: must be finite and positive"),
                ))
            }
        };
        let a = positive("length", data.length)?;
        let b = positive("width", data.width)?;
        let t = positive("thickness", data.thickness)?;
        let rho = positive("density", data.density)?;
        let e = positive("young", data.young)?;
        let nu = data.poisson;
        if !(nu.is_finite() && nu > -1.0 && nu <= 0.5) {
            return Err(block_error(
                block,
                format!("poisson = {nu}: must lie in (-1, 0.5]"),
            ));
        }
        let tol = 1e-9 * a.max(b);
        let mut points = vec![("parent port P".to_string(), data.parent)];
        points.extend(
            data.children
                .iter()
                .map(|(name, p)| (format!("point {name}"), *p)),
        );
        for (what, p) in &points {
            let inside = |x: f64, l: f64| x.is_finite() && x >= -tol && x <= l + tol;
            if !(inside(p[0], a) && inside(p[1], b)) {
                return Err(block_error(
                    block,
                    format!(
                        "{what} = [{}, {}] lies outside the plate [0, {a}] x [0, {b}] (m)",
                        p[0], p[1]
                    ),
                ));
            }
        }
        if let Some(edge) = data.clamped_edge {
            if data.mesh.is_none() {
                return Err(block_error(
                    block,
                    format!(
                        "clamped_edge = \"{}\" needs mesh = [nx, ny] (the reference superelement is clamped at P only)",
                        edge.name()
                    ),
                ));
            }
        }
        let mut parent = Vector3::new(data.parent[0], data.parent[1], 0.0);
        let mut children: Vec<(String, Vector3<f64>)> = data
            .children
            .iter()
            .map(|(name, p)| (name.clone(), Vector3::new(p[0], p[1], 0.0)))
            .collect();
        let mut nodes = Vec::new();
        let mesh = match data.mesh {
            None => None,
            Some([nx, ny]) => {
                if !(1..=MAX_MESH).contains(&nx) || !(1..=MAX_MESH).contains(&ny) {
                    return Err(block_error(
                        block,
                        format!(
                            "mesh = [{nx}, {ny}]: each count must lie in 1..={MAX_MESH} (at most {MAX_MESH} x {MAX_MESH}: the clamped modes come from a dense eigensolver, O(d^3) in the 4 (nx + 1)(ny + 1) coordinates)"
                        ),
                    ));
                }
                let mesh = Mesh {
                    nx,
                    ny,
                    hx: a / nx as f64,
                    hy: b / ny as f64,
                };
                // Ports are nodes: each point is moved onto its node (by at
                // most the tolerance) so that the port maps and tau agree.
                for (k, (what, p)) in points.iter().enumerate() {
                    let ix = (p[0] / mesh.hx).round();
                    let iy = (p[1] / mesh.hy).round();
                    let (x, y) = (ix * mesh.hx, iy * mesh.hy);
                    if (p[0] - x).abs() > tol || (p[1] - y).abs() > tol {
                        return Err(block_error(
                            block,
                            format!(
                                "{what} = [{}, {}] is not a node of mesh = [{nx}, {ny}] (node spacing {} m along x, {} m along y)",
                                p[0], p[1], mesh.hx, mesh.hy
                            ),
                        ));
                    }
                    // In range: the point lies within the plate.
                    let (ix, iy) = (
                        ix.clamp(0.0, nx as f64) as usize,
                        iy.clamp(0.0, ny as f64) as usize,
                    );
                    nodes.push(mesh.node(ix, iy));
                    let at = Vector3::new(ix as f64 * mesh.hx, iy as f64 * mesh.hy, 0.0);
                    if k == 0 {
                        parent = at;
                    } else {
                        children[k - 1].1 = at;
                    }
                }
                if let Some(edge) = data.clamped_edge {
                    let (ix, iy) = (nodes[0] % (nx + 1), nodes[0] / (nx + 1));
                    let on = match edge {
                        Edge::X0 => ix == 0,
                        Edge::X1 => ix == nx,
                        Edge::Y0 => iy == 0,
                        Edge::Y1 => iy == ny,
                    };
                    if !on {
                        return Err(block_error(
                            block,
                            format!(
                                "clamped_edge = \"{}\": the parent port P = [{}, {}] is not on that edge",
                                edge.name(),
                                data.parent[0],
                                data.parent[1]
                            ),
                        ));
                    }
                }
                Some(mesh)
            }
        };
        Ok(Plate {
            a,
            b,
            t,
            rho,
            d: e * t.powi(3) / (12.0 * (1.0 - nu * nu)),
            nu,
            parent,
            children,
            mesh,
            nodes,
            edge: data.clamped_edge,
        })
    }
}

/// The free out-of-plane model of a plate (section 1.1), physical
/// coordinates: for the reference superelement `[z_P, rx_P, ry_P,
/// c_1..c_18]` (m, rad, m); for a mesh `[w, w_x, w_y, w_xy]` per node (m,
/// -, -, 1/m), node `iy (nx + 1) + ix`.
#[derive(Debug, Clone)]
pub struct PlateModel {
    /// Mass `M` (`d x d`; kg, kg m, kg m^2 by coordinate kinds).
    pub mass: DMatrix<f64>,
    /// Stiffness `K` (`d x d`; N/m, N, N m by coordinate kinds).
    pub stiffness: DMatrix<f64>,
    /// Rigid map `R` (`d x 3`): the coordinates of a unit rigid motion
    /// `(z, rx, ry)` of `P`.
    pub rigid: DMatrix<f64>,
    /// Clamped set `c` (coordinate indices, ascending).
    pub clamped: Vec<usize>,
    /// Port maps `G_i` (`3 x d`, rows `(z, rx, ry)`) of the children,
    /// stacked in declaration order.
    pub ports: DMatrix<f64>,
}

/// The element matrices of the Bogner-Fox-Schmit rectangle of size `hx x hy`
/// (m), coordinates `[w, w_x, w_y, w_xy]` at the corners `(0, 0)`, `(hx, 0)`,
/// `(hx, hy)`, `(0, hy)` (section 3.4): `M_e = rho t m0 + (rho t^3 / 12) m1`
/// and `K_e = D k`, `D` the flexural rigidity (N m).
#[derive(Debug, Clone, PartialEq)]
pub struct BfsElement {
    /// `int N N^T` (`16 x 16`, m^2 by the coordinates' units).
    pub m0: DMatrix<f64>,
    /// `int (N_x N_x^T + N_y N_y^T)`.
    pub m1: DMatrix<f64>,
    /// The bending energy matrix per unit `D`.
    pub k: DMatrix<f64>,
}

/// The Bogner-Fox-Schmit element (section 3.4) for Poisson's ratio `nu`,
/// from the exact 1D Hermite matrices.
pub fn bfs_element(hx: f64, hy: f64, nu: f64) -> BfsElement {
    let (x, y) = (Hermite::new(hx), Hermite::new(hy));
    // Local coordinate p: corner p / 4, derivative kind p % 4.
    let corner = [(0, 0), (1, 0), (1, 1), (0, 1)];
    let kind = [(0, 0), (1, 0), (0, 1), (1, 1)];
    let ab = |p: usize| {
        let (i, j) = corner[p / 4];
        let (al, be) = kind[p % 4];
        (2 * i + al, 2 * j + be)
    };
    let mut e = BfsElement {
        m0: DMatrix::zeros(16, 16),
        m1: DMatrix::zeros(16, 16),
        k: DMatrix::zeros(16, 16),
    };
    for p in 0..16 {
        let (ap, bp) = ab(p);
        for q in 0..16 {
            let (aq, bq) = ab(q);
            e.m0[(p, q)] = x.a0[ap][aq] * y.a0[bp][bq];
            e.m1[(p, q)] = x.a1[ap][aq] * y.a0[bp][bq] + x.a0[ap][aq] * y.a1[bp][bq];
            e.k[(p, q)] = x.a2[ap][aq] * y.a0[bp][bq]
                + x.a0[ap][aq] * y.a2[bp][bq]
                + nu * (x.c[ap][aq] * y.c[bq][bp] + x.c[aq][ap] * y.c[bp][bq])
                + 2.0 * (1.0 - nu) * x.a1[ap][aq] * y.a1[bp][bq];
        }
    }
    e
}

/// The free model of plate `block` (section 3.3 or 3.4, physical
/// coordinates), after the data checks of [`plate_body_data`].
pub fn plate_model(block: &str, data: &PlateData) -> Result<PlateModel> {
    let plate = data.validate(block)?;
    Ok(plate.model().0)
}

/// The flexible N-port data of plate `block` (SUPERELEMENTS.md section 3):
/// the rigid data of the solid box (mass kg, inertia at the centre of mass
/// kg m^2, points m), the parent and child ports in the plate plane, and the
/// kept clamped-at-`P` modes (rad/s, ascending) with participation factors
/// (kg^(1/2), kg^(1/2) m) and shapes at the children (kg^(-1/2),
/// kg^(-1/2) m^(-1)), nonzero in `(z, rx, ry)` only.
///
/// Errors (`Error::Block`, naming the plate and the key): a datum that is
/// not finite or out of range, a point outside the plate or (with `mesh`)
/// not on a mesh node, a mesh finer than [`MAX_MESH`], `clamped_edge`
/// without `mesh` or with `P` off that edge, a mode count out of range or
/// one that splits a cluster of equal frequencies, or a reduction whose
/// checks fail (section 1).
pub fn plate_body_data(block: &str, data: &PlateData) -> Result<FlexibleBodyData> {
    let plate = data.validate(block)?;
    let (model, unit) = plate.model();
    let total = model.mass.nrows() - model.clamped.len();
    let kept = data.modes.unwrap_or(total);
    if kept == 0 || kept > total {
        return Err(block_error(
            block,
            format!("modes = {kept}: {} has 1 to {total} modes", plate.what()),
        ));
    }
    let red = plate.reduced(block, &model, &unit)?;
    if let Some((lo, hi)) = cluster_split(&red.omega, kept) {
        let need = (kept + 1..=total)
            .find(|&m| cluster_split(&red.omega, m).is_none())
            .unwrap_or(total);
        return Err(block_error(
            block,
            format!(
                "modes = {kept} splits the equal frequencies {lo} and {hi} rad/s: use modes = {need}"
            ),
        ));
    }
    let modes = red.embedded(&DIRECTIONS);
    body_data(
        block,
        &plate.rigid(),
        plate.parent,
        plate.children.clone(),
        &modes[..kept],
        &data.damping,
    )
}

// ---------------------------------------------------------------- data

/// A mesh: element counts and sizes (m).
#[derive(Debug, Clone, Copy)]
struct Mesh {
    nx: usize,
    ny: usize,
    hx: f64,
    hy: f64,
}

impl Mesh {
    fn node(&self, ix: usize, iy: usize) -> usize {
        iy * (self.nx + 1) + ix
    }
}

/// The checked numbers of a plate (SI units).
#[derive(Debug, Clone)]
struct Plate {
    a: f64,
    b: f64,
    t: f64,
    rho: f64,
    /// Flexural rigidity `E t^3 / (12 (1 - nu^2))`, N m.
    d: f64,
    nu: f64,
    /// `P`, on its node for a mesh.
    parent: Vector3<f64>,
    children: Vec<(String, Vector3<f64>)>,
    mesh: Option<Mesh>,
    /// Node of `P` and of each child (mesh only).
    nodes: Vec<usize>,
    edge: Option<Edge>,
}

impl Plate {
    /// The model's name in messages.
    fn what(&self) -> String {
        match (self.mesh, self.edge) {
            (None, _) => "the reference superelement".to_string(),
            (Some(m), None) => format!("mesh = [{}, {}]", m.nx, m.ny),
            (Some(m), Some(e)) => {
                format!("mesh = [{}, {}] clamped on edge {}", m.nx, m.ny, e.name())
            }
        }
    }

    /// `m = rho a b t`, `G = (a/2, b/2, 0)`, `J_G = (m/12) diag(b^2 + t^2,
    /// a^2 + t^2, a^2 + b^2)`: the solid box (section 3.2).
    fn rigid(&self) -> RigidData {
        let m = self.rho * self.a * self.b * self.t;
        let (a2, b2, t2) = (self.a * self.a, self.b * self.b, self.t * self.t);
        RigidData {
            mass: m,
            inertia: Matrix3::from_diagonal(&Vector3::new(
                m / 12.0 * (b2 + t2),
                m / 12.0 * (a2 + t2),
                m / 12.0 * (a2 + b2),
            )),
            com: Vector3::new(self.a / 2.0, self.b / 2.0, 0.0),
        }
    }

    /// The free model in physical coordinates and the coordinate scaling
    /// used for the reduction (physical value per model unit).
    fn model(&self) -> (PlateModel, Vec<f64>) {
        match self.mesh {
            None => {
                let m = self.ritz_model();
                let d = m.mass.nrows();
                (m, vec![1.0; d])
            }
            Some(mesh) => {
                let m = self.bfs_model(&mesh);
                // (w, hx w_x, hy w_y, hx hy w_xy): entries of one order.
                let per = [1.0, 1.0 / mesh.hx, 1.0 / mesh.hy, 1.0 / (mesh.hx * mesh.hy)];
                let d = m.mass.nrows();
                (m, (0..d).map(|c| per[c % 4]).collect())
            }
        }
    }

    /// Section 1 on the scaled model, with the box's rigid blocks.
    fn reduced(&self, block: &str, model: &PlateModel, unit: &[f64]) -> Result<Reduced> {
        // q_phys = U q: M and K become U M U, R becomes U^-1 R, G becomes G U.
        let both = |m: &DMatrix<f64>| {
            DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| unit[i] * m[(i, j)] * unit[j])
        };
        let scaled = FeModel {
            mass: both(&model.mass),
            stiffness: both(&model.stiffness),
            rigid: DMatrix::from_fn(model.rigid.nrows(), 3, |i, j| model.rigid[(i, j)] / unit[i]),
            clamped: model.clamped.clone(),
            port: DMatrix::from_fn(model.ports.nrows(), model.ports.ncols(), |i, j| {
                model.ports[(i, j)] * unit[j]
            }),
            unit: unit.to_vec(),
        };
        let rigid = self.rigid();
        let d_p = rigid_model(rigid.mass, &rigid.inertia, &(self.parent - rigid.com));
        let restrict = |m: &nalgebra::Matrix6<f64>| {
            DMatrix::from_fn(3, 3, |r, s| m[(DIRECTIONS[r].0, DIRECTIONS[s].0)])
        };
        let nc = self.children.len();
        let mut t = DMatrix::zeros(3 * nc, 3);
        for (i, (_, c)) in self.children.iter().enumerate() {
            t.view_mut((3 * i, 0), (3, 3))
                .copy_from(&restrict(&tau(&(self.parent - c))));
        }
        reduce(block, &self.what(), &scaled, &restrict(&d_p), &t)
    }

    /// The reference superelement (section 3.3): `w = z_P + dy rx_P - dx
    /// ry_P + sum_k c_k u^i v^j`, integrated by 6 x 6 Gauss-Legendre (exact
    /// for degree 10 in each variable).
    fn ritz_model(&self) -> PlateModel {
        let d = 3 + REFERENCE_MODES;
        let (mut mass, mut stiffness) = (DMatrix::zeros(d, d), DMatrix::zeros(d, d));
        let (mu, rot) = (self.rho * self.t, self.rho * self.t.powi(3) / 12.0);
        for (xi, wx) in GAUSS6 {
            for (yi, wy) in GAUSS6 {
                let (x, y) = (0.5 * self.a * (1.0 + xi), 0.5 * self.b * (1.0 + yi));
                let wt = 0.25 * self.a * self.b * wx * wy;
                let f = self.field(x, y);
                for p in 0..d {
                    for q in 0..d {
                        mass[(p, q)] += wt
                            * (mu * f.w[p] * f.w[q]
                                + rot * (f.wx[p] * f.wx[q] + f.wy[p] * f.wy[q]));
                        stiffness[(p, q)] += wt
                            * self.d
                            * (f.wxx[p] * f.wxx[q]
                                + f.wyy[p] * f.wyy[q]
                                + self.nu * (f.wxx[p] * f.wyy[q] + f.wyy[p] * f.wxx[q])
                                + 2.0 * (1.0 - self.nu) * f.wxy[p] * f.wxy[q]);
                    }
                }
            }
        }
        let mut rigid = DMatrix::zeros(d, 3);
        for r in 0..3 {
            rigid[(r, r)] = 1.0;
        }
        let nc = self.children.len();
        let mut ports = DMatrix::zeros(3 * nc, d);
        for (i, (_, c)) in self.children.iter().enumerate() {
            let f = self.field(c.x, c.y);
            for p in 0..d {
                ports[(3 * i, p)] = f.w[p];
                ports[(3 * i + 1, p)] = f.wy[p];
                ports[(3 * i + 2, p)] = -f.wx[p];
            }
        }
        PlateModel {
            mass,
            stiffness,
            rigid,
            clamped: vec![0, 1, 2],
            ports,
        }
    }

    /// The Ritz field's basis at `(x, y)` and its derivatives.
    fn field(&self, x: f64, y: f64) -> Field {
        let (dx, dy) = (x - self.parent.x, y - self.parent.y);
        let (u, v) = (dx / self.a, dy / self.b);
        let pw = |s: f64, n: i32| if n < 0 { 0.0 } else { s.powi(n) };
        let mut f = Field::default();
        f.w[0] = 1.0;
        f.w[1] = dy;
        f.w[2] = -dx;
        f.wx[2] = -1.0;
        f.wy[1] = 1.0;
        for (k, &(i, j)) in MONOMIALS.iter().enumerate() {
            let p = 3 + k;
            let (fi, fj) = (f64::from(i), f64::from(j));
            f.w[p] = pw(u, i) * pw(v, j);
            f.wx[p] = fi * pw(u, i - 1) * pw(v, j) / self.a;
            f.wy[p] = fj * pw(u, i) * pw(v, j - 1) / self.b;
            f.wxx[p] = fi * (fi - 1.0) * pw(u, i - 2) * pw(v, j) / (self.a * self.a);
            f.wyy[p] = fj * (fj - 1.0) * pw(u, i) * pw(v, j - 2) / (self.b * self.b);
            f.wxy[p] = fi * fj * pw(u, i - 1) * pw(v, j - 1) / (self.a * self.b);
        }
        f
    }

    /// A uniform Bogner-Fox-Schmit mesh (section 3.4), clamped at `P`'s
    /// `(w, w_x, w_y)` or on every coordinate of the root edge.
    fn bfs_model(&self, mesh: &Mesh) -> PlateModel {
        let (nx, ny) = (mesh.nx, mesh.ny);
        let nodes = (nx + 1) * (ny + 1);
        let d = 4 * nodes;
        let e = bfs_element(mesh.hx, mesh.hy, self.nu);
        let (mu, rot) = (self.rho * self.t, self.rho * self.t.powi(3) / 12.0);
        let m_e = &e.m0 * mu + &e.m1 * rot;
        let k_e = &e.k * self.d;
        let (mut mass, mut stiffness) = (DMatrix::zeros(d, d), DMatrix::zeros(d, d));
        for r in 0..ny {
            for c in 0..nx {
                let corners = [
                    mesh.node(c, r),
                    mesh.node(c + 1, r),
                    mesh.node(c + 1, r + 1),
                    mesh.node(c, r + 1),
                ];
                let g = |p: usize| 4 * corners[p / 4] + p % 4;
                for p in 0..16 {
                    for q in 0..16 {
                        mass[(g(p), g(q))] += m_e[(p, q)];
                        stiffness[(g(p), g(q))] += k_e[(p, q)];
                    }
                }
            }
        }
        // w = z + dy rx - dx ry, w_x = -ry, w_y = rx, w_xy = 0 (section 3.2).
        let mut rigid = DMatrix::zeros(d, 3);
        for iy in 0..=ny {
            for ix in 0..=nx {
                let n = mesh.node(ix, iy);
                let dx = ix as f64 * mesh.hx - self.parent.x;
                let dy = iy as f64 * mesh.hy - self.parent.y;
                rigid[(4 * n, 0)] = 1.0;
                rigid[(4 * n, 1)] = dy;
                rigid[(4 * n, 2)] = -dx;
                rigid[(4 * n + 1, 2)] = -1.0;
                rigid[(4 * n + 2, 1)] = 1.0;
            }
        }
        let nc = self.children.len();
        let mut ports = DMatrix::zeros(3 * nc, d);
        for (i, &n) in self.nodes[1..].iter().enumerate() {
            ports[(3 * i, 4 * n)] = 1.0;
            ports[(3 * i + 1, 4 * n + 2)] = 1.0;
            ports[(3 * i + 2, 4 * n + 1)] = -1.0;
        }
        let p = self.nodes[0];
        let clamped = match self.edge {
            None => vec![4 * p, 4 * p + 1, 4 * p + 2],
            Some(edge) => {
                let mut on: Vec<usize> = (0..nodes)
                    .filter(|&n| {
                        let (ix, iy) = (n % (nx + 1), n / (nx + 1));
                        match edge {
                            Edge::X0 => ix == 0,
                            Edge::X1 => ix == nx,
                            Edge::Y0 => iy == 0,
                            Edge::Y1 => iy == ny,
                        }
                    })
                    .flat_map(|n| 4 * n..4 * n + 4)
                    .collect();
                on.sort_unstable();
                on
            }
        };
        PlateModel {
            mass,
            stiffness,
            rigid,
            clamped,
            ports,
        }
    }
}

/// The 18 flexible monomials `u^i v^j`, `2 <= i + j <= 5`, in the order of
/// section 3.3.
const MONOMIALS: [(i32, i32); 18] = [
    (2, 0),
    (1, 1),
    (0, 2),
    (3, 0),
    (2, 1),
    (1, 2),
    (0, 3),
    (4, 0),
    (3, 1),
    (2, 2),
    (1, 3),
    (0, 4),
    (5, 0),
    (4, 1),
    (3, 2),
    (2, 3),
    (1, 4),
    (0, 5),
];

/// Gauss-Legendre nodes and weights on `[-1, 1]`, 6 points (exact for
/// degree 11).
const GAUSS6: [(f64, f64); 6] = [
    (-0.932_469_514_203_152, 0.171_324_492_379_170_35),
    (-0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
    (-0.238_619_186_083_196_9, 0.467_913_934_572_691_04),
    (0.238_619_186_083_196_9, 0.467_913_934_572_691_04),
    (0.661_209_386_466_264_5, 0.360_761_573_048_138_6),
    (0.932_469_514_203_152, 0.171_324_492_379_170_35),
];

/// The 21 basis functions of the Ritz field and their derivatives at a point.
#[derive(Debug, Default)]
struct Field {
    w: [f64; 21],
    wx: [f64; 21],
    wy: [f64; 21],
    wxx: [f64; 21],
    wyy: [f64; 21],
    wxy: [f64; 21],
}

/// The exact 1D matrices of the cubic Hermite functions on `[0, h]` (value
/// at 0, slope at 0, value at `h`, slope at `h`), section 3.4.
struct Hermite {
    /// `int H H^T`.
    a0: [[f64; 4]; 4],
    /// `int H' H'^T`.
    a1: [[f64; 4]; 4],
    /// `int H'' H''^T`.
    a2: [[f64; 4]; 4],
    /// `C[m][n] = int H_m'' H_n`.
    c: [[f64; 4]; 4],
}

impl Hermite {
    fn new(h: f64) -> Self {
        let scale = |m: [[f64; 4]; 4], s: f64| m.map(|r| r.map(|x| x * s));
        let h2 = h * h;
        Hermite {
            a0: scale(
                [
                    [156.0, 22.0 * h, 54.0, -13.0 * h],
                    [22.0 * h, 4.0 * h2, 13.0 * h, -3.0 * h2],
                    [54.0, 13.0 * h, 156.0, -22.0 * h],
                    [-13.0 * h, -3.0 * h2, -22.0 * h, 4.0 * h2],
                ],
                h / 420.0,
            ),
            a1: scale(
                [
                    [36.0, 3.0 * h, -36.0, 3.0 * h],
                    [3.0 * h, 4.0 * h2, -3.0 * h, -h2],
                    [-36.0, -3.0 * h, 36.0, -3.0 * h],
                    [3.0 * h, -h2, -3.0 * h, 4.0 * h2],
                ],
                1.0 / (30.0 * h),
            ),
            a2: scale(
                [
                    [12.0, 6.0 * h, -12.0, 6.0 * h],
                    [6.0 * h, 4.0 * h2, -6.0 * h, 2.0 * h2],
                    [-12.0, -6.0 * h, 12.0, -6.0 * h],
                    [6.0 * h, 2.0 * h2, -6.0 * h, 4.0 * h2],
                ],
                1.0 / (h2 * h),
            ),
            c: scale(
                [
                    [-36.0, -3.0 * h, 36.0, -3.0 * h],
                    [-33.0 * h, -4.0 * h2, 3.0 * h, h2],
                    [36.0, 3.0 * h, -36.0, 3.0 * h],
                    [-3.0 * h, h2, 33.0 * h, -4.0 * h2],
                ],
                1.0 / (30.0 * h),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lft::Value;

    /// The Bogner-Fox-Schmit mesh interpolates linear fields exactly, so a
    /// rigid motion of the free model carries the mass of the solid box: a
    /// translation along `z` the mass `rho a b t`, a rotation about the
    /// `x` axis through `P = (0, 0)` (`w = y`, `w_y = 1`) the moment
    /// `rho t a b^3 / 3 + rho t^3 a b / 12` (the plate's own rotary inertia
    /// included), and neither strains the plate.
    #[test]
    fn rigid_motions_carry_the_mass_of_the_box() {
        let (a, b, t, rho) = (1.2, 0.8, 0.004, 2700.0);
        let data = PlateData {
            length: a,
            width: b,
            thickness: t,
            density: rho,
            young: 70e9,
            poisson: 0.33,
            damping: ModalDamping::Common(Value::Number(0.0)),
            parent: [0.0, 0.0],
            children: vec![("C".into(), [a, b])],
            mesh: Some([3, 2]),
            clamped_edge: None,
            modes: None,
        };
        let model = plate_model("panel", &data).unwrap();
        let m_rr = model.rigid.transpose() * &model.mass * &model.rigid;
        let mass = rho * a * b * t;
        assert!(
            (m_rr[(0, 0)] - mass).abs() < 1e-12 * mass,
            "{}",
            m_rr[(0, 0)]
        );
        let i_x = rho * t * a * b.powi(3) / 3.0 + rho * t.powi(3) * a * b / 12.0;
        assert!(
            (m_rr[(1, 1)] - i_x).abs() < 1e-12 * i_x,
            "{} vs {i_x}",
            m_rr[(1, 1)]
        );
        let strain = (&model.stiffness * &model.rigid).amax() / model.stiffness.amax();
        assert!(strain < 1e-12, "{strain}");
    }
}
