"""The README and the pages under docs/: every relative link resolves (file and heading), no page links
outside the repository (localhost examples aside), and the README's first screen keeps its shape: the two
commands, then "Use it on your own data" early, then the list of every docs page."""

from __future__ import annotations

import re
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```.*?^```[ \t]*$", re.S | re.M)
CODE_SPAN = re.compile(r"`[^`\n]*`")
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
AUTOLINK = re.compile(r"<((?:https?|ftp)://[^>\s]+)>")
BARE_URL = re.compile(r"\b(?:https?|ftp)://[^\s)<>`\"']+")
LOCALHOST = re.compile(r"^https?://(localhost|127\.0\.0\.1|\[::1\])(:\d+)?(/|$)")
HTML_COMMENT = re.compile(r"<!--.*?-->", re.S)


def _prose(text: str) -> str:
    """The text a reader sees as prose: code blocks, code spans and HTML comments removed."""
    return CODE_SPAN.sub("", FENCE.sub("", HTML_COMMENT.sub("", text)))


def _slug(heading: str, seen: dict[str, int]) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens, -N for repeats."""
    s = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
    n = seen.get(s, 0)
    seen[s] = n + 1
    return s if n == 0 else f"{s}-{n}"


def _anchors(page: Path) -> set[str]:
    seen: dict[str, int] = {}
    text = FENCE.sub("", page.read_text())
    return {_slug(m.group(1), seen) for m in re.finditer(r"^#{1,6}\s+(.+?)\s*#*\s*$", text, re.M)}


def _links(page: Path) -> list[str]:
    return LINK.findall(_prose(page.read_text()))


def _id(page: Path) -> str:
    return str(page.relative_to(ROOT))


def test_the_pages_are_there():
    names = {p.name for p in PAGES}
    for name in ("README.md", "pipeline.md", "curation.md", "ars.md", "benchmarks.md", "scaling.md",
                 "python_api.md", "data.md", "development.md", "testing.md", "real_robot.md"):  # fmt: skip
        assert name in names, f"docs page missing: {name}"


@pytest.mark.parametrize("page", PAGES, ids=_id)
def test_every_relative_link_resolves(page):
    broken = []
    for target in _links(page):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I):  # a scheme: checked by the next test
            continue
        path, _, anchor = unquote(target).partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            broken.append(f"{target}: no file {dest}")
            continue
        if not dest.is_relative_to(ROOT):
            broken.append(f"{target}: outside the repository")
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            broken.append(f"{target}: no heading #{anchor} in {dest.relative_to(ROOT)}")
    assert not broken, f"{_id(page)}: broken links:\n" + "\n".join(broken)


@pytest.mark.parametrize("page", PAGES, ids=_id)
def test_no_link_leaves_the_repository(page):
    prose = _prose(page.read_text())
    urls = [t for t in _links(page) if re.match(r"^[a-z][a-z0-9+.-]*:", t, re.I)]
    urls += AUTOLINK.findall(prose) + BARE_URL.findall(LINK.sub("", prose))
    outside = [u for u in urls if not LOCALHOST.match(u)]
    assert not outside, f"{_id(page)} links outside the repository: {outside}"


def test_the_readme_starts_with_the_two_commands():
    text = README.read_text()
    first = FENCE.search(text)
    assert first, "the README has no code block"
    lines = first.group(0).splitlines()[1:-1]
    commands = [ln.split("#", 1)[0].strip() for ln in lines if ln.split("#", 1)[0].strip()]
    assert commands == ["make demo", "make test"], commands
    assert all("#" in ln for ln in lines if ln.strip()), "each command keeps its one-line comment"


def test_own_data_comes_early_and_the_documentation_lists_every_page():
    lines = README.read_text().splitlines()
    heading = "## Use it on your own data"
    assert heading in lines[:150], f"{heading!r} is not in the README's first 150 lines"
    assert "## Documentation" in lines
    docs = "\n".join(lines[lines.index("## Documentation") :])
    listed = {Path(t.partition("#")[0]).name for t in LINK.findall(docs)}
    missing = sorted(p.name for p in PAGES[1:] if p.name not in listed)
    assert not missing, f"docs pages not in the README's Documentation list: {missing}"
