//! The calibration from its start to its outcome: the start point and the packings' noise,
//! the damped Newton walk (`solver`'s trial steps and Broyden updates), and what the outcome
//! says of it.

use super::*;

/// Run the calibration; `progress` hears of every iteration.
pub fn calibrate(
    setup: &Setup,
    mut progress: impl FnMut(&Iteration),
) -> Result<Outcome, CalibrateError> {
    check(setup)?;
    let problem = Problem {
        setup,
        cache: Cache::open(setup.cache.as_deref(), setup.ranks.is_root())?,
        packing_alpha: packing_alpha(setup)?,
        weights: Mutex::new(vec![1.0; setup.targets.len()]),
    };
    let reference = setup.reference().expect("checked");
    let start: Vec<f64> = setup
        .parameters
        .iter()
        .map(|&p| file_value(reference, p, problem.packing_alpha))
        .collect();
    let resp = problem.evaluate(std::slice::from_ref(&start))?.remove(0);
    if resp.iter().any(|r| !r.is_finite() || *r <= 0.0) {
        return Err(CalibrateError::Setup(
            "the start point gives no response (a test measured no peak or modulus)".into(),
        ));
    }
    // The noise first: a target cannot be fitted closer than the scatter of its mean over the
    // seeds (a step would chase the packings, not the parameters). Each is iterated down to
    // the larger of the tolerance and its noise; one already inside a noise wider than the
    // tolerance is left out of the iteration, the others fitted on.
    let spread = if setup.check_noise {
        problem.spread(&start, setup.seeds.max(noise::NOISE_SEEDS))?
    } else {
        Vec::new()
    };
    let bands = noise::bands(setup, &spread);
    *problem.weights() = noise::weights(&errors(setup, &resp), &bands, setup.tolerance);
    let mut walk = Walk {
        x: start.iter().map(|v| v.ln()).collect(),
        r: problem.residual(&resp),
        resp,
        goals: bands.iter().map(|b| b.max(setup.tolerance)).collect(),
        jac: Vec::new(),
        fresh_jacobian: false,
        iterations: 0,
        frozen: vec![false; start.len()],
        frozen_notes: Vec::new(),
        history: Vec::new(),
    };
    walk.report(&problem, &mut progress);
    let stopped = walk.iterate(&problem, reference, &mut progress)?;
    let converged = walk.within(setup, setup.tolerance);
    let mut reason = walk.ending(setup, converged, stopped);
    // The sensitivities as they are, every target weighed (the iteration left some out).
    let all_weighed = problem.weights().iter().all(|w| *w == 1.0);
    let left = left_out(setup, &problem.weights());
    let sensitivity = if walk.fresh_jacobian && all_weighed {
        std::mem::take(&mut walk.jac)
    } else {
        *problem.weights() = vec![1.0; setup.targets.len()];
        problem.difference_jacobian(&walk.x, &problem.residual(&walk.resp))?
    };
    // A parameter that no target feels at the solution is not determined there: it may have
    // saturated on the way (the concrete's compressive scale rose until neither τ_f nor the LCS
    // limited the UCS, which then failed in tension alone), so any value beyond gives the same
    // responses. The user should hear so rather than read a fitted value.
    for j in inert_parameters(&sensitivity, INERT_SENSITIVITY) {
        reason.push_str(&format!(
            "; {} moves no target at the solution (every sensitivity below {INERT_SENSITIVITY} \
                 %/%): the responses no longer depend on it, so its value ({:.4}, from {:.4}) is \
                 one of many that give them (it may have saturated); calibrate without it (--fit) \
                 to see whether the others reach the targets alone",
            setup.parameters[j].key(),
            walk.x[j].exp(),
            start[j]
        ));
    }
    for note in &walk.frozen_notes {
        reason.push_str("; ");
        reason.push_str(note);
    }
    if !left.is_empty() {
        reason.push_str(&format!(
            "; left out of the iteration (already inside its noise): {}",
            left.join(", ")
        ));
    }
    let noisy = noise::noisy_targets(setup, &spread, spheres_of(setup));
    if !noisy.is_empty() {
        reason.push_str("; ");
        reason.push_str(&noisy);
    }
    Ok(Outcome {
        parameters: setup.parameters.clone(),
        end: walk.x.iter().map(|v| v.exp()).collect(),
        start,
        targets: setup.targets.clone(),
        errors: errors(setup, &walk.resp),
        responses: walk.resp,
        spread,
        converged,
        reason,
        iterations: walk.iterations,
        history: walk.history,
        sensitivity,
        runs: problem.runs(),
        cached_runs: *problem
            .cache
            .reused
            .lock()
            .unwrap_or_else(|e| e.into_inner()),
        spheres: setup.spheres,
        seeds: setup.seeds,
    })
}

/// α's start on a file that takes Eq. 22: its value on the first packing at the calibration's
/// count (1 where α is not fitted).
fn packing_alpha(setup: &Setup) -> Result<f64, CalibrateError> {
    match setup.reference() {
        Some(spec) if setup.parameters.contains(&Parameter::Alpha) => {
            let req = spec.pack_request(setup.spheres, None);
            let (packing, _) = crate::packing::pack_cached(&req)
                .map_err(|e| CalibrateError::Setup(e.to_string()))?;
            let beta = spec.settings().interaction_range;
            Ok(crate::packing::stats(&packing, &spec.envelope(), beta).alpha)
        }
        _ => Ok(1.0),
    }
}

