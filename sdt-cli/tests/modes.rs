//! `sdt modes` on the NASTRAN fixture: effective masses against the run's
//! own printed fraction table, their transport to another grid, and the
//! `.bdf` that a grid away from the printed reference point needs.

mod common;

use std::path::PathBuf;

use common::{json, sdt, text};

fn fixture(ext: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/nastran")
        .join(format!("rod_2cbar_sol103.{ext}"))
        .display()
        .to_string()
}

fn six(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

#[test]
fn effective_masses_of_the_fixture_match_its_printed_fractions() {
    let (f06, bdf) = (fixture("f06"), fixture("bdf"));
    let t = json(&["modes", &f06, "--bdf", &bdf, "--json"]);
    assert_eq!(t["grid"], 1);
    let total = six(&t["total"]);
    // Three lumped masses m/4, m/2, m/4 on the rod's axis: m = 21.20575,
    // no inertia about the axis.
    assert!((t["total_mass"].as_f64().unwrap() - 21.20575).abs() < 1e-9);
    assert_eq!(total[3], 0.0);
    let modes = t["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 5);
    // NASTRAN prints MODAL EFFECTIVE MASS FRACTION against the A-set mass
    // (the clamped grid's m/4 left out: 15.90431); its table gives mode 1
    // in T2 and mode 2 in T3 7.536103e-1, modes 3 and 4 2.463897e-1, mode 5
    // in T1 9.714045e-1 (7 digits).
    let a_set = 15.90431;
    for (mode, k, fraction) in [
        (0, 1, 7.536103e-1),
        (1, 2, 7.536103e-1),
        (2, 1, 2.463897e-1),
        (3, 2, 2.463897e-1),
        (4, 0, 9.714045e-1),
    ] {
        let e = six(&modes[mode]["effective_mass"])[k];
        assert!(
            (e / a_set - fraction).abs() < 2e-6 * fraction,
            "mode {}: {e}",
            mode + 1
        );
        let share = six(&modes[mode]["share"])[k];
        assert!((share - e / total[k]).abs() < 1e-15);
    }
    // Shares of a direction without rigid mass are null; cumulative shares
    // are running sums and the kept modes carry the A-set's 75 % in y.
    assert!(modes[0]["share"][3].is_null());
    let cumulative = six(&modes[4]["cumulative"]);
    assert!((cumulative[1] - 15.90431 / 21.20575).abs() < 2e-6);
    let table = text(&sdt(&["modes", &f06, "--bdf", &bdf]).stdout);
    assert!(table.contains("56.52 (56.52)"), "{table}");
}

#[test]
fn at_another_grid_rotations_pick_up_the_translations() {
    // At the tip (GRID 3, 1 m along x from GRID 1): L_G = L_Q tau_QG keeps
    // the translations and adds r x to the rotations: rz_G = (L_rz - L_y)^2
    // per mode, with L the signed factors at GRID 1.
    let (f06, bdf) = (fixture("f06"), fixture("bdf"));
    let at_1 = json(&["modes", &f06, "--bdf", &bdf, "--json"]);
    let at_3 = json(&["modes", &f06, "--bdf", &bdf, "--grid", "3", "--json"]);
    assert_eq!(at_3["grid"], 3);
    let m = 21.20575;
    let total_1 = six(&at_1["total"]);
    let total_3 = six(&at_3["total"]);
    for k in 0..3 {
        assert!((total_3[k] - total_1[k]).abs() < 1e-12);
    }
    // About the tip, J_rz = J_rz(GRID 1) - 2 m x_G + m, x_G the centre of
    // mass: 0.5 m in exact arithmetic, 0.4999998 m from the printed MO
    // (SUPERELEMENTS.md 4.8), hence the 1e-5 tolerance.
    assert!(
        (total_3[5] - (total_1[5] - 2.0 * m * 0.5 + m)).abs() < 1e-5,
        "{total_3:?}"
    );
    for (a, b) in at_1["modes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(at_3["modes"].as_array().unwrap())
    {
        let (e1, e3) = (six(&a["effective_mass"]), six(&b["effective_mass"]));
        for k in 0..3 {
            assert!((e3[k] - e1[k]).abs() <= 1e-12 * e1[k].max(1e-30));
        }
        // |L_rz - L_y| is one of |sqrt(rz) -+ sqrt(y)|.
        let (ly, lrz) = (e1[1].sqrt(), e1[5].sqrt());
        let want = [(lrz - ly).powi(2), (lrz + ly).powi(2)];
        assert!(
            want.iter().any(|w| (e3[5] - w).abs() <= 1e-9 * w.max(1.0)),
            "{} vs {want:?}",
            e3[5]
        );
    }
}

#[test]
fn a_grid_away_from_the_printed_points_needs_the_bdf() {
    // The fixture's weight generator is about the origin (GRDPNT 0) and its
    // factors about GRID 1: without the deck GRID 1's position is unknown.
    let f06 = fixture("f06");
    let out = sdt(&["modes", &f06]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.starts_with(&format!("error: {f06}")), "{stderr}");
    assert!(stderr.contains("give the .bdf (--bdf)"), "{stderr}");
    let out = sdt(&["modes", &f06, "--bdf", &fixture("bdf"), "--grid", "99"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("GRID 99"),
        "{}",
        text(&out.stderr)
    );
}
