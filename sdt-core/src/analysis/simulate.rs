//! Time simulation of a linear model under input signals
//! ([`super::signal`]), on the output grid `t_k = k dt`, `k = 0..=N`,
//! `N = floor(t_end / dt)`.
//!
//! - LTI ([`simulate`]): exact zero-order hold. Over a step of length `h`
//!   with the input held at `u`, `x+ = Ad x + Bd u` where `[[Ad, Bd], [0,
//!   I]] = exp([[A, B], [0, 0]] h)` ([`crate::linalg::expm`]); this holds
//!   for a singular `A` (free-floating bases, the integrators of rate and
//!   attitude outputs). Each step takes the inputs' value at its start and
//!   is split at the signals' discontinuities (the edges of steps and
//!   pulses), so that piecewise-constant inputs are propagated exactly.
//! - LPV ([`simulate_scheduled`]): parameters are expressions of time. The
//!   LFT's state coordinates do not depend on the parameters, so the state
//!   is continuous across parameter changes; over a substep `h` the model
//!   is frozen at the substep's midpoint ([`Lft::eval`]) and propagated by
//!   its zero-order hold (the exponential midpoint rule, local error
//!   `O(h^3)`). Error control by step doubling: one substep of `h` against
//!   two of `h / 2`, whose difference over 3 estimates the local error `e`
//!   of the two half steps (the result kept). A substep is accepted when
//!   `e <= tol (h / t_end) max_s |x(s)|_inf` (the largest state so far),
//!   and halved otherwise; so the local errors of a run add up to at most
//!   `tol max_t |x(t)|_inf`. The stated bound: **the state error is at most
//!   `tol` times the largest state magnitude of the run** (infinity norm;
//!   plus the rounding of each substep, at most `64 eps` of the largest
//!   state, below which no estimate is meaningful),
//!   which holds when the propagation does not amplify earlier errors (the
//!   stable and marginally stable models of flexible spacecraft; an error
//!   of a rate integrated into an attitude grows with time, as the
//!   attitude does). The run reports the sum of its local estimates.

use nalgebra::{DMatrix, DVector};

/// Local error accepted whatever the tolerance, relative to the largest
/// state: the rounding of one substep (a few products of `A` and `B`).
const ROUNDING_FLOOR: f64 = 64.0 * f64::EPSILON;

use super::signal::{wrap_angle, Schedule, Signal};
use crate::error::{Error, Result};
use crate::lft::Lft;
use crate::linalg::expm;
use crate::linsys::StateSpace;

/// What to simulate: time span, step, initial state, LPV tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Final time, s (at least `dt`).
    pub t_end: f64,
    /// Output step and zero-order-hold step, s (positive).
    pub dt: f64,
    /// Initial state (zero if absent), one entry per state.
    pub x0: Option<Vec<f64>>,
    /// Relative tolerance of the LPV error control (see the module
    /// documentation); unused for an LTI model.
    pub tol: f64,
    /// Keep the state at every output time in [`Simulation::x`].
    pub record_states: bool,
}

impl Options {
    /// From 0 to `t_end` (s) with step `dt` (s), zero initial state, LPV
    /// tolerance `1e-6`, states not recorded.
    pub fn new(t_end: f64, dt: f64) -> Options {
        Options {
            t_end,
            dt,
            x0: None,
            tol: 1e-6,
            record_states: false,
        }
    }
}

/// A simulated run.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Output times `k dt`, s.
    pub t: Vec<f64>,
    /// Outputs, `y[k][output]`, at `t[k]` (channel units).
    pub y: Vec<Vec<f64>>,
    /// Output channel names.
    pub outputs: Vec<String>,
    /// States, `x[k][state]`, when [`Options::record_states`] (else empty).
    pub x: Vec<Vec<f64>>,
    /// State names.
    pub states: Vec<String>,
    /// Exponential propagations taken: LTI, the discretisations computed
    /// (one per distinct step length); LPV, the accepted substeps.
    pub substeps: usize,
    /// LPV: the sum of the local error estimates of the accepted substeps
    /// (infinity norm, state units); 0 for an LTI run.
    pub error_estimate: f64,
}

