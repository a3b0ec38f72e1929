"""teabot: the embodiment — a simulated ABB YuMi that makes tea in MuJoCo."""

from __future__ import annotations

from typing import Any

__all__ = ["TeaEnv"]


def __getattr__(name: str) -> Any:
    # Import MuJoCo lazily so that `teabot learn` and friends start fast.
    if name == "TeaEnv":
        from teabot.env import TeaEnv

        return TeaEnv
    raise AttributeError(f"module 'teabot' has no attribute {name!r}")
