"""The tea props as objects that carry their own facts: names, sites, arm, place on the table.

The MJCF files in ``assets/props/`` are the source of the geometry; the constants here
repeat the few figures other code needs without a compiled model (and
``tests/test_scene_model.py`` checks that the two agree). Every prop file's frame has its
origin at the centre of the prop's base on the table, z up.

Grasp sites ``<prop>_grasp`` are the TCP target at grasp: z is the approach direction of
the gripper (pointing down, into the prop, for the top-down grasps used everywhere), x is
the direction in which the fingers close.
"""

from __future__ import annotations

from dataclasses import dataclass

XY = tuple[float, float]

N_SUGAR_CUBES = 3
SUGAR_CUBES: tuple[str, ...] = tuple(f"sugar_cube_{i}" for i in range(N_SUGAR_CUBES))

# Liquids: spheres named <prefix><index>, free bodies of their own (radii in m).
WATER_PREFIX, N_WATER, WATER_RADIUS = "water_", 32, 0.005
MILK_PREFIX, N_MILK, MILK_RADIUS = "milk_", 24, 0.004  # smaller: the jug's spout is narrower


@dataclass(frozen=True)
class Prop:
    """One layout entry: a prop file ``assets/props/<name>.xml`` and the facts code needs of it.

    ``name`` is the file, the layout entry and the prop's main free body; ``arm`` the arm(s)
    that work with it (``"lr"``: both); ``nominal`` its (x, y) position (m) on the table and
    ``footprint`` the radius (m) of the disc it occupies there (spouts, which overhang the gap
    towards the cup, left out); ``grasp``, ``inner``, ``spout`` its grasp site, the cylinder
    site of its inner volume and its spout site (``None``: it has none); ``liquid`` the name
    prefix of the particles it holds; ``spouted``: turned at layout so that its spout (+x of
    the file) points at the cup.
    """

    name: str
    arm: str
    nominal: XY
    footprint: float
    grasp: str | None = None
    inner: str | None = None
    spout: str | None = None
    liquid: str | None = None

    @property
    def spouted(self) -> bool:
        return self.spout is not None


# Cup in the middle for both arms; kettle and teabag on the right (-y), milk, sugar and
# spoon on the left (+y). Positions in m, world frame, table top z = 0.
CUP = Prop("cup", "lr", (0.40, 0.00), 0.042, inner="cup_inner")
KETTLE = Prop("kettle", "r", (0.36, -0.21), 0.070, grasp="kettle_grasp", inner="kettle_inner",
              spout="kettle_spout", liquid=WATER_PREFIX)
MILK_JUG = Prop("milk_jug", "l", (0.36, 0.20), 0.060, grasp="milk_jug_grasp", inner="milk_jug_inner",
                spout="milk_jug_spout", liquid=MILK_PREFIX)
SUGAR_BOWL = Prop("sugar_bowl", "l", (0.50, 0.14), 0.051, inner="sugar_bowl_inner")  # and the cubes
TEABAG = Prop("teabag", "r", (0.50, -0.12), 0.053, grasp="teabag_grasp")  # on its saucer
SPOON = Prop("spoon", "l", (0.29, 0.08), 0.035, grasp="spoon_grasp")  # in its holder

# The layout entries in file order (the order the scene attaches them and the jitter draws).
# Each file may hold several free bodies (the kettle and its water, the bowl and its cubes,
# ...), placed together.
PROPS: tuple[Prop, ...] = (CUP, KETTLE, MILK_JUG, SUGAR_BOWL, TEABAG, SPOON)
PROP_BY_NAME: dict[str, Prop] = {prop.name: prop for prop in PROPS}
PROP_FILES: tuple[str, ...] = tuple(PROP_BY_NAME)

# Which arm works with which prop: the right arm (-y side) pours water and drops the teabag,
# the left arm (+y side) pours milk, adds sugar and stirs; both reach the cup ("lr").
PROP_ARM: dict[str, str] = {
    **{prop.name: prop.arm for prop in PROPS},
    **{cube: SUGAR_BOWL.arm for cube in SUGAR_CUBES},
}

# Bodies a hand can hold; each has a site `<prop>_grasp` and, per hand, an inactive weld
# `grasp_{l,r}_<prop>` (activated by teabot.robot.grasp while both fingers pinch the prop).
# The order is the welds' order in the model.
GRASPABLE: tuple[str, ...] = (KETTLE.name, MILK_JUG.name, TEABAG.name, SPOON.name, *SUGAR_CUBES)

# Sites.
CUP_CENTER = "cup_center"  # centre of the cup's inner bottom
CUP_INNER = CUP.inner  # cylinder site: the cup's inner volume
KETTLE_INNER = KETTLE.inner  # cylinder site: the kettle's inner volume
KETTLE_SPOUT_INNER = "kettle_spout_inner"  # cylinder site: the inside of its spout
MILK_JUG_INNER = MILK_JUG.inner
KETTLE_SPOUT = KETTLE.spout  # spout exit, x along the outflow
MILK_JUG_SPOUT = MILK_JUG.spout
KETTLE_SWITCH = "kettle_switch"  # top face of the button, z = press direction (down)
SPOON_TIP = "spoon_tip"
SUGAR_BOWL_INNER = SUGAR_BOWL.inner


