"""A rock-collection instance built from numpy arrays scores as the Rust generator's does."""

import numpy as np
import pytest

import evoi

WIDTH, HEIGHT, NOISE = 5, 30, 0.05
MOVES = [(0, 1), (1, 1), (-1, 1)]  # north, north-east, north-west


def northward_grid():
    """The paper's grid: three northward moves, each slipping with probability 0.05 to one of
    the three uniformly; a move off a side goes north instead; the top row ends the episode."""
    s = WIDTH * HEIGHT
    p = np.zeros((s, len(MOVES), s))

    def target(x, y, move):
        dx, dy = MOVES[move]
        if not 0 <= x + dx < WIDTH:
            dx, dy = MOVES[0]
        return (y + dy) * WIDTH + (x + dx)

    for y in range(HEIGHT - 1):
        for x in range(WIDTH):
            for a in range(len(MOVES)):
                p[y * WIDTH + x, a, target(x, y, a)] += 1 - NOISE
                for m in range(len(MOVES)):
                    p[y * WIDTH + x, a, target(x, y, m)] += NOISE / len(MOVES)
    terminal = np.arange((HEIGHT - 1) * WIDTH, s)
    return p, terminal


@pytest.mark.parametrize("seed", [0, 11])
@pytest.mark.parametrize("method", ["greedy", "optimal", "query-projection"])
def test_numpy_rock_equals_generator(seed, method):
    rust = evoi.rock(candidates=4, setting=2, seed=seed)
    layout = rust.layout
    n = rust.num_candidates
    rewards = np.zeros((n, WIDTH * HEIGHT))
    for i in range(n):
        for rock, (x, y) in enumerate(layout["rocks"]):
            bonus = rock in layout["bonus"][i]
            rewards[i, y * WIDTH + x] = layout["positive"][i] if bonus else layout["negative"]
    p, terminal = northward_grid()
    ours = evoi.Model(p, rewards, start=2, terminal=terminal, grid=(WIDTH, HEIGHT))
    a, b = ours.query(method, 2, seed=1), rust.query(method, 2, seed=1)
    # The same model up to the order in which successors' probabilities are summed: equal to
    # within a few ulps of the values' scale.
    scale = max(abs(b.epu), abs(b.value_without_asking), 1.0)
    for field in ("epu", "evoi", "value_without_asking"):
        assert abs(getattr(a, field) - getattr(b, field)) <= 1e-12 * scale, field
    np.testing.assert_allclose(a.responses, b.responses, rtol=0, atol=1e-12)
    if a.kind == "policy":
        assert a.subsets == b.subsets
        np.testing.assert_allclose(a.values, b.values, rtol=0, atol=1e-12 * scale)
    else:
        assert a.start == b.start
        np.testing.assert_array_equal(a.trajectories, b.trajectories)
