"""Models from gymnasium and seals environments, and their policies back as callables.

`from_gymnasium(env)` reads an environment whose unwrapped form has the tabular model
`P[s][a] = [(p, s', r, done), ...]` (FrozenLake, CliffWalking, Taxi, and environments of that
form); `from_seals(env)` reads seals' tabular environments (`transition_matrix`,
`reward_matrix`, `initial_state_dist`, `horizon`). Neither package is needed to import evoi:
these functions take the environment you made, and `pip install evoi[gym]` (or `evoi[seals]`)
installs the packages.
"""

from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np

from ._evoi import InvalidInputError, Model

# The action names of gymnasium's toy-text environments, as their documentation gives them,
# and whether state s is the cell (s % width, s // width) of a grid (width, height).
_GYMNASIUM = {
    "FrozenLakeEnv": (["left", "down", "right", "up"], lambda u: (int(u.ncol), int(u.nrow))),
    "CliffWalkingEnv": (["up", "right", "down", "left"], lambda u: (int(u.shape[1]), int(u.shape[0]))),
    "TaxiEnv": (["south", "north", "east", "west", "pickup", "dropoff"], None),
}

# seals' CliffWorld: action (drow + 1) + (dcol + 1) // 2 moves diagonally; row 0 is the bottom
# (the cliff), and the wind blows towards higher rows.
_SEALS = {
    "CliffWorldEnv": (
        ["down-left", "down-right", "up-left", "up-right"],
        lambda u: (int(u.width), int(u.height)),
    ),
}


def _make(env: Any, make: Optional[Dict[str, Any]], extra: str) -> Any:
    """`env`, or the environment of that id made with gymnasium (`make`: its keyword arguments),
    after importing the package `extra` names, which registers its environments."""
    if not isinstance(env, str):
        if make:
            raise InvalidInputError("make= goes with an environment id, not an environment")
        return env
    try:
        import gymnasium

        if extra == "seals":
            import seals  # noqa: F401  (registers the seals/ environments)
    except ImportError as e:
        raise ImportError(
            f"{env!r} needs the {e.name} package: pip install 'evoi[{'gym' if extra == 'gymnasium' else extra}]'"
        ) from e
    return gymnasium.make(env, **(make or {}))


def _candidates(
    transitions: np.ndarray,
    own: np.ndarray,
    terminal: np.ndarray,
    on_arrival: bool,
    rewards: Any,
    features: Any,
    weights: Any,
    perturbations: Optional[Dict[str, Any]],
    names: Optional[Sequence[str]],
) -> Dict[str, Any]:
    """Model's candidate arguments: rewards or features with weights as given, else the
    environment's own reward `own` (S, A) and, for each named perturbation, `own` plus it. A
    perturbation per state (S,) is paid when the environment pays its own rewards: on arriving
    at the state (`on_arrival`, gymnasium), or at each step spent in it (seals)."""
    given = [x is not None for x in (rewards, features, perturbations)]
    if sum(given) > 1:
        raise InvalidInputError("give rewards, features with weights, or perturbations (one of them)")
    if (features is None) != (weights is None):
        raise InvalidInputError("features and weights go together")
    if rewards is not None:
        return {"rewards": rewards, "names": names}
    if features is not None:
        return {"features": features, "weights": weights, "names": names}
    s, a = own.shape
    candidates: List[np.ndarray] = [own]
    labels = ["env"]
    for label, p in (perturbations or {}).items():
        p = np.asarray(p, dtype=np.float64)
        if p.shape == (s,):
            p = transitions @ p if on_arrival else np.repeat(p[:, None], a, axis=1)
        elif p.shape != (s, a):
            raise InvalidInputError(
                f"perturbation {label!r}: shape {p.shape}; expected ({s},) per state or ({s}, {a}) per state and action"
            )
        candidates.append(own + p)
        labels.append(str(label))
    stacked = np.stack(candidates)
    stacked[:, terminal, :] = 0.0
    if names is not None:
        labels = list(names)
    return {"rewards": stacked, "names": labels}


def _model(
    env: Any,
    known: Dict[str, Any],
    transitions: np.ndarray,
    start: np.ndarray,
    terminal: np.ndarray,
    given: Dict[str, Any],
    prior: Any,
    gamma: Optional[float],
    horizon: Optional[int],
    name: Optional[str],
) -> Model:
    """The Model of an environment's tables, with the action names and grid `known` gives for
    its type, named by its id."""
    u = getattr(env, "unwrapped", env)
    actions, grid = known.get(type(u).__name__, (None, None))
    return Model(
        transitions,
        start=start,
        terminal=terminal,
        gamma=gamma,
        horizon=horizon,
        prior=prior,
        actions=actions or [f"action {a}" for a in range(transitions.shape[1])],
        grid=grid(u) if grid else None,
        name=name or getattr(getattr(env, "spec", None), "id", None) or type(u).__name__,
        **given,
    )


