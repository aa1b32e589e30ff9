//! The iteration: damped Newton with Broyden updates in log space, over cached runs.

use super::*;

/// The calibration's machinery over one setup.
pub(super) struct Problem<'a> {
    pub(super) setup: &'a Setup,
    pub(super) cache: Cache,
    pub(super) packing_alpha: f64,
    /// Each target's weight in the residual: 1, or 0 for a target left out of the iteration
    /// (inside the packings' noise, which is wider than the tolerance).
    pub(super) weights: Mutex<Vec<f64>>,
}

impl Problem<'_> {
    /// Runs made so far (not counting those read from the cache).
    pub(super) fn runs(&self) -> usize {
        *self.cache.made.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The targets' weights, to read or set.
    pub(super) fn weights(&self) -> std::sync::MutexGuard<'_, Vec<f64>> {
        self.weights.lock().unwrap_or_else(|e| e.into_inner())
    }

    pub(super) fn spec_of(&self, test: TestKind) -> &Specimen {
        self.setup
            .file(test)
            .expect("checked: a file for every target's test")
    }

    /// The tests the targets need, each once.
    pub(super) fn tests(&self) -> Vec<TestKind> {
        TESTS
            .into_iter()
            .map(|(t, _)| t)
            .filter(|&t| self.setup.targets.iter().any(|(r, _)| r.test() == t))
            .collect()
    }

    /// The responses at each of several parameter points (the mean over the setup's seeds),
    /// running what the cache lacks in parallel (one thread per run).
    pub(super) fn evaluate(&self, points: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, CalibrateError> {
        Ok(self
            .responses_by_seed(points, self.setup.seeds)?
            .into_iter()
            .map(|by_target| by_target.iter().map(|v| mean(v)).collect())
            .collect())
    }

    /// One packing's spread of each target's response at `point`: the sample standard
    /// deviation over `seeds` packings (the file's seed and the next ones) over the mean.
    pub(super) fn spread(&self, point: &[f64], seeds: usize) -> Result<Vec<f64>, CalibrateError> {
        let by_target = self.responses_by_seed(std::slice::from_ref(&point.to_vec()), seeds)?;
        Ok(by_target[0]
            .iter()
            .map(|v| {
                let m = mean(v);
                let n = v.len() as f64;
                let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
                var.sqrt() / m
            })
            .collect())
    }

    /// Each target's response on each of `seeds` packings, at each point.
    fn responses_by_seed(
        &self,
        points: &[Vec<f64>],
        seeds: usize,
    ) -> Result<Vec<Vec<Vec<f64>>>, CalibrateError> {
        let s = self.setup;
        let mut jobs = Vec::new();
        for (k, p) in points.iter().enumerate() {
            for test in self.tests() {
                let values: Vec<(Parameter, f64)> = s
                    .parameters
                    .iter()
                    .copied()
                    .zip(p.iter().copied())
                    .collect();
                let spec = apply(self.spec_of(test), &values)?;
                for seed in 0..seeds as u64 {
                    let seed = spec.file().packing.seed + seed;
                    jobs.push((k, test, spec.clone(), seed));
                }
            }
        }
        // What an earlier run left in the cache first (every rank reads the same cache, so
        // every rank counts the same reuses); the others are made across the ranks, each rank
        // its share (study::farm), and gathered.
        let keys: Vec<String> = jobs
            .iter()
            .map(|(_, _, spec, seed)| Cache::key(spec, s.spheres, *seed))
            .collect();
        let mut found: Vec<Option<RunResult>> = keys.iter().map(|k| self.cache.get(k)).collect();
        let missing: Vec<usize> = (0..jobs.len()).filter(|&i| found[i].is_none()).collect();
        // Every run of a calibration has the same count: one share each, in turn.
        let mine = s.ranks.mine(&vec![1.0; missing.len()]);
        // A run on this rank, or on its group of ranks (the result on the group's first).
        let one = |m: usize| -> Result<Option<RunResult>, CalibrateError> {
            let (_, _, spec, seed) = &jobs[missing[m]];
            let Some(summary) = run_on(&s.ranks, spec.clone(), s.spheres, Some(*seed), None)?
            else {
                return Ok(None);
            };
            let r = RunResult::from(&summary);
            self.cache.put(keys[missing[m]].clone(), r)?;
            Ok(Some(r))
        };
        let made = if s.ranks.run_ranks().is_some() {
            // A group's ranks step each of its runs together, one run at a time.
            s.ranks.make(&mine, one)
        } else {
            self.make_runs(&mine, |m| {
                one(m)?.ok_or_else(|| CalibrateError::Setup("a run was not made".into()))
            })
        };
        let made = s
            .ranks
            .gather(missing.len(), made)
            .map_err(ValidateError::from)?;
        let own: std::collections::HashSet<usize> = mine.iter().copied().collect();
        for (m, r) in made.into_iter().enumerate() {
            // The other ranks' runs into this rank's cache (rank 0 writes them to its file).
            if !own.contains(&m) || !s.ranks.reports() {
                self.cache.put(keys[missing[m]].clone(), r)?;
            }
            found[missing[m]] = Some(r);
        }
        let results = jobs.iter().zip(found).map(|((k, test, _, _), r)| {
            r.map(|r| (*k, *test, r))
                .ok_or_else(|| CalibrateError::Setup("a run was not made".into()))
        });
        let mut sums = vec![HashMap::<TestKind, Vec<RunResult>>::new(); points.len()];
        for r in results {
            let (k, test, run) = r?;
            sums[k].entry(test).or_default().push(run);
        }
        Ok(sums
            .into_iter()
            .map(|by_test| {
                s.targets
                    .iter()
                    .map(|(r, _)| {
                        let value: fn(&RunResult) -> Option<f64> = match r {
                            Response::YoungModulusGpa => |x| x.young_modulus_gpa,
                            Response::UcsMpa | Response::BtsMpa => |x| Some(x.peak_mpa),
                            Response::UscPlateauMpa => |x| x.usc_plateau_mpa,
                        };
                        by_test
                            .get(&r.test())
                            .map(|runs| runs.iter().filter_map(value).collect())
                            .unwrap_or_default()
                    })
                    .collect()
            })
            .collect())
    }

    /// `run` for each of `runs` (indices of a batch) on this process's threads, a run a thread,
    /// each result as it comes (by index; an error ends the batch's list there).
    fn make_runs(
        &self,
        runs: &[usize],
        run: impl Fn(usize) -> Result<RunResult, CalibrateError> + Sync,
    ) -> Vec<(usize, Result<RunResult, String>)> {
        use std::sync::atomic::{AtomicUsize, Ordering};
        // Workers of our own, each with a pool of one thread for its runs' parallel loops: a
        // rayon worker that calls `install` on another pool keeps taking work of its own while
        // it waits, so runs started from a parallel iterator all ran at once (twelve on two
        // cores for a difference Jacobian), and none finished — none was cached — until all did.
        let workers = rayon::current_num_threads().clamp(1, runs.len().max(1));
        let next = AtomicUsize::new(0);
        type Slot = Mutex<Option<Result<RunResult, String>>>;
        let slots: Vec<Slot> = (0..runs.len()).map(|_| Mutex::new(None)).collect();
        std::thread::scope(|scope| {
            for _ in 0..workers {
                scope.spawn(|| {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&m) = runs.get(i) else { break };
                        let result = match &pool {
                            Ok(pool) => pool.install(|| run(m)).map_err(|e| e.to_string()),
                            Err(e) => Err(e.to_string()),
                        };
                        *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
                    }
                });
            }
        });
        let mut made = Vec::with_capacity(runs.len());
        for (slot, &m) in slots.into_iter().zip(runs) {
            match slot.into_inner().unwrap_or_else(|e| e.into_inner()) {
                Some(Ok(r)) => made.push((m, Ok(r))),
                Some(Err(e)) => {
                    made.push((m, Err(e)));
                    break;
                }
                None => {
                    made.push((m, Err("a run was not made".into())));
                    break;
                }
            }
        }
        made
    }

    /// The first of [`TRIAL_STEPS`] from `x` (log parameters, residual `r`) that lowers the
    /// residual, the frozen parameters held.
    pub(super) fn trial_step(
        &self,
        reference: &Specimen,
        x: &[f64],
        r: &[f64],
        jac: &[Vec<f64>],
        frozen: &[bool],
    ) -> Result<Trial, CalibrateError> {
        for &(lambda, fraction) in TRIAL_STEPS {
            let Some(step) = capped_step(jac, r, lambda, fraction, frozen) else {
                continue;
            };
            let trial: Vec<f64> = x.iter().zip(&step).map(|(a, b)| a + b).collect();
            let p: Vec<f64> = trial.iter().map(|v| v.exp()).collect();
            let values: Vec<(Parameter, f64)> = self
                .setup
                .parameters
                .iter()
                .copied()
                .zip(p.iter().copied())
                .collect();
            if let Err(e) = apply(reference, &values) {
                return Ok(Trial::OutOfRange(e.to_string()));
            }
            let resp = self.evaluate(&[p])?.remove(0);
            if resp.iter().all(|v| v.is_finite() && *v > 0.0) {
                let r_t = self.residual(&resp);
                if norm(&r_t) < norm(r) {
                    return Ok(Trial::Accepted((trial, resp, r_t)));
                }
            }
        }
        Ok(Trial::NoneLower)
    }

    /// ln(response/target) for each target.
    pub(super) fn residual(&self, responses: &[f64]) -> Vec<f64> {
        responses
            .iter()
            .zip(&self.setup.targets)
            .zip(self.weights().iter())
            .map(|((r, (_, t)), w)| w * (r / t).ln())
            .collect()
    }

    /// A Jacobian d ln R/d ln p by forward differences around `x` (log parameters) whose
    /// residual is `r0`.
    pub(super) fn difference_jacobian(
        &self,
        x: &[f64],
        r0: &[f64],
    ) -> Result<Vec<Vec<f64>>, CalibrateError> {
        let h = 1.1f64.ln();
        let points: Vec<Vec<f64>> = (0..x.len())
            .map(|j| {
                let mut p: Vec<f64> = x.iter().map(|v| v.exp()).collect();
                p[j] = (x[j] + h).exp();
                p
            })
            .collect();
        let responses = self.evaluate(&points)?;
        let m = r0.len();
        let mut jac = vec![vec![0.0; x.len()]; m];
        for (j, resp) in responses.iter().enumerate() {
            let r = self.residual(resp);
            for i in 0..m {
                jac[i][j] = (r[i] - r0[i]) / h;
            }
        }
        Ok(jac)
    }
}

