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


class _RegisterOnImport:
    """A ``sys.meta_path`` finder that registers the ids once Gymnasium has been imported, by
    whom ever: ``import teabot`` stays cheap (Gymnasium takes about a second to import, a second
    in which the ``teabot`` command could not yet handle a Ctrl-C) and ``gymnasium.make`` still
    finds ``teabot/Tea-v0`` after ``import teabot``, in either order of the imports."""

    def find_spec(self, fullname: str, path: object = None, target: object = None) -> object:
        if fullname != "gymnasium":
            return None
        import importlib.util
        import sys

        if self in sys.meta_path:
            sys.meta_path.remove(self)  # once; and the search below must not find this finder again
        spec = importlib.util.find_spec(fullname)
        loader = getattr(spec, "loader", None)
        if loader is None or not hasattr(loader, "exec_module"):
            return spec
        exec_module = loader.exec_module

        def exec_then_register(module: object) -> None:
            exec_module(module)
            register_envs()

        loader.exec_module = exec_then_register  # this spec's own loader (a fresh one per search)
        return spec


def register_when_imported() -> None:
    """Register the Gymnasium ids now if Gymnasium is imported, else as soon as it is (no import here)."""
    import sys

    if "gymnasium" in sys.modules:
        register_envs()
    elif not any(isinstance(finder, _RegisterOnImport) for finder in sys.meta_path):
        sys.meta_path.insert(0, _RegisterOnImport())
