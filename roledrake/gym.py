"""A Gymnasium environment on roledrake's diagram,
``roledrake/RoleAllocation-v0``.

The agent is the role allocator. The environment builds the same diagram
as ``roledrake run`` once, with an allocator whose role the agent sets
(:class:`~roledrake.systems.external_role.ExternalRole`, named through
``allocator.kind`` like any user allocator), and steps it one learning
period (``learning.period``, 10 ms) at a time:

* action: alpha_1, a ``Box([0.1], [1])`` (``action_space="continuous"``)
  or an index into ``learning.actions`` (``"discrete"``); ``step`` refuses
  with a ValueError any action its space does not contain (docs/guide/rl.md);
* observation (float32): the features |f_h| (N, >= 0), d|f_h|/dt (N/s),
  the position feature (m, >= 0: the path left to the target, or the
  distance from the start, as ``fuzzy.position_feature`` says), |xdd_d|
  (m/s^2, >= 0), then the current alpha_1 in [0.1, 1];
* reward: the paper's per-period reward, minus the increase of the
  running cost (OES) over the step;
* ``terminated`` at the target (settled there, or ``task.max_dwell``
  after arriving; or when the loop stops on a fault, with
  ``info["status"]`` saying why), ``truncated`` at ``task.time_limit``;
* ``info``: ``status``, ``oes`` (the running cost), and the episode's
  figures so far under their names in episodes.csv: ``thf_N_s`` (N s),
  ``tjerk_m_s2`` (m/s^2), ``overshoot_m`` (m) and ``time_outside_s``
  (s).

``reset(seed=s)`` reproduces exactly; without a seed the next episode of
the current seed follows. ``reset`` reuses the built diagram. Under
``gymnasium.vector.AsyncVectorEnv`` use ``context="spawn"`` (each worker
imports pydrake afresh; tested). docs/guide/rl.md has a training example.
"""

from __future__ import annotations

from typing import Optional, Sequence

import gymnasium
import numpy as np
from gymnasium import spaces

from roledrake.config import MIN_HUMAN_ROLE, load_scenario
from roledrake.output.results import column
from roledrake.runner import STATUS_REACHED, STATUS_TIME_LIMIT, EpisodeRunner
from roledrake.systems.metrics import TOTAL_NAMES

ENV_ID = "roledrake/RoleAllocation-v0"
EXTERNAL_ROLE = "roledrake.systems.external_role:make"


