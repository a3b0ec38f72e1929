"""A demonstration study: participants × trials, some of them adversarial, fully seeded.

:func:`plan_study` scripts every trial without executing it (a :class:`Trial`: the
actions, the motion noise, a simulator seed); :func:`generate_study` turns the plan
into symbolic demonstrations, whose states come from the transition model.
``teabot.sim_demos`` executes the same plan on the simulated robot instead.

Randomness is split into independent streams keyed by ``(seed, stream, participant,
trial)`` (``numpy.random.SeedSequence`` spawn keys), so that one trial's script does not
depend on how many participants, trials or adversaries the study has: turning a trial
adversarial changes only its mistake.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from tasks.adversaries import Adversary, adversary_count, assign_adversaries
from tasks.demonstration import Demonstration, steps_from
from tasks.participants import Participant, make_participants
from tasks.task import rollout

# The largest study generated: a limit, so that a typo (--trials 100000: 1.4 GB, 78 s) is an
# error at once, not a long silence; the learners' benchmarks tile studies beyond it.
MAX_DEMONSTRATIONS = 10_000
# The largest motion-noise factor of a study (and of teabot execute --noise): ten times the
# documented human. Beyond about 20 the primitives' waypoints leave the workspace and their
# speeds collapse (--noise 1e6 failed deep inside the motion layer, naming max_speed).
MAX_NOISE_SCALE = 10.0

# Spawn-key prefixes of the random streams.
_TRIAL_STREAM, _ADVERSARY_STREAM, _SIM_STREAM = 1, 2, 3


@dataclass(frozen=True)
class Trial:
    """One scripted trial, ready to be rolled out symbolically or executed in simulation.

    ``noise`` is the motion-noise scale for the primitives, ``seed`` the simulator seed
    (scene layout and primitive noise), ``label`` what the script intends
    (``"correct"`` or ``"adversarial"``), ``meta`` plain JSON for the demonstration file.
    """

    id: str
    participant: str
    actions: tuple[str, ...]
    noise: float
    seed: int
    label: str
    meta: Mapping[str, Any]


def _require_integer(name: str, value: Any, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")


def _stream(seed: int, *key: int) -> np.random.SeedSequence:
    return np.random.SeedSequence(seed, spawn_key=key)


@dataclass(frozen=True)
class StudyDesign:
    """The design of a study: ``participants × trials`` trials, ``adversarial`` of them wrong.

    Parameters
    ----------
    participants : how many (the paper's three first, see
        :func:`tasks.participants.make_participants`) or the participants themselves.
    trials : trials per participant.
    adversarial : a count ``0..D`` (int) or a fraction of ``D`` (float), ``D = participants × trials``.
    kind, spread : see :mod:`tasks.adversaries`.
    seed : a non-negative integer; the same design gives the same study.
    hesitation : if given, every participant's hesitation rate (per action) is this.
    missing : how many ingredients a ``missing`` adversary leaves out.
    noise : multiplies every participant's motion noise (0: clean motions).

    Every value is checked when the design is made, before anything is scripted.
    """

    participants: int | Sequence[Participant] = 3
    trials: int = 12
    adversarial: int | float = 0
    kind: str = "missing"
    spread: str = "random"
    seed: int = 0
    hesitation: float | None = None
    missing: int = 1
    noise: float = 1.0

    def __post_init__(self) -> None:
        _require_integer("trials", self.trials, minimum=1)
        _require_integer("seed", self.seed, minimum=0)
        if not 0.0 <= self.noise <= MAX_NOISE_SCALE:  # (a NaN fails too)
            raise ValueError(f"the noise scale must be within 0 ... {MAX_NOISE_SCALE:g}, got {self.noise}")
        if self.hesitation is not None and not 0.0 <= self.hesitation <= 1.0:
            raise ValueError(f"the hesitation rate is a probability per action in [0, 1], got {self.hesitation}")
        people = self.people  # checks the participants
        if len(people) * self.trials > MAX_DEMONSTRATIONS:
            raise ValueError(f"{len(people)} participants x {self.trials} trials = {len(people) * self.trials} "
                             f"demonstrations, more than the limit of {MAX_DEMONSTRATIONS}")
        if len({p.name for p in people}) != len(people):
            raise ValueError("participant names must be unique")
        self.mistakes()  # checks adversarial, kind, spread and missing

    @property
    def people(self) -> tuple[Participant, ...]:
        """The participants, with the hesitation override applied."""
        if isinstance(self.participants, int):
            people = make_participants(self.participants)
        else:
            people = tuple(self.participants)
            if not people:
                raise ValueError("a study needs at least one participant")
        if self.hesitation is None:
            return people
        return tuple(dataclasses.replace(p, hesitation=float(self.hesitation)) for p in people)

    def mistakes(self) -> dict[tuple[int, int], Adversary]:
        """Which ``(participant, trial)`` go wrong, and how (seeded, independent of the scripts)."""
        n_people = len(self.people)
        count = adversary_count(self.adversarial, n_people * self.trials)
        return assign_adversaries(
            n_people, self.trials, count, kind=self.kind, spread=self.spread, missing=self.missing,
            rng=np.random.default_rng(_stream(self.seed, _ADVERSARY_STREAM)),
        )

    def plan(self) -> list[Trial]:
        """Every trial, scripted, in participant-then-trial order (ids ``p1-t01`` …)."""
        mistakes = self.mistakes()
        width = max(2, len(str(self.trials)))
        return [
            _script_trial(person, p, t, f"{person.name}-t{t + 1:0{width}d}", mistakes.get((p, t)), self.seed, self.noise)
            for p, person in enumerate(self.people)
            for t in range(self.trials)
        ]


def plan_study(*args: Any, **design: Any) -> list[Trial]:
    """Script a study without executing it: ``StudyDesign(*args, **design).plan()``.

    Takes :class:`StudyDesign`'s parameters: ``participants=3, trials=12, adversarial=0,
    kind="missing", spread="random", seed=0, hesitation=None, missing=1, noise=1.0``.
    """
    return StudyDesign(*args, **design).plan()


def _script_trial(
    person: Participant, p: int, t: int, trial_id: str, mistake: Adversary | None, seed: int, noise: float
) -> Trial:
    script = person.script(
        np.random.default_rng(_stream(seed, _TRIAL_STREAM, p, t)),
        left_out=mistake.left_out if mistake else (),
        kettle_after_water=mistake is not None and mistake.kind == "cold",
    )
    sim_seed = int(_stream(seed, _SIM_STREAM, p, t).generate_state(1)[0])
    motion_noise = person.motion_noise * noise
    adversary = None
    if mistake:
        # Where the trial departs from its correct twin (the same trial scripted without the
        # mistake, from the same stream): the step tasks.mistakes labels a forgotten ingredient by.
        twin = person.script(np.random.default_rng(_stream(seed, _TRIAL_STREAM, p, t))).actions
        adversary = {**mistake.to_meta(),
                     "departs_at": next((i for i, (a, b) in enumerate(zip(script.actions, twin)) if a != b), None)}
    return Trial(
        id=trial_id,
        participant=person.name,
        actions=script.actions,
        noise=motion_noise,
        seed=sim_seed,
        label="adversarial" if mistake else "correct",
        meta={
            "trial": t + 1,
            "order": list(script.order),
            "adversary": adversary,
            "noise": motion_noise,
            "seed": sim_seed,
        },
    )


def symbolic_demonstration(trial: Trial) -> Demonstration:
    """The trial rolled out through the symbolic model (every action succeeds)."""
    states = rollout(trial.actions)
    return Demonstration(
        id=trial.id,
        participant=trial.participant,
        label=trial.label,
        source="symbolic",
        steps=steps_from(states[:-1], trial.actions),
        final_state=states[-1],
        meta=dict(trial.meta),
    )


def generate_study(*args: Any, **design: Any) -> list[Demonstration]:
    """The symbolic demonstrations of a study (the parameters of :class:`StudyDesign`)."""
    return [symbolic_demonstration(trial) for trial in plan_study(*args, **design)]
