//! Evolution's operators: they see only genotype vectors and fitness numbers (MODEL 7).

pub mod select;
pub mod vary;

use crate::config::{GaConfig, SelectionBaseline};
use crate::controller::{Genotype, GENOTYPE_LENGTH};
use crate::rng::Stream;

pub use select::{rank, Roulette};
pub use vary::{crossover, mutate};

/// Genes uniform in [0, 1].
pub fn random_population(size: usize, rng: &mut Stream) -> Vec<Genotype> {
    (0..size)
        .map(|_| {
            let mut g = [0.0; GENOTYPE_LENGTH];
            g.iter_mut().for_each(|x| *x = rng.uniform());
            g
        })
        .collect()
}

/// The next generation: the elite copied unchanged (best first), then children bred from the
/// `parents` best by roulette selection, crossover and mutation.
pub fn breed(
    ga: &GaConfig,
    population: &[Genotype],
    fitness: &[f64],
    rng: &mut Stream,
) -> Vec<Genotype> {
    let ranked = rank(fitness);
    let baseline = SelectionBaseline::parse(&ga.selection_baseline).expect("validated config");
    let wheel = Roulette::new(
        fitness,
        &ranked,
        ga.parents as usize,
        baseline,
        ga.selection_epsilon,
    );
    let mut next: Vec<Genotype> = ranked[..ga.elite as usize]
        .iter()
        .map(|&i| population[i])
        .collect();
    while next.len() < population.len() {
        let mut child = if rng.uniform() < ga.crossover_probability {
            let (a, b) = (wheel.draw(rng), wheel.draw(rng));
            crossover(&population[a], &population[b], rng)
        } else {
            population[wheel.draw(rng)]
        };
        mutate(&mut child, ga.mutation_probability, ga.mutation_sd, rng);
        next.push(child);
    }
    next
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::StreamKey;

    #[test]
    fn the_elite_survive_unchanged_in_rank_order() {
        let mut rng = Stream::new(StreamKey::default());
        let pop = random_population(80, &mut rng);
        let fitness: Vec<f64> = (0..80).map(|i| ((i * 37) % 80) as f64).collect();
        let next = breed(&GaConfig::default(), &pop, &fitness, &mut rng);
        assert_eq!(next.len(), 80);
        let ranked = rank(&fitness);
        for k in 0..3 {
            assert_eq!(next[k], pop[ranked[k]]);
        }
    }

    #[test]
    fn children_come_only_from_the_best_parents() {
        // without mutation or crossover every child is a copy of one of the 64 best
        let ga = GaConfig {
            crossover_probability: 0.0,
            mutation_probability: 0.0,
            ..GaConfig::default()
        };
        let mut rng = Stream::new(StreamKey::new(4, 0, 0, 0));
        let pop = random_population(80, &mut rng);
        let fitness: Vec<f64> = (0..80).map(|i| i as f64).collect();
        let best: Vec<Genotype> = rank(&fitness)[..64].iter().map(|&i| pop[i]).collect();
        for child in breed(&ga, &pop, &fitness, &mut rng) {
            assert!(best.contains(&child));
        }
    }

    #[test]
    fn bred_genes_stay_in_bounds() {
        let ga = GaConfig {
            mutation_probability: 1.0,
            mutation_sd: 5.0,
            ..GaConfig::default()
        };
        let mut rng = Stream::new(StreamKey::default());
        let pop = random_population(20, &mut rng);
        let fitness = vec![0.5; 20];
        let next = breed(&GaConfig { parents: 10, ..ga }, &pop, &fitness, &mut rng);
        assert!(next.iter().flatten().all(|g| (0.0..=1.0).contains(g)));
    }
}
