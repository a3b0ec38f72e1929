"""The paper's classic-control study: Mountain-Car and Acrobot with adversarial demonstrations.

Gymnasium environments (:mod:`.gym_tasks`) with scripted energy-pumping experts
(:mod:`.experts`), seeded rollouts (:mod:`.rollouts`), sets of expert and action-reversed
adversarial demonstrations (:mod:`.demo_sets`), policy evaluation (:mod:`.evaluation`),
the sweep over the number of adversarial demonstrations (:mod:`.study`), its figures
(:mod:`.plots`) and the ``teabot experiment classic`` command (:mod:`.command`). No
MuJoCo: this study uses the learners, not the embodiment.
"""

from teabot.experiments.classic.demo_sets import DemoSet, adversarial_demos, demo_set, expert_demos
from teabot.experiments.classic.evaluation import accuracy, episode_returns, random_policy
from teabot.experiments.classic.gym_tasks import TASKS, ClassicTask, Policy, get_task
from teabot.experiments.classic.rollouts import Rollout, rollouts
from teabot.experiments.classic.study import ClassicStudy, iter_rows, run_study

__all__ = [
    "TASKS", "ClassicStudy", "ClassicTask", "DemoSet", "Policy", "Rollout", "accuracy", "adversarial_demos",
    "demo_set", "episode_returns", "expert_demos", "get_task", "iter_rows", "random_policy", "rollouts", "run_study",
]
