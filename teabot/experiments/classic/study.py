"""The sweep of section V-A: 0 ... 6 adversarial demonstrations among 6, three learners.

For every run seed the study draws disjoint environment seeds for the 6 demonstrations,
for held-out expert demonstrations (accuracy) and for the 20 evaluation episodes
(return), and an order in which demonstrations turn adversarial: with k adversarial the
first k in that order are the adversary's, so the sets for k = 0 ... 6 are nested and
share their initial states (common random numbers make the curves comparable).

Learners (named as in ``teabot learn``):

- ``rmaxent``: R-MaxEnt trusting M = 6 - k demonstrations, the number of correct ones.
  At k = 6 there is no correct demonstration and M = 0 is not a valid constraint, so it
  trusts M = 1 (the least it can): it then follows the single most self-consistent
  adversary.
- ``maxent``: maximum-entropy feature matching with every weight 1 (multinomial logistic
  regression on all state-action pairs).
- ``bc``: the paper's behaviour-cloning baseline (a neural network, Adam, 70/30 split).

The learners see states normalised by the observation box (``ClassicTask.normalise``);
the learned policies act greedily (most likely action), as ``learners.plan`` does.
"""

from __future__ import annotations

import time
from functools import lru_cache
from dataclasses import dataclass, field
from typing import Any, Iterator

import numpy as np

from teabot.experiments.classic.demo_sets import DemoSet, demo_set, expert_demos
from teabot.experiments.classic.evaluation import accuracy, episode_returns, random_policy
from teabot.experiments.classic.gym_tasks import ClassicTask, Policy, get_task

LEARNER_NAMES: tuple[str, ...] = ("rmaxent", "maxent", "bc")  # the default; also the peers and plug-ins
PEERS: tuple[str, ...] = ("ileed", "em", "segments", "itlm")
FEATURE_NAMES: tuple[str, ...] = ("onehot", "rbf")
KEY_COLUMNS: tuple[str, ...] = ("env", "learner", "n_adversarial", "seed")
COLUMNS: tuple[str, ...] = (  # results.csv: fit_seconds goes to timings.csv (results are the same bytes anywhere)
    *KEY_COLUMNS, "trusted_expert", "trusted_adversarial", "accuracy", "return_mean", "expert_return", "random_return",
)
TIMING_COLUMNS: tuple[str, ...] = (*KEY_COLUMNS, "fit_seconds")
# The L2 weight on lambda for R-MaxEnt and MaxEnt. The experts are deterministic sign rules,
# so the demonstrations are (nearly) separable and the paper's problem is unregularised; the
# learners' default 1e-2 blurs the decision boundary (MaxEnt on 6 expert Mountain-Car
# demonstrations, 5 seeds: return -167 at 1e-2, -149 at 1e-3, -134 at 1e-4).
DEFAULT_ALPHA = 1e-4


