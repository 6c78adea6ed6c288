"""bench/campaign_logs.py reads a campaign's run folders into per-run figures: throughput,
the validations' share of wall time and the learning rate's floor hits and 10-fold jumps."""

import importlib.util
import json
from pathlib import Path

import pytest

_PATH = Path(__file__).resolve().parents[2] / "bench" / "campaign_logs.py"
_spec = importlib.util.spec_from_file_location("campaign_logs", _PATH)
logs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(logs)


def _write(path: Path, rows: list[dict]) -> None:
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))


def test_figures_of_a_run(tmp_path):
    campaign = tmp_path / "campaign"
    run = campaign / "RL-X-s0"
    run.mkdir(parents=True)
    lrs = [1e-3, 1e-5, 1e-3, 8e-4]  # jumps 1e-3 -> 1e-5 -> 1e-3 are 100-fold, the last is not
    _write(
        run / "progress.jsonl",
        [
            {
                "env_steps": 100 * (k + 1),
                "train_time_s": 10.0 * (k + 1),
                "steps_per_s": 30_000 + 1000 * k,
                "collect_s": 0.2,
                "learn_s": 0.6 + 0.1 * k,
                "lr": lr,
            }
            for k, lr in enumerate(lrs)
        ],
    )
    _write(run / "val.jsonl", [{"val_s": 0.5}, {"val_s": 1.5}])
    (campaign / "pending-s0").mkdir()  # no log yet: left out
    out = tmp_path / "out"
    assert logs.main(["--campaign", str(campaign), "--out", str(out)]) == 0
    runs = json.loads((out / "campaign_logs.json").read_text())["runs"]
    assert list(runs) == ["RL-X-s0"]
    fig = runs["RL-X-s0"]
    assert fig["iterations"] == 4 and fig["env_steps"] == 400
    assert fig["throughput"]["env_steps_per_s_median"] == 31_500
    assert fig["throughput"]["learn_s_median"] == pytest.approx(0.75)
    assert fig["validation"]["share_of_wall_time"] == pytest.approx(2.0 / 42.0, abs=1e-4)
    assert fig["lr"]["share_at_floor"] == 0.25
    assert fig["lr"]["share_tenfold_jumps"] == pytest.approx(2 / 3, abs=1e-4)


def test_a_folder_without_runs_is_an_error_naming_it(tmp_path):
    with pytest.raises(SystemExit, match="no run with a progress.jsonl under"):
        logs.main(["--campaign", str(tmp_path), "--out", str(tmp_path / "out")])
