"""Tables of docs/replication.md's investigation for every champion of a store: the spread of
its fitness over fresh evaluations, and what one mutation away from it earns.
    python experiments/diagnose.py data/replication/champions [--children 200] [--probability 0.05]
    python experiments/diagnose.py data/replication/champions --sound-loop 3
    python experiments/diagnose.py runs/lights-inside-fs-speaker --scan-bests 20
    python experiments/diagnose.py runs/handover-half-kept-partner-voice-fs-speaker-16 --scan-bests 25 --since 3000 --scan-seed 1 --runs 5
    python experiments/diagnose.py data/replication/champions --categorisation
    python experiments/diagnose.py data/replication/early-sc-half-kept-partner-voice-fs-speaker-16/champions --calls --runs 5
    python experiments/diagnose.py data/replication/early-sc-half-kept-partner-voice-fs-speaker-16/champions-reevaluated --with-mc-of data/replication/early-sc-half-kept-partner-voice-fs-speaker-16/champions 5
    python experiments/diagnose.py runs/oracle-paper --mirror
    python experiments/diagnose.py runs/oracle-paper --sc-weights
    python experiments/diagnose.py runs/oracle-phase2 --door-work
    python experiments/diagnose.py runs/oracle-phase2 --two-way-search 150   (needs pycma: pip install cma)
    python experiments/diagnose.py runs/lights-inside-incremental --with-oracle 999 1500 2000 --runs 0 1
    python experiments/diagnose.py data/replication/lights-inside-sc-unbroken/champions --with-oracle best
    python experiments/diagnose.py runs/handover-phase2-fs-speaker-16 --with-oracle 999 2999 4799 --oracle oracle_phase2
    python experiments/diagnose.py runs/lights-inside-handover --own-voice-mc 1700 --runs 0 1
    python experiments/diagnose.py runs/lights-inside-handover --mc-reach 1700 --runs 0 1
    python experiments/diagnose.py runs/lights-inside-handover --mc-features 1700 --runs 0 1
    python experiments/diagnose.py data/replication/sc-trial-end/champions --zone-overlap
    python experiments/diagnose.py runs/lights-inside-te-earned --crash-sites --runs 6
    python experiments/diagnose.py data/replication/lights-inside-te-earned/champions --post-under door.friction=0.5 --runs 6
    python experiments/diagnose.py runs/lights-inside-te-earned --continue-from 3393 --more 600 --set door.friction=0.5 --runs 6
    python experiments/diagnose.py runs/lights-inside-te-earned --continue-from 3393 --clones --more 500 --runs 6
    python experiments/diagnose.py runs/lights-inside-fs-speaker --continue-from 4800 --more 1200 --runs 4
    python experiments/diagnose.py data/replication/lights-inside-fs-speaker-16-fresh/champions --starts
    python experiments/diagnose.py data/replication/lights-inside-fs-speaker-16-partner-voice/champions --sound-categorisation
"""

import argparse
import time

import numpy as np

import acoustic_duet as ad
from acoustic_duet.analysis import select_genotype
from acoustic_duet.diagnosis import fitness_spread, mutant_neighbourhood

parser = argparse.ArgumentParser()
parser.add_argument("store")
parser.add_argument("--children", type=int, default=200)
parser.add_argument("--probability", type=float, default=0.05)
parser.add_argument("--sound-loop", type=int, metavar="RUN",
                    help="Instead: what sound does for RUN's champion in phase 1, with and without it.")
parser.add_argument("--categorisation", action="store_true",
                    help="Instead: how much the sound heard and Sc tell of the rotation, with and without hearing.")
parser.add_argument("--mirror", action="store_true",
                    help="Instead: each champion and its mirror image, with Sc as configured and clamped to 0 and 1.")
parser.add_argument("--sc-weights", action="store_true",
                    help="Instead: the best each champion does in each rotation over a grid of its two Sc weights.")
parser.add_argument("--door-work", action="store_true",
                    help="Instead: per rotation, how far each champion opens the door when it fails, and from what lever.")
parser.add_argument("--two-way-search", type=int, metavar="ITERATIONS",
                    help="Instead: CMA-ES from each champion's MM aimed at its weaker rotation, ITERATIONS iterations.")
parser.add_argument("--sc-timing", action="store_true",
                    help="Instead: when each champion's Sc is right, in windows around the phase switch.")
parser.add_argument("--with-oracle", nargs="+", metavar="GENERATION",
                    help="Instead: each run's best of these generations (or 'best', its champion), success with its "
                         "own Sc and with the oracle's.")
parser.add_argument("--oracle", choices=["oracle", "oracle_phase2"], default="oracle",
                    help="With --with-oracle: the whole-trial oracle or the phase-2 one.")
parser.add_argument("--own-voice-mc", metavar="GENERATION",
                    help="Instead: each run's best of GENERATION (or 'best') with its own MC and with the hand-built "
                         "MC of diagnosis.OWN_VOICE_MC: success per environment and F under each reading of c_i.")
