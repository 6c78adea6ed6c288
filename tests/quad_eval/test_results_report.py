"""The committed report docs/results/README.md: made by the one command, every experiment in
it, every figure it shows present."""

import re
from pathlib import Path

import pytest

RESULTS = Path(__file__).resolve().parents[2] / "docs" / "results"


@pytest.mark.skipif(not (RESULTS / "README.md").is_file(), reason="report not generated")
def test_committed_report_is_complete():
    text = (RESULTS / "README.md").read_text()
    assert "`ros2 run quad_eval experiments --experiment all" in text
    for title in (
        "Ablation",
        "Best of the best",
        "Transient",
        "Ball catching",
        "Domain randomisation",
        "Realistic dynamics",
    ):
        assert re.search(rf"^## \d\. {title}", text, re.M), title
    images = re.findall(r"!\[[^]]*\]\(([^)]+\.png)\)", text)
    assert len(images) >= 7
    for image in images:
        assert (RESULTS / image).is_file(), image
    assert "What the numbers say" in text


def test_an_experiments_own_readme_rewrites_the_reports_links_to_resolve_from_its_folder():
    from quad_eval.experiments.report import links_from

    section = (
        "![fig](lag/error.png) [files](lag/) [bench](../../bench/results/lag.md) "
        "[web](https://x.org/a) [anchor](#top) [other](best/README.md)"
    )
    assert links_from(section, "lag") == (
        "![fig](error.png) [files](./) [bench](../../../bench/results/lag.md) "
        "[web](https://x.org/a) [anchor](#top) [other](../best/README.md)"
    )
