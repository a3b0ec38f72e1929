"""Running the robot on the task: what ties the learner, the task and the embodiment.

- :mod:`.execution`: one action executed with its listener told (the loop every runner shares);
- :mod:`.closed_loop`: a policy executed closed-loop until the tea is made;
- :mod:`.sim_demonstrations`: the ``sim`` source: scripted trials performed by the robot;
- :mod:`.learning`: demonstrations in, a learner, a policy and a plan out;
- :mod:`.config`: one run's configuration (:class:`~teabot.run.config.RunConfig`), validated;
- :mod:`.pipeline`: ``teabot run`` as a function (:func:`~teabot.run.pipeline.run_tea`) and its report;
- :mod:`.output`: files written atomically; :mod:`.interrupts`: SIGTERM handled like Ctrl-C.
"""