parser.add_argument("--mc-reach", metavar="GENERATION",
                    help="Instead: each run's best of GENERATION (or 'best') with 1,000 fresh MCs and 1,000 mutants "
                         "of its own: how many succeed in half the trials of one rotation, and of both.")
parser.add_argument("--mc-features", metavar="GENERATION",
                    help="Instead: each run's best of GENERATION (or 'best') with 300 fresh MCs: how many gate the "
                         "speaker by the floor's colour, and how many set Sc by what they hear, in phase 1; as "
                         "evolved and with each --set.")
parser.add_argument("--zone-overlap", action="store_true",
                    help="Instead: per champion, the median length of phase 1 and of the time both robots stand on their zones.")
parser.add_argument("--mean-f", nargs="+", metavar="GENERATION",
                    help="Each run's best of these generations (or 'best'): F over 320 fresh evaluations, "
                         "against the one evaluation that made it the best.")
parser.add_argument("--f-spread", nargs="+", metavar="GENERATION",
                    help="Instead: each run's best of these generations (or 'best'): mean and sd of F over 320 "
                         "fresh evaluations of 8 and of 16 trials, with noise and placement as evolved, each "
                         "removed, and both.")
parser.add_argument("--sound-categorisation", action="store_true",
                    help="Instead: per champion, Sc correct in phase 2 per environment as evolved and deafened (24 x 10), "
                         "and whether the sound sets a categorisation right in all four.")
parser.add_argument("--calls", action="store_true",
                    help="Instead: per champion, environment and the floor colour a robot found, how often its speaker is on "
                         "while it stands on its zone, how much of phase 1 it hears its partner, its Sc at the phase switch, "
                         "and in how many trials that Sc is never wrong in phase 2 (24 orders x 2 traced sequences).")
parser.add_argument("--with-mc-of", nargs=2, metavar=("STORE", "RUN"),
                    help="Instead: each champion with its MC's genes replaced by those of that store's run's champion, "
                         "post-evaluated 24 x 20 beside the champion itself: is a failure MC's alone?")
parser.add_argument("--crash-sites", action="store_true",
                    help="Instead: where each champion's crashed trials end, over 48 traced sequences.")
parser.add_argument("--continue-from", type=int, metavar="GENERATION",
                    help="Instead: each run replayed from its seed to GENERATION (checked against the "
                         "store), then continued --more generations as evolved and with each --set.")
parser.add_argument("--more", type=int, default=600)
parser.add_argument("--reseed", type=int, metavar="SEED",
                    help="With --continue-from: the continuation draws its random numbers from this seed.")
parser.add_argument("--store-to", metavar="DIRECTORY",
                    help="With --continue-from: also store each continuation as a run of a new store, its "
                         "generations from the one continued from on, so that its champion can be shipped, "
                         "verified and replayed.")
parser.add_argument("--clones", action="store_true",
                    help="With --continue-from: start from 80 copies of the run's best of GENERATION instead "
                         "of its replayed population.")
parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="FIELD=VALUE")
parser.add_argument("--only-set", action="store_true",
                    help="With --continue-from: continue under each --set only, not also as evolved.")
parser.add_argument("--save-bests", metavar="NPZ",
                    help="With --continue-from: write every sampled best genotype to NPZ "
                         "(keys '<run>/<setting>/<generation>').")
parser.add_argument("--post-under", nargs="+", metavar="FIELD=VALUE",
                    help="Instead: each champion post-evaluated (24 orders x 10) as evolved and with each "
                         "setting changed.")
parser.add_argument("--scan-bests", type=int, metavar="STEP",
                    help="Post-evaluate the best of every STEP-th generation (24 orders x 1, then the five "
                         "best again x 10): does a run hold a better group than its champion?")
parser.add_argument("--starts", action="store_true",
                    help="Each champion's success after a success and from a placement, and its phase 1 from each.")
parser.add_argument("--post-starts", nargs="+", metavar="GENERATION",
                    help="Success in the post-evaluation (24 x 10) by how a trial starts: first of its sequence, "
                         "after a failure, after a success, for each run's best of GENERATION ('best': its champion).")
parser.add_argument("--arrival", metavar="GENERATION",
                    help="Success of the first trials of a sequence (100 per environment) by how many cycles apart "
                         "the two robots reach the bar, per rotation, for each run's best of GENERATION ('best': its "
                         "champion), as evolved and with all the --set changes.")
parser.add_argument("--classes", type=int, metavar="STEP",
                    help="Class (duet screen's: T two-way, b both rotations, 1 one rotation, . none) of the best of "
                         "every STEP-th generation from STEP on (24 x 2 each), per run, and how many of each.")
parser.add_argument("--until", type=int, default=None, metavar="GENERATION", help="With --classes: the last one.")
parser.add_argument("--since", type=int, default=0, metavar="GENERATION",
                    help="With --scan-bests: scan from this generation on (a group found after a handover).")
