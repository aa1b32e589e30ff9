//! What a rock lab reads of an acoustic-emission catalogue: the b-value of Gutenberg–Richter's
//! law (Aki 1965's maximum-likelihood estimate above a completeness magnitude picked by maximum
//! curvature, Wiemer & Wyss 2000; its error by Shi & Bolt 1982), the crack initiation stress
//! (σ_ci, where the event count departs from its early trend) and the crack damage stress (σ_cd,
//! the volumetric strain's reversal; Martin & Chandler 1994), and the Felicity ratio of each
//! reloading (Kaiser 1950). Pure functions over numbers.

/// Events a b-value is estimated from, at least (its error b/√n is then under 15 %).
pub const MIN_EVENTS_FOR_B: usize = 50;

/// Width of the magnitude bins the completeness magnitude is picked on.
pub const MAGNITUDE_BIN: f64 = 0.1;

/// A b-value and what it rests on.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BValue {
    pub b: f64,
    /// Shi & Bolt's (1982) standard error.
    pub error: f64,
    /// The completeness magnitude: only events at or above it count.
    pub completeness: f64,
    /// The events at or above it.
    pub events: usize,
}

/// The completeness magnitude by maximum curvature (Wiemer & Wyss 2000): the lower edge of the
/// fullest bin of [`MAGNITUDE_BIN`] in the frequency–magnitude distribution (`None` for no
/// finite magnitude).
pub fn completeness_magnitude(magnitudes: &[f64]) -> Option<f64> {
    let finite = magnitudes.iter().copied().filter(|m| m.is_finite());
    let lo = finite.clone().fold(f64::INFINITY, f64::min);
    if !lo.is_finite() {
        return None;
    }
    let first = (lo / MAGNITUDE_BIN).floor() as i64;
    let mut counts: Vec<usize> = Vec::new();
    for m in finite {
        let k = ((m / MAGNITUDE_BIN).floor() as i64 - first) as usize;
        if k >= counts.len() {
            counts.resize(k + 1, 0);
        }
        counts[k] += 1;
    }
    // The first of equally full bins: the lowest magnitude that is still complete.
    let (k, _) = counts.iter().enumerate().fold(
        (0, 0),
        |best, (k, &c)| if c > best.1 { (k, c) } else { best },
    );
    Some((first + k as i64) as f64 * MAGNITUDE_BIN)
}

/// Aki's (1965) maximum-likelihood b-value b = log10(e)/(⟨M⟩ − M_c) over the magnitudes at or
/// above the completeness magnitude M_c (by maximum curvature), for continuous magnitudes (no
/// bin correction); `None` with fewer than [`MIN_EVENTS_FOR_B`] events above it.
pub fn b_value(magnitudes: &[f64]) -> Option<BValue> {
    let mc = completeness_magnitude(magnitudes)?;
    // A hair below the bin's edge, so the events on it count.
    let edge = mc - 1e-9;
    let above: Vec<f64> = magnitudes
        .iter()
        .copied()
        .filter(|m| m.is_finite() && *m >= edge)
        .collect();
    let n = above.len();
    if n < MIN_EVENTS_FOR_B {
        return None;
    }
    let mean = above.iter().sum::<f64>() / n as f64;
    if mean <= mc {
        return None;
    }
    let b = std::f64::consts::LOG10_E / (mean - mc);
    let var = above.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
    let error = 2.30 * b * b * (var / n as f64).sqrt();
    Some(BValue {
        b,
        error,
        completeness: mc,
        events: n,
    })
}

/// Bins of the test stress (fractions of the peak) the event rate is counted in for σ_ci.
const CI_BINS: usize = 20;

/// The crack initiation stress: where the event rate against the test stress departs from its
/// early level for good, as a lab picks σ_ci at the onset of AE (Eberhardt et al. 1998: the
/// first significant, sustained rise of the AE rate). The events are counted in twentieths of
/// the peak stress; the early level is the mean count of the bins below 30 % of the peak; the
/// onset is the first bin that, with the next, holds at least twice the early level and at
/// least 1 % of the events (and one event), and σ_ci the stress of its first event.
/// `stresses`: each event's test stress, in time order, up to the peak `peak`. `None` with
/// fewer than ten events.
pub fn crack_initiation_stress(stresses: &[f64], peak: f64) -> Option<f64> {
    if stresses.len() < 10 || peak <= 0.0 {
        return None;
    }
    let bin = |s: f64| ((s / peak * CI_BINS as f64).floor().max(0.0) as usize).min(CI_BINS - 1);
    let mut counts = [0usize; CI_BINS];
    for &s in stresses {
        counts[bin(s)] += 1;
    }
    let early_bins = (0.3 * CI_BINS as f64) as usize;
    let early = counts[..early_bins].iter().sum::<usize>() as f64 / early_bins as f64;
    let threshold = (2.0 * early).max(0.01 * stresses.len() as f64).max(1.0);
    let onset = (0..CI_BINS).find(|&k| {
        counts[k] as f64 >= threshold && counts.get(k + 1).is_none_or(|&c| c as f64 >= threshold)
    })?;
    stresses.iter().copied().find(|&s| bin(s) == onset)
}

