#!/usr/bin/env python3
"""Modal data of the solar-array panel of `examples/models/sc_ten_mode_arrays.toml`.

A finite-element model of the cantilevered panel (numpy only):

- a straight 3-D beam along +y of the panel frame, from the root point
  P = [0, 0, 0] (the drive axis) to the tip at y = 3.5 m, 20 equal elements,
  6 degrees of freedom per node [ux, uy, uz, rx, ry, rz];
- out-of-plane bending (uz, rx = duz/dy) and in-plane bending
  (ux, rz = -dux/dy): Euler-Bernoulli stiffness, consistent translational
  mass plus the consistent rotary inertia of the section (the panel is 2 m
  wide along x, so its in-plane rotary inertia matters); torsion about y and
  traction along y: linear elements with consistent mass;
- uniform panel: 18 kg over 3.5 m, width 2 m, thickness 0.03 m (for the
  section inertia only); stiffnesses chosen for a first out-of-plane mode
  near 0.7 Hz, a first torsion mode near 2.5 Hz and a first in-plane mode
  near 3 Hz, as for a deployed array wing;
- clamped at P (node 0), generalised eigenproblem K phi = w^2 M phi solved
  through the Cholesky factor of M.

The rigid properties come from the same mass matrix, D_P = R^T M R with R
the rigid-body modes of the panel about P, and the recipe of BLOCKS.md
section 1 (m = D_P[0][0], OG from the coupling block, J_G = D_P[3:, 3:] +
m [OG]x^2), so that D_P - sum_j l_j^T l_j is the mass of the omitted modes
plus the (positive semi-definite) Schur complement of the clamped node.

Participation factors (BLOCKS.md section 3, one-port flexible body):
l_j = phi_j^T M R, phi_j mass-normalised (phi_j^T M phi_j = 1) on the free
degrees of freedom, M the rows of the free degrees of freedom (coupling to
the clamped node included); components [translation (3); rotation (3)] of
Xdd_P = [a_P; wd] in the panel frame, kg^(1/2) and kg^(1/2) m. The sign of
each mode is fixed so that its largest participation component is
positive.

Prints the TOML keys of the flexible body (mass, inertia at the centre of
mass, com, the point P, damping and the lowest 10 modes: omega in rad/s
and the participation vector), then, as comments, the frequencies in Hz,
the effective masses and the eigenvalues of the residual mass.

Run: python3 scripts/panel_modes.py [--modes 10] [--elements 20]
"""
import argparse

import numpy as np

LENGTH = 3.5  # m, along +y
MASS = 18.0  # kg
WIDTH = 2.0  # m, along x
THICKNESS = 0.03  # m, along z (section inertia only)
EI_OUT = 1.2e3  # N m^2, bending in (y, z): uz, rx
EI_IN = 2.5e4  # N m^2, bending in (x, y): ux, rz
GJ = 2.2e3  # N m^2, torsion about y
EA = 5.0e6  # N, traction along y
DAMPING = 0.003

UX, UY, UZ, RX, RY, RZ = range(6)


