"""Where the MJCF files are: the checkout's ``assets/`` beside the package, else where a wheel
put them (``<prefix>/share/teabot/assets``, see pyproject.toml).

A leaf that the scene and the robot's model read; ``teabot.ASSETS`` re-exports it.
"""

from __future__ import annotations

import sys
from pathlib import Path


def find_assets() -> Path:
    """The folder that holds ``yumi.xml`` and ``props/``: the checkout's, else the wheel's."""
    checkout = Path(__file__).resolve().parent.parent / "assets"
    if (checkout / "yumi.xml").is_file():
        return checkout
    return Path(sys.prefix) / "share" / "teabot" / "assets"


ASSETS: Path = find_assets()
