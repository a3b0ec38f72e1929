"""The layout the Rerun viewer opens a recording with."""

from __future__ import annotations

import rerun.blueprint as rrb


def default_blueprint(learner: bool = True) -> rrb.Blueprint:
    """The layout the viewer opens with: the 3-D scene (contacts, TCP trails, the camera's
    pinhole) and the logs on the left; the camera, the lanes (task state, action, grasp welds,
    the kettle), the motion plots (joints, grippers, tracking error, finger forces) and the
    decisions and learner on the right. ``learner=False`` (a demonstration, which no learner
    has seen) leaves the learner's and the policy's tabs out."""
    decisions: list[rrb.View] = []
    if learner:
        decisions = [
            rrb.BarChartView(name="π(a | s) at the last decision", origin="decisions/policy"),
            rrb.TimeSeriesView(name="π(a | s) over time", origin="decisions/pi"),
            rrb.TextDocumentView(name="Plan", origin="decisions/plan"),
            rrb.Spatial2DView(name="Demonstration weights", origin="learner/weight_bars"),
            rrb.TextDocumentView(name="Demonstrations", origin="learner/summary"),
            rrb.GraphView(name="Task the trusted agree on", origin="learner/task_graph"),
            rrb.GraphView(name="Edges the flagged broke", origin="learner/broken_edges"),
            rrb.TextDocumentView(name="Who broke which edge", origin="learner/broken_edges/who"),
        ]
    details = [
        rrb.TimeSeriesView(name="Liquid in the cup (%)", origin="state/cup_liquid"),
        rrb.TimeSeriesView(name="Stirring (turns)", origin="state/stirring"),
        rrb.TimeSeriesView(name="Water in the kettle and the cup (°C)", origin="state/temperature"),
    ]
    lanes = ["+ /action/current", "+ /state/bits/**", "+ /state/kettle/**", "+ /grasp/**"]
    if learner:
        lanes.insert(1, "+ /decisions/chosen")
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(name="Scene", origin="world"),
                rrb.TextLogView(name="Action and decision log", origin="/", contents=["+ /action/log", "+ /decisions/log"]),
                row_shares=[3, 1],
            ),
            rrb.Vertical(
                rrb.Spatial2DView(name="Camera", origin="world/camera"),
                rrb.StateTimelineView(name="Task state, action and grasps", origin="/", contents=lanes),
                rrb.Tabs(
                    rrb.TimeSeriesView(name="Joints (rad)", origin="robot/joints"),
                    rrb.TimeSeriesView(name="Grippers (m)", origin="robot/gripper_opening"),
                    rrb.TimeSeriesView(name="Tracking error (rad)", origin="robot/tracking_error"),
                    rrb.TimeSeriesView(name="Finger forces (N)", origin="contacts/finger_force"),
                ),
                rrb.Tabs(*decisions, *details),
                row_shares=[3, 2, 2, 2],
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