parser.add_argument("--scan-seed", type=int, default=5, metavar="SEED",
                    help="With --scan-bests: the post-evaluation's seed (another seed, other 24 x 1 and 24 x 10 samples).")
parser.add_argument("--runs", type=int, nargs="*", help="Only these runs (0-based).")
args = parser.parse_args()


def print_header(*columns: str) -> None:
    """A Markdown table's header row and the separator below it."""
    print("| " + " | ".join(columns) + " |")
    print("|" + "---|" * len(columns))


def percentages(values) -> str:
    """Rates per environment as one table cell, e.g. "100 / 98 / 0 / 0"."""
    return " / ".join(f"{v:.0f}" for v in values)


def generation_bests(which):
    """(run info, generation, genotype) of each run's best of generation ``which``, or with
    'best', of its champion."""
    with ad.RunStore.open(args.store) as store:
        for info in store.runs():
            if not args.runs or info.run in args.runs:
                g, _, _, genes = store.best_genotype(info.run, None if which == "best" else int(which))
                yield info, g, genes


def fresh_fitness(genes, config):
    """F of 320 fresh evaluations: 8 copies in each of 40 generations."""
    return np.concatenate([ad.evaluate(np.repeat(genes[None], 8, 0), config, seed=11, generation=k).fitness
                           for k in range(40)])


def champions():
    """Each run's champion, for runs with at least one stored generation."""
    with ad.RunStore.open(args.store) as store:
        for info in store.runs():
            if info.done and (not args.runs or info.run in args.runs):
                yield info, select_genotype(store, info.run, "best")


if args.scan_bests:
    from acoustic_duet.post import post_evaluate, summarise

    def success(genes, config, repetitions):
        return summarise(post_evaluate(genes, config, seed=args.scan_seed, repetitions=repetitions))["success %"].to_numpy()

    print_header("run", "scanned", "two-way at 24 x 1 (>= 50 % in all four)", "champion: generation, E10 / E01 / E00 / E11 %",
                 "best scanned (by its worst environment, then its mean): generation, F, E10 / E01 / E00 / E11 % (24 x 10)")
    with ad.RunStore.open(args.store) as store:
        infos = [i for i in store.runs() if i.done and (not args.runs or i.run in args.runs)]
        for info in infos:
            champion_generation, _, _, champion_genes = store.best_genotype(info.run)
            scanned = []
            bests = [b for b in store.generation_bests(info.run) if b[0] >= args.since]
            for g, _, f, genes in bests[::args.scan_bests]:
                rates = success(genes, info.config, 1)
                scanned.append(((rates.min(), rates.mean()), g, f, genes))
            two_way = sum(1 for (worst, _), *_ in scanned if worst >= 50)
            top = sorted(scanned, key=lambda t: t[0], reverse=True)[:5]
            again = [(success(genes, info.config, 10), g, f) for _, g, f, genes in top]
            best = max(again, key=lambda t: (t[0].min(), t[0].mean()))
            champ = success(champion_genes, info.config, 10)
            print(f"| {info.run} | {len(scanned)} | {two_way} | {champion_generation}, {percentages(champ)} "
                  f"| {best[1]}, {best[2]:.3f}, {percentages(best[0])} |", flush=True)
    raise SystemExit

if args.sc_weights:
    from acoustic_duet.diagnosis import sc_weight_sweep

    print_header("run", "condition", "champion's best rotation %", "best anticlockwise % on the grid",
                 "best clockwise % on the grid", "best % in both at once")
    for info, champ in champions():
        t = sc_weight_sweep(champ.genotype, champ.run.config)
        a, c = t["anticlockwise success %"], t["clockwise success %"]
        at_champion = t[(t.iloc[:, 0] == champ.genotype[14]) & (t.iloc[:, 1] == champ.genotype[15])].iloc[0]
        print(f"| {info.run} | {info.condition} | {max(at_champion.iloc[2], at_champion.iloc[3]):.0f} | {a.max():.0f} "
              f"| {c.max():.0f} | {np.minimum(a, c).max():.0f} |", flush=True)
    raise SystemExit

if args.door_work:
    from acoustic_duet.diagnosis import door_work

    print_header("run", "condition", "rotation", "success %", "failed trials with the door moved %",
                 "largest opening in failed trials (deg)", "median lever while the door turned (cm)",
                 "driving forwards then %")
    for info, champ in champions():
        for row in door_work(champ.genotype, champ.run.config).itertuples(index=False):
            print(f"| {info.run} | {info.condition} | {row[0]} | {row[2]:.0f} | {row[3]:.0f} | {row[4]:.1f} | {row[5]:.1f} "
                  f"| {row[6]:.0f} |", flush=True)
    raise SystemExit