/// The crack damage stress: the test stress where the volumetric strain (compaction +) is
/// largest before the peak, its reversal (Martin & Chandler 1994; Bieniawski 1967).
/// `samples`: (volumetric strain, test stress) in time order up to the peak.
pub fn crack_damage_stress(samples: &[(f64, f64)]) -> Option<f64> {
    samples
        .iter()
        .copied()
        .filter(|(e, s)| e.is_finite() && s.is_finite())
        .fold(None, |best: Option<(f64, f64)>, (e, s)| match best {
            Some((be, _)) if be >= e => best,
            _ => Some((e, s)),
        })
        .map(|(_, s)| s)
}

/// Events of a reloading that make its AE onset: a count threshold, as AE systems detect the
/// Kaiser effect on the onset of significant emission rather than on one stray hit.
pub const ONSET_EVENTS: usize = 10;

/// One reloading of a cycled test: its Felicity ratio (Kaiser 1950; the Felicity ratio of
/// Fowler 1977) — the stress at which AE resumes over the previous largest stress.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Reloading {
    /// The previous largest test stress [MPa].
    pub previous_max_mpa: f64,
    /// The stress of the reloading's [`ONSET_EVENTS`]th event [MPa] (`None`: it stayed quieter
    /// than that).
    pub onset_mpa: Option<f64>,
    /// onset / previous maximum: 1 or more where the Kaiser effect holds.
    pub felicity_ratio: Option<f64>,
    /// Events of the reloading below the previous maximum.
    pub events_below_previous_max: usize,
}

