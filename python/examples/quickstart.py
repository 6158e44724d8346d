"""Quickstart: a grid world from numpy arrays, the best questions to ask about it, and an
elicitation with a simulated operator.

Run it from anywhere after `pip install ./python`:

    python python/examples/quickstart.py [--plot belief.png]

With matplotlib installed it also plots the belief after each answer (to quickstart-belief.png,
or the file given; an existing file is never replaced: a free name is taken instead).
"""

import argparse
import os
import sys

import numpy as np

import evoi

WIDTH, HEIGHT = 6, 5
MOVES = {"north": (0, 1), "east": (1, 0), "south": (0, -1), "west": (-1, 0)}
SLIP = 0.1  # the chance that a move goes in one of the other three directions instead


def cell(s):
    """The (x, y) cell of a state (of any layer, under the finite horizon)."""
    s = int(s) % (WIDTH * HEIGHT)
    return s % WIDTH, s // WIDTH


def state(x, y):
    return y * WIDTH + x


def grid_world():
    """Transitions (S, A, S): a move into a wall stays put."""
    s_count, moves = WIDTH * HEIGHT, list(MOVES.values())
    p = np.zeros((s_count, len(moves), s_count))
    for s in range(s_count):
        x, y = cell(s)
        for a in range(len(moves)):
            for m, (dx, dy) in enumerate(moves):
                prob = 1 - SLIP if m == a else SLIP / (len(moves) - 1)
                nx, ny = x + dx, y + dy
                inside = 0 <= nx < WIDTH and 0 <= ny < HEIGHT
                p[s, a, state(nx, ny) if inside else s] += prob
    return p


ROSES = [(0, 3), (0, 4), (1, 4)]
TULIPS = [(5, 0), (5, 1), (4, 0)]
MUD = [(1, 1), (2, 1), (2, 2), (3, 2), (3, 3), (4, 3)]


def features():
    """(S, d): a step on roses, on tulips, in the mud."""
    phi = np.zeros((WIDTH * HEIGHT, 3))
    for column, cells in enumerate([ROSES, TULIPS, MUD]):
        for x, y in cells:
            phi[state(x, y), column] = 1.0
    return phi


def free_name(path):
    """`path`, or `path` with -1, -2, ... before its suffix when a file of that name exists."""
    root, ext = os.path.splitext(path)
    i = 0
    while True:
        candidate = path if i == 0 else f"{root}-{i}{ext}"
        try:
            return candidate, open(candidate, "xb")
        except FileExistsError:
            i += 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", default="quickstart-belief.png", help="where to save the belief plot")
    parser.add_argument("--rounds", type=int, default=4, help="questions the simulated operator answers")
    args = parser.parse_args()

    # Eight candidate rewards, as if sampled from a posterior over the features' weights: the
    # operator likes roses and tulips by unknown amounts, and dislikes mud by an unknown amount.
    # The robot walks for 10 steps from the south-west corner.
    rng = np.random.default_rng(7)
    weights = np.column_stack([rng.uniform(0, 1, 8), rng.uniform(0, 1, 8), rng.uniform(-1, 0, 8)])
    model = evoi.Model(
        grid_world(),
        features=features(),
        weights=weights,
        start=state(0, 0),
        horizon=10,
        grid=(WIDTH, HEIGHT),
        names=[f"roses {w[0]:.2f}, tulips {w[1]:.2f}, mud {w[2]:.2f}" for w in weights],
        name="garden",
    )
    print(model)

    # The best two-plan question (greedy: within its bound of the optimum, here certified).
    q = model.query("greedy", 2)
    print(f"\ngreedy: EVOI {q.evoi:.4f} (EPU {q.epu:.4f}, without asking {q.value_without_asking:.4f})")
    print(f"  no 2-plan question has EPU above {q.epu_upper_bound:.4f} (relative gap {q.relative_gap:.1e})")
    for j, subset in enumerate(q.subsets):
        print(f"  plan {j + 1} is optimal for the mean reward of candidates {subset}")

    # The same question projected onto two 4-step paths from one start (Eq. 8).
    t = model.query("query-projection", 2, seed=1)
    print(f"\nquery-projection: EVOI {t.evoi:.4f}, from cell {cell(t.start)}")
    for j, path in enumerate(t.trajectories):
        print(f"  path {j + 1}: " + " -> ".join(str(cell(s)) for s in path if s >= 0))

    # An operator who holds candidate 3's reward answers a few questions, now and then picking
    # the path she likes less (Boltzmann, beta 2: the robot knows she is noisy).
    truth = 3
    # She may also say the two are "about equal" (within 2% of the largest difference two paths
    # can have, the default of a session), which the robot models too.
    session = evoi.Session(model, k=2, method="query-projection", beta=2.0, seed=1, rounds=args.rounds, truth=truth)
    best = model.values(model.candidate_policy(truth))[truth]
    beliefs = [session.belief]
    print(f"\nsimulated operator: candidate {truth} ({model.candidate_names[truth]})")
    while (question := session.question()) is not None:
        answer = session.answer_simulated()
        beliefs.append(session.belief)
        plan, _ = session.plan()
        regret = best - model.values(plan)[truth]
        said = "about equal" if answer == question.num_options else f"answer {answer + 1}"
        print(f"  round {question.round}: {said}, belief {np.round(session.belief, 2)}, regret {regret:.4f}")
    print(f"  stopped: {session.stopped}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("\nmatplotlib is not installed: no plot (pip install matplotlib)")
        return 0
    fig, ax = plt.subplots(figsize=(7, 3.5))
    b = np.array(beliefs)
    for r in range(model.num_candidates):
        ax.plot(range(len(b)), b[:, r], marker="o", label=model.candidate_names[r], lw=3 if r == truth else 1)
    ax.set_xticks(range(len(b)))
    ax.set_xlabel("answers")
    ax.set_ylabel("P(candidate)")
    ax.set_title("belief after each answer (thick: the operator's)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    name, handle = free_name(args.plot)
    with handle:
        fig.savefig(handle, format="png")
    print(f"\nbelief plot: {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