if args.sc_timing:
    from acoustic_duet.diagnosis import SC_WINDOWS, sc_timing

    print_header("run", "condition", "environment", *(label for label, _, _ in SC_WINDOWS))
    for info, champ in champions():
        for row in sc_timing(champ.genotype, champ.run.config).itertuples(index=False):
            print(f"| {info.run} | {info.condition} | {row[0]} | " + " | ".join(f"{v:.2f}" for v in row[1:]) + " |",
                  flush=True)
    raise SystemExit

if args.with_oracle:
    from acoustic_duet.diagnosis import with_and_without_oracle

    print_header("run", "condition", "generation", "F", "own Sc: E10 / E01 / E00 / E11 %",
                 "own Sc right in phase 2 %", f"{args.oracle}'s Sc: E10 / E01 / E00 / E11 %")
    with ad.RunStore.open(args.store) as store:
        infos = [i for i in store.runs() if not args.runs or i.run in args.runs]
    for info in infos:
        t = with_and_without_oracle(args.store, info.run, [None if g == "best" else int(g) for g in args.with_oracle],
                                    oracle=args.oracle)
        for _, row in t.iterrows():
            own = percentages(row[f"own {e}"] for e in ad.ENVIRONMENTS)
            right = percentages(row[f"own Sc {e}"] for e in ad.ENVIRONMENTS)
            given = percentages(row[f"oracle {e}"] for e in ad.ENVIRONMENTS)
            print(f"| {info.run} | {info.condition} | {row['generation']:.0f} | {row['F']:.3f} | {own} | {right} "
                  f"| {given} |", flush=True)
    raise SystemExit

if args.mean_f:
    print_header("run", "condition", "generation", "stored F", "mean F of 320 evaluations", "sd")
    for which in args.mean_f:
        for info, g, genes in generation_bests(which):
            with ad.RunStore.open(args.store) as store:
                stored = store.best_genotype(info.run, g)[2]
            f = fresh_fitness(genes, info.config)
            print(f"| {info.run} | {info.condition} | {g} | {stored:.3f} | {f.mean():.3f} | {f.std():.3f} |", flush=True)
    raise SystemExit

if args.f_spread:
    fixed_start = {"trial": {"place_x_max": 0.0, "place_y_min": 16.0, "place_y_max": 16.0}}
    sources = {"as evolved": {}, "noise off": {"noise": {"enabled": False}}, "one start point": fixed_start,
               "both": {"noise": {"enabled": False}, **fixed_start}}
    print_header("run", "generation", "setting", "trials", "mean F", "sd")
    for which in args.f_spread:
        for info, g, genes in generation_bests(which):
            for name, updates in sources.items():
                for per_environment in (2, 4):
                    c = info.config.with_updates({**updates, "evaluation": {"trials_per_environment": per_environment}})
                    f = fresh_fitness(genes, c)
                    print(f"| {info.run} | {g} | {name} | {4 * per_environment} | {f.mean():.3f} | {f.std():.3f} |",
                          flush=True)
    raise SystemExit

if args.own_voice_mc:
    from acoustic_duet.diagnosis import MC_GENES, OWN_VOICE_MC, mc_genes, without_oracle_stage
    from acoustic_duet.post import post_evaluate, summarise

    spans = ("to_cycle_900", "to_trial_end", "unbroken")
    print_header("run", "condition", "generation", "MC", "success E10 / E01 / E00 / E11 %", *(f"F, {s}" for s in spans))
    for info, g, genes in generation_bests(args.own_voice_mc):
        config = without_oracle_stage(info.config).with_updates({"controller": {"sc_source": "network"}})
        hand = genes.copy()
        hand[MC_GENES] = mc_genes(*OWN_VOICE_MC, config=config)
        for name, x in (("own", genes), ("hand-built", hand)):
            success = summarise(post_evaluate(x, config, seed=1, repetitions=2))["success %"]
            fs = []
            for span in spans:
                c = config.with_updates({"fitness": {"categorisation_span": span}})
                fs.append(np.mean([ad.evaluate(np.repeat(x[None], 8, 0), c, seed=11, generation=k).fitness
                                   for k in range(12)]))
            print(f"| {info.run} | {info.condition} | {g} | {name} | {' / '.join(f'{v:.0f}' for v in success)} | "
                  + " | ".join(f"{f:.2f}" for f in fs) + " |", flush=True)
    raise SystemExit

if args.mc_reach:
    from acoustic_duet.diagnosis import mc_reach

    print_header("run", "condition", "generation", "MCs", "one rotation >= 50 %", "both >= 50 %", "both >= 25 %",
                 "best of the weaker rotation %")
    for info, g, genes in generation_bests(args.mc_reach):
        for mode in ("random", "mutant"):
            t = mc_reach(genes, info.config, samples=1000, mode=mode)
            weaker = np.minimum(t.anticlockwise, t.clockwise)
            one = ((t.anticlockwise >= 0.5) | (t.clockwise >= 0.5)).sum()
            print(f"| {info.run} | {info.condition} | {g} | {mode} | {one} | {(weaker >= 0.5).sum()} | "
                  f"{(weaker >= 0.25).sum()} | {100 * weaker.max():.0f} |", flush=True)
    raise SystemExit

