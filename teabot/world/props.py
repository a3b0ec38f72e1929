"""Names and dimensions of the tea props that code outside the scene relies on.

The MJCF files in ``assets/props/`` are the source of the geometry; the constants here
repeat the few figures other code needs without a compiled model (and
``tests/test_scene_model.py`` checks that the two agree). Every prop file's frame has its
origin at the centre of the prop's base on the table, z up.

Grasp sites ``<prop>_grasp`` are the TCP target at grasp: z is the approach direction of
the gripper (pointing down, into the prop, for the top-down grasps used everywhere), x is
the direction in which the fingers close.
"""

from __future__ import annotations

# The layout entries: one MJCF file per entry (assets/props/<entry>.xml). Each file may hold
# several free bodies (the kettle and its water, the bowl and its cubes, ...), placed together.
PROP_FILES: tuple[str, ...] = ("cup", "kettle", "milk_jug", "sugar_bowl", "teabag", "spoon")

N_SUGAR_CUBES = 3
SUGAR_CUBES: tuple[str, ...] = tuple(f"sugar_cube_{i}" for i in range(N_SUGAR_CUBES))

# Which arm works with which prop: the right arm (-y side) pours water and drops the teabag,
# the left arm (+y side) pours milk, adds sugar and stirs; both reach the cup ("lr").
PROP_ARM: dict[str, str] = {
    "kettle": "r",
    "teabag": "r",
    "milk_jug": "l",
    "sugar_bowl": "l",
    **{cube: "l" for cube in SUGAR_CUBES},
    "spoon": "l",
    "cup": "lr",
}

# Bodies a hand can hold; each has a site `<prop>_grasp` and, per hand, an inactive weld
# `grasp_{l,r}_<prop>` (activated by teabot.robot.grasp while both fingers pinch the prop).
GRASPABLE: tuple[str, ...] = ("kettle", "milk_jug", "teabag", "spoon", *SUGAR_CUBES)
HAND_BODY: dict[str, str] = {"l": "gripper_l_base", "r": "gripper_r_base"}

# Sites.
CUP_CENTER = "cup_center"  # centre of the cup's inner bottom
CUP_INNER = "cup_inner"  # cylinder site: the cup's inner volume
KETTLE_INNER = "kettle_inner"  # cylinder site: the kettle's inner volume
KETTLE_SPOUT_INNER = "kettle_spout_inner"  # cylinder site: the inside of its spout
MILK_JUG_INNER = "milk_jug_inner"
KETTLE_SPOUT = "kettle_spout"  # spout exit, x along the outflow
MILK_JUG_SPOUT = "milk_jug_spout"
KETTLE_SWITCH = "kettle_switch"  # top face of the button, z = press direction (down)
SPOON_TIP = "spoon_tip"


def grasp_site(prop: str) -> str:
    """The name of ``prop``'s grasp site (raises ``ValueError`` for a prop no hand can hold)."""
    if prop not in GRASPABLE:
        raise ValueError(f"{prop!r} is not graspable; graspable: {', '.join(GRASPABLE)}")
    return f"{prop}_grasp"


# The kettle's push button: a slide joint along the kettle's z, 0 at rest, negative pressed.
KETTLE_BUTTON_JOINT = "kettle_button"
KETTLE_BUTTON_TRAVEL = 0.008  # m, to the end stop
KETTLE_BUTTON_LATCH_DEPTH = 0.005  # m: pressed this deep, the kettle switches on

# Liquids: spheres named <prefix><index>, free bodies of their own (radii in m).
WATER_PREFIX, N_WATER, WATER_RADIUS = "water_", 32, 0.005
MILK_PREFIX, N_MILK, MILK_RADIUS = "milk_", 24, 0.004  # smaller: the jug's spout is narrower

# Cup geometry (m), in the cup's frame.
CUP_INNER_RADIUS = 0.036
CUP_INNER_BOTTOM = 0.006  # z of the inner bottom (cup_center)
CUP_INNER_HEIGHT = 0.075  # inner bottom to rim
CUP_RIM_HEIGHT = CUP_INNER_BOTTOM + CUP_INNER_HEIGHT
