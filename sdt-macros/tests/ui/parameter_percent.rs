// A parameter whose percentage is negative: the error points at the
// `percent` entry of the parameter's table (the field of the error).
use sdt_macros::sdt_model;

sdt_model! {
    name = "sc_hub",
    params: {
        m_hub: { nominal = 1000.0, percent = -20 },
    },
    bodies: {
        hub: {
            kind = rigid,
            mass = m_hub,
            inertia = [[75, 0, 0], [0, 40, 0], [0, 0, 80]],
            com = [0, 0, 0],
            points: { B = [0, 0, 0] },
        },
    },
    base: { body = "hub", point = "B", free = true },
    inputs: [{ name = "W_B", wrench = hub.B }],
    outputs: [{ name = "Xdd_B", accel = hub.B }],
}

fn main() {}
