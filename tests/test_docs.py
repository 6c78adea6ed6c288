"""The docs a newcomer reads: short README, links that resolve, CI running the README's command."""

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOCS = [
    REPO / "README.md",
    *sorted((REPO / "docs").glob("*.md")),
    *sorted((REPO / "docs" / "results").rglob("*.md")),
]
LINK = re.compile(r"\]\(([^)#\s]+)(#[^)\s]*)?\)")


def relative_links(path: Path) -> list[str]:
    return [
        m.group(1)
        for m in LINK.finditer(path.read_text())
        if not m.group(1).startswith(("http://", "https://", "mailto:"))
    ]


def test_every_relative_link_in_the_docs_names_a_file_that_exists():
    broken = [
        f"{doc.relative_to(REPO)} -> {target}"
        for doc in DOCS
        for target in relative_links(doc)
        if not (doc.parent / target).exists()
    ]
    assert not broken, broken


def test_no_link_in_the_docs_is_empty():
    empty = [str(doc.relative_to(REPO)) for doc in DOCS if "]()" in doc.read_text()]
    assert not empty, empty


def test_the_readme_is_short_and_starts_with_the_two_commands():
    lines = (REPO / "README.md").read_text().splitlines()
    assert len(lines) <= 150, len(lines)
    block = lines[lines.index("```bash") + 1 : lines.index("```")]
    assert [line.split("#")[0].strip() for line in block] == [
        "./bootstrap.sh benchmark",
        "./bootstrap.sh test",
    ]


def test_ci_runs_exactly_the_readmes_test_command():
    ci = (REPO / ".ci" / "run").read_text()
    assert re.search(r"^exec \./bootstrap\.sh test$", ci, re.M), ci


def test_nothing_cites_the_journal():
    """docs/journal/ is the team's history: the facts a user needs live in the docs proper."""
    citing = [
        str(p.relative_to(REPO))
        for p in DOCS
        if "docs/journal" in p.read_text() or "journal/" in p.read_text()
    ]
    for folder in ("ros2_ws/src", "training", "bench"):
        citing += [
            str(p.relative_to(REPO))
            for p in (REPO / folder).rglob("*.py")
            if "docs/journal" in p.read_text() or "docs/notes" in p.read_text()
        ]
    assert not citing, citing