if args.mc_features:
    from acoustic_duet.diagnosis import mc_features

    print_header("run", "condition", "generation", "setting", "MCs seeing both colours", "speaker on black only",
                 "speaker on grey only", "speaker differs by colour", "speaker always on / off",
                 "MCs hearing and not", "Sc follows the sound", "Sc the opposite", "Sc constant")
    for info, g, genes in generation_bests(args.mc_features):
        for setting in ["as evolved"] + args.overrides:
            config = ad.Config.coerce(info.config).with_overrides([] if setting == "as evolved" else [setting])
            t = mc_features(genes, config)
            b, gr = t["speaker on black"], t["speaker on grey"]
            seen = b.notna() & gr.notna()
            b, gr = b[seen], gr[seen]
            h, s = t["Sc = 1 hearing"], t["Sc = 1 silent"]
            both = h.notna() & s.notna()
            h, s = h[both], s[both]
            print(f"| {info.run} | {info.condition} | {g} | {setting} | {seen.sum()} | {((b > .8) & (gr < .2)).sum()} | "
                  f"{((gr > .8) & (b < .2)).sum()} | {((b - gr).abs() > .5).sum()} | "
                  f"{((b > .9) & (gr > .9)).sum()} / {((b < .1) & (gr < .1)).sum()} | {both.sum()} | "
                  f"{((h > .8) & (s < .2)).sum()} | {((h < .2) & (s > .8)).sum()} | "
                  f"{(((h > .9) & (s > .9)) | ((h < .1) & (s < .1))).sum()} |", flush=True)
    raise SystemExit

if args.zone_overlap:
    from acoustic_duet.diagnosis import zone_overlap

    print_header("run", "condition", "trials", "phase 1, median (s)", "both on their zones, median (s)")
    for info, champ in champions():
        t = zone_overlap(champ.genotype, champ.run.config)
        print(f"| {info.run} | {info.condition} | {len(t)} | {t['phase 1 (s)'].median():.1f} | "
              f"{t['both on zones (s)'].median():.1f} |", flush=True)
    raise SystemExit

if args.two_way_search:
    from acoustic_duet.diagnosis import two_way_search

    print_header("run", "condition", "champion: anticlockwise % / clockwise % (first iteration's best)",
                 "best weaker-rotation success % in any iteration",
                 "last iteration's best: anticlockwise % / clockwise %")
    for info, champ in champions():
        history, _ = two_way_search(champ.genotype, champ.run.config, iterations=args.two_way_search)
        weaker = history[["anticlockwise success %", "clockwise success %"]].min(axis=1)
        first, last = history.iloc[0], history.iloc[-1]
        print(f"| {info.run} | {info.condition} | {first.iloc[2]:.0f} / {first.iloc[3]:.0f} | {weaker.max():.0f} "
              f"| {last.iloc[2]:.0f} / {last.iloc[3]:.0f} |", flush=True)
    raise SystemExit

if args.mirror:
    from acoustic_duet.diagnosis import mirror_test

    for info, champ in champions():
        table = mirror_test(champ.genotype, champ.run.config)
        print(f"run {info.run} ({info.condition}, seed {info.seed}), champion of generation {champ.generation}")
        print(table.round(1).to_string(index=False), flush=True)
    raise SystemExit

if args.categorisation:
    from acoustic_duet.post import Intervention
    from acoustic_duet.protocol import protocol_measures

    print_header("run", "I(rotation; Sc) start of phase 2", "I(rotation; heard) phase 2", "I(rotation; Sc) phase 2",
                 "I(rotation; Sc) phase 2, deafened")
    with ad.RunStore.open(args.store) as store:
        for info in store.runs():
            champ = select_genotype(store, info.run, "best")
            m, deaf = (protocol_measures(champ.genotype, champ.run.config, seed=1, per_order=2, intervention=iv).mean()
                       for iv in (None, Intervention(deafen="both")))
            print(f"| g{info.run + 1} | {m['I(rotation; Sc) start of phase 2']:.2f} | {m['I(rotation; heard) phase 2']:.2f} "
                  f"| {m['I(rotation; Sc) phase 2']:.2f} | {deaf['I(rotation; Sc) phase 2']:.2f} |", flush=True)
    raise SystemExit

if args.sound_categorisation:
    from acoustic_duet.post import Intervention, post_evaluate, summarise

    # right: Sc correct in at least 80 % of phase 2 in every environment; by the sound: deafening
    # both robots costs at least 30 points of it in some environment (a timer would not care)
    print_header("run", "Sc correct E10 / E01 / E00 / E11 %", "deafened", "right in all four", "set by the sound")
    right = by_sound = 0
    for info, champ in champions():
        sc = [summarise(post_evaluate(champ.genotype, info.config, seed=5, repetitions=10, intervention=iv))
              ["Sc correct lower %"].to_numpy() for iv in (None, Intervention(deafen="both"))]
        ok = sc[0].min() >= 80
        sound = ok and (sc[0] - sc[1]).max() >= 30
        right, by_sound = right + ok, by_sound + sound
        print(f"| {info.run} | {percentages(sc[0])} | {percentages(sc[1])} | {'yes' if ok else 'no'} | {'yes' if sound else 'no'} |", flush=True)
    print(f"\nright in all four: {right}; set by the sound: {by_sound}")
    raise SystemExit

