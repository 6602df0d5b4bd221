//! Post-evaluation and interventions (MODEL 5.7).

use duet_core::controller::{Genotype, GENOTYPE_LENGTH};
use duet_core::engine::{post_evaluate, trace_sequence};
use duet_core::rng::{Stream, StreamKey};
use duet_core::sim::sensors::SI;
use duet_core::sim::{Environment, Side};
use duet_core::task::{all_orders, Intervention};
use duet_core::Config;

fn genotype(seed: u64) -> Genotype {
    let mut rng = Stream::new(StreamKey::new(seed, 0, 0, 0));
    let mut g = [0.0; GENOTYPE_LENGTH];
    g.iter_mut().for_each(|x| *x = rng.uniform());
    g
}

#[test]
fn there_are_twenty_four_distinct_orders() {
    let orders = all_orders();
    assert_eq!(orders.len(), 24);
    for (i, a) in orders.iter().enumerate() {
        for e in Environment::ALL {
            assert_eq!(a.iter().filter(|&&x| x == e).count(), 1);
        }
        assert!(orders[i + 1..].iter().all(|b| b != a));
    }
}

#[test]
fn post_evaluation_runs_24_orders_times_repetitions_of_four_trials() {
    let evals = post_evaluate(&Config::default(), &genotype(1), 5, 3, &Intervention::NONE);
    assert_eq!(evals.len(), 72);
    assert!(evals.iter().all(|e| e.trials.len() == 4));
    let orders = all_orders();
    for (n, e) in evals.iter().enumerate() {
        let envs: Vec<_> = e.trials.iter().map(|t| t.environment).collect();
        assert_eq!(envs, orders[n / 3].to_vec());
    }
    let again = post_evaluate(&Config::default(), &genotype(1), 5, 3, &Intervention::NONE);
    assert_eq!(evals, again);
}

fn side_index(s: Side) -> usize {
    if s == Side::Lower {
        0
    } else {
        1
    }
}

#[test]
fn a_deafened_robot_hears_nothing_and_a_muted_one_never_sounds() {
    let config = Config::default();
    // a genotype whose speaker is on from the start: neuron 5 biased high
    let mut g = genotype(2);
    g[19 + 8 * 4 + 7] = 1.0;
    let order = [
        Environment::E10,
        Environment::E01,
        Environment::E00,
        Environment::E11,
    ];
    let (_, free) = trace_sequence(&config, &g, 3, 0, &order, &Intervention::NONE);
    assert!(free
        .rows
        .iter()
        .any(|r| r.readings[0][SI] == 1.0 && r.readings[1][SI] == 1.0));
    let deaf_lower = Intervention {
        deaf: [true, false],
        ..Intervention::NONE
    };
    let (_, t) = trace_sequence(&config, &g, 3, 0, &order, &deaf_lower);
    let mut lower_rows = 0;
    for row in &t.rows {
        let start = &t
            .start_poses
            .iter()
            .rev()
            .find(|(k, _)| *k == row.trial)
            .unwrap()
            .1;
        for i in 0..2 {
            let side = side_index(Side::of(start[i].position));
            if side == 0 {
                assert_eq!(row.readings[i][SI], 0.0);
                lower_rows += 1;
            }
        }
    }
    assert!(lower_rows > 0);
    let mute_both = Intervention {
        mute: [true, true],
        ..Intervention::NONE
    };
    let (_, t) = trace_sequence(&config, &g, 3, 0, &order, &mute_both);
    assert!(t
        .rows
        .iter()
        .all(|r| r.speakers == [false, false] && r.readings[0][SI] == 0.0));
}

#[test]
fn clamping_sc_fixes_it_everywhere() {
    let config = Config::default();
    for value in [false, true] {
        let clamp = Intervention {
            clamp_sc: Some(value),
            ..Intervention::NONE
        };
        let (e, t) = trace_sequence(
            &config,
            &genotype(4),
            1,
            0,
            &[Environment::E10, Environment::E00],
            &clamp,
        );
        assert!(t
            .rows
            .iter()
            .all(|r| r.brains[0].sc == value && r.brains[1].sc == value));
        for trial in &e.trials {
            let right = (trial.environment == Environment::E10) == value;
            let expected = if right { trial.phase_two_cycles } else { 0 };
            assert_eq!(trial.sc_correct, [expected; 2]);
        }
    }
}

#[test]
fn traces_record_the_networks_neurons() {
    let (_, t) = trace_sequence(
        &Config::default(),
        &genotype(6),
        1,
        0,
        &[Environment::E11],
        &Intervention::NONE,
    );
    assert!(t
        .rows
        .iter()
        .any(|r| r.brains[0].neurons.iter().any(|&y| y != 0.0)));
}