/// A progress report: the fraction of the run done, in `[0, 1]`.
pub type Progress<'a> = &'a mut dyn FnMut(f64);

/// The output grid, checked: the number of steps `N`.
fn steps(o: &Options) -> Result<usize> {
    let bad = |reason: String| Error::Argument {
        context: "simulation".into(),
        reason,
    };
    if !(o.dt.is_finite() && o.dt > 0.0) {
        return Err(bad(format!("dt = {} s must be positive and finite", o.dt)));
    }
    if !o.t_end.is_finite() || o.t_end < o.dt {
        return Err(bad(format!(
            "t_end = {} s must be finite and at least dt = {} s",
            o.t_end, o.dt
        )));
    }
    if !(o.tol.is_finite() && o.tol > 0.0) {
        return Err(bad(format!("tol = {} must be positive and finite", o.tol)));
    }
    // A t_end that is a multiple of dt up to rounding is one.
    let n = (o.t_end / o.dt * (1.0 + 1e-12)).floor();
    if n > 1e9 {
        return Err(bad(format!(
            "t_end / dt = {n:e} steps: more than 1e9 output samples"
        )));
    }
    Ok(n as usize)
}

/// The inputs resolved to channel indices, with the merged jump times.
struct Drive {
    /// `(channel, signal)`; a channel named twice gets the sum.
    signals: Vec<(usize, Signal)>,
    /// Jump times in `(0, t_end)`, ascending, without duplicates.
    jumps: Vec<f64>,
    /// Times closer than this (s) are the same instant.
    eps: f64,
}

impl Drive {
    fn new(names: &[String], inputs: &[(String, Signal)], o: &Options) -> Result<Drive> {
        let signals = inputs
            .iter()
            .map(|(name, s)| {
                Ok((
                    crate::linsys::state_space::find_channel("input", names, name)?,
                    s.clone(),
                ))
            })
            .collect::<Result<Vec<_>>>()?;
        let eps = 1e-9 * o.dt;
        let mut jumps: Vec<f64> = signals
            .iter()
            .flat_map(|(_, s)| s.discontinuities())
            .filter(|&b| b > eps && b < o.t_end + o.dt)
            .collect();
        jumps.sort_by(f64::total_cmp);
        jumps.dedup_by(|a, b| (*a - *b).abs() <= eps);
        Ok(Drive {
            signals,
            jumps,
            eps,
        })
    }

    /// `t`, or the jump time within `eps` of it: the value at a grid time
    /// that is a jump up to rounding is the value after the jump.
    fn snap(&self, t: f64) -> f64 {
        let i = self.jumps.partition_point(|&b| b < t - self.eps);
        match self.jumps.get(i) {
            Some(&b) if (b - t).abs() <= self.eps => b,
            _ => t,
        }
    }

    /// The input vector at time `t` (snapped), into `u`.
    fn value(&self, t: f64, u: &mut DVector<f64>) {
        let t = self.snap(t);
        u.fill(0.0);
        for (k, s) in &self.signals {
            u[*k] += s.value(t);
        }
    }

    /// The step `[a, b]` split at the jumps strictly inside it: the segment
    /// boundaries, `a` first and `b` last.
    fn segments(&self, a: f64, b: f64, out: &mut Vec<f64>) {
        out.clear();
        out.push(a);
        let i = self.jumps.partition_point(|&x| x <= a + self.eps);
        out.extend(
            self.jumps[i..]
                .iter()
                .take_while(|&&x| x < b - self.eps)
                .copied(),
        );
        out.push(b);
    }
}

