"""Finite-state-machine behaviours: states are behaviours, transitions follow exit codes."""

from __future__ import annotations

from dataclasses import dataclass

from agentrt import _supervisor
from agentrt._exceptions import FSMError
from agentrt.behaviours.base import Behaviour, FailurePolicy

__all__ = ["FSMBehaviour"]


@dataclass(frozen=True, slots=True)
class _State:
    behaviour: Behaviour
    final: bool


class FSMBehaviour(Behaviour):
    """Runs one state's behaviour at a time; its exit code picks the next state.

    Build it with :meth:`register_state` (exactly one ``initial``, at least one
    ``final``), :meth:`register_transition` (``src`` to ``dst`` on one exit
    code) and :meth:`register_default_transition` (``src`` to ``dst`` on any
    other code). When the FSM starts it checks that every transition names
    registered states, that every non-final state has a way out and that every
    state is reachable from the initial one; it raises :class:`FSMError`
    naming the problem otherwise (handled like any behaviour failure).

    Each time a state is entered its behaviour is reset and run to its end
    (with its own failure policy: a failed state ends with
    ``Behaviour.FAILED``, which transitions may name). The FSM ends after a
    final state, with that state's exit code. :attr:`path` lists the states
    entered, in order.
    """

    def __init__(
        self,
        *,
        name: str | None = None,
        on_failure: FailurePolicy = FailurePolicy.RECORD,
        max_restarts: int = 3,
    ) -> None:
        """Create an empty FSM (see :class:`Behaviour` for the arguments)."""
        super().__init__(name=name, on_failure=on_failure, max_restarts=max_restarts)
        self._states: dict[str, _State] = {}
        self._initial: list[str] = []
        self._transitions: dict[str, dict[int, str]] = {}
        self._defaults: dict[str, str] = {}
        self._current: str | None = None
        self.path: list[str] = []

    def register_state(
        self, name: str, behaviour: Behaviour, *, initial: bool = False, final: bool = False
    ) -> None:
        """Add state ``name`` run by ``behaviour``.

        Raises:
            FSMError: when the name is taken.
        """
        if name in self._states:
            raise FSMError(f"FSM {self.name}: state {name!r} is registered twice")
        behaviour._adopt(self)
        if self._agent is not None:
            behaviour._attach(self._agent)
        self._states[name] = _State(behaviour, final)
        if initial:
            self._initial.append(name)

    def register_transition(self, src: str, dst: str, exit_code: int) -> None:
        """Go from ``src`` to ``dst`` when ``src`` ends with ``exit_code``."""
        codes = self._transitions.setdefault(src, {})
        if exit_code in codes:
            raise FSMError(f"FSM {self.name}: two transitions from {src!r} on {exit_code}")
        codes[exit_code] = dst

    def register_default_transition(self, src: str, dst: str) -> None:
        """Go from ``src`` to ``dst`` on any exit code without its own transition."""
        if src in self._defaults:
            raise FSMError(f"FSM {self.name}: two default transitions from {src!r}")
        self._defaults[src] = dst

    @property
    def current_state(self) -> str | None:
        """The state running now (``None`` before start)."""
        return self._current

    def validate(self) -> None:
        """Check the machine (see the class docstring).

        Raises:
            FSMError: naming the first problem found.
        """
        where = f"FSM {self.name}"
        if len(self._initial) != 1:
            raise FSMError(f"{where}: expected exactly one initial state, got {self._initial}")
        if not any(s.final for s in self._states.values()):
            raise FSMError(f"{where}: expected at least one final state")
        edges: dict[str, set[str]] = {name: set() for name in self._states}
        for src, codes in self._transitions.items():
            for code, dst in codes.items():
                for end in (src, dst):
                    if end not in self._states:
                        raise FSMError(
                            f"{where}: transition {src!r} -> {dst!r} on {code}: no state {end!r}"
                        )
                edges[src].add(dst)
        for src, dst in self._defaults.items():
            for end in (src, dst):
                if end not in self._states:
                    raise FSMError(
                        f"{where}: default transition {src!r} -> {dst!r}: no state {end!r}"
                    )
            edges[src].add(dst)
        for name, state in self._states.items():
            if not state.final and not edges[name]:
                raise FSMError(f"{where}: non-final state {name!r} has no transition out")
        seen = {self._initial[0]}
        frontier = [self._initial[0]]
        while frontier:
            for dst in edges[frontier.pop()]:
                if dst not in seen:
                    seen.add(dst)
                    frontier.append(dst)
        unreachable = sorted(set(self._states) - seen)
        if unreachable:
            raise FSMError(f"{where}: states {unreachable} are unreachable from the initial state")

    async def on_start(self) -> None:
        """Validate and enter the initial state (call super() when overriding)."""
        self.validate()
        self._current = self._initial[0]

    async def step(self) -> None:
        """Run the current state to its end, then take a transition or finish."""
        name = self._current
        assert name is not None, "FSMBehaviour.on_start was overridden without super()"
        state = self._states[name]
        self.path.append(name)
        state.behaviour.reset()
        await _supervisor.drive(self.agent, state.behaviour)
        code = state.behaviour.exit_code
        if state.final:
            self.exit_code = code
            self._finished = True
            return
        dst = self._transitions.get(name, {}).get(code, self._defaults.get(name))
        if dst is None:
            raise FSMError(f"FSM {self.name}: state {name!r} ended with {code}: no transition")
        self._current = dst

    def reset(self) -> None:
        """Back to before the initial state."""
        super().reset()
        self._current = None
        self.path = []

    def to_dot(self) -> str:
        """The machine in Graphviz DOT (final states double circles, initial marked)."""
        lines = [f'digraph "{self.name}" {{', "  rankdir=LR;"]
        for name, state in self._states.items():
            shape = "doublecircle" if state.final else "circle"
            lines.append(f'  "{name}" [shape={shape}];')
        if self._initial:
            lines.append('  "__start" [shape=point];')
            lines.append(f'  "__start" -> "{self._initial[0]}";')
        for src, codes in self._transitions.items():
            for code, dst in codes.items():
                lines.append(f'  "{src}" -> "{dst}" [label="{code}"];')
        for src, dst in self._defaults.items():
            lines.append(f'  "{src}" -> "{dst}" [label="*", style=dashed];')
        lines.append("}")
        return "\n".join(lines) + "\n"

    def _children(self) -> tuple[Behaviour, ...]:
        return tuple(s.behaviour for s in self._states.values())
