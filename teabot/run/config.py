"""One ``teabot run``, as :func:`teabot.run.pipeline.run_tea` takes it: :class:`RunConfig`,
validated when it is made (:class:`ConfigError` names the bad field)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tasks import KINDS, SOURCES, SPREADS


class ConfigError(ValueError):
    """A bad :class:`RunConfig` field: ``field`` names it, ``problem`` says what is wrong with it."""

    def __init__(self, field: str, problem: str) -> None:
        super().__init__(f"{field} {problem}")
        self.field = field
        self.problem = problem


@dataclass(frozen=True)
class RunConfig:
    """One run. ``adversarial=None`` is a third of the ``participants × trials`` demonstrations;
    ``trusted=None`` is R-MaxEnt's M = D − K (``"auto"`` estimates it); ``out=None`` writes no
    files. An impossible value raises :class:`ConfigError` (a ``ValueError``) naming the field."""

    seed: int = 0
    participants: int = 3
    trials: int = 12
    adversarial: int | None = None
    kind: str = "missing"
    spread: str = "random"
    learner: str = "rmaxent"
    trusted: int | str | None = None
    source: str = "symbolic"
    max_attempts: int = 3
    out: Path | None = None
    record: bool = True

    def __post_init__(self) -> None:
        from teabot.run.learning import LEARNERS, TAKES_M, is_plugin, make_learner  # noqa: PLC0415 - loaded for a run

        if self.seed < 0:
            raise ConfigError("seed", f"must be >= 0, got {self.seed}")
        for name in ("participants", "trials", "max_attempts"):
            if getattr(self, name) < 1:
                raise ConfigError(name, f"must be >= 1, got {getattr(self, name)}")
        if is_plugin(self.learner):
            try:
                make_learner(self.learner, n_trusted="auto", seed=0)  # imports it, calls it once, checks the result
            except ValueError as exc:
                raise ConfigError("learner", str(exc)) from None
        for name, known in (("kind", KINDS), ("spread", SPREADS), ("source", SOURCES),
                            ("learner", LEARNERS if not is_plugin(self.learner) else (self.learner,))):
            if getattr(self, name) not in known:
                raise ConfigError(name, f"must be one of {', '.join(known)}, got {getattr(self, name)!r}")
        n_demos = self.participants * self.trials
        adversarial = round(n_demos / 3) if self.adversarial is None else self.adversarial
        if not 0 <= adversarial <= n_demos:
            raise ConfigError("adversarial", f"{adversarial}: the study has {n_demos} demonstrations, K must be in 0..{n_demos}")
        object.__setattr__(self, "adversarial", adversarial)
        if self.trusted is None:
            object.__setattr__(self, "trusted", max(n_demos - adversarial, 1))
        elif self.learner not in TAKES_M and not is_plugin(self.learner):
            raise ConfigError("trusted", f"is for the learners given M ({', '.join(TAKES_M)}, plug-ins); "
                                         f"the {self.learner} learner weighs the demonstrations itself")
        elif self.trusted != "auto" and not (isinstance(self.trusted, int) and 1 <= self.trusted <= n_demos):
            raise ConfigError("trusted", f"{self.trusted}: must be in 1..{n_demos} (the number of demonstrations)")

    @property
    def n_demos(self) -> int:
        return self.participants * self.trials