/// The zero-order hold of `(a, b)` over `h` seconds: `(Ad, Bd)`.
pub fn zero_order_hold(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    h: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let (nx, nu) = (a.nrows(), b.ncols());
    let mut m = DMatrix::zeros(nx + nu, nx + nu);
    m.view_mut((0, 0), (nx, nx)).copy_from(&(a * h));
    m.view_mut((0, nx), (nx, nu)).copy_from(&(b * h));
    let e = expm(&m, "zero-order hold exp([[A, B], [0, 0]] dt)")?;
    Ok((
        e.view((0, 0), (nx, nx)).into_owned(),
        e.view((0, nx), (nx, nu)).into_owned(),
    ))
}

fn initial_state(o: &Options, nx: usize) -> Result<DVector<f64>> {
    match &o.x0 {
        None => Ok(DVector::zeros(nx)),
        Some(v) if v.len() != nx => Err(Error::Argument {
            context: "initial state x0".into(),
            reason: format!("{} values for {nx} states", v.len()),
        }),
        Some(v) => match v.iter().position(|x| !x.is_finite()) {
            Some(i) => Err(Error::Argument {
                context: "initial state x0".into(),
                reason: format!("entry {} is not finite ({})", i + 1, v[i]),
            }),
            None => Ok(DVector::from_column_slice(v)),
        },
    }
}

fn non_finite(t: f64, states: &[String], x: &DVector<f64>) -> Error {
    let i = x.iter().position(|v| !v.is_finite()).unwrap_or(0);
    Error::numerical(
        "simulation",
        format!(
            "the state `{}` is not finite ({}) at t = {t} s: the response overflows (an unstable model?)",
            states.get(i).map_or("?", String::as_str),
            x[i]
        ),
    )
}

/// How often to report progress: every `n / 200` steps.
fn stride(n: usize) -> usize {
    (n / 200).max(1)
}

/// Simulates an LTI model (exact zero-order hold) under `inputs` (channel
/// name, signal; inputs not named are zero). Errors: unknown input names
/// ([`Error::UnknownChannel`], with a suggestion), bad options
/// ([`Error::Argument`]), a non-finite state ([`Error::Numerical`] naming
/// the time).
pub fn simulate(
    sys: &StateSpace,
    inputs: &[(String, Signal)],
    o: &Options,
    progress: Progress<'_>,
) -> Result<Simulation> {
    let n = steps(o)?;
    let drive = Drive::new(sys.inputs(), inputs, o)?;
    let (nx, nu, ny) = (sys.nx(), sys.nu(), sys.ny());
    let (c, d) = (sys.c(), sys.d());
    let mut x = initial_state(o, nx)?;
    let (ad, bd) = zero_order_hold(sys.a(), sys.b(), o.dt)?;
    // Discretisations of the shorter steps left by splitting at jumps.
    let mut cache: Vec<(f64, DMatrix<f64>, DMatrix<f64>)> = Vec::new();
    let mut u = DVector::zeros(nu);
    let mut y = DVector::zeros(ny);
    let mut next = DVector::zeros(nx);
    let mut sim = Simulation {
        t: Vec::with_capacity(n + 1),
        y: Vec::with_capacity(n + 1),
        outputs: sys.outputs().to_vec(),
        x: Vec::new(),
        states: sys.state_names().to_vec(),
        substeps: 1,
        error_estimate: 0.0,
    };
    let mut record = |sim: &mut Simulation, t: f64, x: &DVector<f64>, u: &DVector<f64>| {
        y.gemv(1.0, c, x, 0.0);
        y.gemv(1.0, d, u, 1.0);
        sim.t.push(t);
        sim.y.push(y.as_slice().to_vec());
        if o.record_states {
            sim.x.push(x.as_slice().to_vec());
        }
    };
    drive.value(0.0, &mut u);
    record(&mut sim, 0.0, &x, &u);
    let mut cuts = Vec::new();
    let every = stride(n);
    for k in 0..n {
        let (ta, tb) = (k as f64 * o.dt, (k + 1) as f64 * o.dt);
        drive.segments(ta, tb, &mut cuts);
        for w in cuts.windows(2) {
            let (s, e) = (w[0], w[1]);
            drive.value(s, &mut u);
            let (a_h, b_h) = if cuts.len() == 2 {
                (&ad, &bd)
            } else {
                let h = e - s;
                let i = match cache
                    .iter()
                    .position(|(l, _, _)| (l - h).abs() <= drive.eps)
                {
                    Some(i) => i,
                    None => {
                        let (p, q) = zero_order_hold(sys.a(), sys.b(), h)?;
                        cache.push((h, p, q));
                        sim.substeps += 1;
                        cache.len() - 1
                    }
                };
                (&cache[i].1, &cache[i].2)
            };
            next.gemv(1.0, a_h, &x, 0.0);
            next.gemv(1.0, b_h, &u, 1.0);
            std::mem::swap(&mut x, &mut next);
        }
        if !x.iter().all(|v| v.is_finite()) {
            return Err(non_finite(tb, sys.state_names(), &x));
        }
        drive.value(tb, &mut u);
        record(&mut sim, tb, &x, &u);
        if (k + 1) % every == 0 {
            progress((k + 1) as f64 / n as f64);
        }
    }
    Ok(sim)
}

