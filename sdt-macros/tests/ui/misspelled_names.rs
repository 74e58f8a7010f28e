// Misspelled names inside an expression and in `body.point`: each error
// points at the misspelled token, with a suggestion.
use sdt_macros::sdt_model;

sdt_model! {
    name = "sc_one_array",
    params: {
        theta: { nominal = 0.0, range = [-3.14159, 3.14159], angle = true },
        m_hub: { nominal = 1000.0, percent = 20 },
    },
    bodies: {
        hub: {
            kind = rigid,
            mass = m_hub,
            inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]],
            com = [0, 0, 0],
            points: { A1 = [0, 1, 0], B = [0, 0, 0] },
        },
        sa1: {
            kind = flexible,
            mass = 18,
            inertia = [[6, 0, 0], [0, 1, 0], [0, 0, 6]],
            com = [0, 1.75, 0],
            points: { P = [0, 0, 0] },
            damping = 0.003,
            modes = [
                { omega = 5.6, participation = [0, 0, 2.5, 4.0, 0, 0] },
                { omega = 19.3, participation = [1.2, 0, 0, 0, 0, -1.9] },
            ],
        },
    },
    joints: {
        sadm1: {
            kind = revolute,
            parent = hub.A9,
            child = sa1.P,
            axis = [0, 1, 0],
            angle = -thetta + pi / 2,
            mechanism: { stiffness = 1000, damping = 50 },
        },
    },
    base: { body = hub, point = B, free = true },
    inputs: [{ name = "W_B", wrench = hub.B }, { name = "Cm1", torque = sadm1 }],
    outputs: [{ name = "Xdd_B", accel = hub.B }],
}

fn main() {}