/// What the trial steps from a point came to.
pub(super) enum Trial {
    /// (log parameters, responses, residual) of the first step that lowered the residual.
    Accepted((Vec<f64>, Vec<f64>, Vec<f64>)),
    /// No trial step lowered it.
    NoneLower,
    /// A step left a parameter's allowed range (the message).
    OutOfRange(String),
}

/// Broyden's rank-one update of the Jacobian after the step from `x` to `trial` moved the
/// residual from `r` to `r_t`: J += (Δr − JΔx) Δxᵀ / (Δxᵀ Δx).
pub(super) fn broyden_update(
    jac: &mut [Vec<f64>],
    trial: &[f64],
    x: &[f64],
    r_t: &[f64],
    r: &[f64],
) {
    let dx: Vec<f64> = trial.iter().zip(x).map(|(a, b)| a - b).collect();
    let dr: Vec<f64> = r_t.iter().zip(r).map(|(a, b)| a - b).collect();
    let dd: f64 = dx.iter().map(|v| v * v).sum();
    if dd > 0.0 {
        for (i, row) in jac.iter_mut().enumerate() {
            let jdx: f64 = row.iter().zip(&dx).map(|(a, b)| a * b).sum();
            let u = (dr[i] - jdx) / dd;
            for (cell, d) in row.iter_mut().zip(&dx) {
                *cell += u * d;
            }
        }
    }
}

