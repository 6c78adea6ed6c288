"""Provenance: one git helper, where shipped gain/policy files and campaign checkpoints do not
make a tree dirty."""

import subprocess

from quad_eval.run_metadata import commit_label, git_commit


def _git(repo, *args):
    subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True)


def _repo(tmp_path):
    for rel in (
        "pkg/config/policies/p.pt",
        "pkg/config/gains/g.yaml",
        "pkg/code.py",
        "campaign/run-s0/model_1.pt",
    ):
        f = tmp_path / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text("0\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", ".")
    _git(tmp_path, "-c", "user.email=ci@example.org", "-c", "user.name=ci", "commit", "-qm", "x")
    return tmp_path


def test_clean_tree_then_outputs_changed_stays_clean(tmp_path):
    repo = _repo(tmp_path)
    info = git_commit(repo / "pkg")
    assert info["dirty"] is False and len(info["commit"]) == 40
    (repo / "pkg/config/policies/p.pt").write_text("1\n")
    (repo / "pkg/config/gains/g.yaml").write_text("1\n")
    (repo / "campaign/run-s0/model_1.pt").write_text("1\n")  # a campaign checkpoint
    (repo / "untracked.txt").write_text("new\n")
    assert git_commit(repo)["dirty"] is False
    assert git_commit(repo / "pkg")["dirty"] is False  # the default start is a package dir
    assert commit_label(repo) == info["commit"]


def test_code_change_makes_it_dirty_from_any_subfolder(tmp_path):
    repo = _repo(tmp_path)
    (repo / "pkg/code.py").write_text("1\n")
    assert git_commit(repo / "pkg/config")["dirty"] is True
    assert commit_label(repo).endswith("-dirty")


def test_outside_a_repository_is_unknown(tmp_path):
    assert git_commit(tmp_path) == {"commit": None, "dirty": None}
    assert commit_label(tmp_path) == "unknown"


def test_a_bench_record_carries_the_machine_and_the_load(tmp_path, capsys):
    import json

    from quad_eval.run_metadata import write_bench_record

    path = write_bench_record(tmp_path / "results", "demo", {"steps_per_s": 123.0})
    data = json.loads(path.read_text())
    assert path == tmp_path / "results" / "demo.json" and data["steps_per_s"] == 123.0
    assert data["benchmark"] == "demo" and len(data["loadavg_at_end"]) == 3
    assert {"created_utc", "host", "commit", "versions"} <= set(data)
    assert f"wrote {path}" in capsys.readouterr().out
