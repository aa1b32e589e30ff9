//! What the packings' noise lets a calibration fit: each target's noise band (two standard
//! errors of its mean over the seeds), the targets left out of the iteration, and what to say
//! of those the tolerance lies inside.

use super::Setup;

/// Packings the noise of the responses is measured on at the start, at least.
pub(super) const NOISE_SEEDS: usize = 3;

/// Two standard errors of each target's mean over the setup's seeds (`spread`: one packing's
/// relative standard deviation; 0 for every target when it was not measured): how close the
/// calibration can bring it.
pub(super) fn bands(setup: &Setup, spread: &[f64]) -> Vec<f64> {
    let seeds = setup.seeds.max(1) as f64;
    (0..setup.targets.len())
        .map(|i| spread.get(i).map_or(0.0, |s| 2.0 * s / seeds.sqrt()))
        .collect()
}

/// Each target's weight in the iteration: 0 for one whose noise band is wider than the
/// tolerance and whose error already lies inside it (a step would chase the packings, not
/// the parameters), 1 for the others, which are fitted down to the larger of the tolerance
/// and their band.
pub(super) fn weights(errors: &[f64], bands: &[f64], tolerance: f64) -> Vec<f64> {
    errors
        .iter()
        .zip(bands)
        .map(|(e, b)| {
            if *b > tolerance && e.abs() <= *b {
                0.0
            } else {
                1.0
            }
        })
        .collect()
}

/// The targets whose noise (twice the standard error of the mean over the setup's seeds)
/// exceeds the tolerance, said with the seeds that would resolve each; empty when none does.
pub(super) fn noisy_targets(setup: &Setup, spread: &[f64], spheres: usize) -> String {
    let noisy: Vec<String> = setup
        .targets
        .iter()
        .zip(bands(setup, spread))
        .zip(spread)
        .filter(|&((_, band), _)| band > setup.tolerance)
        .map(|(((r, _), band), s)| {
            let needed = (2.0 * s / setup.tolerance).powi(2).ceil();
            format!(
                "{}: one packing scatters by {:.1} % at {spheres} spheres, a mean over {} by \
                 ±{:.1} % (two standard errors), more than the tolerance {:.1} %, so it was \
                 fitted to its noise only: --seeds {needed} or more spheres would resolve it",
                r.key(),
                100.0 * s,
                setup.seeds,
                100.0 * band,
                100.0 * setup.tolerance
            )
        })
        .collect();
    noisy.join("; ")
}

#[cfg(test)]
mod tests {
    use super::weights;

    #[test]
    fn a_target_inside_a_noise_wider_than_the_tolerance_is_left_out() {
        // Errors 13.6, 13.9 and 3 % against bands of 4.6, 6.6 and 20.5 % at a 5 % tolerance:
        // the modulus and the UCS are fitted, the BTS (inside its noise) left.
        let w = weights(&[0.136, 0.139, 0.03], &[0.046, 0.066, 0.205], 0.05);
        assert_eq!(w, vec![1.0, 1.0, 0.0]);
        // A noisy target outside its noise is fitted (down to its noise), a quiet one always.
        assert_eq!(
            weights(&[0.236, 0.01], &[0.205, 0.001], 0.05),
            vec![1.0, 1.0]
        );
    }
}
