"""The paper's classic-control study: Mountain-Car and Acrobot with adversarial demonstrations.

Gymnasium environments with scripted energy-pumping experts (:mod:`.experts`), seeded
rollouts (:mod:`.rollouts`), expert and action-reversed adversarial demonstrations
(:mod:`.demos`), policy evaluation (:mod:`.evaluation`) and the sweep over the number of
adversarial demonstrations (:mod:`.study`).
"""

from teabot.classic.demos import DemoSet, adversarial_demos, demo_set, expert_demos
from teabot.classic.evaluation import accuracy, episode_returns, random_policy
from teabot.classic.rollouts import Episode, rollouts
from teabot.classic.study import ClassicStudy, iter_rows, run_study
from teabot.classic.tasks import TASKS, ClassicTask, Policy, get_task

__all__ = [
    "TASKS",
    "ClassicStudy",
    "ClassicTask",
    "DemoSet",
    "Episode",
    "Policy",
    "accuracy",
    "adversarial_demos",
    "demo_set",
    "episode_returns",
    "expert_demos",
    "get_task",
    "iter_rows",
    "random_policy",
    "rollouts",
    "run_study",
]
