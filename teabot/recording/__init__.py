"""Rerun recordings of episodes, one concept a module:

- :mod:`.recorder`: :class:`Recorder`, an observer of ``TeaEnv`` that writes one ``.rrd``;
- :mod:`.remote` and :mod:`.writer`: the recorder describes what to log, a writer process
  makes it with rerun-sdk (the physics' process never imports it);
- :mod:`.geometry`: the scene's geoms as Rerun archetypes;
- :mod:`.camera`: the offscreen camera, its frames drawn by the writer as they arrive;
- :mod:`.buffers`: samples kept and sent in column batches on the ``sim_time`` timeline;
- :mod:`.blueprint`: the viewer's default layout;
- :mod:`.reader`: what a recording holds, read back.

The names below are imported when first used (PEP 562), so that the writer process imports
only what it uses (:mod:`.remote`, :mod:`.blueprint`, :mod:`.closing`, and :mod:`.camera`
with MuJoCo when there is a camera).
"""

from __future__ import annotations

import importlib
from typing import Any

_HOMES = {
    "default_blueprint": "blueprint",
    "TIMELINE": "buffers", "JointBuffer": "buffers", "PoseBuffer": "buffers", "RateLimiter": "buffers",
    "ScalarBuffer": "buffers", "send_scalars": "buffers",
    "DeferredCamera": "camera", "jpeg_image": "camera", "make_renderer": "camera",
    "geometry_archetypes": "geometry", "visible_geoms": "geometry",
    "entity_values": "reader", "recording_properties": "reader", "recording_summary": "reader",
    "Recorder": "recorder",
    "RemoteStream": "remote", "WriterFault": "remote", "resolve": "remote", "rerun_call": "remote", "rr": "remote",
}

__all__ = sorted(_HOMES)


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_HOMES[name]}"), name)
