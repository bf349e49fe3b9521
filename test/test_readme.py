"""The README's navigation: its contents list names every section and subsection (## and ###,
in order), and every in-page link (``](#anchor)``) and link to a repository file resolves, with
anchors made as GitHub makes them (lower case, punctuation but '-' and '_' dropped, spaces to
'-')."""
from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
README = REPO / "README.md"


def _prose(text: str) -> list[str]:
    """The lines outside fenced code blocks."""
    out, fenced = [], False
    for line in text.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced:
            out.append(line)
    return out


def _anchor(title: str) -> str:
    return re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")


def _headings(lines: list[str], deepest: int = 6) -> list[tuple[int, str]]:
    found = [(len(m.group(1)), m.group(2)) for m in map(re.compile(r"^(#+) (.+)$").match, lines)
             if m]
    return [(level, title) for level, title in found if level <= deepest]


def test_contents_list_every_section_in_order():
    lines = _prose(README.read_text(encoding="utf-8"))
    start = lines.index("## Contents")
    end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("#"))
    listed = [(len(m.group(1)) // 2 + 2, m.group(2), m.group(3)) for m in
              map(re.compile(r"^( *)- \[(.+)\]\(#(.+)\)$").match, lines[start + 1:end]) if m]
    sections = [(level, title, _anchor(title)) for level, title in _headings(lines[end:], 3)]
    assert listed == sections


def test_links_resolve():
    text = README.read_text(encoding="utf-8")
    lines = _prose(text)
    anchors = {_anchor(title) for _, title in _headings(lines)}
    for target in re.findall(r"\]\(([^)\s]+)\)", "\n".join(lines)):
        if target.startswith(("http://", "https://")):
            continue
        path, _, anchor = target.partition("#")
        if path:
            assert (REPO / path).exists(), target
            if anchor and path.endswith(".md"):
                other = _prose((REPO / path).read_text(encoding="utf-8"))
                assert anchor in {_anchor(t) for _, t in _headings(other)}, target
        else:
            assert anchor in anchors, target