def beam_bending(ei, mu, rho_i, h):
    """Hermite cubic element on [w1, t1, w2, t2] with t = dw/ds: stiffness,
    consistent translational mass and consistent rotary-inertia mass."""
    k = ei / h**3 * np.array([
        [12, 6 * h, -12, 6 * h],
        [6 * h, 4 * h * h, -6 * h, 2 * h * h],
        [-12, -6 * h, 12, -6 * h],
        [6 * h, 2 * h * h, -6 * h, 4 * h * h],
    ])
    m = mu * h / 420 * np.array([
        [156, 22 * h, 54, -13 * h],
        [22 * h, 4 * h * h, 13 * h, -3 * h * h],
        [54, 13 * h, 156, -22 * h],
        [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
    ])
    r = rho_i / (30 * h) * np.array([
        [36, 3 * h, -36, 3 * h],
        [3 * h, 4 * h * h, -3 * h, -h * h],
        [-36, -3 * h, 36, -3 * h],
        [3 * h, -h * h, -3 * h, 4 * h * h],
    ])
    return k, m + r


def bar(stiffness, inertia, h):
    """Linear element on [u1, u2]: stiffness and consistent mass."""
    k = stiffness / h * np.array([[1, -1], [-1, 1]])
    m = inertia * h / 6 * np.array([[2, 1], [1, 2]])
    return k, m


def assemble(elements):
    """Global K and M (6 dof per node, nodes 0..elements along y)."""
    h = LENGTH / elements
    mu = MASS / LENGTH
    n = 6 * (elements + 1)
    k_glob = np.zeros((n, n))
    m_glob = np.zeros((n, n))
    # Section inertias per unit length (kg m): about x (out-of-plane bending
    # rotation), about z (in-plane), polar about y (torsion).
    rho_ix = mu * THICKNESS**2 / 12
    rho_iz = mu * WIDTH**2 / 12
    rho_ip = mu * (WIDTH**2 + THICKNESS**2) / 12
    k_out, m_out = beam_bending(EI_OUT, mu, rho_ix, h)
    k_in, m_in = beam_bending(EI_IN, mu, rho_iz, h)
    k_ax, m_ax = bar(EA, mu, h)
    k_to, m_to = bar(GJ, rho_ip, h)
    for e in range(elements):
        a, b = 6 * e, 6 * (e + 1)
        # Out-of-plane: w = uz, slope dw/dy = +rx.
        dof = [a + UZ, a + RX, b + UZ, b + RX]
        k_glob[np.ix_(dof, dof)] += k_out
        m_glob[np.ix_(dof, dof)] += m_out
        # In-plane: w = ux, slope dux/dy = -rz.
        dof = [a + UX, a + RZ, b + UX, b + RZ]
        s = np.diag([1.0, -1.0, 1.0, -1.0])
        k_glob[np.ix_(dof, dof)] += s @ k_in @ s
        m_glob[np.ix_(dof, dof)] += s @ m_in @ s
        dof = [a + UY, b + UY]
        k_glob[np.ix_(dof, dof)] += k_ax
        m_glob[np.ix_(dof, dof)] += m_ax
        dof = [a + RY, b + RY]
        k_glob[np.ix_(dof, dof)] += k_to
        m_glob[np.ix_(dof, dof)] += m_to
    return k_glob, m_glob


def rigid_modes(elements):
    """R (n x 6): nodal displacements for Xdd_P = [v; w] at P = origin,
    u = v + w x r, rotation = w, r = [0, y, 0]."""
    h = LENGTH / elements
    r_mat = np.zeros((6 * (elements + 1), 6))
    for i in range(elements + 1):
        r = np.array([0.0, i * h, 0.0])
        block = np.zeros((6, 6))
        block[:3, :3] = np.eye(3)
        block[:3, 3:] = -skew(r)  # w x r = -[r]x w
        block[3:, 3:] = np.eye(3)
        r_mat[6 * i:6 * i + 6, :] = block
    return r_mat


def skew(x):
    return np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]])


def tau(ab):
    t = np.eye(6)
    t[:3, 3:] = skew(ab)
    return t


def body_data(d_p):
    """m, OG, J_G from a 6x6 direct model at O (BLOCKS.md section 1)."""
    m = d_p[0, 0]
    og = np.array([d_p[1, 5], -d_p[0, 5], d_p[0, 4]]) / m
    j_g = d_p[3:, 3:] + m * skew(og) @ skew(og)
    return m, og, j_g


