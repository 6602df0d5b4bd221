//! Ranking and roulette-wheel selection (paper §3; baseline MODEL 7.3).

use crate::config::SelectionBaseline;
use crate::rng::Stream;

/// Indices of `fitness` from best to worst; ties keep index order, so ranking is deterministic.
pub fn rank(fitness: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..fitness.len()).collect();
    order.sort_by(|&a, &b| fitness[b].total_cmp(&fitness[a]).then(a.cmp(&b)));
    order
}

/// A roulette wheel over the `parents` best: each slot weighs f_i - f_baseline + epsilon, the
/// baseline being the best genotype left out (or the worst one if none is left out), or zero.
#[derive(Debug, Clone, PartialEq)]
pub struct Roulette {
    /// Population indices of the candidates, best first.
    candidates: Vec<usize>,
    cumulative: Vec<f64>,
}

impl Roulette {
    pub fn new(
        fitness: &[f64],
        ranked: &[usize],
        parents: usize,
        baseline: SelectionBaseline,
        epsilon: f64,
    ) -> Self {
        let parents = parents.min(ranked.len());
        let candidates = ranked[..parents].to_vec();
        let baseline = match (baseline, ranked.get(parents)) {
            (SelectionBaseline::Zero, _) => 0.0,
            (SelectionBaseline::LeftOut, Some(&left_out)) => fitness[left_out],
            (SelectionBaseline::LeftOut, None) => fitness[ranked[parents - 1]],
        };
        let mut total = 0.0;
        let cumulative = candidates
            .iter()
            .map(|&i| {
                total += (fitness[i] - baseline).max(0.0) + epsilon;
                total
            })
            .collect();
        Self {
            candidates,
            cumulative,
        }
    }

    /// A population index drawn with probability proportional to its weight.
    pub fn draw(&self, rng: &mut Stream) -> usize {
        let total = *self.cumulative.last().expect("at least one candidate");
        let x = rng.uniform() * total;
        let slot = self
            .cumulative
            .partition_point(|&c| c <= x)
            .min(self.candidates.len() - 1);
        self.candidates[slot]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::StreamKey;

    #[test]
    fn rank_is_best_first_with_stable_ties() {
        assert_eq!(rank(&[1.0, 3.0, 2.0, 3.0]), vec![1, 3, 2, 0]);
    }

    /// How often each of 80 genotypes scoring 0, 0.1, ..., 7.9 is drawn in 100,000 spins.
    fn draws_from_a_ladder_of_scores(baseline: SelectionBaseline) -> Vec<u32> {
        let fitness: Vec<f64> = (0..80).map(|i| i as f64 / 10.0).collect();
        let wheel = Roulette::new(&fitness, &rank(&fitness), 64, baseline, 1e-6);
        let mut rng = Stream::new(StreamKey::default());
        let mut counts = vec![0u32; 80];
        for _ in 0..100_000 {
            counts[wheel.draw(&mut rng)] += 1;
        }
        counts
    }

    #[test]
    fn only_the_best_can_be_drawn_and_better_more_often() {
        let counts = draws_from_a_ladder_of_scores(SelectionBaseline::LeftOut);
        assert!(
            counts[..16].iter().all(|&c| c == 0),
            "the 16 worst are never drawn"
        );
        assert!(counts[79] > counts[40] && counts[40] > counts[20]);
        // weight of the best is 79/10 - 15/10 = 6.4 out of a total of sum_{k=1..64} k/10 = 208
        let expected = 100_000.0 * 6.4 / 208.0;
        assert!(
            (counts[79] as f64 - expected).abs() < 0.06 * expected,
            "{}",
            counts[79]
        );
    }

    #[test]
    fn a_zero_baseline_draws_in_proportion_to_fitness_itself() {
        let counts = draws_from_a_ladder_of_scores(SelectionBaseline::Zero);
        assert!(counts[..16].iter().all(|&c| c == 0));
        // the best weighs 7.9 out of sum_{k=16..79} k/10 = 304; the 64th, 1.6, is still drawn
        let expected = 100_000.0 * 7.9 / 304.0;
        assert!(
            (counts[79] as f64 - expected).abs() < 0.06 * expected,
            "{}",
            counts[79]
        );
        let worst_expected = 100_000.0 * 1.6 / 304.0;
        assert!(
            (counts[16] as f64 - worst_expected).abs() < 0.12 * worst_expected,
            "{}",
            counts[16]
        );
    }

    #[test]
    fn equal_fitnesses_still_draw_everyone_eligible() {
        let fitness = vec![1.0; 10];
        let ranked = rank(&fitness);
        let wheel = Roulette::new(&fitness, &ranked, 6, SelectionBaseline::LeftOut, 1e-6);
        let mut rng = Stream::new(StreamKey::default());
        let mut seen = [false; 10];
        for _ in 0..1000 {
            seen[wheel.draw(&mut rng)] = true;
        }
        assert_eq!(
            seen,
            [true, true, true, true, true, true, false, false, false, false]
        );
    }
}