class RoleAllocationEnv(gymnasium.Env):
    """The role-allocation loop as a Gymnasium environment.

    Args:
        task: "one_dof" or "arm".
        overrides: ``FIELD=VALUE`` scenario overrides (as ``--set``).
        action_space: "continuous" (alpha_1) or "discrete" (an index into
            ``learning.actions``).
        render_mode: None, or "rgb_array": :meth:`render` returns a
            frame of the installation (:mod:`roledrake.output.gym_render`).
    """

    # One frame per step of 10 ms (the default learning period).
    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(self, task: str = "one_dof", overrides: Sequence[str] = (),
                 action_space: str = "continuous",
                 render_mode: Optional[str] = None):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode: must be None or 'rgb_array' "
                             f"(got {render_mode!r})")
        self.render_mode = render_mode
        if action_space not in ("continuous", "discrete"):
            raise ValueError(f"action_space: must be 'continuous' or "
                             f"'discrete' (got {action_space!r})")
        self.scenario = load_scenario(task=task, overrides=[
            *overrides, "visualization.record=false",
            f"allocator.kind={EXTERNAL_ROLE}"])
        self.runner = EpisodeRunner(self.scenario)
        self._roles = np.asarray(self.scenario.learning.actions, float)
        self.action_space = (
            spaces.Box(MIN_HUMAN_ROLE, 1.0, (1,), np.float32)
            if action_space == "continuous"
            else spaces.Discrete(self._roles.size))
        self.observation_space = spaces.Box(
            np.array([0, -np.inf, 0, 0, MIN_HUMAN_ROLE], np.float32),
            np.array([np.inf, np.inf, np.inf, np.inf, 1.0], np.float32))
        allocator = self.runner.system.allocator
        self._context = allocator.GetMyMutableContextFromRoot(
            self.runner.simulator.get_mutable_context())
        self._features = allocator.GetOutputPort("features")
        self._cost = allocator.GetOutputPort("running_cost")
        self._alpha = allocator.GetOutputPort("alpha")
        metrics = self.runner.system.metrics
        self._metrics_context = metrics.GetMyContextFromRoot(
            self.runner.simulator.get_context())
        self._totals = metrics.GetOutputPort("totals")
        self._seed = self.scenario.seed
        self._episode = -1
        self._last_cost = 0.0

    def _observation(self) -> np.ndarray:
        return np.append(self._features.Eval(self._context),
                         self._alpha.Eval(self._context)).astype(np.float32)

    def reset(self, *, seed: Optional[int] = None, options=None):
        """Starts an installation; with ``seed``, the first of that seed."""
        super().reset(seed=seed)
        if seed is not None:
            self._seed, self._episode = int(seed), -1
        self._episode += 1
        self.runner.start_episode(self._episode, seed=self._seed)
        self._last_cost = float(self._cost.Eval(self._context)[0])
        return self._observation(), {"episode": self._episode}

    def _role(self, action) -> float:
        """The role ``action`` asks for, once ``action_space.contains`` it.

        Raises:
            ValueError: naming the action and the space.
        """
        space, value = self.action_space, None
        if isinstance(space, spaces.Box):
            # A number array of the space's shape is converted to its
            # dtype to be checked (float64 0.4 is float32 0.4); a scalar,
            # a bool, a string, or another shape is not converted.
            given = np.asarray(action) if not isinstance(
                action, (str, bytes)) else None
            if (given is not None and given.dtype.kind in "iuf"
                    and given.shape == space.shape):
                value = given.astype(space.dtype)
        elif (isinstance(action, (int, np.integer)) and not isinstance(
                action, (bool, np.bool_))) or (
                isinstance(action, np.ndarray) and action.shape == ()
                and action.dtype.kind in "iu"):
            # Any integer type: as the space's integer if it fits.
            number = int(action)
            value = np.asarray(number, space.dtype) if (
                np.iinfo(space.dtype).min <= number
                <= np.iinfo(space.dtype).max) else None
        if value is None or not space.contains(value):
            text = repr(action)
            text = text if len(text) <= 60 else text[:57] + "..."
            hint = ("a float array of shape (1,), e.g. np.array([0.4])"
                    if isinstance(space, spaces.Box) else
                    f"an integer from 0 to {space.n - 1}")
            raise ValueError(f"action {text} ({type(action).__name__}) is "
                             f"not in the action space {space}: give "
                             f"{hint}")
        if isinstance(space, spaces.Box):
            # The agent's own value (a float64 0.6 stays 0.6), within the
            # space's bounds as float32 rounds them.
            return float(np.clip(np.asarray(action, float).reshape(-1)[0],
                                 MIN_HUMAN_ROLE, 1.0))
        return float(self._roles[int(value)])

    def step(self, action):
        """Holds the role ``action`` for one learning period.

        Raises:
            ValueError: ``action`` is not in ``action_space`` (checked with
                its ``contains``; see :meth:`_role`).
        """
        role = self._role(action)
        self.runner.system.allocator.set_role(self._context, role)
        time = self.runner.simulator.get_context().get_time()
        ended = self.runner.advance_to(time + self.scenario.learning.period)
        cost = float(self._cost.Eval(self._context)[0])
        reward, self._last_cost = -(cost - self._last_cost), cost
        status = self.runner.status
        truncated = status == STATUS_TIME_LIMIT
        terminated = ended and not truncated
        totals = dict(zip(TOTAL_NAMES, self._totals.Eval(
            self._metrics_context)))
        info = {"status": status, "oes": cost, **{
            column(name): float(totals[name]) for name in (
                "thf_integral", "tjerk_integral", "overshoot",
                "time_outside")}}
        if status not in (None, STATUS_REACHED, STATUS_TIME_LIMIT):
            info["fault"] = status
        return self._observation(), reward, terminated, truncated, info

    def render(self) -> Optional[np.ndarray]:
        """With ``render_mode="rgb_array"``, the installation now as an
        RGB frame (uint8, height x width x 3); None otherwise."""
        if self.render_mode != "rgb_array":
            return None
        from roledrake.output.gym_render import render_frame
        context = self.runner.simulator.get_context()
        system = self.runner.system
        state = system.diagram.GetOutputPort("panel_state").Eval(context)
        force = system.diagram.GetOutputPort("f_h").Eval(context)
        return render_frame(system.geometry, state[:system.geometry.dim],
                            float(self._alpha.Eval(self._context)[0]),
                            float(np.linalg.norm(force)),
                            context.get_time())

    def episode_result(self):
        """The figures of the episode so far (OES, THF, TJerk, ...: the
        :class:`~roledrake.output.results.EpisodeResult` the runner gives), for
        scoring a policy with the bench's metrics."""
        return self.runner.finish_episode()


gymnasium.register(id=ENV_ID, entry_point="roledrake.gym:RoleAllocationEnv")