def gymnasium_tables(env: Any) -> Dict[str, Any]:
    """The tables of an environment whose unwrapped form has `P[s][a] = [(p, s', r, done), ...]`
    and `initial_state_distrib`, as `from_gymnasium` reads them: `transitions` (S, A, S),
    `rewards` (S, A) (the expected r of each pair), `start` (S,), `terminal` (S,) bool (a state is
    terminal when a transition into it ends the episode), and `rows`, P as lists of
    (p, next, reward, done) per state and action."""
    u = getattr(env, "unwrapped", env)
    table = getattr(u, "P", None)
    if not isinstance(table, dict) or not table:
        raise InvalidInputError(
            f"{type(u).__name__} has no tabular model P[s][a] = [(p, next, reward, done), ...]; "
            "from_gymnasium takes environments such as FrozenLake, CliffWalking and Taxi"
        )
    start = np.asarray(getattr(u, "initial_state_distrib", None), dtype=np.float64)
    s_count = len(table)
    if start.shape != (s_count,):
        raise InvalidInputError(f"{type(u).__name__}: no initial_state_distrib of {s_count} states")
    try:
        a_count = len(table[0])
        rows = [[[(float(p), int(nxt), float(r), bool(done)) for p, nxt, r, done in table[s][a]] for a in range(a_count)] for s in range(s_count)]
    except (KeyError, IndexError, TypeError, ValueError) as e:
        raise InvalidInputError(
            f"{type(u).__name__}.P: expected P[s][a] = [(p, next, reward, done), ...] for s < {s_count} and every action ({e!r})"
        ) from e
    transitions = np.zeros((s_count, a_count, s_count))
    own = np.zeros((s_count, a_count))
    for s in range(s_count):
        if len(table[s]) != a_count:
            raise InvalidInputError(f"state {s} has {len(table[s])} actions, state 0 has {a_count}")
        for a in range(a_count):
            for p, nxt, r, _ in rows[s][a]:
                if not 0 <= nxt < s_count:
                    raise InvalidInputError(f"P[{s}][{a}] leads to state {nxt}, not one of the {s_count}")
                transitions[s, a, nxt] += p
                own[s, a] += p * r
    # Where the episode goes, from the start: a state is terminal when a transition taken there
    # ends the episode on arriving in it, and the episode must end by the state reached, not by
    # the transition taken (a state both ends it and does not is refused).
    terminal = np.zeros(s_count, dtype=bool)
    goes_on = start > 0
    frontier = list(np.nonzero(goes_on)[0])
    while frontier:
        s = frontier.pop()
        for a in range(a_count):
            for p, nxt, _, done in rows[s][a]:
                if p <= 0 or (terminal if done else goes_on)[nxt]:
                    continue
                if (goes_on if done else terminal)[nxt]:
                    raise InvalidInputError(
                        f"state {nxt} ends the episode when reached by some transitions and not others "
                        f"(from state {s} by action {a} it {'ends' if done else 'does not end'} it): "
                        "evoi needs states that end the episode"
                    )
                if done:
                    terminal[nxt] = True
                else:
                    goes_on[nxt] = True
                    frontier.append(nxt)
    return {"transitions": transitions, "rewards": own, "start": start, "terminal": terminal, "rows": rows}


def from_gymnasium(
    env: Any,
    *,
    rewards: Any = None,
    features: Any = None,
    weights: Any = None,
    perturbations: Optional[Dict[str, Any]] = None,
    names: Optional[Sequence[str]] = None,
    prior: Any = None,
    gamma: Optional[float] = None,
    horizon: Optional[int] = None,
    name: Optional[str] = None,
    make: Optional[Dict[str, Any]] = None,
) -> Model:
    """A Model of an environment (or of an environment id, made with gymnasium.make and the
    keyword arguments `make`) whose unwrapped form has the tabular model
    `P[s][a] = [(p, s', r, done), ...]` and `initial_state_distrib`.

    Transitions are P's probabilities; a state is terminal when a transition into it ends the
    episode (`done`), and the start is the initial state distribution. The candidates are
    `rewards` ((n, S) or (n, S, A), as for Model), or `features` with `weights`, or by default
    the environment's own reward, the expected r of each (s, a) (named "env"), and for each of
    `perturbations` (name -> (S,) collected on arriving at a state, or (S, A)) that reward plus
    it (an (S,) one paid on arriving at the state, as gymnasium pays rewards). The criterion is
    the environment's episode as gymnasium runs it: undiscounted, with its
    time limit (`max_episode_steps`) as a finite horizon, so that a policy's value is its mean
    return; `horizon` gives another length and `gamma` a discount instead (some policies never
    end an episode, so an undiscounted model needs a horizon). FrozenLake, CliffWalking and Taxi keep their action names, and FrozenLake and
    CliffWalking their grid (for drawings and trajectory distances)."""
    env = _make(env, make, "gymnasium")
    u = getattr(env, "unwrapped", env)
    t = gymnasium_tables(env)
    transitions, own, start, terminal = t["transitions"], t["rewards"], t["start"], t["terminal"]
    if gamma is None and horizon is None:
        horizon = getattr(getattr(env, "spec", None), "max_episode_steps", None)
        if horizon is None:
            raise InvalidInputError(
                f"{type(u).__name__} has no time limit (max_episode_steps) and some policies never end its "
                "episodes: give horizon= (the episodes' length) or gamma= (a discount)"
            )
    given = _candidates(transitions, own, terminal, True, rewards, features, weights, perturbations, names)
    return _model(env, _GYMNASIUM, transitions, start, terminal, given, prior, gamma, horizon, name)