@dataclass(frozen=True)
class ClassicStudy:
    """What to run: one environment, ``seeds`` repetitions of the 0 ... n_demos sweep."""

    env: str
    seeds: int = 3
    features: str = "onehot"
    n_demos: int = 6
    n_heldout: int = 6
    n_eval_episodes: int = 20
    learners: tuple[str, ...] = LEARNER_NAMES
    alpha: float = DEFAULT_ALPHA
    n_adversarial: tuple[int, ...] = field(default=())  # empty: 0 ... n_demos

    def __post_init__(self) -> None:
        get_task(self.env)  # raises on an unknown environment
        from teabot.experiments.contestants import MAX_SEEDS

        if not 1 <= self.seeds <= MAX_SEEDS:
            raise ValueError(f"seeds must be in 1 ... {MAX_SEEDS}, got {self.seeds}")
        if self.features not in FEATURE_NAMES:
            raise ValueError(f"unknown features {self.features!r} (known: {', '.join(FEATURE_NAMES)})")
        for name in ("n_demos", "n_heldout", "n_eval_episodes"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not (np.isfinite(self.alpha) and self.alpha >= 0):
            raise ValueError(f"alpha must be a finite number >= 0, got {self.alpha}")
        from teabot.run.learning import is_plugin, load_plugin

        unknown = {name for name in self.learners if name not in LEARNER_NAMES + PEERS and not is_plugin(name)}
        if unknown or not self.learners:
            raise ValueError(f"unknown learners {sorted(unknown)} (known: {', '.join(LEARNER_NAMES + PEERS)}, "
                             "or module:callable)")
        for name in filter(is_plugin, self.learners):
            load_plugin(name)(n_actions=get_task(self.env).n_actions, n_trusted="auto", seed=0)
        if any(not 0 <= k <= self.n_demos for k in self.n_adversarial):
            raise ValueError(f"numbers of adversarial demonstrations must lie in 0 ... {self.n_demos}")

    @property
    def sweep(self) -> tuple[int, ...]:
        return self.n_adversarial or tuple(range(self.n_demos + 1))


def n_trusted(n_adversarial: int, n_demos: int) -> int:
    """R-MaxEnt's M: the number of correct demonstrations, at least 1."""
    return max(n_demos - n_adversarial, 1)


def make_learner(name: str, features: str, n_actions: int, n_trusted_demos: int, seed: int,
                 alpha: float = DEFAULT_ALPHA) -> Any:
    """An unfitted learner called ``name`` (see the module docstring), on the feature family
    ``features`` of :data:`FEATURE_NAMES` (built by :data:`teabot.run.learning.FEATURE_MAPS`)."""
    from teabot.run.learning import FEATURE_MAPS, build_learner, is_plugin, load_plugin

    if features not in FEATURE_NAMES:
        raise ValueError(f"unknown features {features!r} (known: {', '.join(FEATURE_NAMES)})")
    if is_plugin(name):
        return load_plugin(name)(n_actions=n_actions, n_trusted=n_trusted_demos, seed=seed)
    if name not in LEARNER_NAMES + PEERS:
        raise ValueError(f"unknown learner {name!r} (known: {', '.join(LEARNER_NAMES + PEERS)})")
    # R-MaxEnt's feature map is fitted once on all demonstrations: the solver solves exactly Fig. 2.
    options = {"rmaxent": {"alpha": alpha, "refit_features": False}, "bc": {}}.get(name, {"alpha": alpha})
    return build_learner(name, n_actions, lambda: FEATURE_MAPS[features](n_actions, seed),
                         n_trusted=n_trusted_demos, seed=seed, **options)


@dataclass(frozen=True)
class _SeedSetup:
    """Everything a run seed fixes: demonstration seeds, adversarial order, held-out data, references."""

    demo_seeds: np.ndarray
    adversarial_order: np.ndarray
    heldout_states: np.ndarray
    heldout_actions: np.ndarray
    eval_seeds: np.ndarray
    expert_return: float
    random_return: float

    def demos(self, task: ClassicTask, n_adversarial: int) -> DemoSet:
        mask = np.zeros(len(self.demo_seeds), dtype=bool)
        mask[self.adversarial_order[:n_adversarial]] = True
        return demo_set(task, self.demo_seeds, mask)


def _setup(task: ClassicTask, study: ClassicStudy, seed: int) -> _SeedSetup:
    rng = np.random.default_rng(seed)
    env_seeds = rng.choice(2**31 - 1, size=study.n_demos + study.n_heldout + study.n_eval_episodes, replace=False)
    demo_seeds, heldout_seeds, eval_seeds = np.split(env_seeds, [study.n_demos, study.n_demos + study.n_heldout])
    heldout = expert_demos(task, heldout_seeds)
    return _SeedSetup(
        demo_seeds=demo_seeds,
        adversarial_order=rng.permutation(study.n_demos),
        heldout_states=np.concatenate([e.states for e in heldout]),
        heldout_actions=np.concatenate([e.actions for e in heldout]),
        eval_seeds=eval_seeds,
        expert_return=float(episode_returns(task, task.expert, eval_seeds).mean()),
        random_return=float(episode_returns(task, random_policy(task.n_actions, seed), eval_seeds).mean()),
    )


def _greedy_policy(task: ClassicTask, learner: Any) -> Policy:
    """The learner's most likely action, on the normalised states it was fitted on."""
    from teabot.run.learning import greedy

    return lambda states: greedy(learner).predict(task.normalise(states))


def run_study(study: ClassicStudy) -> list[dict]:
    """All rows of ``results.csv`` (one per seed, number of adversarial demonstrations and learner)."""
    return list(iter_rows(study))


def iter_rows(study: ClassicStudy) -> Iterator[dict]:
    """The study's rows, one at a time (learners fitted and evaluated lazily, in this process)."""
    for cell in cells(study):
        yield from fit_cell(cell.args)


def cells(study: ClassicStudy) -> list:
    """One :class:`teabot.experiments.cells.Cell` per (seed, k, learner), in that order (that of ``results.csv``)."""
    from teabot.experiments.cells import Cell

    return [Cell(("fit", seed, k, name), (study, seed, k, name))
            for seed in range(study.seeds) for k in study.sweep for name in study.learners]


@lru_cache(maxsize=4)
def _seed_setup(study: ClassicStudy, seed: int) -> _SeedSetup:
    """A run seed's set-up, once per process: every k and learner of that seed shares it."""
    return _setup(get_task(study.env), study, seed)


def fit_cell(args: tuple) -> list[dict]:
    """A cell: one learner fitted on the seed's demonstrations with k adversarial, and evaluated."""
    study, seed, k, name = args
    task = get_task(study.env)
    setup = _seed_setup(study, seed)
    learner = make_learner(name, study.features, task.n_actions, n_trusted(k, study.n_demos), seed, study.alpha)
    return [{"env": study.env, "learner": name, "n_adversarial": k, "seed": seed,
             **_fit_and_evaluate(task, setup, setup.demos(task, k), learner)}]


def _fit_and_evaluate(task: ClassicTask, setup: _SeedSetup, demos: DemoSet, learner: Any) -> dict:
    """Fit ``learner`` on ``demos``; what it trusted, its accuracy, return and fit time."""
    started = time.perf_counter()
    learner.fit([(task.normalise(states), actions) for states, actions in demos.pairs()])
    fit_seconds = time.perf_counter() - started
    policy = _greedy_policy(task, learner)
    from teabot.run.learning import TRUST_THRESHOLD

    trusted = np.asarray(learner.weights_) > TRUST_THRESHOLD  # trusted: above the threshold
    return {
        "trusted_expert": int(np.sum(trusted & ~demos.adversarial)),
        "trusted_adversarial": int(np.sum(trusted & demos.adversarial)),
        "accuracy": accuracy(policy, setup.heldout_states, setup.heldout_actions),
        "return_mean": float(episode_returns(task, policy, setup.eval_seeds).mean()),
        "fit_seconds": fit_seconds,
        "expert_return": setup.expert_return,
        "random_return": setup.random_return,
    }


def summary(rows: list[dict]) -> str:
    """A text table: per number of adversarial demonstrations and learner, mean return, accuracy and trust."""
    learners = list(dict.fromkeys(row["learner"] for row in rows))
    seeds = len({row["seed"] for row in rows})
    lines = [
        f"{rows[0]['env']}, {seeds} seed(s): expert return {np.mean([r['expert_return'] for r in rows]):.1f}, "
        f"random return {np.mean([r['random_return'] for r in rows]):.1f}",
        "k_adv  " + "".join(f"{name:>30}" for name in learners),
        "       " + "".join(f"{'return  acc  trusted e/a':>30}" for _ in learners),
    ]
    for k in sorted({row["n_adversarial"] for row in rows}):
        cells = []
        for name in learners:
            group = [row for row in rows if row["learner"] == name and row["n_adversarial"] == k]
            cells.append(
                f"{np.mean([r['return_mean'] for r in group]):9.1f} {np.mean([r['accuracy'] for r in group]):5.2f}"
                f"  {np.mean([r['trusted_expert'] for r in group]):4.1f}/{np.mean([r['trusted_adversarial'] for r in group]):3.1f}"
            )
        lines.append(f"{k:5d}  " + "".join(f"{cell:>30}" for cell in cells))
    return "\n".join(lines)
