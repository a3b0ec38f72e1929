"""The props' facts live in :mod:`teabot.props`, a leaf below the world and the state (which both
read them); this name re-exports them for the importers not yet moved (the primitives)."""

from teabot.props import *  # noqa: F401,F403 - the same objects under their old module name
