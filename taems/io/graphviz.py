"""The adapter to Graphviz's ``dot`` program, which draws :func:`taems.dot.to_dot` text.

Graphviz is optional: without it :func:`render` writes the DOT text next to the
requested file and says how to draw it later.
"""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import final

__all__ = ["Rendered", "render"]

_FORMATS = frozenset({"svg", "png", "pdf"})


@final
@dataclass(frozen=True, slots=True)
class Rendered:
    """What :func:`render` wrote.

    Attributes:
        path: The file written.
        rendered: True when Graphviz drew it; False when DOT text was written instead.
        message: A line for the user saying what happened.
    """

    path: Path
    rendered: bool
    message: str


def render(dot: str, output: Path) -> Rendered:
    """Write ``dot`` to ``output``: drawn by Graphviz for .svg/.png/.pdf, else as text.

    Without the ``dot`` program the DOT text goes to ``output`` with the suffix
    ``.dot`` and the message says how to draw it later.

    Raises:
        OSError: the file cannot be written.
        subprocess.CalledProcessError: Graphviz rejected the input.
    """
    fmt = output.suffix.lower().lstrip(".")
    if fmt not in _FORMATS:
        output.write_text(dot, encoding="utf-8")
        return Rendered(output, False, f"wrote DOT text to {output}")
    program = shutil.which("dot")
    if program is None:
        fallback = output.with_suffix(".dot")
        fallback.write_text(dot, encoding="utf-8")
        return Rendered(
            fallback,
            False,
            f"Graphviz 'dot' is not installed: wrote DOT text to {fallback} instead of "
            f"{output} (install graphviz, then: dot -T{fmt} {fallback} -o {output})",
        )
    subprocess.run(
        [program, f"-T{fmt}", "-o", str(output)],
        input=dot.encode("utf-8"),
        check=True,
        capture_output=True,
        timeout=60,
    )
    return Rendered(output, True, f"rendered {output} with Graphviz")
