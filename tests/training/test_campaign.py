"""The campaign trains a run to its stopping rule, exports, ships and commits it; its config is
the cpu recipe on a wall-clock-free schedule."""

import dataclasses
import json
import subprocess

from quad_rl.policy import load_policy
from training import campaign, results_tables
from training.plateau import PlateauRule
from training.rl_configs import CPU_PPO, get_config
from training.scoring import policy_held_out


def test_the_campaign_config_is_the_cpu_recipe_without_a_clock():
    cfg = campaign.campaign_config("RL-Opt-Liss-FF_aerial_manipulator")
    recipe = get_config("RL-Opt-Liss-FF_aerial_manipulator", "cpu")
    assert cfg.ppo.torch_compile == "default"  # the recipe's maths, compiled
    assert dataclasses.replace(cfg.ppo, torch_compile="none") == CPU_PPO and cfg.env == recipe.env
    assert campaign.campaign_config(recipe.name, "none").ppo == CPU_PPO
    assert (cfg.schedule.num_envs, cfg.schedule.num_steps_per_env) == (1024, 32)
    sched = cfg.schedule
    assert sched.time_budget_s is None and sched.val_every_s is None
    assert (sched.val_every_steps, sched.val_episodes) == (5_000_000, 1000)
    assert (sched.plateau_min_env_steps, sched.max_env_steps, sched.plateau_gain) == (
        100_000_000,
        200_000_000,
        0.05,
    )
    names = [r.name for r in campaign.RUNS]
    assert len(names) == len(set(names)) == 11
    headline = [r for r in campaign.RUNS if r.model == "RL-Opt-Liss-FF_quadrotor"]
    assert sum(r.ship for r in headline) == 1
    assert sorted(r.keep_as for r in headline) == [f"RL-Opt-Liss-FF-s{k}" for k in range(3)]
    assert all(r.keep_as.endswith(f"-s{r.seed}") for r in headline)


def test_the_seed_experiment_names_the_campaigns_seed_copies_and_runs():
    from quad_eval.experiments.registry import seed_models

    rl = [m for m in seed_models() if m.kind == "rl"]
    runs = {r.keep_as: r for r in campaign.RUNS if r.keep_as}
    assert sorted(m.name for m in rl) == sorted(runs)
    for m in rl:
        assert m.command.endswith(f"--only {runs[m.name].name}")
        assert m.vehicle == runs[m.name].model.split("_", 1)[1]