def clamped_modes(elements):
    """Clamped-at-P modes, sorted by frequency: omega (rad/s), participation
    factors (one row per mode), D_P, mass-normalised shapes, M of the free dofs.

    The four motions (out-of-plane bending, in-plane bending, torsion,
    traction) are uncoupled in K and M: each is solved on its own degrees of
    freedom, so that a mode has exact zeros where its motion does not reach
    (no mixing of nearly equal frequencies of different motions)."""
    k, m = assemble(elements)
    r = rigid_modes(elements)
    nodes = range(1, elements + 1)  # node 0 (P) clamped
    free = np.array([6 * i + d for i in nodes for d in range(6)])
    groups = [(UZ, RX), (UX, RZ), (RY,), (UY,)]
    omega, shapes = [], []
    for group in groups:
        dof = np.array([6 * i + d for i in nodes for d in group])
        chol = np.linalg.cholesky(m[np.ix_(dof, dof)])
        linv = np.linalg.inv(chol)
        sym = linv @ k[np.ix_(dof, dof)] @ linv.T
        lam, vec = np.linalg.eigh(0.5 * (sym + sym.T))
        phi_g = linv.T @ vec  # mass-normalised on the group
        for j, lj in enumerate(lam):
            full = np.zeros(k.shape[0])
            full[dof] = phi_g[:, j]
            omega.append(np.sqrt(lj))
            shapes.append(full)
    order = np.argsort(omega)
    omega = np.array(omega)[order]
    phi = np.array(shapes)[order].T[free, :]  # free dofs x modes
    mff = m[np.ix_(free, free)]
    part = phi.T @ m[free, :] @ r  # l_j = phi_j^T M R (coupling to P included)
    for j in range(part.shape[0]):
        if part[j, np.argmax(np.abs(part[j]))] < 0:
            part[j] = -part[j]
            phi[:, j] = -phi[:, j]
    d_p = r.T @ m @ r
    return omega, part, d_p, phi, mff


def fmt(x):
    """A number with 12 significant digits, exact zeros as 0."""
    if abs(x) < 1e-13:
        return "0"
    return f"{x:.12g}"


def vec(v):
    return "[" + ", ".join(fmt(x) for x in v) + "]"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--modes", type=int, default=10)
    ap.add_argument("--elements", type=int, default=20)
    args = ap.parse_args()

    omega, part, d_p, phi, mff = clamped_modes(args.elements)
    n = args.modes
    assert np.allclose(phi.T @ mff @ phi, np.eye(phi.shape[1]), atol=1e-9)
    m, og, j_g = body_data(d_p)
    # The body data give back D_P exactly (BLOCKS.md: D_P = tau_GP^T D_G tau_GP).
    d_g = np.zeros((6, 6))
    d_g[:3, :3] = m * np.eye(3)
    d_g[3:, 3:] = j_g
    t_gp = tau(-og)  # G -> P = -OG (P is the origin)
    assert np.allclose(t_gp.T @ d_g @ t_gp, d_p, rtol=0, atol=1e-9 * np.abs(d_p).max())
    l = part[:n]
    residual = d_p - l.T @ l
    eig = np.linalg.eigvalsh(0.5 * (residual + residual.T))
    assert eig.min() > 0, "residual mass not positive definite"

    print(f"# From scripts/panel_modes.py ({args.elements} beam elements, lowest {n} clamped-at-P modes).")
    print(f"mass = {fmt(m)}")
    print("inertia = [" + ", ".join(vec(row) for row in j_g) + "]")
    print(f"com = {vec(og)}")
    print("points = { P = [0, 0, 0] }")
    print(f"damping = {DAMPING}")
    print("modes = [")
    for j in range(n):
        print(f"  {{ omega = {fmt(omega[j])}, participation = {vec(l[j])} }},")
    print("]")
    print("# f (Hz): " + ", ".join(f"{w / (2 * np.pi):.3f}" for w in omega[:n]))
    eff = (l**2).sum(axis=0)
    print("# effective mass of the kept modes, [x, y, z] kg: " + vec(eff[:3])
          + f" of {fmt(m)}; [rx, ry, rz] kg m^2: " + vec(eff[3:])
          + " of " + vec(np.diag(d_p)[3:]))
    print("# residual mass D_P - L^T L eigenvalues: " + ", ".join(f"{x:.4g}" for x in eig))


if __name__ == "__main__":
    main()