/// A scheduled parameter resolved against the LFT.
struct Scheduled<'a> {
    schedule: &'a Schedule,
    angle: bool,
}

/// The plain models of an LFT along parameter schedules.
struct Along<'a> {
    lft: &'a Lft,
    params: Vec<Scheduled<'a>>,
}

impl Along<'_> {
    fn new<'a>(lft: &'a Lft, schedules: &'a [Schedule]) -> Result<Along<'a>> {
        let params = schedules
            .iter()
            .map(|s| {
                let block = lft
                    .blocks()
                    .iter()
                    .find(|b| b.parameter.name() == s.name)
                    .ok_or_else(|| {
                        let names: Vec<&str> =
                            lft.blocks().iter().map(|b| b.parameter.name()).collect();
                        Error::Parameter {
                            name: s.name.clone(),
                            reason: format!(
                                "scheduled, but not a parameter of this model (parameters: {}){}",
                                if names.is_empty() {
                                    "none".to_string()
                                } else {
                                    names.join(", ")
                                },
                                crate::names::did_you_mean(&s.name, names.iter().copied())
                            ),
                        }
                    })?;
                Ok(Scheduled {
                    schedule: s,
                    angle: block.parameter.is_angle(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Along { lft, params })
    }

    /// The model at time `t` (s).
    fn at(&self, t: f64) -> Result<StateSpace> {
        let mut values = Vec::with_capacity(self.params.len());
        for p in &self.params {
            let v = p.schedule.value(t)?;
            values.push((
                p.schedule.name.as_str(),
                if p.angle { wrap_angle(v) } else { v },
            ));
        }
        self.lft.eval(&values).map_err(|e| {
            let at: Vec<String> = values.iter().map(|(n, v)| format!("{n} = {v}")).collect();
            let context = format!("simulation at t = {t} s ({})", at.join(", "));
            match e {
                // The schedule leaves the declared range: bad input.
                Error::OutOfRange { .. } => Error::Argument {
                    context,
                    reason: format!("{e}: the schedule must stay inside the range"),
                },
                e => Error::numerical(context, e.to_string()),
            }
        })
    }

    /// One zero-order-hold substep of `h` from `t` with the model frozen at
    /// `t + h / 2`.
    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, t: f64, h: f64) -> Result<DVector<f64>> {
        let m = self.at(t + 0.5 * h)?;
        let (ad, bd) = zero_order_hold(m.a(), m.b(), h)?;
        Ok(ad * x + bd * u)
    }
}

fn norm_inf(x: &DVector<f64>) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Simulates an LFT whose parameters `schedules` follow expressions of time
/// (an angle wrapped into `(-pi, pi]`; the other parameters nominal) under
/// `inputs`, with the error control of the module documentation
/// ([`Options::tol`]). Without schedules, the nominal model by
/// [`simulate`]. Errors as [`simulate`], and: a scheduled name that is not
/// a parameter ([`Error::Parameter`]), a schedule value outside the
/// parameter's range or where the model is singular ([`Error::Numerical`]
/// naming the time), a substep below `1e-12 t_end` ([`Error::Numerical`]).
pub fn simulate_scheduled(
    lft: &Lft,
    schedules: &[Schedule],
    inputs: &[(String, Signal)],
    o: &Options,
    progress: Progress<'_>,
) -> Result<Simulation> {
    let along = Along::new(lft, schedules)?;
    if schedules.is_empty() {
        return simulate(&lft.nominal()?, inputs, o, progress);
    }
    let n = steps(o)?;
    let drive = Drive::new(lft.inputs(), inputs, o)?;
    let (nx, nu) = (lft.nx(), lft.nu());
    let mut x = initial_state(o, nx)?;
    let mut u = DVector::zeros(nu);
    let mut sim = Simulation {
        t: Vec::with_capacity(n + 1),
        y: Vec::with_capacity(n + 1),
        outputs: lft.outputs().to_vec(),
        x: Vec::new(),
        states: lft.state_names().to_vec(),
        substeps: 0,
        error_estimate: 0.0,
    };
    let record = |sim: &mut Simulation, t: f64, x: &DVector<f64>, u: &DVector<f64>| -> Result<()> {
        let m = along.at(t)?;
        let y = m.c() * x + m.d() * u;
        sim.t.push(t);
        sim.y.push(y.as_slice().to_vec());
        if o.record_states {
            sim.x.push(x.as_slice().to_vec());
        }
        Ok(())
    };
    drive.value(0.0, &mut u);
    record(&mut sim, 0.0, &x, &u)?;
    let mut largest = norm_inf(&x);
    let mut h_next = o.dt;
    let h_min = 1e-12 * o.t_end;
    let mut cuts = Vec::new();
    let every = stride(n);
    for k in 0..n {
        let (ta, tb) = (k as f64 * o.dt, (k + 1) as f64 * o.dt);
        drive.segments(ta, tb, &mut cuts);
        for w in cuts.windows(2) {
            let (s, e) = (w[0], w[1]);
            drive.value(s, &mut u);
            let mut t = s;
            while t < e - drive.eps {
                let full = h_next >= e - t;
                let h = if full { e - t } else { h_next };
                let one = along.step(&x, &u, t, h)?;
                let half = along.step(&x, &u, t, 0.5 * h)?;
                let two = along.step(&half, &u, t + 0.5 * h, 0.5 * h)?;
                // Local error of `two`: (two - one) / (2^2 - 1) for a
                // second-order method.
                let estimate = norm_inf(&(&two - &one)) / 3.0;
                let scale = largest.max(norm_inf(&two));
                // A substep is not computed better than a few units of
                // rounding of the state: below that floor the estimate is
                // noise, and a long run (tol h / t_end below eps) would
                // halve its substeps down to h_min at the first input edge
                // after rest, where the largest state is still tiny.
                let allowed = (o.tol * (h / o.t_end)).max(ROUNDING_FLOOR) * scale;
                if !estimate.is_finite() || !two.iter().all(|v| v.is_finite()) {
                    return Err(non_finite(t + h, &sim.states, &two));
                }
                if estimate <= allowed {
                    x = two;
                    t += h;
                    largest = scale;
                    sim.substeps += 1;
                    sim.error_estimate += estimate;
                    // The error per unit time goes as h^2: doubling h
                    // multiplies it by 4; grow only with a margin.
                    if !full && estimate <= allowed / 8.0 {
                        h_next = (2.0 * h).min(o.dt);
                    }
                } else {
                    h_next = 0.5 * h;
                    if h_next < h_min {
                        return Err(Error::numerical(
                            "simulation",
                            format!(
                                "the error control needs substeps below {h_min:e} s at t = {t} s \
                                 (tolerance {}): the schedule or the model varies too fast",
                                o.tol
                            ),
                        ));
                    }
                }
            }
        }
        drive.value(tb, &mut u);
        record(&mut sim, tb, &x, &u)?;
        if (k + 1) % every == 0 {
            progress((k + 1) as f64 / n as f64);
        }
    }
    Ok(sim)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::test_util::rng;
    use rand::Rng;

    fn none() -> impl FnMut(f64) {
        |_| {}
    }

    /// Mass `m` on a spring `k` and damper `c`, force input `F`; outputs
    /// the elongation and the acceleration `(F - k x - c v) / m`.
    fn spring_mass(k: f64, m: f64, c: f64) -> StateSpace {
        StateSpace::with_names(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k / m, -c / m]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / m]),
            DMatrix::from_row_slice(2, 2, &[1.0, 0.0, -k / m, -c / m]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / m]),
            vec!["F".into()],
            vec!["x".into(), "a".into()],
        )
        .unwrap()
    }

    /// Closed-form elongation of the underdamped spring-mass after a unit
    /// force step at time 0, at `tau >= 0` (0 before).
    fn unit_step(k: f64, m: f64, c: f64, tau: f64) -> f64 {
        if tau < 0.0 {
            return 0.0;
        }
        let w = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let wd = w * (1.0 - zeta * zeta).sqrt();
        (1.0 - (-zeta * w * tau).exp() * ((wd * tau).cos() + zeta * w / wd * (wd * tau).sin())) / k
    }

    #[test]
    fn spring_mass_step_response_matches_its_closed_form() {
        let mut r = rng(3);
        for _ in 0..4 {
            let (k, m): (f64, f64) = (r.gen_range(0.5..50.0), r.gen_range(0.2..5.0));
            let c = r.gen_range(0.0..0.6) * 2.0 * (k * m).sqrt();
            let (t0, amp) = (r.gen_range(0.01..0.5), r.gen_range(-3.0..3.0));
            let sys = spring_mass(k, m, c);
            let input = vec![("F".to_string(), Signal::Step { t0, amp })];
            let o = Options::new(8.0, 0.013);
            let sim = simulate(&sys, &input, &o, &mut none()).unwrap();
            assert_eq!(sim.t.len(), 616);
            let scale = amp.abs() / k;
            for (t, y) in sim.t.iter().zip(&sim.y) {
                let want = amp * unit_step(k, m, c, t - t0);
                assert!(
                    (y[0] - want).abs() <= 1e-9 * scale,
                    "k {k} m {m} c {c}: x({t}) = {} vs {want}",
                    y[0]
                );
            }
        }
    }

    #[test]
    fn a_jump_on_a_grid_time_counts_from_that_step_despite_rounding() {
        // 11 * 0.03 = 0.32999999999999996 < 0.33: the step from that grid
        // time holds the value after the jump; progress ends at 1.
        let (k, m, c) = (3.0, 0.7, 0.1);
        let sys = spring_mass(k, m, c);
        let input = vec![("F".to_string(), Signal::Step { t0: 0.33, amp: 1.0 })];
        let mut seen = Vec::new();
        let sim = simulate(&sys, &input, &Options::new(3.0, 0.03), &mut |f| {
            seen.push(f)
        })
        .unwrap();
        for (t, y) in sim.t.iter().zip(&sim.y) {
            let want = unit_step(k, m, c, t - 0.33);
            assert!(
                (y[0] - want).abs() < 1e-9 / k,
                "x({t}) = {} vs {want}",
                y[0]
            );
        }
        assert!(seen.windows(2).all(|w| w[0] < w[1]) && seen.last() == Some(&1.0));
    }

    #[test]
    fn pulses_with_edges_inside_steps_are_exact() {
        // Pulse = step(t0) - step(t0 + w): superposition of closed forms;
        // the edges fall at 0.3 and 0.3 + 0.0377 inside steps of 0.1.
        let (k, m, c) = (4.0, 1.3, 0.2);
        let (t0, w, amp) = (0.3, 0.0377, 5.0);
        let sys = spring_mass(k, m, c);
        let input = vec![("F".to_string(), Signal::Pulse { t0, width: w, amp })];
        let sim = simulate(&sys, &input, &Options::new(6.0, 0.1), &mut none()).unwrap();
        for (t, y) in sim.t.iter().zip(&sim.y) {
            let want = amp * (unit_step(k, m, c, t - t0) - unit_step(k, m, c, t - t0 - w));
            assert!(
                (y[0] - want).abs() < 1e-9 * amp / k,
                "x({t}) = {} vs {want}",
                y[0]
            );
        }
        // An input named twice gets the sum: two half pulses make the same run.
        let half = Signal::Pulse {
            t0,
            width: w,
            amp: amp / 2.0,
        };
        let twice = vec![("F".to_string(), half.clone()), ("F".to_string(), half)];
        let again = simulate(&sys, &twice, &Options::new(6.0, 0.1), &mut none()).unwrap();
        for (a, b) in sim.y.iter().zip(&again.y) {
            assert!((a[0] - b[0]).abs() < 1e-15 * amp);
        }
    }

    #[test]
    fn a_free_body_under_a_torque_pulse_reaches_impulse_over_inertia() {
        // theta'' = tau / J: A singular (double integrator), outputs rate and angle.
        let j = 7.3;
        let sys = StateSpace::with_names(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / j]),
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]),
            DMatrix::zeros(2, 1),
            vec!["tau".into()],
            vec!["rate".into(), "angle".into()],
        )
        .unwrap();
        let (t0, w, amp) = (0.123, 0.456, 2.5);
        let input = vec![("tau".to_string(), Signal::Pulse { t0, width: w, amp })];
        let sim = simulate(&sys, &input, &Options::new(3.0, 0.05), &mut none()).unwrap();
        let last = sim.y.last().unwrap();
        let rate = amp * w / j;
        assert!(
            (last[0] - rate).abs() < 1e-9 * rate,
            "{} vs {rate}",
            last[0]
        );
        // After the pulse: angle = rate (t - t0 - w / 2).
        let angle = rate * (3.0 - t0 - w / 2.0);
        assert!(
            (last[1] - angle).abs() < 1e-9 * angle,
            "{} vs {angle}",
            last[1]
        );
    }

    #[test]
    fn bad_options_and_names_are_refused() {
        let sys = spring_mass(1.0, 1.0, 0.1);
        let step = vec![("F".to_string(), Signal::Step { t0: 0.0, amp: 1.0 })];
        for (o, want) in [
            (Options::new(1.0, 0.0), "dt = 0 s must be positive"),
            (Options::new(0.01, 0.1), "at least dt"),
        ] {
            let e = simulate(&sys, &step, &o, &mut none())
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{e}");
        }
        let typo = vec![("Fx".to_string(), Signal::Step { t0: 0.0, amp: 1.0 })];
        let e = simulate(&sys, &typo, &Options::new(1.0, 0.1), &mut none())
            .unwrap_err()
            .to_string();
        assert!(e.contains("did you mean `F`"), "{e}");
        // An unstable model overflows: the error names the time.
        let unstable = spring_mass(-1.0, 1.0, 0.0);
        let e = simulate(&unstable, &step, &Options::new(2000.0, 0.5), &mut none())
            .unwrap_err()
            .to_string();
        assert!(e.contains("not finite") && e.contains("at t = "), "{e}");
    }
}