if args.with_mc_of:
    from acoustic_duet.diagnosis import MC_GENES
    from acoustic_duet.post import post_evaluate, summarise

    with ad.RunStore.open(args.with_mc_of[0]) as donors:
        donor = select_genotype(donors, int(args.with_mc_of[1]), "best").genotype
    print_header("run", "champion: E10 / E01 / E00 / E11 %", "with the donor's MC: E10 / E01 / E00 / E11 %")
    for info, champ in champions():
        chimera = np.array(champ.genotype, dtype=float)
        chimera[MC_GENES] = donor[MC_GENES]
        rates = [summarise(post_evaluate(g, info.config, seed=0, repetitions=20))["success %"].to_numpy()
                 for g in (champ.genotype, chimera)]
        print(f"| {info.run} | {percentages(rates[0])} | {percentages(rates[1])} |", flush=True)
    raise SystemExit

if args.calls:
    import itertools

    import pandas as pd

    from acoustic_duet.post import trace_sequence

    orders = list(itertools.permutations(ad.ENVIRONMENTS))
    for info, champ in champions():
        rows = []
        for k in range(48):
            frame, _, _ = trace_sequence(champ.genotype, champ.run.config, seed=0, order=orders[k % 24], index=k)
            for _, trial in frame.groupby("trial"):
                env = trial.environment.iloc[0]
                right = env in ("E10", "E01")
                one, two = trial[trial.phase == 1], trial[trial.phase == 2]
                for r in (0, 1):
                    zone = one[one[f"r{r}_FS"] > 0]
                    if zone.empty or two.empty:
                        continue
                    sc = two[f"r{r}_sc"].to_numpy().astype(bool)
                    rows.append({"environment": env, "colour": "black" if zone[f"r{r}_FS"].iloc[-1] > 0.75 else "grey",
                                 "speaker on the zone %": 100 * zone[f"r{r}_speaker"].mean(),
                                 "hears in phase 1 %": 100 * one[f"r{r}_SI"].mean(),
                                 "Sc = 1 at the switch %": 100 * sc[0], "Sc never wrong %": 100 * (sc == right).all(),
                                 "robot-trials": 1})
        table = pd.DataFrame(rows).groupby(["environment", "colour"]).agg(
            {**{c: "mean" for c in rows[0] if c not in ("environment", "colour", "robot-trials")}, "robot-trials": "sum"})
        print(f"\nrun {info.run} (seed {info.seed}), generation {champ.generation}:")
        print_header("environment", "colour", *table.columns)
        for (env, colour), row in table.iterrows():
            print(f"| {env} | {colour} | " + " | ".join(f"{v:.0f}" for v in row) + " |")
    raise SystemExit

if args.crash_sites:
    import itertools

    from acoustic_duet.post import trace_sequence

    print_header("run", "condition", "crashed trials of 192", "in phase 2", "a robot at a side wall",
                 "a robot at an end wall", "the crashing robot reversing", "the door turned", "E10 / E01 / E00 / E11")
    orders = list(itertools.permutations(ad.ENVIRONMENTS))
    for info, champ in champions():
        config = ad.Config.coerce(champ.run.config)
        side = config["arena.width"] / 2 - config["robot.radius"] - 0.1
        end = config["arena.length"] / 2 - config["robot.radius"] - 0.1
        crashes = []
        for k in range(48):
            frame, trials, _ = trace_sequence(champ.genotype, config, seed=1000 + k, order=orders[k % 24], index=k)
            for t, trial in trials.iterrows():
                if trial.outcome == "crash":
                    rows = frame[frame.trial == t]
                    last = rows.iloc[-1]
                    at_wall = [max(abs(last[f"r{r}_x"]) - side, abs(last[f"r{r}_y"]) - end) for r in (0, 1)]
                    crasher = int(at_wall[1] > at_wall[0])
                    # mean wheel speed over the last second: negative when it backs into the wall
                    wheels = rows[[f"r{crasher}_left", f"r{crasher}_right"]].iloc[-10:].to_numpy().mean()
                    crashes.append((trial.environment, last.phase == 2,
                                    max(abs(last.r0_x), abs(last.r1_x)) >= side,
                                    max(abs(last.r0_y), abs(last.r1_y)) >= end,
                                    wheels < 0, abs(last.door_angle) > 0.05))
        n = len(crashes)
        by_env = " / ".join(str(sum(c[0] == e for c in crashes)) for e in ad.ENVIRONMENTS)
        counts = " | ".join(str(sum(c[i] for c in crashes)) for i in range(1, 6))
        print(f"| {info.run} | {info.condition} | {n} | {counts} | {by_env} |", flush=True)
    raise SystemExit