/// The reloadings of a cycled test from its samples (test strain, test stress in time order)
/// and its events' (time index into the samples, stress): a reloading starts where the strain
/// turns up again after falling and lasts until it falls again (or the test ends), so its
/// onset may come past the previous maximum (a ratio above 1); the events below the previous
/// maximum are those before the reloading reaches it (in stress or in strain).
pub fn reloadings(samples: &[(f64, f64)], events: &[(usize, f64)]) -> Vec<Reloading> {
    // (start, end, the previous maxima of strain and stress) of each reloading.
    let mut spans: Vec<(usize, usize, f64, f64)> = Vec::new();
    let (mut max_strain, mut max_stress) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut falling = false;
    for (k, &(strain, stress)) in samples.iter().enumerate() {
        if k > 0 {
            let last = samples[k - 1].0;
            if strain < last {
                if let Some(open) = spans.last_mut().filter(|s| s.1 == usize::MAX) {
                    open.1 = k - 1;
                }
                falling = true;
            } else if falling && strain > last {
                spans.push((k, usize::MAX, max_strain, max_stress));
                falling = false;
            }
        }
        max_strain = max_strain.max(strain);
        max_stress = max_stress.max(stress);
    }
    spans
        .into_iter()
        .map(|(start, end, prev_strain, prev_stress)| {
            let end = end.min(samples.len().saturating_sub(1));
            let reached = (start..=end)
                .find(|&k| samples[k].0 >= prev_strain || samples[k].1 >= prev_stress)
                .unwrap_or(end);
            let during: Vec<(usize, f64)> = events
                .iter()
                .copied()
                .filter(|(i, _)| (start..=end).contains(i))
                .collect();
            let onset = during.get(ONSET_EVENTS - 1).map(|e| e.1);
            Reloading {
                previous_max_mpa: prev_stress,
                onset_mpa: onset,
                felicity_ratio: onset.map(|o| o / prev_stress),
                events_below_previous_max: during
                    .iter()
                    .filter(|(i, s)| *i <= reached && *s < prev_stress)
                    .count(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A Gutenberg–Richter catalogue: magnitudes above `m_min` with b-value `b`.
    fn gutenberg_richter(n: usize, b: f64, m_min: f64, seed: u64) -> Vec<f64> {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let u: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
                m_min - u.log10() / b
            })
            .collect()
    }

    #[test]
    fn the_b_value_of_a_gutenberg_richter_catalogue_is_recovered() {
        for seed in 1..=5 {
            let m = gutenberg_richter(5000, 1.0, -8.0, seed);
            let b = b_value(&m).unwrap();
            assert!((b.b - 1.0).abs() < 0.05, "seed {seed}: {b:?}");
            assert!((b.completeness + 8.0).abs() < 1e-9, "{b:?}");
            assert!(b.error > 0.005 && b.error < 0.03, "{b:?}");
        }
        // b = 1.5 too, and an incomplete catalogue (fewer small events) is cut at its mode.
        let mut m = gutenberg_richter(5000, 1.5, -7.0, 9);
        let b = b_value(&m).unwrap();
        assert!((b.b - 1.5).abs() < 0.075, "{b:?}");
        m.retain(|v| *v >= -6.8 || v.to_bits() % 3 == 0);
        let b = b_value(&m).unwrap();
        assert!(b.completeness >= -6.85, "{b:?}");
        assert!((b.b - 1.5).abs() < 0.12, "{b:?}");
        // Too few events: no estimate.
        assert!(b_value(&m[..20]).is_none());
    }

    #[test]
    fn crack_initiation_is_where_the_event_rate_rises_for_good() {
        // A stray event at 3 MPa, then a steady rate from 12 MPa to the peak at 30 MPa.
        let mut stresses = vec![3.0];
        stresses.extend((0..200).map(|k| 12.0 + 18.0 * k as f64 / 200.0));
        let ci = crack_initiation_stress(&stresses, 30.0).unwrap();
        assert!((ci - 12.0).abs() < 1e-9, "{ci}");
        // An early background of two events a bin: the onset is where the rate doubles it.
        let mut stresses: Vec<f64> = (0..12).map(|k| 0.75 + 1.5 * k as f64 / 2.0).collect();
        stresses.extend((0..100).map(|k| 15.0 + 15.0 * k as f64 / 100.0));
        let ci = crack_initiation_stress(&stresses, 30.0).unwrap();
        assert!((ci - 15.0).abs() < 1e-9, "{ci}");
        assert!(crack_initiation_stress(&stresses[..5], 30.0).is_none());
    }

    #[test]
    fn crack_damage_is_the_volumetric_strains_reversal() {
        // Compaction grows to 0.3 % at 25 MPa, then the specimen dilates up to its peak.
        let samples = [
            (0.001, 10.0),
            (0.002, 20.0),
            (0.003, 25.0),
            (0.0025, 28.0),
            (0.001, 30.0),
        ];
        assert_eq!(crack_damage_stress(&samples), Some(25.0));
        assert_eq!(crack_damage_stress(&[]), None);
    }

    #[test]
    fn a_reloading_quiet_to_its_previous_maximum_has_a_felicity_ratio_of_one() {
        // Load to 20 MPa (strain 2), unload to 5 (strain 1), reload past strain 2 to 24.
        let samples = [
            (1.0, 10.0),
            (2.0, 20.0),
            (1.5, 12.0),
            (1.0, 5.0),
            (1.5, 13.0),
            (1.9, 19.0),
            (2.1, 21.0),
            (2.4, 24.0),
        ];
        // Events at sample 1 (the first loading), then from 21 MPa up (above the previous
        // maximum): the onset is the tenth of the reloading's.
        let mut events = vec![(1, 20.0)];
        events.extend((0..12).map(|k| (6, 21.0 + 0.1 * k as f64)));
        let r = reloadings(&samples, &events);
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].previous_max_mpa, 20.0);
        assert!((r[0].onset_mpa.unwrap() - 21.9).abs() < 1e-12);
        assert!((r[0].felicity_ratio.unwrap() - 1.095).abs() < 1e-12);
        assert_eq!(r[0].events_below_previous_max, 0);
        // A stray event at 5 MPa does not make the onset; ten from 13 MPa on do: ratio 0.65.
        let mut early = vec![(4, 5.0)];
        early.extend((0..9).map(|_| (5, 13.0)));
        early.extend((0..5).map(|_| (6, 21.0)));
        let r = reloadings(&samples, &early);
        assert!((r[0].felicity_ratio.unwrap() - 0.65).abs() < 1e-12);
        assert_eq!(r[0].events_below_previous_max, 10);
        // Quieter than the threshold: no onset.
        assert_eq!(reloadings(&samples, &events[..5])[0].onset_mpa, None);
        // Quiet to the previous maximum and loud past it: a ratio above 1, nothing below.
        let mut late = vec![(1, 20.0)];
        late.extend((0..10).map(|k| (7, 24.0 + 0.01 * k as f64)));
        let r = reloadings(&samples, &late);
        assert!(
            (r[0].felicity_ratio.unwrap() - 24.09 / 20.0).abs() < 1e-12,
            "{r:?}"
        );
        assert_eq!(r[0].events_below_previous_max, 0);
    }
}
