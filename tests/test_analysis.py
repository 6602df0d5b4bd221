import math

import numpy as np
import pandas as pd
import pytest

import acoustic_duet as ad
from acoustic_duet.post import ORDERS, Intervention, post_evaluate, summarise, trace_sequence
from acoustic_duet.protocol import mutual_information

TINY = ["--set", "ga.population=8", "--set", "ga.parents=6", "--set", "ga.elite=2",
        "--set", "evaluation.trials_per_environment=1"]


def genotype(seed=0):
    return np.random.default_rng(seed).uniform(size=67)


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    import subprocess
    import sys

    out = tmp_path_factory.mktemp("analysis") / "store"
    subprocess.run([sys.executable, "-m", "acoustic_duet", "evolve", "--generations", "3", "--out", str(out), *TINY],
                   check=True, capture_output=True)
    return out


def test_post_evaluation_is_24_orders_by_repetitions_by_4_trials():
    t = post_evaluate(genotype(), repetitions=3, seed=2)
    assert len(t) == 24 * 3 * 4
    assert t.evaluation.nunique() == 72 and (t.groupby("evaluation").size() == 4).all()
    for (o, r), group in t.groupby(["order", "repetition"]):
        assert list(group.environment) == ORDERS[o]
    assert (t.groupby("environment").size() == 72).all()
    again = post_evaluate(genotype(), repetitions=3, seed=2, threads=1)
    assert t.equals(again), "thread count does not matter"


def test_summary_table_percentages():
    t = post_evaluate(genotype(1), repetitions=2)
    s = summarise(t)
    assert list(s.index) == list(ad.ENVIRONMENTS)
    outcome_cols = ["success %", "crash %", "trial_and_error %", "timeout %"]
    assert np.allclose(s[outcome_cols].sum(axis=1), 100.0)
    assert ((s["Sc correct lower %"].fillna(0) >= 0) & (s["Sc correct upper %"].fillna(0) <= 100)).all()


def test_deafened_and_muted_robots_are_really_cut_off():
    g = genotype(2)
    g[19 + 8 * 4 + 7] = 1.0  # neuron 5 (speaker) strongly biased on
    frame, _, _ = trace_sequence(g, seed=1)
    assert frame.r0_SI.max() == 1.0, "the speaker is heard without intervention"
    deaf, _, _ = trace_sequence(g, seed=1, intervention=Intervention(deafen="both"))
    assert (deaf.r0_SI == 0).all() and (deaf.r1_SI == 0).all()
    lower_deaf, _, starts = trace_sequence(g, seed=1, intervention=Intervention(deafen="lower"))
    lower_of = {int(t): (0 if y < 0 else 1) for t, y in zip(starts.trial, starts.r0_y)}
    for trial, rows in lower_deaf.groupby("trial"):
        lower = lower_of[int(trial)]
        assert (rows[f"r{lower}_SI"] == 0).all()
    muted, _, _ = trace_sequence(g, seed=1, intervention=Intervention(mute="both"))
    assert not muted.r0_speaker.any() and not muted.r1_speaker.any() and (muted.r0_SI == 0).all()
    clamped, _, _ = trace_sequence(g, seed=1, intervention=Intervention(clamp_sc=1))
    assert clamped.r0_sc.all() and clamped.r1_sc.all()


def test_intervention_arguments_are_checked():
    with pytest.raises(ValueError, match="deafen"):
        Intervention(deafen="left")
    with pytest.raises(ValueError, match="clamp_sc"):
        Intervention(clamp_sc=2)
    assert Intervention.from_label(Intervention(mute="upper", clamp_sc=0).label) == Intervention(mute="upper", clamp_sc=0)


def test_mutual_information_on_synthetic_data():
    rng = np.random.default_rng(0)
    n = 40_000
    x = rng.integers(0, 2, n)
    assert abs(mutual_information(x, rng.integers(0, 2, n))) < 0.002
    assert abs(mutual_information(x, x) - 1.0) < 0.002
    flipped = np.where(rng.uniform(size=n) < 0.1, 1 - x, x)
    h = -(0.1 * math.log2(0.1) + 0.9 * math.log2(0.9))
    assert abs(mutual_information(x, flipped) - (1 - h)) < 0.01
    four = rng.integers(0, 4, n)
    assert abs(mutual_information(four, four % 2) - 1.0) < 0.002
    assert abs(mutual_information(four, four) - 2.0) < 0.002


def test_bias_correction_pulls_small_samples_towards_zero():
    rng = np.random.default_rng(1)
    x, y = rng.integers(0, 4, 60), rng.integers(0, 4, 60)
    from collections import Counter
    plugin = lambda c: -sum(v / 60 * math.log2(v / 60) for v in c.values())
    naive = plugin(Counter(x)) + plugin(Counter(y)) - plugin(Counter(zip(x, y)))
    assert mutual_information(x, y) < naive


def test_post_evaluate_cli_stores_and_prints_the_table(duet, store):
    proc = duet("post-evaluate", store, "--repetitions", 2, "--mute", "both", check=True)
    assert "intervention mute=both" in proc.stdout and "Sc correct lower %" in proc.stdout
    with ad.RunStore.open(store) as s:
        posts = s.post_evaluations(0)
        assert "mute=both" in list(posts.intervention)
        assert len(s.post_trials(int(posts.post.iloc[-1]))) == 24 * 2 * 4
    bad = duet("post-evaluate", store, "--deafen", "left")
    assert bad.returncode != 0 and "left" in bad.stderr and "Traceback" not in bad.stderr
    bad = duet("post-evaluate", store, "--genotype", "99")
    assert bad.returncode != 0 and "generation 99" in bad.stderr and "Traceback" not in bad.stderr


