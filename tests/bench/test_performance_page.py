"""bench/performance_page.py writes docs/performance.md from the records: every row with its
before, after and target, met or missed, the measured reason beside a miss, and the load."""

import importlib.util
import json
from pathlib import Path

_PATH = Path(__file__).resolve().parents[2] / "bench" / "performance_page.py"
_spec = importlib.util.spec_from_file_location("performance_page", _PATH)
page = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(page)


def _kernel(launches, us):
    return {"launches_per_step": launches, "us_per_launch": us}


def _loop(n, us, inside, kernels):
    return {
        "n": n,
        "us_per_control_step": us,
        "launches_per_control_step": 4.0,
        "us_in_launches_per_control_step": inside,
        "us_outside_launches_per_control_step": us - inside,
        "kernels": kernels,
    }


def test_page_has_every_row_with_its_verdict_reason_and_load(tmp_path):
    rows = {
        "closed_loop_n1_us": {
            "label": "closed loop, N = 1 (us per control step)",
            "target": 50.0,
            "target_is": "max",
            "before": 368.0,
            "after": 120.0,
        },
        "rl_env_n4096_env_steps_per_s": {
            "label": "RL environment step",
            "target": 2e6,
            "target_is": "min",
            "before": 0.69e6,
            "after": 2.5e6,
        },
    }
    (tmp_path / "kernels.json").write_text(
        json.dumps(
            {
                "rows": rows,
                "load_average_before": [0.25, 0.5, 0.5],
                "loadavg_at_end": [0.3, 0.5, 0.5],
                "host": "box",
                "cpus": 2,
                "commit": "abc",
                "created_utc": "2026-12-19T03:00:00+00:00",
                "baseline": {"path": "/old", "commit": "def"},
            }
        )
    )
    k = {"control_kernel": _kernel(1, 40.0), "step_score_kernel": _kernel(1, 30.0)}
    (tmp_path / "profile_step.json").write_text(
        json.dumps(
            {
                "offline": {
                    "rollout_N1": _loop(1, 120.0, 70.0, k),
                    "rollout_N4096": _loop(4096, 9e3, 8e3, k),
                    "vec_env_N4096": _loop(4096, 5e3, 4e3, k),
                },
                "load_average_before": [0.2, 0.2, 0.2],
                "load_average_after": [0.2, 0.2, 0.2],
            }
        )
    )
    out = tmp_path / "performance.md"
    page.main(["--results", str(tmp_path), "--out", str(out)])
    text = out.read_text()
    n1 = next(line for line in text.splitlines() if line.startswith("| closed loop, N = 1"))
    assert "| 368 | 120 | ≤ 50 | **missed** |" in n1
    assert "4.0 kernel launches per control step, 70 us inside them" in n1
    assert "50 us of Python and torch" in n1
    env = next(line for line in text.splitlines() if line.startswith("| RL environment"))
    assert "| 0.69 M | 2.50 M | ≥ 2.00 M | met |  |" in env
    assert "load average 0.25, 0.50, 0.50 at the start, 0.30, 0.50, 0.50 at the end" in text
    assert "Before = checkout /old at def" in text
    assert "Not measured yet" in text  # no ros_loop.json here