/// Each response's relative error against its target.
fn errors(setup: &Setup, resp: &[f64]) -> Vec<f64> {
    resp.iter()
        .zip(&setup.targets)
        .map(|(r, (_, t))| r / t - 1.0)
        .collect()
}

/// The targets the iteration leaves out (weight 0).
fn left_out(setup: &Setup, weights: &[f64]) -> Vec<&'static str> {
    setup
        .targets
        .iter()
        .zip(weights)
        .filter(|(_, w)| **w == 0.0)
        .map(|((r, _), _)| r.key())
        .collect()
}

/// Where the walk is: log parameters, responses, residual, Jacobian and what was frozen.
struct Walk {
    x: Vec<f64>,
    resp: Vec<f64>,
    r: Vec<f64>,
    /// Each target's goal: the larger of the tolerance and its noise band.
    goals: Vec<f64>,
    jac: Vec<Vec<f64>>,
    fresh_jacobian: bool,
    iterations: usize,
    /// Parameters that moved no target: held where they were, the others fitted on.
    frozen: Vec<bool>,
    frozen_notes: Vec<String>,
    history: Vec<Iteration>,
}

impl Walk {
    /// Every error within `tolerance`.
    fn within(&self, setup: &Setup, tolerance: f64) -> bool {
        errors(setup, &self.resp)
            .iter()
            .all(|e| e.abs() <= tolerance)
    }

    /// Every error within its goal.
    fn reached(&self, setup: &Setup) -> bool {
        errors(setup, &self.resp)
            .iter()
            .zip(&self.goals)
            .all(|(e, g)| e.abs() <= *g)
    }

    /// The iteration now, to the history and to `progress`.
    fn report(&mut self, problem: &Problem, progress: &mut impl FnMut(&Iteration)) {
        let i = Iteration {
            iteration: self.iterations,
            parameters: self.x.iter().map(|v| v.exp()).collect(),
            responses: self.resp.clone(),
            errors: errors(problem.setup, &self.resp),
            runs: problem.runs(),
        };
        progress(&i);
        self.history.push(i);
    }

    /// Step until every target reaches its goal or the budget is spent; returns why it stopped
    /// short (empty when it did not).
    fn iterate(
        &mut self,
        problem: &Problem,
        reference: &Specimen,
        progress: &mut impl FnMut(&Iteration),
    ) -> Result<String, CalibrateError> {
        let setup = problem.setup;
        if self.reached(setup) {
            // No Jacobian to take where no step is to be made (the sensitivities are taken
            // at the end).
            return Ok(String::new());
        }
        self.jac = problem.difference_jacobian(&self.x, &self.r)?;
        self.fresh_jacobian = true;
        while !self.reached(setup) && self.iterations < setup.max_iterations {
            self.iterations += 1;
            let it = self.iterations;
            for j in freeze_inert(&self.jac, &mut self.frozen) {
                self.frozen_notes.push(format!(
                    "{} frozen at {:.4} in iteration {it}: it moves no target (every \
                     sensitivity below {UNFITTABLE_SENSITIVITY} %/%; it may have saturated)",
                    setup.parameters[j].key(),
                    self.x[j].exp()
                ));
            }
            if self.frozen.iter().all(|&f| f) {
                return Ok(
                    "no parameter moves a target any more: fit other parameters (--fit)".into(),
                );
            }
            if free_step(&self.jac, &self.r, TRIAL_STEPS[0].0, &self.frozen).is_none() {
                return Ok(
                    "the sensitivities are singular: two parameters move the responses alike"
                        .into(),
                );
            }
            match problem.trial_step(reference, &self.x, &self.r, &self.jac, &self.frozen)? {
                Trial::OutOfRange(e) => {
                    return Ok(format!("the step leaves the allowed range: {e}"));
                }
                Trial::Accepted((trial, resp_t, r_t)) => {
                    broyden_update(&mut self.jac, &trial, &self.x, &r_t, &self.r);
                    self.fresh_jacobian = false;
                    self.x = trial;
                    self.resp = resp_t;
                    self.r = r_t;
                    self.report(problem, progress);
                }
                Trial::NoneLower if !self.fresh_jacobian => {
                    self.jac = problem.difference_jacobian(&self.x, &self.r)?;
                    self.fresh_jacobian = true;
                }
                Trial::NoneLower => {
                    return Ok(format!(
                        "no step lowers the error any more (best errors {}): a target may lie \
                         outside what the model reaches with these parameters, or the \
                         responses are too noisy at {} spheres (more --seeds or --spheres)",
                        percentages(&errors(setup, &self.resp)),
                        spheres_of(setup)
                    ));
                }
            }
        }
        Ok(String::new())
    }

    /// Why the calibration ended, given whether it converged and why the walk stopped.
    fn ending(&self, setup: &Setup, converged: bool, stopped: String) -> String {
        let it = self.iterations;
        let errors = percentages(&errors(setup, &self.resp));
        if converged {
            format!(
                "every target within {:.1} % after {it} iterations",
                100.0 * setup.tolerance
            )
        } else if self.reached(setup) {
            // Fitted as far as the packings let it be: the rest is their noise.
            format!(
                "every target within the larger of the tolerance and its noise after {it} \
                 iterations (errors {errors}), not every one within {:.1} %",
                100.0 * setup.tolerance
            )
        } else if stopped.is_empty() {
            format!(
                "the iteration budget ({}) is spent with errors {errors}",
                setup.max_iterations
            )
        } else {
            stopped
        }
    }
}
