"""Faults in mid-action, and what the closed loop makes of them (issue #18).

Each test injects one fault into an episode on the physics — a prop where an arm brushes
it, a container taken out of the hand mid-pour, a grasp that slips — and checks that the
loop either makes tea by retrying or stops with an honest reason: after every outcome
that is not ``stuck`` the robot is free (both arms in the work pose, nothing held, no arm
in a forbidden contact), no two consecutive actions fail on the same contact, and MuJoCo
reports no warnings. The fault injectors act on the physics as a person would (a hand
that takes the jug and sets it down, fingers that open); they are test code, not the
robot's.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import teabot.primitives as primitives
from teabot.primitives import pour
from tasks.task import ACTION_BIT
from teabot import TeaEnv, robot
from teabot.primitives.outcome import STUCK, Outcome
from teabot.primitives.hand import WORK_POSE_TOLERANCE, body_pose, upright_tilt
from teabot.robot import grasp
from teabot.robot.motion.collisions import CollisionMonitor
from teabot.run.closed_loop import ClosedLoopExecutor
from teabot.props import GRASPABLE, MILK_JUG, MILK_PREFIX, SUGAR_CUBES
from teabot.state.readout import particle_bodies

RUN_ORDER = ("switch_kettle", "add_water", "add_milk", "add_sugar", "add_teabag", "stir")


def first_missing(order):
    def policy(state):
        return next(action for action in order if not state[ACTION_BIT[action]])

    return policy


def warnings(env: TeaEnv) -> int:
    return int(sum(int(w.number) for w in env.data.warning))


def free_robot_problems(env: TeaEnv) -> list[str]:
    """What keeps the robot from starting the next action: an arm away from "work", a weld
    still active, an arm in a forbidden contact."""
    problems = []
    arms = {arm: robot.ArmIndex.from_model(env.model, arm) for arm in robot.ARMS}
    for arm, index in arms.items():
        if np.max(np.abs(env.data.qpos[index.qpos] - robot.pose("work", arm))) > WORK_POSE_TOLERANCE:
            problems.append(f"arm {arm} not in the work pose")
        problems += [f"{arm} holds {prop}" for prop in GRASPABLE if grasp.is_held(env.model, env.data, arm, prop)]
    if CollisionMonitor(env.model).in_collision(env.data):
        problems.append("an arm is in a forbidden contact")
    return problems


def run_checked(env: TeaEnv, order=RUN_ORDER):
    """The closed loop, the robot checked free after every outcome that is not stuck."""
    after: list[tuple[str, Outcome, list[str]]] = []

    def on_step(step):
        after.append((step.action, step.outcome, [] if step.outcome.reason == STUCK else free_robot_problems(env)))

    episode = ClosedLoopExecutor(first_missing(order)).run(env, on_step=on_step)
    for action, outcome, problems in after:
        assert not problems, f"after {action} ({outcome.reason}, {outcome.detail}): {problems}"
    failed = [step.outcome for step in episode.steps]
    for a, b in zip(failed, failed[1:]):
        assert a.ok or b.ok or a.detail is None or a.detail != b.detail, f"two failures on the same contact: {a.detail}"
    assert warnings(env) == 0
    if not episode.success:  # an honest stop: a reason, and not a collision loop
        assert episode.stop_reason.startswith(("gave up", "stuck")), episode.stop_reason
        assert "(collision)" not in episode.stop_reason, episode.stop_reason
    return episode


def run_with_fault(seed: int, make_fault):
    """The checked closed loop on ``TeaEnv(seed)`` with the observer ``make_fault(env)`` in it;
    the episode, once the fault has struck."""
    env = TeaEnv(seed=seed)
    fault = make_fault(env)
    env.add_observer(fault)
    episode = run_checked(env)
    assert fault.done
    return episode


def test_an_arm_brushing_the_spoon_mid_pour_backs_out_and_the_episode_goes_on(monkeypatch):
    # The IK's prop margins taken away and the left arm's pour heading turned to 120 deg,
    # the spoon stands where link 5's swept path dips deepest into it among the layouts
    # the scene accepts (its handle about 1 cm inside the path, the same on MuJoCo 4.1 and
    # 4.2): a brush that does not hang on a millimetre of trajectory. Recovery leaves that
    # contact (a motion that starts in it is not stopped by it), tilts the jug back, sets it
    # down and goes home: the next action starts, and none fails on that contact again.
    monkeypatch.setattr("teabot.primitives.robot.IK_OBSTACLES", ())  # the motion layer is built with them
    monkeypatch.setitem(pour.POUR_HEADING, "l", math.radians(120.0))
    env = TeaEnv(seed=25, jitter=0.0, positions={"spoon": (0.25, 0.19)})
    episode = run_checked(env)
    milk = next(step.outcome for step in episode.steps if step.action == "add_milk")
    assert milk.reason == "collision" and "yumi_link_5_l" in milk.detail and "spoon" in milk.detail
    later = episode.steps[[s.outcome for s in episode.steps].index(milk) + 1 :]
    assert later and later[0].outcome.ok, "the action after the collision could not start"
    assert not any(s.outcome.detail and "yumi_link_5_l" in s.outcome.detail for s in later)
    jug = body_pose(env, MILK_JUG.name)
    assert upright_tilt(jug) < np.radians(8.0) and jug.translation()[2] < 0.01  # standing on the table


def test_the_spoon_in_the_pours_path_is_kept_clear_of():
    # The spoon (in its holder) moved 2 cm nearer the jug's pour: the pour keeps its margin
    # (before the margins the arm knocked it and stir could not take it any more).
    env = TeaEnv(seed=0, positions={"spoon": (0.31, 0.10)}, jitter=0.0)
    episode = run_checked(env)
    assert episode.success, episode.stop_reason


class TakeTheJugMidPour:
    """Once the jug is tilted past ``tilt`` in the hand, a person takes it out of the hand
    (the grasp weld off) and sets it back down where it stood, upright, its milk with it."""

    def __init__(self, env: TeaEnv, tilt_deg: float = 45.0) -> None:
        self.tilt = np.radians(tilt_deg)
        self.place = body_pose(env, MILK_JUG.name)
        self.done = False
        self.bodies = [env.model.body(MILK_JUG.name).id, *particle_bodies(env.model, MILK_PREFIX)]

    def __call__(self, env: TeaEnv) -> None:
        if self.done or not grasp.is_held(env.model, env.data, "l", MILK_JUG.name):
            return
        now = body_pose(env, MILK_JUG.name)
        if upright_tilt(now) < self.tilt:
            return
        self.done = True
        env.grasps.release(env.data, "l", MILK_JUG.name)
        move = self.place @ now.inverse()
        for body in self.bodies:
            joint = int(env.model.body_jntadr[body])
            q, v = int(env.model.jnt_qposadr[joint]), int(env.model.jnt_dofadr[joint])
            position = env.data.qpos[q : q + 3]
            if body != self.bodies[0] and np.linalg.norm(position[:2] - now.translation()[:2]) > 0.08:
                continue  # a particle already poured out stays where it is
            pose = move @ body_pose(env, env.model.body(body).name)
            env.data.qpos[q : q + 3] = pose.translation()
            env.data.qpos[q + 3 : q + 7] = pose.rotation().wxyz
            env.data.qvel[v : v + 6] = 0.0
        mujoco.mj_forward(env.model, env.data)


def test_a_jug_taken_out_of_the_hand_mid_pour_is_poured_again():
    episode = run_with_fault(3, TakeTheJugMidPour)
    milk = [step.outcome for step in episode.steps if step.action == "add_milk"]
    assert milk[0].reason == "grasp_lost"
    assert episode.success, episode.stop_reason


class SlipOnce:
    """The first time the left hand has carried a sugar cube ``rise`` up, the grasp slips:
    the weld lets go and the fingers open (the cube falls back)."""

    def __init__(self, env: TeaEnv, rise: float = 0.03) -> None:
        self.rise, self.start, self.done = rise, None, False
        self.gripper = robot.ArmIndex.from_model(env.model, "l").gripper_actuator

    def __call__(self, env: TeaEnv) -> None:
        if self.done:
            return
        held = [c for c in SUGAR_CUBES if grasp.is_held(env.model, env.data, "l", c)]
        if not held:
            return
        z = env.data.body(held[0]).xpos[2]
        self.start = z if self.start is None else self.start
        if z - self.start > self.rise:
            self.done = True
            env.grasps.release(env.data, "l", held[0])
            env.data.ctrl[self.gripper] = robot.GRIPPER_MAX_GAP


def test_a_slipping_sugar_cube_is_taken_again():
    episode = run_with_fault(1, SlipOnce)
    sugar = [step for step in episode.steps if step.action == "add_sugar"]
    assert sugar[0].outcome.reason == "grasp_lost" and sugar[-1].outcome.ok
    assert episode.success, episode.stop_reason


def test_a_retry_draws_another_approach():
    # After a failure, the same action from the same state takes another sugar cube.
    from teabot.primitives.drop import sugar_cube_to_take

    env = TeaEnv(seed=0)
    assert sugar_cube_to_take(env, 0) != sugar_cube_to_take(env, 1) != sugar_cube_to_take(env, 2)
    motion = primitives.Robot(env).motion_for_action()
    hand = primitives.Hand(env, motion, "l", primitives.as_noise(None, env.rng), variant=1)
    assert hand.vary(1.0) == 1.0 and primitives.Hand(env, hand.motion, "l", hand.noise).vary(1.0) == 0.0


@pytest.mark.parametrize("stuck_at", [1, 2])
def test_a_stuck_outcome_ends_the_loop_at_once(stuck_at):
    class StuckEnv:
        def __init__(self):
            self.calls = 0

        def state(self):
            return (0,) * 6

        def water_temperature(self):
            return None

        def execute(self, action, noise=None):
            self.calls += 1
            if self.calls < stuck_at:
                return Outcome(False, "collision", (0,) * 6, (0,) * 6, 1.0, "a touches b")
            return Outcome(False, STUCK, (0,) * 6, (0,) * 6, 1.0, "after collision: a touches b, in contact: a touches b")

    env = StuckEnv()
    episode = ClosedLoopExecutor(first_missing(RUN_ORDER), max_attempts=3).run(env)
    assert env.calls == stuck_at and not episode.success
    assert episode.stop_reason.startswith("stuck") and "a touches b" in episode.stop_reason
