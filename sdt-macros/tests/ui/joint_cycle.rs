// Three bars hanging from each other in a ring (a loop needs a closure, not a joint).
use sdt_macros::sdt_model;

sdt_model! {
    name = "four_bar",
    constants: {
        rho = 2700,
        a = 0.01,
        m1 = rho * a^2 * 0.75,
        m2 = rho * a^2 * 1,
        jt1 = m1 * 0.75^2 / 12,
        jt2 = m2 * 1^2 / 12,
        ja1 = m1 * 2 * a^2 / 12,
        ja2 = m2 * 2 * a^2 / 12,
    },
    params: { theta: { nominal = 1.0, range = [0.2, 2.9], angle = true } },
    bodies: {
        ground: { kind = rigid, mass = m2, inertia = [[ja2, 0, 0], [0, jt2, 0], [0, 0, jt2]], com = [0.5, 0, 0], points: { O1 = [0, 0, 0], O4 = [1, 0, 0] } },
        bar1: { kind = rigid, mass = m1, inertia = [[ja1, 0, 0], [0, jt1, 0], [0, 0, jt1]], com = [0.375, 0, 0], points: { A = [0, 0, 0], B = [0.75, 0, 0] } },
        bar2: { kind = rigid, mass = m2, inertia = [[ja2, 0, 0], [0, jt2, 0], [0, 0, jt2]], com = [0.5, 0, 0], points: { A = [0, 0, 0], B = [1, 0, 0] } },
        bar3: { kind = rigid, mass = m1, inertia = [[ja1, 0, 0], [0, jt1, 0], [0, 0, jt1]], com = [0.375, 0, 0], points: { A = [0, 0, 0], B = [0.75, 0, 0] } },
    },
    joints: {
        j1: { kind = revolute, parent = bar3.B, child = bar1.A, axis = [0, 0, 1], angle = theta },
        j2: { kind = revolute, parent = bar1.B, child = bar2.A, axis = [0, 0, 1], angle = -theta },
        j3: { kind = revolute, parent = bar2.B, child = bar3.A, axis = [0, 0, 1], angle = theta + pi },
    },
    closures: [{ name = "pin", kind = rigid, a = bar3.B, b = ground.O4, dofs = ["x", "y"] }],
    base: { body = ground, point = O1, free = false },
    inputs: [{ name = "Cm1", torque = j1 }],
    outputs: [
        { name = "thdd1", joint_accel = j1 },
        { name = "thdd2", joint_accel = j2 },
        { name = "thdd3", joint_accel = j3 },
        { name = "W_pin", wrench = pin },
    ],
}

fn main() {}