def test_a_tiny_run_reaches_its_cap_and_is_exported_shipped_and_committed(tmp_path, monkeypatch):
    repo = tmp_path
    subprocess.run(["git", "init", "-q", str(repo)], check=True)
    for key, value in (("user.email", "ci@example.org"), ("user.name", "ci")):
        subprocess.run(["git", "-C", str(repo), "config", key, value], check=True)
    monkeypatch.setattr(campaign, "CAMPAIGN_DIR", repo / "campaign")
    monkeypatch.setattr(campaign, "POLICIES", repo / "policies")
    monkeypatch.setattr(campaign, "RULE", PlateauRule(min_env_steps=96, max_env_steps=96))
    for name in ("VAL_EPISODES", "FAILURE_EPISODES", "EVAL_EPISODES"):
        monkeypatch.setattr(campaign, name, 2)
    monkeypatch.setattr(results_tables, "RL_TABLE", repo / "rl.md")
    run = campaign.Run("RL-Opt-Hover-None_quadrotor", keep_as="RL-Opt-Hover-None-s0")
    cfg = campaign.campaign_config(run.model, "none")  # eager: compiling takes ~20 s
    cfg = dataclasses.replace(
        cfg,
        ppo=dataclasses.replace(cfg.ppo, hidden_dims=(16,)),
        schedule=dataclasses.replace(
            cfg.schedule,
            num_envs=8,
            num_steps_per_env=4,
            val_every_steps=32,
            val_episodes=2,
            max_env_steps=96,
            plateau_min_env_steps=96,
            save_every=1,
            save_every_s=None,
        ),
    )
    result = campaign.train_run(run, campaign.Committer(0.0, repo), "abc123", "test", cfg=cfg)

    assert result["verdict"]["state"] == "cap" and result["env_steps"] == 96
    assert json.loads((run.run_dir / "result.json").read_text())["env_steps"] == 96
    assert [p.name for p in run.run_dir.glob("model_*.pt")] == ["model_3.pt"]  # newest only
    shipped = load_policy(run.shipped_path)
    assert result["shipped"] and shipped.metadata["plateau"]["env_steps"] == 96
    assert shipped.metadata["val_failures"]["episodes"] == 2
    assert shipped.metadata["commit"] == "abc123"
    # the float64 held-out record is what a fresh float64 evaluation of the shipped file gives
    record = shipped.metadata["eval_float64"]
    assert record["dtype"] == "float64" and record["episodes"] == 2
    again = policy_held_out(load_policy(run.shipped_path), 2, dtype="float64")
    assert again["reward_mean"] == record["reward_mean"]
    log = subprocess.run(
        ["git", "-C", str(repo), "log", "--format=%s"], capture_output=True, text=True, check=True
    ).stdout
    assert "finished" in log.splitlines()[0] and "checkpoint model_1.pt" in log
    tracked = subprocess.run(
        ["git", "-C", str(repo), "ls-files"], capture_output=True, text=True, check=True
    ).stdout.split()
    assert "campaign/RL-Opt-Hover-None_quadrotor-s0/model_3.pt" in tracked
    assert "policies/quadrotor/RL-Opt-Hover-None.pt" in tracked
    # kept under its seed's name too: the same network and metadata as the shipped file
    assert "policies/quadrotor/RL-Opt-Hover-None-s0.pt" in tracked
    kept = load_policy(run.kept_path)
    assert result["kept_as"] == "RL-Opt-Hover-None-s0"
    assert kept.metadata["eval_float64"]["reward_mean"] == record["reward_mean"]
    assert all(
        (a == b).all()
        for a, b in zip(
            kept.network.state_dict().values(), shipped.network.state_dict().values(), strict=True
        )
    )
    assert "rl.md" in tracked and "## The campaign" in (repo / "rl.md").read_text()
    assert campaign.status_line(run).split()[1] == "done"

    # a seed that does not ship (ship=False) is still kept under its own name, and a finished
    # run's missing copy is restored from its policy.pt
    before = run.shipped_path.read_bytes()
    other = campaign.Run(run.model, ship=False, keep_as="RL-Opt-Hover-None-s9")
    again = campaign.train_run(other, campaign.Committer(None, repo), "abc123", "test", cfg=cfg)
    assert not again["shipped"] and again["kept_as"] == "RL-Opt-Hover-None-s9"
    assert run.shipped_path.read_bytes() == before and other.kept_path.is_file()
    other.kept_path.unlink()
    assert campaign.restore_kept(other) == other.kept_path
    assert load_policy(other.kept_path).metadata["plateau"]["env_steps"] == 96
    assert campaign.restore_kept(other) is None  # present: left alone


def test_the_rl_table_shows_finished_runs_and_the_rule():
    run = campaign.RUNS[0]
    result = {
        "env_steps": 150_000_000,
        "train_time_s": 5400.0,
        "shipped": True,
        "verdict": {
            "summary": "plateau at 150.0 M env-steps: best 'val' 13.000, gain over "
            "the last third +0.010"
        },
        "best_val": {"val_reward_mean": 13.0},
        "val_failures": {"failures": 3},
        "eval": {"reward_mean": 12.9, "failures": 1},
    }
    lines = results_tables.render_campaign_section({run.name: result})
    text = "\n".join(lines)
    assert "best(S) - best(2S/3)" in text and "5000 `val`" in text
    row = next(line for line in lines if line.startswith(f"| {run.name} "))
    assert row == (
        f"| {run.name} | 150.0 M | 1.50 h | plateau at 150.0 M env-steps: best 'val' "
        "13.000, gain over the last third +0.010 | 13.000 | 3 | 12.900 (1 failures) "
        "| yes |"
    )
    seed = {**result, "shipped": False, "kept_as": "RL-Opt-Liss-FF-s0"}
    row = results_tables.render_campaign_section({run.name: seed})[-len(campaign.RUNS)]
    assert row.endswith("| no; as RL-Opt-Liss-FF-s0 |")
    assert f"| {campaign.RUNS[1].name} | not finished |" in text