/// Freeze the parameters that move no target (every sensitivity below
/// `UNFITTABLE_SENSITIVITY`) and are not frozen yet; the ones frozen now.
pub(super) fn freeze_inert(jac: &[Vec<f64>], frozen: &mut [bool]) -> Vec<usize> {
    let newly: Vec<usize> = inert_parameters(jac, UNFITTABLE_SENSITIVITY)
        .into_iter()
        .filter(|&j| !frozen[j])
        .collect();
    for &j in &newly {
        frozen[j] = true;
    }
    newly
}

/// The mean of `v`; NaN for none.
fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// The columns (parameters) of a sensitivity table that move no response: every entry below
/// `below` in magnitude.
pub(super) fn inert_parameters(sensitivity: &[Vec<f64>], below: f64) -> Vec<usize> {
    let n = sensitivity.first().map_or(0, Vec::len);
    (0..n)
        .filter(|&j| sensitivity.iter().all(|row| row[j].abs() < below))
        .collect()
}

/// The steps tried from one point, in order, as (Levenberg–Marquardt λ, fraction of the
/// step): the Gauss–Newton step and its half, then more and more damped ones, which turn
/// from the Newton direction towards the steepest descent of each parameter's own scale.
/// Halving alone keeps the direction, which fails where two responses move almost alike
/// (an ill-conditioned Jacobian asks for large opposite moves of two parameters).
pub(super) const TRIAL_STEPS: &[(f64, f64)] = &[
    (1e-3, 1.0),
    (1e-3, 0.5),
    (0.1, 1.0),
    (1.0, 1.0),
    (10.0, 1.0),
];