def grasp_site(prop: str) -> str:
    """The name of ``prop``'s grasp site (raises ``ValueError`` for a prop no hand can hold)."""
    if prop not in GRASPABLE:
        raise ValueError(f"{prop!r} is not graspable; graspable: {', '.join(GRASPABLE)}")
    return f"{prop}_grasp"


# The kettle's push button: a slide joint along the kettle's z, 0 at rest, negative pressed.
KETTLE_BUTTON_JOINT = "kettle_button"
KETTLE_BUTTON_TRAVEL = 0.008  # m, to the end stop
KETTLE_BUTTON_LATCH_DEPTH = 0.005  # m: pressed this deep, the kettle switches on

# Cup geometry (m), in the cup's frame.
CUP_INNER_RADIUS = 0.036
CUP_INNER_BOTTOM = 0.006  # z of the inner bottom (cup_center)
CUP_INNER_HEIGHT = 0.075  # inner bottom to rim
CUP_RIM_HEIGHT = CUP_INNER_BOTTOM + CUP_INNER_HEIGHT


# --- margins the arms keep from props they are not handling ---------------------------------


@dataclass(frozen=True)
class Obstacle:
    """A convex stand-in for a prop in the IK's collision rows: a geom of ``shape``
    (``"capsule"``, ``"cylinder"`` or ``"box"``, MuJoCo ``size``) at ``pos`` (turned by
    ``quat``, w x y z) in the frame of the scene body ``body``, which it follows. It encloses
    the part of the prop an arm could brush; the arm links keep :data:`PROP_MARGIN` from it,
    the grippers a third of that, unless the hand is handling the prop (reaching for it,
    holding it) or ``arms`` is False. A held container's stand-ins
    (:data:`HELD_STAND_INS`) keep :data:`HELD_MARGIN` from every obstacle."""

    body: str
    shape: str
    size: tuple[float, ...]
    pos: tuple[float, float, float]
    arms: bool = True  # False: only held objects keep a margin from it (the hands work inside it)
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)


IK_OBSTACLES: tuple[Obstacle, ...] = (
    # The spoon's handle above its holder (the spoon's frame is at its tip, 10 mm up).
    Obstacle(SPOON.name, "capsule", (0.008, 0.06), (0.0, 0.0, 0.125)),
    # The holder's tube (inner radius 9.5 mm, walls 3 mm, 0.08 m tall).
    Obstacle("spoon_holder", "capsule", (0.014, 0.03), (0.0, 0.0, 0.05)),
    # The sugar bowl (radius 0.049 m, walls 0.037 m tall).
    Obstacle(SUGAR_BOWL.name, "cylinder", (0.05, 0.019), (0.0, 0.0, 0.019)),
    # The cup (outer radius 0.040 m, the walls' corners 0.0408 m) up to 9 mm below its rim
    # (0.081 m): a held container's body keeps off it while its spout reaches over the rim
    # (the stand-ins of held containers leave the spouts out). Only held objects avoid it:
    # the fingers go below the rim to lower the teabag in.
    Obstacle(CUP.name, "cylinder", (0.042, 0.036), (0.0, 0.0, 0.036), arms=False),
)
PROP_MARGIN = 0.015  # m between an arm link and an obstacle it is not handling (grippers: a third)

# Stand-ins for held containers, in the container's frame (``body``: the prop), carried by
# the hand in the IK (:meth:`teabot.robot.motion.ik.DualArmIK.place_held`): the body of
# the container, base to lid, and its spout tube (a box along the tube, rising 35 deg), with
# 1-2 mm to spare; not the handle (the fingers are in it). Several per container: one body.
_SPOUT_RISE = (0.95372, 0.0, -0.30071, 0.0)  # the spout frames' euler="0 -0.61086524 0"
HELD_STAND_INS: tuple[Obstacle, ...] = (
    # Kettle: 12-gon walls to r 0.0456 m at the corners, the lid r 0.046 m up to z 0.089 m;
    # the spout's frame at (0.040, 0, 0.005), the tube x 0..0.07, |y| <= 0.0146, z -0.004..0.026 in it.
    Obstacle(KETTLE.name, "cylinder", (0.047, 0.045), (0.0, 0.0, 0.045)),
    Obstacle(KETTLE.name, "box", (0.036, 0.0155, 0.016), (0.0624, 0.0, 0.0341), quat=_SPOUT_RISE),
    # The switch at the back: foot, ledge and button, x -0.070..-0.040, |y| <= 0.015, z 0..0.085.
    Obstacle(KETTLE.name, "box", (0.0165, 0.016, 0.0435), (-0.055, 0.0, 0.0435)),
    # Jug: walls to r 0.0373 m at the corners, the lid r 0.038 m up to z 0.074 m; the spout's
    # frame at (0.032, 0, 0.005), the tube x 0..0.065, |y| <= 0.0125, z -0.004..0.023 in it.
    Obstacle(MILK_JUG.name, "cylinder", (0.039, 0.0375), (0.0, 0.0, 0.0375)),
    Obstacle(MILK_JUG.name, "box", (0.0335, 0.0135, 0.0145), (0.0532, 0.0, 0.0314), quat=_SPOUT_RISE),
)
# m a held container's stand-in keeps from the props' stand-ins, the other arm and the
# robot's body (not from the table: it is set down on it).
HELD_MARGIN = 0.01
