"""The learners the tea studies compare, by name, and plug-ins (``module:callable``).

A study generates a study with k wrong demonstrations of D and asks ``make(k, seed)`` for a
fresh learner. Names: ``rmaxent`` (the default, M = D − k given), ``rmaxent-auto`` (M not
given), ``rmaxent-paper`` / ``rmaxent-paper-auto`` (the paper's Fig. 2 set-up: TPG features,
every step counted), ``maxent`` / ``maxent-paper`` (w ≡ 1), ``bc`` (the MLP), and the peers
``ileed``, ``em`` and ``itlm`` (these two given M = D − k) and ``segments``
(:mod:`teabot.run.learning`); a plug-in is given M = D − k too (``docs/learners.md``).
"""

from __future__ import annotations

from typing import Any, Callable

from teabot.learner_names import CONTESTANTS

# The most seeds a study sweeps: a limit so that a typo (--seeds 100000) is an error, not days of work.
MAX_SEEDS = 1000


def check_contestant(name: str) -> None:
    """``ValueError`` unless ``name`` is a contestant or a plug-in that loads and builds a learner."""
    from teabot.run.learning import is_plugin, make_learner

    if is_plugin(name):
        make_learner(name, n_trusted="auto", seed=0)  # imports it, calls it once, checks what it returns
    elif name not in CONTESTANTS:
        raise ValueError(f"unknown learner {name!r}; known: {', '.join(CONTESTANTS)}, or module:callable")


def contestant(name: str, n_demos: int) -> Callable[[int, int], Any]:
    """``make(k, seed)``: a fresh learner ``name`` for a study of ``n_demos`` with k wrong."""
    from teabot.run.learning import make_learner

    check_contestant(name)
    base, _, variant = name.partition("-")
    features = "tpg" if "paper" in variant else "precedence"
    given_m = "auto" not in variant

    def make(k: int, seed: int) -> Any:
        n_trusted = max(n_demos - k, 1) if given_m else "auto"  # M = 0 is no problem to solve
        if ":" in name:
            return make_learner(name, n_trusted=n_trusted, seed=seed)
        return make_learner(base, n_trusted=n_trusted, seed=seed, features=features)

    return make
