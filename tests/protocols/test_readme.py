"""The README's Contract Net example runs and prints what its comments say."""

from __future__ import annotations

import re
from pathlib import Path
from typing import cast

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"


def protocols_example() -> str:
    text = README.read_text(encoding="utf-8")
    section = text.split("## Interaction protocols", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.DOTALL)
    assert len(blocks) == 1, "the section has exactly one python example"
    return cast(str, blocks[0])


async def test_readme_contract_net_example(capsys: pytest.CaptureFixture[str]) -> None:
    source = protocols_example()
    namespace: dict[str, object] = {"__name__": "readme_example"}
    exec(compile(source, str(README), "exec"), namespace)
    main = namespace["main"]
    assert callable(main)
    await main()
    expected = [line.split("# ", 1)[1] for line in source.splitlines() if "print(" in line]
    assert capsys.readouterr().out.splitlines() == expected
