"""The one owner of the ``pymunk.Space``: fixed-step physics driven by queued actions.

:class:`Physics` is the only code that touches the space. Agents' actions are
queued with :meth:`Physics.submit` and applied at the start of the next
:meth:`Physics.step`, in the order they were submitted (a list, never a set), so the
same scenario and the same input sequence give the same trajectory bit for bit.

Bodies are steered, not teleported: a :class:`~world.actions.MoveTo` or
:class:`~world.actions.SetVelocity` sets a per-body controller, and each step the
controller force (clamped to the body's ``max_force``) is computed for all bodies at
once with numpy and written in one batch with ``pymunk.batch.set_space_bodies``.
State is read back in one batch the same way.

Collision categories keep sensors honest: an agent's sensor shape (``sensor_shape``
in the scenario) is a pymunk sensor that only reports contacts with objects, through
``space.on_collision``, and never produces a collision response.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import final

import numpy as np
import pymunk
import pymunk.batch

from world.actions import Act, Action, MoveTo, SetVelocity, Stop
from world.scenario import ActionEffect, ObjectSpec, Scenario
from world.snapshot import FloatArray, Snapshot

__all__ = ["Physics", "goal_reached"]

_AGENT, _SENSOR, _OBJECT, _OBSTACLE = 0b0001, 0b0010, 0b0100, 0b1000
_TYPE_AGENT, _TYPE_SENSOR, _TYPE_OBJECT = 1, 2, 3
_IDLE, _MOVE, _VELOCITY = 0, 1, 2
_STATE_FIELDS = (
    pymunk.batch.BodyFields.ANGLE
    | pymunk.batch.BodyFields.POSITION
    | (pymunk.batch.BodyFields.VELOCITY)
)


@dataclass(slots=True)
class _ObjectState:
    spec: ObjectSpec
    position: tuple[float, float]
    shape: pymunk.Circle | None
    carrier: int | None = None


@final
class Physics:
    """Owns the space of one scenario and steps it at the scenario's fixed ``dt``.

    Invariants: only this class mutates the space; between two :meth:`step` calls
    the space is never touched, so a :meth:`snapshot` is consistent; actions apply in
    submission order at the start of the step that follows their submission.
    """

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.dt = scenario.world.dt
        self.steps = 0
        self._space = pymunk.Space()
        self._space.gravity = scenario.forces.gravity
        self._queue: list[tuple[int, Action]] = []
        self._events: list[list[str]] = [[] for _ in scenario.agents]
        self._row = {spec.name: i for i, spec in enumerate(scenario.agents)}
        self._bodies: list[pymunk.Body] = []
        self._sensor_owner: dict[pymunk.Shape, int] = {}
        self._object_of: dict[pymunk.Shape, str] = {}
        self._objects: dict[str, _ObjectState] = {}
        self._actions = {spec.name: spec for spec in scenario.actions}
        n = len(scenario.agents)
        self._mode = np.zeros(n, np.int8)
        self._goal = np.zeros((n, 2))
        self._mass = np.array([a.mass for a in scenario.agents], float).reshape(n)
        self._max_speed = np.array([a.max_speed for a in scenario.agents], float).reshape(n)
        self._max_force = np.array([a.max_force for a in scenario.agents], float).reshape(n)
        self._radii = np.array([a.radius for a in scenario.agents], float).reshape(n)
        self._sensor_radii = np.array([a.sensor_radius for a in scenario.agents], float).reshape(n)
        self._comm_radii = np.array([a.comm_radius for a in scenario.agents], float).reshape(n)
        self._names = tuple(a.name for a in scenario.agents)
        self._build()
        self._object_cache: tuple[tuple[str, ...], tuple[str, ...], FloatArray, FloatArray] | None
        self._object_cache = None
        self._state = pymunk.batch.Buffer()
        self._cached: tuple[int, tuple[FloatArray, FloatArray, FloatArray]] | None = None
        self._force_buffer = pymunk.batch.Buffer()
        self._native_rows = self._map_native_order()
        self._forces = np.zeros((self._native_count, 2))

    @property
    def time(self) -> float:
        """Simulated seconds since the start: ``steps * dt``."""
        return self.steps * self.dt

    def submit(self, agent: str, action: Action) -> None:
        """Queue ``action`` by ``agent`` for the next step.

        Raises:
            KeyError: ``agent`` has no body in this scenario.
        """
        self._queue.append((self._row[agent], action))

    def take_events(self, agent: str) -> tuple[str, ...]:
        """Return and forget the events of ``agent`` since the last call, oldest first."""
        row = self._row[agent]
        events = tuple(self._events[row])
        self._events[row].clear()
        return events

    def step(self) -> None:
        """Apply the queued actions in order, then advance the space by one ``dt``."""
        queue, self._queue = self._queue, []
        for row, action in queue:
            self._apply(row, action)
        positions, velocities, _ = self._read()
        forces = self._control(positions, velocities)
        self._forces[self._native_rows] = forces
        self._force_buffer.set_float_buf(self._forces.reshape(-1))
        pymunk.batch.set_space_bodies(
            self._space, pymunk.batch.BodyFields.FORCE, self._force_buffer
        )
        self._space.step(self.dt)
        self.steps += 1

    def snapshot(self) -> Snapshot:
        """Read the whole world in one batch into an immutable :class:`Snapshot`."""
        positions, velocities, angles = self._read()
        names, kinds, opos, orad = self._object_arrays(positions)
        return Snapshot(
            step=self.steps,
            time=self.time,
            agents=self._names,
            positions=positions,
            velocities=velocities,
            angles=angles,
            radii=self._radii,
            sensor_radii=self._sensor_radii,
            comm_radii=self._comm_radii,
            objects=names,
            object_kinds=kinds,
            object_positions=opos,
            object_radii=orad,
            carried=frozenset(n for n, s in self._objects.items() if s.carrier is not None),
        )

    # -- construction -------------------------------------------------------------

    def _build(self) -> None:
        space = self._space
        static = space.static_body
        arena = self.scenario.arena
        if arena.walls:
            w, h = arena.width, arena.height
            for a, b in (((0, 0), (w, 0)), ((w, 0), (w, h)), ((w, h), (0, h)), ((0, h), (0, 0))):
                wall = pymunk.Segment(static, a, b, 1.0)
                wall.filter = pymunk.ShapeFilter(categories=_OBSTACLE, mask=_AGENT)
                space.add(wall)
        for obstacle in self.scenario.obstacles:
            x, y = obstacle.position
            shape: pymunk.Shape
            if obstacle.shape == "circle":
                shape = pymunk.Circle(static, obstacle.radius, offset=(x, y))
            else:
                sx, sy = obstacle.size[0] / 2, obstacle.size[1] / 2
                corners = [(x - sx, y - sy), (x + sx, y - sy), (x + sx, y + sy), (x - sx, y + sy)]
                shape = pymunk.Poly(static, corners)
            shape.filter = pymunk.ShapeFilter(categories=_OBSTACLE, mask=_AGENT)
            space.add(shape)
        for spec in self.scenario.objects:
            self._objects[spec.name] = _ObjectState(spec, spec.position, None)
            self._place_object(spec.name, spec.position)
        for row, agent in enumerate(self.scenario.agents):
            moment = pymunk.moment_for_circle(agent.mass, 0, agent.radius)
            body = pymunk.Body(agent.mass, moment)
            body.position = agent.position
            body.angle = agent.angle
            circle = pymunk.Circle(body, agent.radius)
            circle.collision_type = _TYPE_AGENT
            circle.filter = pymunk.ShapeFilter(categories=_AGENT, mask=_AGENT | _OBJECT | _OBSTACLE)
            circle.friction = 0.5
            space.add(body, circle)
            if agent.sensor_shape and agent.sensor_radius > 0:
                sensor = pymunk.Circle(body, agent.sensor_radius)
                sensor.sensor = True
                sensor.collision_type = _TYPE_SENSOR
                sensor.filter = pymunk.ShapeFilter(categories=_SENSOR, mask=_OBJECT)
                space.add(sensor)
                self._sensor_owner[sensor] = row
            self._bodies.append(body)
        space.on_collision(
            _TYPE_SENSOR, _TYPE_OBJECT, begin=self._sensor_begin, separate=self._sensor_end
        )

    def _place_object(self, name: str, position: tuple[float, float]) -> None:
        state = self._objects[name]
        shape = pymunk.Circle(self._space.static_body, state.spec.radius, offset=position)
        shape.sensor = not state.spec.solid
        shape.collision_type = _TYPE_OBJECT
        shape.filter = pymunk.ShapeFilter(categories=_OBJECT, mask=_AGENT | _SENSOR)
        self._space.add(shape)
        state.shape, state.position, state.carrier = shape, position, None
        self._object_of[shape] = name
        self._object_cache = None

    def _lift_object(self, name: str) -> None:
        state = self._objects[name]
        if state.shape is not None:
            self._space.remove(state.shape)
            del self._object_of[state.shape]
            state.shape = None
        self._object_cache = None

    def _map_native_order(self) -> np.ndarray:
        ids = pymunk.batch.Buffer()
        pymunk.batch.get_space_bodies(self._space, pymunk.batch.BodyFields.BODY_ID, ids)
        native = np.frombuffer(ids.int_buf(), dtype=np.int64)
        self._native_count = len(native)
        where = {int(body_id): i for i, body_id in enumerate(native.tolist())}
        return np.array([where[body.id] for body in self._bodies], dtype=np.int64)

    # -- stepping -----------------------------------------------------------------

    def _read(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        # The space only changes in step(), so one read serves every caller until then.
        if self._cached is not None and self._cached[0] == self.steps:
            return self._cached[1]
        self._state.clear()
        pymunk.batch.get_space_bodies(self._space, _STATE_FIELDS, self._state)
        records = np.frombuffer(self._state.float_buf(), dtype=np.float64).reshape(-1, 5)
        mine = records[self._native_rows]
        state = (mine[:, 1:3].copy(), mine[:, 3:5].copy(), mine[:, 0].copy())
        for array in state:
            array.flags.writeable = False
        self._cached = (self.steps, state)
        return state

    def _control(self, positions: FloatArray, velocities: FloatArray) -> FloatArray:
        desired = np.zeros_like(velocities)
        moving = self._mode == _MOVE
        if moving.any():
            offset = self._goal[moving] - positions[moving]
            distance = np.hypot(offset[:, 0], offset[:, 1])
            accel = self._max_force[moving] / self._mass[moving]
            speed = np.minimum(self._max_speed[moving], np.sqrt(2 * accel * distance) * 0.9)
            scale = np.divide(speed, distance, out=np.zeros_like(speed), where=distance > 1e-9)
            desired[moving] = offset * scale[:, None]
        holding = self._mode == _VELOCITY
        desired[holding] = self._goal[holding]
        controlled = moving | holding
        forces = np.zeros_like(velocities)
        if controlled.any():
            wanted = (desired[controlled] - velocities[controlled]) * (
                self._mass[controlled] / self.dt
            )[:, None]
            norm = np.hypot(wanted[:, 0], wanted[:, 1])
            limit = self._max_force[controlled]
            factor = np.minimum(1.0, np.divide(limit, norm, out=np.ones_like(norm), where=norm > 0))
            forces[controlled] = wanted * factor[:, None]
        forces_spec = self.scenario.forces
        if forces_spec.drag > 0:
            phase = math.sin(2 * math.pi * self.time / forces_spec.tide_period)
            current = np.array(forces_spec.current) + phase * np.array(forces_spec.tide_amplitude)
            forces += forces_spec.drag * self._mass[:, None] * (current[None, :] - velocities)
        return forces

    def _apply(self, row: int, action: Action) -> None:
        match action:
            case MoveTo(target=target):
                self._mode[row] = _MOVE
                self._goal[row] = target
            case SetVelocity(velocity=(vx, vy)):
                speed = math.hypot(vx, vy)
                cap = self._max_speed[row]
                scale = 1.0 if speed <= cap else cap / speed
                self._mode[row] = _VELOCITY
                self._goal[row] = (vx * scale, vy * scale)
            case Stop():
                self._mode[row] = _VELOCITY
                self._goal[row] = (0.0, 0.0)
            case Act():
                self._events[row].append(self._act(row, action))

    def _act(self, row: int, action: Act) -> str:
        label = f"act {action.name} {action.target}"
        spec = self._actions.get(action.name)
        if spec is None:
            return f"{label} failed: unknown action"
        state = self._objects.get(action.target)
        if state is None:
            return f"{label} failed: unknown object"
        if state.spec.kind not in spec.kinds:
            return f"{label} failed: wrong kind {state.spec.kind}"
        body = self._bodies[row]
        if spec.effect is ActionEffect.DROP:
            if state.carrier != row:
                return f"{label} failed: not carried"
            self._place_object(action.target, (body.position.x, body.position.y))
            return f"{label} ok"
        if state.carrier is not None:
            return f"{label} failed: carried"
        x, y = state.position
        gap = math.hypot(body.position.x - x, body.position.y - y)
        if gap > self._radii[row] + state.spec.radius + spec.reach:
            return f"{label} failed: out of reach"
        self._lift_object(action.target)
        if spec.effect is ActionEffect.REMOVE:
            del self._objects[action.target]
        else:
            state.carrier = row
        return f"{label} ok"

    def _sensor_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._sensor_event(arbiter, "sensor_begin")

    def _sensor_end(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._sensor_event(arbiter, "sensor_end")

    def _sensor_event(self, arbiter: pymunk.Arbiter, what: str) -> None:
        sensor, target = arbiter.shapes
        row = self._sensor_owner.get(sensor)
        name = self._object_of.get(target)
        if row is not None and name is not None:
            self._events[row].append(f"{what} {name}")

    def _object_arrays(
        self, positions: FloatArray
    ) -> tuple[tuple[str, ...], tuple[str, ...], FloatArray, FloatArray]:
        carried = any(s.carrier is not None for s in self._objects.values())
        if self._object_cache is None or carried:
            states = list(self._objects.values())
            names = tuple(s.spec.name for s in states)
            kinds = tuple(s.spec.kind for s in states)
            where = [positions[s.carrier] if s.carrier is not None else s.position for s in states]
            opos = np.array(where, float).reshape(len(states), 2)
            orad = np.array([s.spec.radius for s in states], float).reshape(len(states))
            self._object_cache = (names, kinds, opos, orad)
        return self._object_cache


def goal_reached(scenario: Scenario, snapshot: Snapshot) -> bool:
    """True when every goal agent, and every goal object put down, is within the
    goal's tolerance of its ``at`` object.

    A scenario without a goal never reaches it (it runs until ``max_time``); a goal
    object that is carried, or gone from the world, is not delivered.
    """
    goal = scenario.goal
    if goal is None or goal.at not in snapshot.objects:
        return False
    target = snapshot.object_positions[snapshot.objects.index(goal.at)]
    if any(name not in snapshot.objects or name in snapshot.carried for name in goal.objects):
        return False
    rows = [snapshot.index(name) for name in goal.agents]
    offsets = snapshot.positions[rows] - target
    items = [snapshot.objects.index(name) for name in goal.objects]
    placed = snapshot.object_positions[items] - target
    offsets = np.concatenate([offsets.reshape(-1, 2), placed.reshape(-1, 2)])
    return bool(np.all(np.hypot(offsets[:, 0], offsets[:, 1]) <= goal.tolerance))
