//! The model's named variants: oracle Sc (MODEL 4.6) and the door's hinge threshold and contact
//! friction (MODEL 2.9), seen through whole evaluations.

use duet_core::controller::{genotypes_from_le_bytes, Genotype};
use duet_core::engine::post_evaluate;
use duet_core::sim::Rotation;
use duet_core::task::Intervention;
use duet_core::Config;

/// Genotype `n` of the evolved population `duet bench` uses: its groups reach phase 2 and
/// push the door.
fn genotype(n: u64) -> Genotype {
    let raw = include_bytes!("../../../python/acoustic_duet/data/bench_population.f64");
    genotypes_from_le_bytes(raw)[n as usize]
}

fn oracle() -> Config {
    let mut c = Config::default();
    c.controller.sc_source = "oracle".into();
    c
}

#[test]
fn under_the_oracle_every_phase_two_cycle_has_the_right_sc() {
    let mut phase_two = 0;
    for seed in 1..6 {
        for e in post_evaluate(&oracle(), &genotype(seed), 3, 2, &Intervention::NONE) {
            for t in &e.trials {
                assert_eq!(t.sc_correct, [t.phase_two_cycles; 2], "{t:?}");
                phase_two += t.phase_two_cycles;
            }
        }
    }
    assert!(phase_two > 1000, "phase 2 was reached: {phase_two} cycles");
}

#[test]
fn the_network_sc_is_not_always_right_and_a_clamp_overrides_the_oracle() {
    let wrong = |config: &Config, intervention: &Intervention| -> u32 {
        (1..6)
            .flat_map(|seed| post_evaluate(config, &genotype(seed), 3, 2, intervention))
            .flat_map(|e| e.trials)
            .map(|t| 2 * t.phase_two_cycles - t.sc_correct[0] - t.sc_correct[1])
            .sum()
    };
    assert!(wrong(&Config::default(), &Intervention::NONE) > 0);
    let clamp = Intervention {
        clamp_sc: Some(true),
        ..Intervention::NONE
    };
    // clamped to 1, Sc is wrong in every clockwise phase-2 cycle
    let evals: Vec<_> = (1..6)
        .flat_map(|seed| post_evaluate(&oracle(), &genotype(seed), 3, 2, &clamp))
        .flat_map(|e| e.trials)
        .collect();
    for t in &evals {
        let right = match t.environment.rotation() {
            Rotation::Anticlockwise => t.phase_two_cycles,
            Rotation::Clockwise => 0,
        };
        assert_eq!(t.sc_correct, [right; 2]);
    }
}

#[test]
fn door_variants_at_zero_are_the_paper_rule_to_the_bit() {
    let mut zero = Config::default();
    zero.door.min_lever_sum = 0.0;
    zero.door.friction = 0.0;
    for seed in 1..4 {
        let a = post_evaluate(
            &Config::default(),
            &genotype(seed),
            7,
            2,
            &Intervention::NONE,
        );
        let b = post_evaluate(&zero, &genotype(seed), 7, 2, &Intervention::NONE);
        assert_eq!(a, b);
    }
}

#[test]
fn door_variants_change_what_happens() {
    let mut gripped = Config::default();
    gripped.door.friction = 1.0;
    gripped.door.min_lever_sum = 20.0;
    let mut differ = false;
    for seed in 1..6 {
        let a = post_evaluate(
            &Config::default(),
            &genotype(seed),
            7,
            1,
            &Intervention::NONE,
        );
        let b = post_evaluate(&gripped, &genotype(seed), 7, 1, &Intervention::NONE);
        differ |= a != b;
    }
    assert!(differ, "friction and a hinge threshold change some trial");
}

#[test]
fn unknown_variant_names_are_refused_by_field() {
    for (json, field) in [
        (
            r#"{"controller": {"sc_source": "god"}}"#,
            "controller.sc_source",
        ),
        (
            r#"{"trial": {"trial_and_error": "lean"}}"#,
            "trial.trial_and_error",
        ),
        (r#"{"door": {"friction": -1}}"#, "door.friction"),
        (r#"{"door": {"min_lever_sum": -2}}"#, "door.min_lever_sum"),
    ] {
        let err = Config::from_json(json).unwrap_err().to_string();
        assert!(err.contains(field), "{err}");
    }
}

#[test]
fn the_phase_two_oracle_holds_sc_at_zero_until_phase_two() {
    use duet_core::engine::trace_sequence;
    use duet_core::sim::Environment;

    let mut config = Config::default();
    config.controller.sc_source = "oracle_phase2".into();
    let order = [
        Environment::E10,
        Environment::E00,
        Environment::E01,
        Environment::E11,
    ];
    let (mut phase_one, mut phase_two) = (0, 0);
    for n in 0..4 {
        let (e, trace) = trace_sequence(&config, &genotype(n), 5, n, &order, &Intervention::NONE);
        for t in &e.trials {
            assert_eq!(t.sc_correct, [t.phase_two_cycles; 2]);
        }
        for row in &trace.rows {
            let category = row.environment.rotation() == Rotation::Anticlockwise;
            let expected = row.phase == 2 && category;
            assert!(row.brains.iter().all(|b| b.sc == expected), "{row:?}");
            if row.phase == 1 {
                phase_one += 1;
            } else {
                phase_two += 1;
            }
        }
    }
    assert!(
        phase_one > 500 && phase_two > 500,
        "{phase_one} {phase_two}"
    );
}
