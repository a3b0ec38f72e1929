"""The world: the tea scene composed from the MJCF files, its props (:mod:`teabot.props`, every
prop as an object that carries its own facts) and their layout, and
:class:`~teabot.world.env.TeaEnv`, which steps it.

- :mod:`.layout`: where the props stand, validated for every jitter;
- :mod:`.scene`: the composition with ``mujoco.MjSpec`` (arena + YuMi + props, grasp welds);
- :mod:`.env`: ``TeaEnv``, the scene stepped with its kettle, temperatures and stirring.
"""
