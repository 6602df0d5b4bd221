"""How often a random MC gates its speaker by the floor's colour, for each wiring of its inputs
(docs/model.md, `controller.fs_neuron` and `controller.si_neuron`).

Each of N random MCs (genes uniform in [0, 1], mapped as the paper preset maps them) stands
3 s on white floor and then 6 s on grey, and again on black, hearing its own speaker one cycle
late (a partner that stays silent). A network gates its speaker by colour when the share of
those 6 s with the speaker on differs between black and grey by at least the threshold. This
is MC alone, with equation (1) integrated as the engine integrates it, in numpy; it measures
how common the first building block of a protocol is, not a protocol.

    python experiments/mc_wiring.py [N]
"""
import sys

import numpy as np

N = int(sys.argv[1]) if len(sys.argv) > 1 else 200_000
DT, WHITE, ZONE = 0.1, 30, 60
WIRINGS = {"FS -> 1, SI -> 2 (the paper preset)": (0, 1), "FS -> 5, SI -> 6": (4, 5),
           "FS -> 5, SI -> 2": (4, 1), "FS -> 1, SI -> 5": (0, 4)}

rng = np.random.default_rng(1)
weights = -10 + 20 * rng.random((N, 6, 6))  # weights[n, j, i] = w_ji
bias = -5 + 10 * rng.random((N, 6))
gain = 1 + 12 * rng.random(N)
rate = DT / 10 ** (-1 + 3 * rng.random((N, 6)))


def speaker_share(colour: float, fs_neuron: int, si_neuron: int) -> tuple[np.ndarray, np.ndarray]:
    """Share of the time on the zone with the speaker on, and how often it switched there."""
    y, heard, on, switches = np.zeros((N, 6)), np.zeros(N), np.zeros(N), np.zeros(N)
    for t in range(WHITE + ZONE):
        fs = 0.0 if t < WHITE else colour
        inputs = np.zeros((N, 6))
        inputs[:, fs_neuron] += gain * fs
        inputs[:, si_neuron] += gain * heard
        firing = 1 / (1 + np.exp(-(y + bias)))
        y = y + rate * (-y + np.einsum("nj,nji->ni", firing, weights) + inputs)
        speaker = y[:, 4] + bias[:, 4] >= 0
        switches += (speaker != (heard > 0)) * (t > WHITE)
        heard = speaker.astype(float)
        on += speaker * (t >= WHITE)
    return on / ZONE, switches


def share(mask: np.ndarray) -> str:
    return f"{mask.mean():.2%} (1 in {1 / max(mask.mean(), 1 / N):.0f})"


# a burst on black: the speaker on for 20-80 % of the zone's 6 s, switching at least 4 times,
# and silent on grey, as the paper's g4 begins its protocol (section 5)
print("| wiring | speaker share black - grey >= 0.5 | >= 0.9 | on black only, steady (>= 0.9, <= 1 switch) "
      "| on black only, in bursts |")
print("|---|---|---|---|---|")
for name, (fs_neuron, si_neuron) in WIRINGS.items():
    black, black_switches = speaker_share(1.0, fs_neuron, si_neuron)
    grey, _ = speaker_share(0.5, fs_neuron, si_neuron)
    gap, silent_on_grey = np.abs(black - grey), grey <= 0.1
    steady = silent_on_grey & (black >= 0.9) & (black_switches <= 1)
    bursts = silent_on_grey & (black >= 0.2) & (black <= 0.8) & (black_switches >= 4)
    print(f"| {name} | {share(gap >= 0.5)} | {share(gap >= 0.9)} | {share(steady)} | {share(bursts)} |")
