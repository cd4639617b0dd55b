"""Small TTAEMS texts for scheduler tests (one agent ``A`` unless said otherwise)."""

from __future__ import annotations

import taems


def method(label: str, q: float, d: float, c: float = 1.0, *, extra: str = "") -> str:
    """A method with one certain outcome."""
    return (
        f"(spec_method (label {label}) (agent A) {extra}"
        f" (outcomes (default (density 1) (quality_distribution {q} 1)"
        f" (duration_distribution {d} 1) (cost_distribution {c} 1))))\n"
    )


def group(qaf: str, *children: str, label: str = "Root", extra: str = "") -> str:
    """A task group of agent ``A``."""
    return f"(spec_task_group (label {label}) (agent A) (subtasks {' '.join(children)})" + (
        f" (qaf {qaf}) {extra})\n"
    )


def task(label: str, qaf: str, *children: str, extra: str = "") -> str:
    """A (non-root) task of agent ``A``."""
    return f"(spec_task (label {label}) (agent A) (subtasks {' '.join(children)})" + (
        f" (qaf {qaf}) {extra})\n"
    )


def nle(kind: str, source: str, target: str, powers: str = "") -> str:
    """An interrelationship spec."""
    label = f"{kind}-{source}-{target}"
    return f"(spec_{kind} (label {label}) (from {source}) (to {target}) {powers})\n"


def load(text: str) -> taems.Structure:
    """Parse and validate ``text``."""
    return taems.loads(text, file="<test>")
