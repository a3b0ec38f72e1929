"""Rerun recordings of episodes, one concept a module:

- :mod:`.recorder`: :class:`Recorder`, an observer of ``TeaEnv`` that writes one ``.rrd``;
- :mod:`.geometry`: the scene's geoms as Rerun archetypes;
- :mod:`.camera`: the offscreen camera, its frames drawn when the recording closes;
- :mod:`.buffers`: samples kept and sent in column batches on the ``sim_time`` timeline;
- :mod:`.blueprint`: the viewer's default layout;
- :mod:`.reader`: what a recording holds, read back.
"""

from teabot.recording.blueprint import default_blueprint
from teabot.recording.buffers import TIMELINE, JointBuffer, PoseBuffer, RateLimiter, ScalarBuffer, send_scalars
from teabot.recording.camera import DeferredCamera, jpeg_image, make_renderer
from teabot.recording.geometry import geometry_archetypes, visible_geoms
from teabot.recording.reader import entity_values, recording_properties, recording_summary
from teabot.recording.recorder import Recorder

__all__ = [
    "TIMELINE", "DeferredCamera", "JointBuffer", "PoseBuffer", "RateLimiter", "Recorder", "ScalarBuffer",
    "default_blueprint", "entity_values", "geometry_archetypes", "jpeg_image", "make_renderer", "recording_properties", "recording_summary",
    "send_scalars", "visible_geoms",
]