if args.post_under:
    from acoustic_duet.post import post_evaluate, summarise

    print_header("run", "condition", "setting", "E10 / E01 / E00 / E11 success %", "crash %",
                 "trial-and-error %", "timeout %")
    for info, champ in champions():
        for setting in ["as evolved"] + args.post_under:
            config = ad.Config.coerce(champ.run.config).with_overrides([] if setting == "as evolved" else [setting])
            t = summarise(post_evaluate(champ.genotype, config, repetitions=10))
            success = " / ".join(f"{t.loc[e, 'success %']:.1f}" for e in ad.ENVIRONMENTS)
            print(f"| {info.run} | {info.condition} | {setting} | {success} | {t['crash %'].mean():.1f} "
                  f"| {t['trial_and_error %'].mean():.1f} | {t['timeout %'].mean():.1f} |", flush=True)
    raise SystemExit

if args.starts:
    from acoustic_duet.diagnosis import success_by_start

    print_header("run", "champion F", "trials after a success", "success after a success (anticlockwise / clockwise)",
                 "success from a placement (anticlockwise / clockwise)", "phase 1 after a success / placed (cycles)")
    for info, champ in champions():
        t = success_by_start(champ.genotype, champ.run.config)
        cell = lambda start: (f"{t.loc[start, 'anticlockwise success']:.0%} / {t.loc[start, 'clockwise success']:.0%}"
                              if start in t.index else "-")
        median = lambda start: f"{t.loc[start, 'phase 1 median (cycles)']:.0f}" if start in t.index else "-"
        share = t.loc["after a success", "share of trials"] if "after a success" in t.index else 0.0
        print(f"| g{info.run + 1} | {champ.fitness:.3f} | {share:.0%} | {cell('after a success')} | {cell('placed')} "
              f"| {median('after a success')} / {median('placed')} |", flush=True)
    raise SystemExit

if args.classes:
    from acoustic_duet.screen import CLASSES, classify, success_per_environment

    letters = dict(zip(CLASSES, "Tb1."))
    totals = dict.fromkeys(CLASSES, 0)
    print_header("run", f"class of every {args.classes}th generation's best", *CLASSES)
    with ad.RunStore.open(args.store) as store:
        for info in store.runs():
            if args.runs and info.run not in args.runs:
                continue
            picked = [b for b in store.generation_bests(info.run)
                      if b[0] % args.classes == 0 and 0 < b[0] <= (args.until or b[0])]
            classes = [classify(success_per_environment(genes, info.config, 2)) for _, _, _, genes in picked]
            for c in classes:
                totals[c] += 1
            print(f"| {info.run} | `{''.join(letters[c] for c in classes)}` | "
                  + " | ".join(str(classes.count(c)) for c in CLASSES) + " |", flush=True)
    print(f"| all | | " + " | ".join(str(totals[c]) for c in CLASSES) + " |")
    raise SystemExit

if args.post_starts:
    from acoustic_duet.diagnosis import POST_STARTS, post_evaluation_by_start

    print_header("run", "generation", "E10 / E01 / E00 / E11 %", *(f"{start}: success % (trials)" for start in POST_STARTS))
    for which in args.post_starts:
        for info, g, genes in generation_bests(which):
            t = post_evaluation_by_start(genes, info.config)
            cells = [f"{t.loc[s, 'success %']:.1f} ({t.loc[s, 'trials']})" if s in t.index else "-" for s in POST_STARTS]
            everywhere = " / ".join(f"{t.loc['all', f'{e} %']:.1f}" for e in ad.ENVIRONMENTS)
            print(f"| {info.run} | {g} | {everywhere} | {' | '.join(cells)} |", flush=True)
    raise SystemExit

if args.arrival:
    from acoustic_duet.diagnosis import first_trials_by_arrival, success_by_arrival_lag

    print_header("run", "generation", "setting", "rotation", "arrival lag (cycles)", "trials", "success %")
    for info, g, genes in generation_bests(args.arrival):
        config = ad.Config.coerce(info.config)
        settings = [("as evolved", config)]
        if args.overrides:
            settings.append((" ".join(args.overrides), config.with_overrides(args.overrides)))
        for setting, changed in settings:
            trials = first_trials_by_arrival(genes, changed)
            for (rotation, lag), row in success_by_arrival_lag(trials).iterrows():
                print(f"| {info.run} | {g} | {setting} | {rotation} | {lag} | {row.trials:.0f} | {100 * row.success:.1f} |")
            late = trials.early_sc_wrong > 0.05
            for (environment, is_late), group in trials.groupby([trials.environment, late]):
                print(f"| {info.run} | {g} | {setting} | {environment}, Sc wrong in > 5 % of phase 2's first 50 "
                      f"cycles: {'yes' if is_late else 'no'} | | {len(group)} | "
                      f"{100 * (group.outcome == 'success').mean():.1f} |")
    raise SystemExit

