"""The layout the Rerun viewer opens a recording with."""

from __future__ import annotations

import rerun.blueprint as rrb


def default_blueprint() -> rrb.Blueprint:
    """The layout the viewer opens with: the 3-D scene and the action log on the left; the
    camera, the task state and action lanes, joints and grippers, and the learner on the right."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(name="Scene", origin="world"),
                rrb.TextLogView(name="Action log", origin="action/log"),
                row_shares=[3, 1],
            ),
            rrb.Vertical(
                rrb.Spatial2DView(name="Camera", origin="camera"),
                rrb.StateTimelineView(name="Task state and action", origin="/", contents=["+ /action/current", "+ /state/bits/**"]),
                rrb.TimeSeriesView(name="Joints (rad) and grippers (m)", origin="robot"),
                rrb.Tabs(
                    rrb.BarChartView(name="Demonstration weights", origin="learner/weights"),
                    rrb.TextDocumentView(name="Learner", origin="learner/summary"),
                    rrb.TimeSeriesView(name="Water in the kettle and the cup (°C)", origin="state/temperature"),
                ),
                row_shares=[3, 2, 2, 2],
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
