"""The tea task where robot-learning code expects it: dm_env and Gymnasium environments, Minari datasets.

Two levels of the same task over one :class:`teabot.TeaEnv` each (no second simulator):

* task level — an action is one of the seven primitives, performed by the robot
  (``teabot/Tea-v0``, :func:`teabot.envs.dm.task_environment`);
* control level — an action is the servo interface the primitives use, one control tick
  (``teabot/TeaControl-v0``, :func:`teabot.envs.dm.control_environment`).

Modules: ``judge`` (reward and termination from the task's rules), ``observe`` (what is
observed), ``hand`` (the grasp welds at the control level), ``dm`` (dm_control Physics and
Tasks), ``gym_envs`` (Gymnasium), ``scripted`` (servo commands recorded off the primitives),
``minari_export`` (datasets). Importing this package imports nothing heavy: registration
names entry points only.
"""

from __future__ import annotations

ENV_IDS: dict[str, str] = {
    "teabot/Tea-v0": "teabot.envs.gym_envs:TeaGymEnv",
    "teabot/TeaControl-v0": "teabot.envs.gym_envs:TeaControlGymEnv",
}


def register_envs() -> None:
    """Register the Gymnasium ids (entry-point strings: MuJoCo loads only at ``gym.make``)."""
    try:
        import gymnasium
    except ImportError:  # gymnasium is a dependency; a broken install should not break `import teabot`
        return
    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point, disable_env_checker=False)
