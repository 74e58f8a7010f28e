//! The model evaluated at a list of parameter points (samples or a grid):
//! per point its poles, static gain and state-space data, or the reason it
//! has none (the LPV grid a gain-scheduled design starts from).

use crate::error::{Error, Result};
use crate::lft::Lft;
use crate::linsys::StateSpace;

use super::dcgain::StaticGain;
use super::poles::Pole;
use super::sampling::ParameterPoints;

/// The model at one parameter point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointModel {
    /// The state-space model there.
    pub system: StateSpace,
    /// Its damping table (as [`StateSpace::damp`]).
    pub poles: Vec<Pole>,
    /// Its static gain (as [`StateSpace::dcgain`]; `None` entries integrate).
    pub dcgain: StaticGain,
}

/// One point of a sample run: the physical parameter values and the model,
/// or the error met there (the LFT is ill-posed at that point, an
/// eigenvalue iteration failed, ...). A point with an error is an entry of
/// the run, not a failure of it.
#[derive(Debug, Clone, PartialEq)]
pub struct SamplePoint {
    /// `(name, value)` for every parameter of the model (SI, rad).
    pub params: Vec<(String, f64)>,
    /// The model there, or why there is none.
    pub result: std::result::Result<PointModel, Error>,
}

/// The model at one point: evaluation, poles and static gain.
pub fn evaluate_point(lft: &Lft, values: &[(&str, f64)]) -> Result<PointModel> {
    let system = lft.eval(values)?;
    let poles = system.damp()?;
    let dcgain = system.dcgain()?;
    Ok(PointModel {
        system,
        poles,
        dcgain,
    })
}

/// The model at every point of `points`, in order. Errors at a point are
/// kept in its entry; `progress(done, total)` is called after each point.
pub fn sample_models(
    lft: &Lft,
    points: &ParameterPoints,
    mut progress: impl FnMut(usize, usize),
) -> Vec<SamplePoint> {
    (0..points.len())
        .map(|k| {
            let pairs = points.pairs(k);
            let result = evaluate_point(lft, &pairs);
            progress(k + 1, points.len());
            SamplePoint {
                params: pairs.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
                result,
            }
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use nalgebra::DMatrix;

    use super::*;
    use crate::analysis::sampling::{grid, latin_hypercube, GridAxis};
    use crate::lft::{Parameter, Range};

    /// A mass `m` on a spring `k` (force in, position out):
    /// `G(0) = 1 / k`, poles `+- j sqrt(k / m)` damped by `c = 2 zeta sqrt(k m)`
    /// with the fixed damping coefficient `c`.
    pub(crate) fn spring_mass(m: &Parameter, k: &Parameter, c: f64) -> Lft {
        let e = |rows: usize, cols: usize, entries: &[f64]| {
            Lft::constant(DMatrix::from_row_slice(rows, cols, entries)).unwrap()
        };
        // [x; xd; F] -> [xd; xdd; y]; xdd = (F - k x - c xd) / m.
        let fixed = e(3, 3, &[0., 1., 0., 0., 0., 0., 1., 0., 0.]);
        let inv_m = (1.0 / Lft::parameter(m)).build().unwrap();
        let force = (e(1, 3, &[0., -c, 1.]) - Lft::parameter(k) * e(1, 3, &[1., 0., 0.]))
            .build()
            .unwrap();
        let acc = (e(3, 1, &[0., 1., 0.]) * inv_m * force).build().unwrap();
        let abcd = (fixed + acc).build().unwrap();
        Lft::with_states(&abcd, 2).unwrap()
    }

    /// Each grid point's model has the closed-form poles and static gain of
    /// a spring-mass at its (m, k); a grid over one parameter leaves the
    /// other at its nominal; the point where the mass is 0 (the model
    /// does not exist) is an entry with an error, the run goes on.
    #[test]
    fn grid_points_have_the_closed_form_poles_and_gain() {
        let m = Parameter::new("m", 2.0, Range::Interval(0.0, 4.0)).unwrap();
        let k = Parameter::new("k", 8.0, Range::Interval(2.0, 18.0)).unwrap();
        let lft = spring_mass(&m, &k, 0.1);
        let axes = [
            GridAxis {
                name: "m".into(),
                lo: 0.0,
                hi: 4.0,
                count: 3,
            },
            GridAxis {
                name: "k".into(),
                lo: 2.0,
                hi: 18.0,
                count: 2,
            },
        ];
        let points = grid(&lft, &axes).unwrap();
        assert_eq!(points.len(), 6);
        let mut calls = 0;
        let run = sample_models(&lft, &points, |_, _| calls += 1);
        assert_eq!(calls, 6);
        for p in &run {
            let value = |name: &str| p.params.iter().find(|(n, _)| n == name).unwrap().1;
            let (mv, kv) = (value("m"), value("k"));
            if mv == 0.0 {
                assert!(p.result.is_err(), "{:?}", p.params);
                continue;
            }
            let r = p.result.as_ref().unwrap();
            let g = r.dcgain.gain[0][0].unwrap();
            assert!((g - 1.0 / kv).abs() < 1e-14 / kv, "{g}");
            // s^2 m + c s + k = 0.
            let (re, im) = (
                -0.1 / (2.0 * mv),
                (kv / mv - (0.1 / (2.0 * mv)).powi(2)).sqrt(),
            );
            for pole in &r.poles {
                assert!((pole.re - re).abs() < 1e-12, "{pole:?}");
                assert!((pole.im.abs() - im).abs() < 1e-12 * im, "{pole:?}");
            }
        }
        assert_eq!(run.iter().filter(|p| p.result.is_err()).count(), 2);
        // One axis: the other parameter nominal.
        let one = grid(&lft, &axes[1..]).unwrap();
        let mut one: Vec<Vec<f64>> = (0..2)
            .map(|j| {
                let pairs = one.pairs(j);
                ["m", "k"]
                    .iter()
                    .map(|n| pairs.iter().find(|(q, _)| q == n).unwrap().1)
                    .collect()
            })
            .collect();
        one.sort_by(|a, b| a[1].total_cmp(&b[1]));
        assert_eq!(one, vec![vec![2.0, 2.0], vec![2.0, 18.0]]);
        for bad in [
            GridAxis {
                name: "q".into(),
                ..axes[0].clone()
            },
            GridAxis {
                hi: 5.0,
                ..axes[0].clone()
            },
            GridAxis {
                count: 0,
                ..axes[0].clone()
            },
        ] {
            let e = grid(&lft, &[bad]).unwrap_err().to_string();
            assert!(e.starts_with("grid axis "), "{e}");
        }
        let twice = grid(&lft, &[axes[0].clone(), axes[0].clone()]).unwrap_err();
        assert!(twice.to_string().contains("two grid axes"), "{twice}");
        // Samples: in the box, all evaluated.
        let s = latin_hypercube(&lft.parameters(), 20, 3);
        let run = sample_models(&lft, &s, |_, _| ());
        assert_eq!(run.len(), 20);
    }
}
