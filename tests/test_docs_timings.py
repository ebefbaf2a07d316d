"""README.md and docs/*.md type no duration: every wall time they quote is in a generated section
(between a generator's begin and end markers, e.g. the Numbers section from docs/numbers.json).

A duration is a number with s, ms or min, or the words seconds and minutes. Inline code spans
are left out (they quote messages and keys, such as an error's ``period 0.37 s``, a case time);
fenced code blocks are read (a comment there is prose).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

DURATION = re.compile(r"(?<![\w.])\d+(?:\.\d+)?\s?(?:s|ms|min)\b(?![\w/^])"
                      r"|\b(?:seconds|minutes)\b", re.IGNORECASE)

GENERATED = re.compile(r"<!-- ?([\w-]+): ?begin.*?<!-- ?\1: ?end ?-->", re.DOTALL)

LEFT_OUT = {
    "api.md": "generated whole by caudal.pages.api",
    "performance.md": "the log of measured experiments (profiles, before and after each change), "
                      "beside its generated headline table",
}
"""Pages not read, and why."""


def pages() -> list[Path]:
    return [ROOT / "README.md", *(p for p in sorted((ROOT / "docs").glob("*.md"))
                                  if p.name not in LEFT_OUT)]


def typed_durations(text: str) -> list[str]:
    """The durations of ``text`` outside generated sections and inline code spans."""
    text = GENERATED.sub("", text)
    found = []
    for k, part in enumerate(re.split(r"^```.*$", text, flags=re.MULTILINE)):
        prose = part if k % 2 else re.sub(r"`[^`]+`", "", part)  # odd parts: fenced blocks
        for line in prose.splitlines():
            found += [f"{m.group()!r} in: {line.strip()}" for m in DURATION.finditer(line)]
    return found


@pytest.mark.parametrize("page", pages(), ids=lambda p: p.name)
def test_no_typed_duration_outside_generated_sections(page: Path) -> None:
    found = typed_durations(page.read_text(encoding="utf-8"))
    assert not found, f"{page.name} types durations (take them from docs/numbers.json):\n" + (
        "\n".join(found))


def test_the_check_finds_what_it_should() -> None:
    assert typed_durations("About 30 s on a 2-core machine.")
    assert typed_durations("takes about five minutes")
    assert typed_durations("```sh\ncaudal sweep x   # ~1 min on 2 cores\n```")
    assert typed_durations("each case 12 ms")
    assert not typed_durations("<!-- numbers: begin (x) -->\n| run | 3.71 s |\n"
                               "<!-- numbers: end -->")
    assert not typed_durations("the error `period 0.37 s does not fit`; speed 0.4 m/s, 5 m/s^2")
    assert not typed_durations("a second vortex; the second harmonic; 4 GB")