def test_trace_cli_writes_csv_and_parquet(duet, store, tmp_path):
    duet("trace", store, "--sequence", "E00,E11", "--out", tmp_path / "t.csv", check=True)
    frame = pd.read_csv(tmp_path / "t.csv")
    assert set(frame.environment) <= {"E00", "E11"} and frame.outcome.notna().sum() == 2
    for col in ("r0_x", "r1_heading", "r0_speaker", "r1_sc", "r0_y6", "r1_FS", "door_angle", "L3", "phase"):
        assert col in frame.columns
    duet("trace", store, "--out", tmp_path / "t.parquet", check=True)
    assert len(pd.read_parquet(tmp_path / "t.parquet")) > 0
    bad = duet("trace", store, "--sequence", "E10,E99")
    assert bad.returncode != 0 and "E99" in bad.stderr and "Traceback" not in bad.stderr


def test_every_figure_and_the_report_render(duet, store, tmp_path):
    duet("post-evaluate", store, "--repetitions", 1, check=True)
    duet("post-evaluate", store, "--repetitions", 1, "--deafen", "both", check=True)
    duet("figures", store, "--out", tmp_path / "figs", check=True)
    for name in ("fig3a_fitness", "fig3b_success", "fig4_protocol", "fig_interventions"):
        for ext in ("png", "svg"):
            path = tmp_path / "figs" / f"{name}.{ext}"
            assert path.exists() and path.stat().st_size > 2000, path
        assert len(pd.read_csv(tmp_path / "figs" / f"{name}.csv")) >= 1, name
    duet("report", store, "--out", tmp_path / "rep" / "report.md", check=True)
    text = (tmp_path / "rep" / "report.md").read_text()
    for heading in ("## Runs", "## Post-evaluation", "## What each run's best group does", "## Interventions",
                    "## Configuration", "Protocol measures"):
        assert heading in text
    assert "<table>" in (tmp_path / "rep" / "report.html").read_text()


def test_the_protocol_figure_traces_the_run_asked_for(duet, store, tmp_path):
    from pathlib import Path

    from acoustic_duet.figures import RunRef
    from acoustic_duet.report import _protocol_ref

    refs = [RunRef(Path("s"), run, f"run {run}") for run in range(3)]
    summaries = {f"run {run}": pd.DataFrame({"success %": [10.0 * run]}) for run in (0, 2)}
    assert _protocol_ref(refs, summaries).run == 2
    assert _protocol_ref(refs, summaries, run=1).run == 1
    with pytest.raises(ValueError, match="--protocol-run 7"):
        _protocol_ref(refs, summaries, run=7)
    bad = duet("figures", store, "--out", tmp_path / "figs", "--protocol-run", 7)
    assert bad.returncode != 0 and "--protocol-run 7" in bad.stderr and "Traceback" not in bad.stderr


def test_the_protocol_figure_traces_the_genotype_asked_for(duet, tmp_path):
    from acoustic_duet.analysis import trace_champion

    store = tmp_path / "store"
    duet("evolve", "--generations", 8, "--seed", 5, "--out", store, *TINY, check=True)
    generations = [str(g) for g in range(8)]
    traces = {which: trace_champion(store, 0, which)[1] for which in ["best", *generations]}
    # a generation whose best is traced differently from the champion, so that the figure can tell
    which = next(w for w in generations if not traces[w][["r0_x", "r1_x"]].equals(traces["best"][["r0_x", "r1_x"]]))
    duet("figures", store, "--out", tmp_path / which, "--protocol-genotype", which, check=True)
    drawn = pd.read_csv(tmp_path / which / "fig4_protocol.csv")
    frame = traces[which]
    assert len(drawn) == len(frame)
    assert (drawn.floor_lower + drawn.floor_upper).sum() == pytest.approx((frame.r0_FS + frame.r1_FS).sum())
    bad = duet("figures", store, "--out", tmp_path / "bad", "--protocol-genotype", "soon")
    assert bad.returncode != 0 and "soon" in bad.stderr and "Traceback" not in bad.stderr


def test_the_replication_summary_script_reads_a_store(store):
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parent.parent / "experiments" / "summary.py"
    subprocess.run([sys.executable, "-m", "acoustic_duet", "post-evaluate", str(store), "--repetitions", "1",
                    "--deafen", "both"], check=True, capture_output=True)
    subprocess.run([sys.executable, "-m", "acoustic_duet", "post-evaluate", str(store), "--repetitions", "1"],
                   check=True, capture_output=True)
    out = subprocess.run([sys.executable, str(script), str(store)], check=True, capture_output=True, text=True).stdout
    row = next(line for line in out.splitlines() if line.startswith("| g1 |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert len(cells) == 14 and cells[-1] in ("yes", "no")
    assert all(0 <= float(c) <= 100 for c in cells[4:8] + cells[12:13])
    assert all(c == "-" or 0 <= float(c) <= 100 for c in cells[8:12])  # "-": no phase 2 reached
    assert out.rstrip().endswith("of 1 runs successful (more than 98% in every environment).")


def test_the_fitness_figure_of_a_history_that_starts_late_keeps_its_size(tmp_path):
    from PIL import Image

    from acoustic_duet.figures import fitness_curves

    late = pd.DataFrame({"generation": [5466, 5470], "best": [3.4, 3.38], "mean": [3.0, 3.1]})
    paths = fitness_curves({"continued": late}, tmp_path)
    width, height = Image.open(next(p for p in paths if p.suffix == ".png")).size
    assert width < 3 * height, (width, height)
