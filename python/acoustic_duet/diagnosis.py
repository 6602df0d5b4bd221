"""Why a run stops where it does: how noisy a genotype's fitness is, and what lies one mutation
away from it. Both re-evaluate genotypes exactly as evolution does (``evaluate``), with keys
of their own that evolution never used.
"""

from __future__ import annotations

from itertools import permutations
from typing import Any

import numpy as np

from .config import Config
from .evaluation import as_genotypes, evaluate
from .simulation import ANTICLOCKWISE, ENVIRONMENTS

#: Copies of a genotype evaluated per generation key: each copy is its own genotype index.
_COPIES = 8


def _evaluations(genotype: np.ndarray, config: Config, seed: int, generations) -> tuple[np.ndarray, Any]:
    import pandas as pd

    population = np.repeat(genotype[None, :], _COPIES, 0)
    results = [evaluate(population, config, seed=seed, generation=g, threads=1) for g in generations]
    return np.concatenate([r.fitness for r in results]), pd.concat([r.trials for r in results])


def _success_by_rotation(trials) -> tuple[float, float]:
    anticlockwise = trials.environment.isin(ANTICLOCKWISE)
    success = trials.outcome == "success"
    return float(success[anticlockwise].mean()), float(success[~anticlockwise].mean())


def fitness_spread(genotype: Any, config: Any = None, evaluations: int = 200, seed: int = 999) -> np.ndarray:
    """F of ``evaluations`` fresh evaluations of one genotype (each generation key gives its own
    trial order)."""
    g = as_genotypes(genotype, "genotype")[0]
    if isinstance(evaluations, bool) or not isinstance(evaluations, int) or evaluations < 1:
        raise ValueError(f"evaluations = {evaluations!r}: expected an integer >= 1")
    generations = range(-(-evaluations // _COPIES))
    return _evaluations(g, Config.coerce(config), seed, generations)[0][:evaluations]


def mutant_neighbourhood(genotype: Any, config: Any = None, children: int = 200, probability: float = 0.05,
                         sd: float = 0.1, evaluations: int = 16, seed: int = 7):
    """The genotype's children by mutation alone (each gene, with ``probability``, gets a
    Gaussian offset of ``sd`` and is clipped to [0, 1], as in MODEL 7.4), each evaluated
    ``evaluations`` times. Returns (parent, children): the parent's mean F and success in the
    anticlockwise and clockwise environments over 200 evaluations, and a DataFrame with one row
    per child: its mean F, the change from the parent, and its success in each rotation."""
    import pandas as pd

    g = as_genotypes(genotype, "genotype")[0]
    config = Config.coerce(config)
    for name, value, low, high in (("probability", probability, 0, 1), ("sd", sd, 0, np.inf)):
        if not (isinstance(value, (int, float)) and low <= value <= high):
            raise ValueError(f"{name} = {value!r}: expected a number in [{low}, {high}]")
    if isinstance(children, bool) or not isinstance(children, int) or children < 1:
        raise ValueError(f"children = {children!r}: expected an integer >= 1")
    per_child = -(-evaluations // _COPIES)
    f, trials = _evaluations(g, config, seed, range(200 // _COPIES))
    parent = {"F": float(f.mean()), **dict(zip(("anticlockwise", "clockwise"), _success_by_rotation(trials)))}
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(children):
        child = g.copy()
        hit = rng.random(g.size) < probability
        child[hit] = np.clip(child[hit] + rng.normal(0.0, sd, hit.sum()), 0.0, 1.0)
        f, trials = _evaluations(child, config, seed, range(1000 + k * per_child, 1000 + (k + 1) * per_child))
        acw, cw = _success_by_rotation(trials)
        rows.append({"child": k, "genes_mutated": int(hit.sum()), "F": float(f.mean()), "delta_F": float(f.mean()) - parent["F"],
                     "anticlockwise": acw, "clockwise": cw})
    return parent, pd.DataFrame(rows)


def phase_one_sound(directory: Any, run: int, sequences: int = 20, intervention: Any = None) -> dict[str, float]:
    """What a champion does in phase 1 of the trials after the first of a sequence (E10, E01,
    E00, E11; trace keys 0..sequences-1): the share of cycles with Sc = 1 and with its speaker
    on, the share of those trials ending in a crash, and the success of all trials."""
    from .analysis import trace_champion

    sc, speaker, crashes, successes = [], [], [], []
    for index in range(sequences):
        _, frame, trials, _ = trace_champion(directory, run=run, index=index, intervention=intervention)
        later = frame[(frame.phase == 1) & (frame.trial > 0)]
        sc.append(np.concatenate([later.r0_sc, later.r1_sc]))
        speaker.append(np.concatenate([later.r0_speaker, later.r1_speaker]))
        crashes.extend(trials.outcome[1:] == "crash")
        successes.extend(trials.outcome == "success")
    return {"sc_1": float(np.concatenate(sc).mean()), "speaker_on": float(np.concatenate(speaker).mean()),
            "crash_after_first": float(np.mean(crashes)), "success": float(np.mean(successes))}


#: MM's inputs in gene order (IR1..IR5, AL1, AL2, Sc) and the input each is mirrored onto.
_MIRRORED_INPUT = (4, 3, 2, 1, 0, 6, 5, 7)


def mirror_mm(genotype: Any) -> np.ndarray:
    """The genotype with MM mirrored left for right: each input's weights are those of its
    mirror input (IR1 for IR5, IR2 for IR4, AL1 for AL2) with the two wheels swapped. In the
    arena, which is symmetric about x = 0, the mirrored MM does what the original does, seen in
    a mirror: it pushes the other rotation, as long as it receives the same Sc."""
    g = as_genotypes(genotype, "genotype")[0].copy()
    original = g.copy()
    for j, m in enumerate(_MIRRORED_INPUT):
        g[2 * j], g[2 * j + 1] = original[2 * m + 1], original[2 * m]
    return g


def mirror_test(genotype: Any, config: Any = None, repetitions: int = 3, seed: int = 0):
    """Success in each rotation of the genotype and of its mirror image (:func:`mirror_mm`),
    each with Sc as the config gives it and clamped to 0 and to 1: whether a behaviour that
    pushes one way survives the other value of Sc, and whether its mirror pushes the other way.
    One row per (genotype, Sc)."""
    import pandas as pd

    from .post import Intervention, post_evaluate

    config = Config.coerce(config)
    rows = []
    for label, g in (("as evolved", as_genotypes(genotype, "genotype")[0]), ("mirrored", mirror_mm(genotype))):
        for clamp in (None, 0, 1):
            trials = post_evaluate(g, config, seed=seed, repetitions=repetitions,
                                   intervention=Intervention(clamp_sc=clamp))
            anticlockwise, clockwise = _success_by_rotation(trials)
            rows.append({"MM": label, "Sc": "as configured" if clamp is None else f"clamped to {clamp}",
                         "anticlockwise success %": 100 * anticlockwise, "clockwise success %": 100 * clockwise})
    return pd.DataFrame(rows)


def sc_weight_sweep(genotype: Any, config: Any = None, steps: int = 11, evaluations: int = 2, seed: int = 11):
    """The genotype with MM's two Sc weights (genes 14 and 15) set to every pair of values on a
    grid of [0, 1] (``steps`` even values, and the genotype's own), each evaluated
    ``evaluations`` times as evolution does: whether the rotation a champion lacks is one change
    of how Sc drives the wheels away. One row per pair: the two genes and the success in each
    rotation."""
    import pandas as pd

    g = as_genotypes(genotype, "genotype")[0]
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 2:
        raise ValueError(f"steps = {steps!r}: expected an integer >= 2")
    left, right = (np.union1d(np.linspace(0.0, 1.0, steps), [g[k]]) for k in (14, 15))
    population = np.repeat(g[None, :], len(left) * len(right), 0)
    population[:, 14] = np.repeat(left, len(right))
    population[:, 15] = np.tile(right, len(left))
    config = Config.coerce(config)
    trials = pd.concat([evaluate(population, config, seed=seed, generation=k).trials for k in range(evaluations)])
    rows = []
    for i, genes in enumerate(population):
        anticlockwise, clockwise = _success_by_rotation(trials[trials.genotype == i])
        rows.append({"gene 14 (Sc to left wheel)": genes[14], "gene 15 (Sc to right wheel)": genes[15],
                     "anticlockwise success %": 100 * anticlockwise, "clockwise success %": 100 * clockwise})
    return pd.DataFrame(rows)


def door_work(genotype: Any, config: Any = None, sequences: int = 6, seed: int = 0):
    """How a group moves the door in each rotation: over ``sequences`` post-evaluation
    sequences (E10, E01, E00, E11, trace keys 0..sequences-1), per rotation, the success, the
    share of failed trials in which the door opened at all, their mean largest opening, and the
    robots' median lever (distance of the centre from the pivot along the bar) at the cycles the
    door turned, and the share of those robot-cycles in which the robot drove forwards (its two
    wheels' mean speed above 0) rather than reversing. A lever of a few centimetres is the kinematic door's turn by dn / s working the
    door open from next to the pivot (MODEL 2.4), which a hinge with friction would not let move.
    One row per rotation."""
    import pandas as pd

    from .post import trace_sequence

    g = as_genotypes(genotype, "genotype")[0]
    config = Config.coerce(config)
    rows = {"anticlockwise": [], "clockwise": []}
    levers = {"anticlockwise": [], "clockwise": []}
    forwards = {"anticlockwise": [], "clockwise": []}
    for index in range(sequences):
        frame, trials, _ = trace_sequence(g, config, seed=seed, index=index)
        for t, trial in trials.iterrows():
            rotation = "anticlockwise" if trial.environment in ANTICLOCKWISE else "clockwise"
            f = frame[frame.trial == t]
            angle = f.door_angle.to_numpy()
            turned = np.flatnonzero(np.abs(np.diff(angle)) > 1e-9) + 1
            for r in ("r0", "r1"):
                x, y = f[f"{r}_x"].to_numpy()[turned], f[f"{r}_y"].to_numpy()[turned]
                levers[rotation].extend(np.abs(x * np.cos(angle[turned]) + y * np.sin(angle[turned])))
                speed = (f[f"{r}_left"].to_numpy() + f[f"{r}_right"].to_numpy())[turned] / 2
                forwards[rotation].extend(speed > 0)
            rows[rotation].append((trial.outcome == "success", turned.size > 0, np.degrees(np.abs(angle).max())))
    out = []
    for rotation, trial_rows in rows.items():
        success = np.array([r[0] for r in trial_rows])
        failed = [r for r in trial_rows if not r[0]]
        out.append({"rotation": rotation, "trials": len(trial_rows), "success %": 100 * success.mean(),
                    "failed trials with the door moved %": 100 * np.mean([r[1] for r in failed]) if failed else np.nan,
                    "largest opening in failed trials (deg)": np.mean([r[2] for r in failed]) if failed else np.nan,
                    "median lever while turning (cm)": float(np.median(levers[rotation])) if levers[rotation] else np.nan,
                    "forwards while turning %": 100 * float(np.mean(forwards[rotation])) if forwards[rotation] else np.nan})
    return pd.DataFrame(out)


#: The windows of :func:`sc_timing`, in cycles relative to the phase switch t_c.
SC_WINDOWS = (("last 5 s of phase 1", -50, 0), ("first 2 s of phase 2", 0, 20),
              ("2-10 s of phase 2", 20, 100), ("after 10 s of phase 2", 100, None))


def sc_timing(genotype: Any, config: Any = None, per_order: int = 1, seed: int = 0):
    """When Sc is right: over ``per_order`` sequences of each of the 24 orders of the four
    environments (trace keys 0, 1, ... in turn), per environment, the share of robot-cycles with Sc correct in
    each window of :data:`SC_WINDOWS` around the phase switch, over the trials that reached
    phase 2. A categorisation made through the sound is right from the switch on; a timer that
    turns Sc once the door has not opened is right only late. One row per environment (NaN
    where no trial lasted into a window)."""
    import pandas as pd

    from .post import trace_sequence

    g = as_genotypes(genotype, "genotype")[0]
    config = Config.coerce(config)
    hits: dict[tuple[str, str], list[float]] = {}
    orders = [order for order in permutations(ENVIRONMENTS) for _ in range(per_order)]
    for index, order in enumerate(orders):
        frame, _, _ = trace_sequence(g, config, seed=seed, order=order, index=index)
        for (_, env), trial in frame.groupby(["trial", "environment"], sort=False):
            phase_two = np.flatnonzero(trial["phase"].to_numpy() == 2)
            if len(phase_two) == 0:
                continue
            right = float(env in ANTICLOCKWISE)
            correct = ((trial["r0_sc"].to_numpy() == right).astype(float)
                       + (trial["r1_sc"].to_numpy() == right)) / 2
            t_c = phase_two[0]
            for label, lo, hi in SC_WINDOWS:
                part = correct[max(t_c + lo, 0):None if hi is None else t_c + hi]
                if len(part):
                    hits.setdefault((env, label), []).extend(part)
    rows = [{"environment": env, **{label: float(np.mean(hits[(env, label)])) if (env, label) in hits else np.nan
                                    for label, _, _ in SC_WINDOWS}}
            for env in ENVIRONMENTS]
    return pd.DataFrame(rows)


def two_way_search(genotype: Any, config: Any = None, iterations: int = 150, sigma: float = 0.1,
                   population: int = 24, keys: int = 3, seed: int = 1, threads: int = 0):
    """Whether a two-way MM lies near a champion: CMA-ES (pycma) over MM's 18 genes, started
    at the champion's, maximising the weaker rotation (its mean trial score / 3.4 plus half its
    success), each candidate evaluated on ``keys`` generation keys of 8 trials (MC's genes stay
    the champion's). A search aimed straight at the second rotation, with none of the GA's
    handicaps: if it finds nothing within ``sigma`` of the champion, the GA's failure is not
    for want of trying nearby. Returns (history, best genotype): one row per iteration with the
    best candidate's objective and its success in each rotation."""
    import cma
    import pandas as pd

    g = as_genotypes(genotype, "genotype")[0]
    config = Config.coerce(config)
    es = cma.CMAEvolutionStrategy(g[:18].tolist(), sigma, {"popsize": population, "seed": seed,
                                                            "bounds": [0, 1], "verbose": -9})
    rows, best = [], (-np.inf, g)
    for iteration in range(iterations):
        candidates = es.ask()
        genotypes = np.repeat(g[None, :], len(candidates), 0)
        genotypes[:, :18] = np.clip(candidates, 0, 1)
        trials = pd.concat([evaluate(genotypes, config, seed=seed, generation=iteration * keys + k, threads=threads).trials
                            for k in range(keys)])
        anticlockwise = trials.environment.isin(ANTICLOCKWISE)
        success = (trials.outcome == "success").astype(float)
        by = {name: (trials.F[mask].groupby(trials.genotype[mask]).mean().to_numpy(),
                     success[mask].groupby(trials.genotype[mask]).mean().to_numpy())
              for name, mask in (("anticlockwise", anticlockwise), ("clockwise", ~anticlockwise))}
        weaker_f = np.minimum(by["anticlockwise"][0], by["clockwise"][0])
        weaker_success = np.minimum(by["anticlockwise"][1], by["clockwise"][1])
        objective = weaker_f / 3.4 + 0.5 * weaker_success
        es.tell(candidates, (-objective).tolist())
        i = int(np.argmax(objective))
        if objective[i] > best[0]:
            best = (objective[i], genotypes[i])
        rows.append({"iteration": iteration, "objective": objective[i],
                     "anticlockwise success %": 100 * by["anticlockwise"][1][i],
                     "clockwise success %": 100 * by["clockwise"][1][i]})
    return pd.DataFrame(rows), best[1]


def zone_door_twins(config: Any = None) -> float:
    """How different a robot's MM readings (IR1..IR5, AL1, AL2) are at its zone in phase 1 and
    at the door in phase 2, at the same pose relative to the obstacle in front of it: the lower
    robot facing the end wall, and the upper robot facing the door from above, where the first
    scene lies 60 cm down the arena, at surface gaps of 0.05 to 20 cm, offsets of up to 14 cm
    from the middle and headings tilted up to 0.6 rad; noise off. The largest difference in any
    reading over the 210 poses: near 0 means MM cannot tell the two places apart, so that with
    the same Sc a push on the door is also a push into the end wall."""
    from .simulation import Simulation

    config = Config.coerce(config)
    wall_y = config["arena.length"] / 2
    half_thickness, radius = config["door.half_thickness"], config["robot.radius"]

    def readings(phase: int, x: float, gap: float, tilt: float) -> np.ndarray:
        sim = Simulation(environment="E00", seed=0, noise=False, start_phase=phase, config=config)
        if phase == 1:
            sim.place(1, 0.0, wall_y - 20.0, 0.0)
            sim.place(0, x, -wall_y + radius + gap, -np.pi / 2 + tilt)
        else:
            sim.place(1, 0.0, -wall_y + 20.0, 0.0)
            sim.place(0, x, half_thickness + radius + gap, -np.pi / 2 + tilt)
        return sim.observe()[0, :7]

    worst = 0.0
    for x in (-14.0, -8.0, -4.0, 0.0, 4.0, 8.0, 14.0):
        for gap in (0.05, 1.0, 3.0, 6.0, 10.0, 20.0):
            for tilt in (-0.6, -0.3, 0.0, 0.3, 0.6):
                worst = max(worst, float(np.abs(readings(1, x, gap, tilt) - readings(2, x, gap, tilt)).max()))
    return worst


def with_and_without_oracle(directory: Any, run: int, generations, repetitions: int = 2, seed: int = 1,
                             oracle: str = "oracle"):
    """What MM can do and what MC lets it do, along a run: for each generation's best genotype,
    its stored fitness and its success per environment in a post-evaluation (24 orders x
    ``repetitions``) with Sc from its own MC and with Sc from the oracle (``oracle`` or
    ``oracle_phase2``; a generation of None: the run's champion), and how often its own Sc is
    right in phase 2 (``own Sc E..``, the two robots' mean). Where the oracle's column opens
    both rotations and the own only one, MC is what fails; where the oracle's opens one, MM has
    lost the other push."""
    import pandas as pd

    from .post import post_evaluate, summarise
    from .store import RunStore

    rows = []
    with RunStore.open(directory) as store:
        config = store.run(run).config
        given = config.with_updates({"controller": {"sc_source": oracle}})
        for generation in generations:
            g, _, fitness, genes = store.best_genotype(run, generation)
            row: dict[str, Any] = {"generation": g, "F": fitness}
            for source, c in (("own", config), ("oracle", given)):
                table = summarise(post_evaluate(genes, c, seed=seed, repetitions=repetitions))
                row.update({f"{source} {env}": float(table.loc[env, "success %"]) for env in ENVIRONMENTS})
                if source == "own":
                    right = (table["Sc correct lower %"] + table["Sc correct upper %"]) / 2
                    row.update({f"own Sc {env}": float(right[env]) for env in ENVIRONMENTS})
            rows.append(row)
    return pd.DataFrame(rows)


#: Genes of MC in a genotype (MODEL 4.4).
MC_GENES = slice(18, 67)


def without_oracle_stage(config: Any = None) -> Config:
    """``config`` with no incremental-evolution stage, so that evaluations keyed by small
    generation numbers are the task itself."""
    return Config.coerce(config).with_updates({"controller": {"oracle_generations": 0, "oracle_handover": 0, "oracle_kept": 0}})


def mc_reach(genotype: Any, config: Any = None, samples: int = 1000, mode: str = "random",
             probability: float = 0.05, sd: float = 0.1, generations: int = 2, seed: int = 3):
    """How far a categorisation lies from a genotype on MC's side alone: ``samples`` genotypes
    keep its MM and take a new MC, either drawn afresh (``mode = "random"``, genes uniform in
    [0, 1]) or its own mutated as the GA mutates (``"mutant"``); each is evaluated on
    ``generations`` generation keys of 8 trials. One row per sample: its mean F and its success
    in each rotation. With an MM that pushes both ways when given the right Sc, a sample that
    succeeds in both rotations has an MC that categorises at the door."""
    import pandas as pd

    g = as_genotypes(genotype, "genotype")[0]
    config = without_oracle_stage(config)
    if mode not in ("random", "mutant"):
        raise ValueError(f"mode = {mode!r}: expected random or mutant")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise ValueError(f"samples = {samples!r}: expected an integer >= 1")
    rng = np.random.default_rng(seed)
    population = np.repeat(g[None, :], samples, 0)
    if mode == "random":
        population[:, MC_GENES] = rng.random((samples, 49))
    else:
        mc = population[:, MC_GENES]
        hit = rng.random(mc.shape) < probability
        mc[hit] = np.clip(mc[hit] + rng.normal(0.0, sd, hit.sum()), 0.0, 1.0)
        population[:, MC_GENES] = mc
    results = [evaluate(population, config, seed=seed, generation=k) for k in range(generations)]
    trials = pd.concat([r.trials for r in results])
    success = (trials.outcome == "success").groupby([trials.genotype, trials.environment.isin(ANTICLOCKWISE)]).mean()
    table = success.unstack().rename(columns={True: "anticlockwise", False: "clockwise"})
    table.insert(0, "F", np.mean([r.fitness for r in results], axis=0))
    return table.reset_index(drop=True)


def mc_genes(gain: float, neurons: dict, config: Any = None) -> np.ndarray:
    """MC's 49 genes for a network given by its parameters (the inverse of MODEL 4.5 under
    ``config``'s ranges): MC's input gain, and per neuron i in 1..6 a dict with ``w`` (its
    incoming weights, {j: w_ji}), ``tau`` (s) and ``beta``; what is not given is 0 (tau 0.1 s)."""
    c = Config.coerce(config)
    lin = lambda value, lo, hi, name: _unit((value - c[f"controller.{lo}"]) / (c[f"controller.{hi}"] - c[f"controller.{lo}"]), name)
    genes = [lin(gain, "gain_min", "gain_max", "gain")]
    for i in range(1, 7):
        n = neurons.get(i, {})
        genes += [lin(n.get("w", {}).get(j, 0.0), "weight_min", "weight_max", f"w_{j}{i}") for j in range(1, 7)]
        genes.append(lin(np.log10(n.get("tau", 0.1)), "tau_log10_min", "tau_log10_max", f"tau_{i}"))
        genes.append(lin(n.get("beta", 0.0), "bias_min", "bias_max", f"beta_{i}"))
    return np.array(genes)


def _unit(x: float, name: str) -> float:
    if not 0.0 <= x <= 1.0:
        raise ValueError(f"{name}: outside the range its gene maps to")
    return float(x)


#: A hand-built MC for the simplest protocol the sound allows: a robot on black sounds while it
#: is there; hearing any sound sets Sc to 1, a zone reached in silence sets it to 0, and it
#: holds between. Right in E10, E01 and E00, wrong in E11 (both on black hear themselves).
OWN_VOICE_MC = (13.0, {
    1: dict(beta=-5.0),                              # the floor: grey 0.82, black 1.00, white 0.01
    2: dict(beta=-5.0),                              # hearing
    3: dict(w={1: 10.0, 2: -10.0}, beta=-5.0),       # on a zone and nothing heard
    5: dict(w={1: 5.5}, beta=-5.0),                  # the speaker: on black only
    6: dict(w={2: 10.0, 3: -10.0, 6: 10.0}, beta=-5.0),  # Sc: set by sound, reset on a silent zone, latched
})


def mc_features(genotype: Any, config: Any = None, samples: int = 300, seed: int = 5):
    """What fresh MCs do in phase 1 under a genotype's MM: each of ``samples`` MCs drawn
    afresh (genes uniform in [0, 1]) is traced through one sequence E00, E10, E01, E11, and one
    row gives, over the phase-1 cycles of both robots, the share with the speaker on over black
    and over grey floor, and the share with Sc = 1 while hearing a sound and while not (NaN where
    no such cycle came). The simplest protocol needs the speaker on over black and off over grey
    (or the other way round) and Sc that follows what is heard."""
    import pandas as pd

    from .post import trace_sequence

    g = as_genotypes(genotype, "genotype")[0]
    config = Config.coerce(config)  # traces are keyed as post-evaluations: no oracle stage applies
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(samples):
        x = g.copy()
        x[MC_GENES] = rng.random(49)
        frame, _, _ = trace_sequence(x, config, seed=1, order=["E00", "E10", "E01", "E11"], index=k)
        p1 = frame[frame.phase == 1]
        col = lambda name: np.concatenate([p1[f"r0_{name}"].to_numpy(), p1[f"r1_{name}"].to_numpy()]).astype(float)
        fs, speaker, heard, sc = col("FS"), col("speaker"), col("SI"), col("sc")
        share = lambda v, mask: float(v[mask].mean()) if mask.any() else np.nan
        rows.append({"speaker on black": share(speaker, fs == 1.0), "speaker on grey": share(speaker, fs == 0.5),
                     "Sc = 1 hearing": share(sc, heard == 1.0), "Sc = 1 silent": share(sc, heard == 0.0)})
    return pd.DataFrame(rows)


def zone_overlap(genotype: Any, config: Any = None, orders: int = 12, seed: int = 1):
    """The window for talking: over the first ``orders`` of the 24 orders (one sequence each),
    one row per trial that reached phase 2, with its phase-1 length and the phase-1 time both
    robots stood on their zones at once (s)."""
    import pandas as pd

    from .post import trace_sequence

    g = as_genotypes(genotype, "genotype")[0]
    config = Config.coerce(config)
    dt = config["trial.dt"]
    rows = []
    for index, order in enumerate(list(permutations(ENVIRONMENTS))[:orders]):
        frame, _, _ = trace_sequence(g, config, seed=seed, order=list(order), index=index)
        for (_, env), trial in frame.groupby(["trial", "environment"], sort=False):
            if not (trial.phase == 2).any():
                continue
            one = trial[trial.phase == 1]
            together = (one.r0_FS.to_numpy() > 0) & (one.r1_FS.to_numpy() > 0)
            rows.append({"environment": env, "phase 1 (s)": len(one) * dt, "both on zones (s)": together.sum() * dt})
    return pd.DataFrame(rows)


def success_by_start(genotype: Any, config: Any = None, evaluations: int = 100, traces: int = 20,
                     seed: int = 21):
    """How a trial's start bears on its outcome: success in trials that follow a success (the
    robots left where it put them, unless ``trial.after_success = "replace"``) and in trials
    that start from a placement (the first, and those after a failure), per rotation, over
    ``evaluations`` evaluations as evolution runs them; and the median length of phase 1 from
    each start, in the trials that reached phase 2 of ``traces`` traced four-trial sequences.
    One row per start."""
    import pandas as pd

    from .post import trace_sequence

    g = as_genotypes(genotype, "genotype")[0]
    if not (isinstance(evaluations, int) and evaluations >= 1 and isinstance(traces, int) and traces >= 1):
        raise ValueError(f"evaluations = {evaluations!r}, traces = {traces!r}: expected integers >= 1")
    config = Config.coerce(config)
    _, trials = _evaluations(g, config, seed, range(-(-evaluations // _COPIES)))
    trials = trials.assign(ok=trials.outcome == "success").reset_index(drop=True)
    # the trials of one evaluation are consecutive rows, in order; run per round, a sequence
    # begins at every fourth
    per_round = config["evaluation.sequences"] == "per_round"
    first = trials.trial % len(ENVIRONMENTS) == 0 if per_round else trials.trial == 0
    stays = config["trial.after_success"] == "stay"
    follows_success = ~first & trials.ok.shift(1, fill_value=False) & stays
    trials["start"] = np.where(follows_success, "after a success", "placed")
    phase_one = {"after a success": [], "placed": []}
    rng = np.random.default_rng(seed)
    for k in range(traces):
        frame, outcomes, _ = trace_sequence(g, config, seed=seed, order=list(rng.permutation(ENVIRONMENTS)), index=k)
        previous = None
        for trial, outcome in enumerate(outcomes.outcome):
            cycles = frame[frame.trial == trial]
            if (cycles.phase == 2).any():
                left = previous == "success" and stays
                phase_one["after a success" if left else "placed"].append(int((cycles.phase == 1).sum()))
            previous = outcome
    rows = []
    for start, group in trials.groupby("start"):
        anticlockwise = group.environment.isin(ANTICLOCKWISE)
        rows.append({"start": start, "share of trials": len(group) / len(trials),
                     "anticlockwise success": group.ok[anticlockwise].mean(),
                     "clockwise success": group.ok[~anticlockwise].mean(),
                     "phase 1 median (cycles)": float(np.median(phase_one[start])) if phase_one[start] else np.nan})
    return pd.DataFrame(rows).set_index("start")


#: How a trial of the post-evaluation starts, in the order its table lists them.
POST_STARTS = ("first of a sequence", "after a failure", "after a success")


def post_evaluation_by_start(genotype: Any, config: Any = None, repetitions: int = 10, seed: int = 0):
    """Success in the paper's post-evaluation (24 orders x ``repetitions``) by how each trial
    starts: the first of its four-trial sequence (reset controllers, robots placed), after a
    failure (placed, controllers carried on) or after a success (left where it put them, unless
    ``trial.after_success = "replace"``). One row for all the trials, then one per start that
    occurred: trials, success %, and the success % of each environment."""
    import pandas as pd

    from .post import post_evaluate

    config = Config.coerce(config)
    trials = post_evaluate(genotype, config, seed=seed, repetitions=repetitions).sort_values(["evaluation", "trial"])
    before = trials.groupby("evaluation").outcome.shift(1)
    start = np.where(trials.trial == 0, POST_STARTS[0], np.where(before == "success", POST_STARTS[2], POST_STARTS[1]))
    trials = trials.assign(start=start, ok=trials.outcome == "success")
    rows = []
    for name in ("all", *POST_STARTS):
        group = trials if name == "all" else trials[trials.start == name]
        if len(group):
            row = {"start": name, "trials": len(group), "success %": 100.0 * group.ok.mean()}
            row.update({f"{e} %": 100.0 * group.ok[group.environment == e].mean() for e in ENVIRONMENTS})
            rows.append(row)
    return pd.DataFrame(rows).set_index("start")


def _first_cycle(flags) -> int | None:
    hits = np.flatnonzero(flags)
    return int(hits[0]) if len(hits) else None


def first_trials_by_arrival(genotype: Any, config: Any = None, sequences: int = 100, seed: int = 0,
                            bar_distance: float = 7.5, early: int = 50):
    """The first trial of ``sequences`` sequences per environment (reset controllers, robots
    placed), one row each: its outcome, how many cycles apart the two robots completed their
    zones (``phase1_gap``), and how many cycles apart, after the phase switch, their centres
    first came within ``bar_distance`` cm of the closed bar's axis (``arrival_lag``; missing when
    a robot never got there), and the share of the first ``early`` cycles of phase 2 in which the
    robots' Sc was wrong (``early_sc_wrong``, both robots together)."""
    import pandas as pd

    from .post import trace_sequence

    if isinstance(sequences, bool) or not isinstance(sequences, int) or sequences < 1:
        raise ValueError(f"sequences = {sequences!r}: expected an integer >= 1")
    config = Config.coerce(config)
    rows = []
    for environment in ENVIRONMENTS:
        for index in range(sequences):
            # a sequence's first trial does not depend on the trials after it
            first, trials, _ = trace_sequence(genotype, config, seed=seed, order=(environment,), index=index)
            done = [_first_cycle(first[f"r{k}_zone_done"].values) for k in (0, 1)]
            phase2 = first[first.phase == 2]
            arrived = [_first_cycle(phase2[f"r{k}_y"].abs().values < bar_distance) for k in (0, 1)]
            right = float(environment in ANTICLOCKWISE)
            wrong = [(phase2[f"r{k}_sc"].values[:early] != right).mean() if len(phase2) else np.nan for k in (0, 1)]
            rows.append({"environment": environment, "outcome": trials.outcome[0], "early_sc_wrong": np.mean(wrong),
                         "phase1_gap": abs(done[0] - done[1]) if None not in done else None,
                         "arrival_lag": abs(arrived[0] - arrived[1]) if None not in arrived else None})
    return pd.DataFrame(rows)


def success_by_arrival_lag(trials, bins=(5, 10)) -> Any:
    """Success of :func:`first_trials_by_arrival`'s trials per rotation and arrival lag, in bins
    whose upper edges are ``bins`` (cycles) and a last one beyond them."""
    import pandas as pd

    reached = trials.dropna(subset=["arrival_lag"])
    labels = [f"{lo + 1}-{hi}" for lo, hi in zip((-1, *bins[:-1]), bins)] + [f">{bins[-1]}"]
    lag = pd.cut(reached.arrival_lag, [-1, *bins, np.inf], labels=labels)
    rotation = np.where(reached.environment.isin(ANTICLOCKWISE), "anticlockwise", "clockwise")
    ok = reached.outcome == "success"
    return (ok.groupby([rotation, lag], observed=True).agg(trials="size", success="mean")
            .rename_axis(["rotation", "arrival lag (cycles)"]))
