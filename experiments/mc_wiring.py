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


def speaker_share(colour: float, fs_neuron: int, si_neuron: int) -> np.ndarray:
    y, heard, on = np.zeros((N, 6)), np.zeros(N), np.zeros(N)
    for t in range(WHITE + ZONE):
        fs = 0.0 if t < WHITE else colour
        inputs = np.zeros((N, 6))
        inputs[:, fs_neuron] += gain * fs
        inputs[:, si_neuron] += gain * heard
        firing = 1 / (1 + np.exp(-(y + bias)))
        y = y + rate * (-y + np.einsum("nj,nji->ni", firing, weights) + inputs)
        speaker = y[:, 4] + bias[:, 4] >= 0
        heard = speaker.astype(float)
        on += speaker * (t >= WHITE)
    return on / ZONE


print("| wiring | speaker share black - grey >= 0.5 | >= 0.9 |")
print("|---|---|---|")
for name, (fs_neuron, si_neuron) in WIRINGS.items():
    gap = np.abs(speaker_share(1.0, fs_neuron, si_neuron) - speaker_share(0.5, fs_neuron, si_neuron))
    cells = [f"{(gap >= t).mean():.2%} (1 in {1 / max((gap >= t).mean(), 1 / N):.0f})" for t in (0.5, 0.9)]
    print(f"| {name} | {' | '.join(cells)} |")