def from_seals(
    env: Any,
    *,
    rewards: Any = None,
    features: Any = None,
    weights: Any = None,
    perturbations: Optional[Dict[str, Any]] = None,
    names: Optional[Sequence[str]] = None,
    prior: Any = None,
    gamma: Optional[float] = None,
    horizon: Optional[int] = None,
    name: Optional[str] = None,
    make: Optional[Dict[str, Any]] = None,
) -> Model:
    """A Model of one of seals' tabular environments (or of its id, such as
    "seals/CliffWorld7x4-v0", made with gymnasium.make and `make`) (`transition_matrix` (S, A, S),
    `reward_matrix` (S,), (S, A) or (S, A, S), `initial_state_dist`, `horizon`).

    seals collects the reward of each step's (state, action, next state) for `horizon` steps
    and ends no episode early, so the model has that finite horizon (or `horizon`, or `gamma`
    for a discounted one) and no terminal states; the candidates are as for
    `from_gymnasium`, "env" being the expected reward of each (s, a). The planner sees the
    state, also where the environment shows only an observation of it. An (S,) perturbation is
    paid at each step spent in the state, as seals pays an (S,) reward."""
    env = _make(env, make, "seals")
    u = getattr(env, "unwrapped", env)
    missing = [a for a in ("transition_matrix", "reward_matrix", "initial_state_dist") if not hasattr(u, a)]
    if missing:
        raise InvalidInputError(
            f"{type(u).__name__} is not one of seals' tabular environments (it has no {', '.join(missing)}); "
            "from_seals takes environments such as seals/CliffWorld7x4-v0 and seals/RiskyPath-v0"
        )
    transitions = np.asarray(u.transition_matrix, dtype=np.float64)
    r = np.asarray(u.reward_matrix, dtype=np.float64)
    s_count, a_count = transitions.shape[:2]
    if r.shape == (s_count,):
        own = np.repeat(r[:, None], a_count, axis=1)
    elif r.shape == (s_count, a_count):
        own = r
    elif r.shape == (s_count, a_count, s_count):
        own = (transitions * r).sum(axis=2)
    else:
        raise InvalidInputError(f"{type(u).__name__}: a reward_matrix of shape {r.shape}")
    if horizon is None and gamma is None:
        horizon = getattr(u, "horizon", None) or getattr(getattr(env, "spec", None), "max_episode_steps", None)
        if horizon is None:
            raise InvalidInputError(
                f"{type(u).__name__} has no horizon and its episodes never end: give horizon= or gamma="
            )
    no_terminal = np.zeros(s_count, dtype=bool)
    given = _candidates(transitions, own, no_terminal, False, rewards, features, weights, perturbations, names)
    start = np.asarray(u.initial_state_dist, dtype=np.float64)
    return _model(env, _SEALS, transitions, start, no_terminal, given, prior, gamma, horizon, name)


def as_gymnasium_policy(policy: Any, model: Model, env: Any = None) -> Callable[..., int]:
    """The policy of `Model.solve`, `Model.candidate_policy` or `Session.plan` as a callable
    `obs -> action` for the environment the model came from. With a finite horizon the policy
    depends on the step too: the callable is `(obs, t) -> action`, t from 0. An observation
    that is not a state's index (seals' observation vectors) is looked up among the rows of
    `env`'s observation matrix."""
    actions = np.asarray(policy, dtype=np.int64)
    horizon = model.horizon
    states = model.num_states if horizon is None else model.num_states // (horizon + 1)
    if actions.shape != (model.num_states,):
        raise InvalidInputError(f"a policy of {actions.shape} actions for a model of {model.num_states} states")
    observations = getattr(getattr(env, "unwrapped", env), "observation_matrix", None)

    def state_of(obs: Any) -> int:
        o = np.asarray(obs)
        if o.ndim == 0:
            if not (np.issubdtype(o.dtype, np.integer) and 0 <= int(o) < states):
                raise InvalidInputError(f"the observation {obs!r} is not a state (0 to {states - 1})")
            return int(o)
        if observations is None:
            raise InvalidInputError("an observation vector: pass env= to look it up in its observation_matrix")
        matches = np.nonzero(np.all(np.asarray(observations) == o, axis=1))[0]
        if len(matches) != 1:
            raise InvalidInputError(f"the observation {o} is {len(matches)} states' (not one)")
        return int(matches[0])

    if horizon is None:
        return lambda obs: int(actions[state_of(obs)])

    def act(obs: Any, t: int) -> int:
        if not (isinstance(t, (int, np.integer)) and 0 <= t < horizon):
            raise InvalidInputError(f"step {t}: the model decides at steps 0 to {horizon - 1}")
        return int(actions[t * states + state_of(obs)])

    return act
