"""Rerun recordings of episodes: written by :class:`~teabot.recording.recorder.Recorder`."""

from teabot.recording.recorder import *  # noqa: F401,F403