if args.continue_from is not None:
    from acoustic_duet import _core
    from acoustic_duet.post import post_evaluate, summarise
    from acoustic_duet.runs import code_version

    print_header("run", "condition", "continued", "generation", "best F", "E10 / E01 / E00 / E11 %", "crash %")
    with ad.RunStore.open(args.store) as store:
        infos = [i for i in store.runs() if not args.runs or i.run in args.runs]
        stored = {i.run: store.history(i.run).set_index("generation")["best"] for i in infos}
        checkpoints = {i.run: store.checkpoint(i.run) for i in infos}
    sampled = {}
    for info in infos:
        config = ad.Config.coerce(info.config)
        if args.clones:
            with ad.RunStore.open(args.store) as store:
                best = store.best_genotype(info.run, args.continue_from)[3]
            population = np.repeat(best[None], config["ga.population"], 0)
        elif checkpoints[info.run] and checkpoints[info.run][0] == args.continue_from:
            population = checkpoints[info.run][1]  # a run continued past its last generation
        else:
            evo = _core.Evolution(config.to_json(), info.seed, 1)
            while evo.generation < args.continue_from:
                s = evo.step()
                assert s["best"] == stored[info.run][s["generation"]], f"replay differs at {s['generation']}"
            population = evo.population()
        settings = [] if args.only_set else [("as evolved", [])]
        for label, overrides in settings + [(o, [o]) for o in args.overrides]:
            cfg = config.with_overrides(overrides)
            seed = info.seed if args.reseed is None else args.reseed
            evo = _core.Evolution(cfg.to_json(), seed, 1, args.continue_from, population)
            target = None
            if args.store_to:
                target = ad.RunStore.open(args.store_to, write=True, create=True)
                stored_run = target.add_run(seed, cfg, args.continue_from + args.more, code_version(),
                                            f"{info.condition} (seed {info.seed}) from generation {args.continue_from}: {label}")
            for k in range(args.more):
                started = time.perf_counter()
                s = evo.step()
                if target:
                    target.commit_generation(stored_run, s, evo.population(), evo.generation, seed,
                                             time.perf_counter() - started)
                if k % 50 == 0 or k == args.more - 1:
                    sampled[f"{info.run}/{label}/{s['generation']}"] = np.asarray(s["best_genotype"])
                    if args.save_bests:
                        np.savez(args.save_bests, **sampled)
                    summary = summarise(post_evaluate(np.asarray(s["best_genotype"]), cfg, repetitions=2))
                    success = percentages(summary.loc[e, "success %"] for e in ad.ENVIRONMENTS)
                    print(f"| {info.run} | {info.condition} | {label} | {s['generation']} | {s['best']:.3f} | {success} "
                          f"| {summary['crash %'].mean():.0f} |", flush=True)
            if target:
                target.set_status(stored_run, "finished")
                target.close()
    raise SystemExit

if args.sound_loop is not None:
    from acoustic_duet.diagnosis import phase_one_sound
    from acoustic_duet.post import Intervention

    print_header("intervention", "Sc = 1 in phase 1 (trials 2-4)", "speaker on", "crashes (trials 2-4)", "success")
    for iv in (None, Intervention(deafen="both"), Intervention(mute="both")):
        r = phase_one_sound(args.store, args.sound_loop, intervention=iv)
        print(f"| {iv.label if iv else 'none'} | {r['sc_1']:.0%} | {r['speaker_on']:.0%} | {r['crash_after_first']:.0%} | {r['success']:.0%} |")
    raise SystemExit

store = ad.RunStore.open(args.store)
print_header("run", "stored best F", "at generation", "re-evaluated mean F", "sd", "pushes",
             "children better by > 0.1", "within 0.1", "worse by > 0.1", "children > 10% in the other rotation",
             "best child there")
for info in store.runs():
    champ = select_genotype(store, info.run, "best")
    f = fitness_spread(champ.genotype, champ.run.config)
    parent, kids = mutant_neighbourhood(champ.genotype, champ.run.config, args.children, args.probability)
    own = "anticlockwise" if parent["anticlockwise"] >= parent["clockwise"] else "clockwise"
    other = "clockwise" if own == "anticlockwise" else "anticlockwise"
    reach = kids[other]
    if max(parent["anticlockwise"], parent["clockwise"]) < 0.05:
        own, reach = "neither", kids[["anticlockwise", "clockwise"]].max(axis=1)
    d = kids.delta_F
    print(f"| g{info.run + 1} | {champ.fitness:.3f} | {champ.generation} | {f.mean():.3f} | {f.std():.3f} | {own} "
          f"| {np.mean(d > 0.1):.1%} | {np.mean(abs(d) <= 0.1):.1%} | {np.mean(d < -0.1):.1%} "
          f"| {np.mean(reach > 0.1):.1%} | {reach.max():.1%} |", flush=True)