/// The damped step of [`damped_step`] times `fraction`, scaled down so that no parameter
/// changes by more than a factor 2.
pub(super) fn capped_step(
    jac: &[Vec<f64>],
    r: &[f64],
    lambda: f64,
    fraction: f64,
    frozen: &[bool],
) -> Option<Vec<f64>> {
    let mut step = free_step(jac, r, lambda, frozen)?;
    let biggest = step.iter().fold(0.0f64, |m, s| m.max(s.abs()));
    let cap = 2f64.ln();
    let scale = fraction * if biggest > cap { cap / biggest } else { 1.0 };
    step.iter_mut().for_each(|s| *s *= scale);
    Some(step)
}

/// The damped step of the parameters not `frozen` (theirs zero): the columns of the frozen
/// ones left out of the system. None with no parameter free, or a singular system.
pub(super) fn free_step(
    jac: &[Vec<f64>],
    r: &[f64],
    lambda: f64,
    frozen: &[bool],
) -> Option<Vec<f64>> {
    let free: Vec<usize> = (0..frozen.len()).filter(|&j| !frozen[j]).collect();
    if free.is_empty() {
        return None;
    }
    let reduced: Vec<Vec<f64>> = jac
        .iter()
        .map(|row| free.iter().map(|&j| row[j]).collect())
        .collect();
    let step = damped_step(&reduced, r, lambda)?;
    let mut full = vec![0.0; frozen.len()];
    for (&j, v) in free.iter().zip(step) {
        full[j] = v;
    }
    Some(full)
}

/// Solve (JᵀJ + λ·diag(JᵀJ)) Δ = −Jᵀr by Gaussian elimination with partial pivoting.
pub(super) fn damped_step(jac: &[Vec<f64>], r: &[f64], lambda: f64) -> Option<Vec<f64>> {
    let n = jac.first()?.len();
    let mut a = vec![vec![0.0; n + 1]; n];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate().take(n) {
            *cell = jac.iter().map(|jr| jr[i] * jr[j]).sum();
        }
        row[n] = -jac.iter().zip(r).map(|(jr, ri)| jr[i] * ri).sum::<f64>();
    }
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += lambda * row[i].abs().max(1e-12);
    }
    for c in 0..n {
        let pivot = (c..n).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))?;
        if a[pivot][c].abs() < 1e-14 {
            return None;
        }
        a.swap(c, pivot);
        let (top, below) = a.split_at_mut(c + 1);
        let pivot_row = &top[c];
        for row in below.iter_mut() {
            let f = row[c] / pivot_row[c];
            for (cell, p) in row[c..].iter_mut().zip(&pivot_row[c..]) {
                *cell -= f * p;
            }
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| a[i][k] * x[k]).sum();
        x[i] = (a[i][n] - s) / a[i][i];
    }
    Some(x)
}

pub(super) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
