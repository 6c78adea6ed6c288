"""A tiny PPO run finishes, exports a policy that loads and acts the same in batch 1 as in a
batch, refuses mismatching setups, and is reproducible from its seed."""

import dataclasses
import json
from pathlib import Path

import pytest
import torch

from quad_rl.controller import PolicyController
from quad_rl.policy import load_policy, save_policy
from quad_sim.control_interface import observe
from quad_sim.episodes import make_episodes
from quad_sim.vehicles import AERIAL_MANIPULATOR, QUADROTOR
from training import runs, train_rl
from training.plateau import judge
from training.rl_configs import example_names, get_config, parse_model_name

TINY = [
    "--num-envs",
    "16",
    "--num-steps-per-env",
    "8",
    "--hidden-dims",
    "32,32",
    "--iterations",
    "2",
    "--no-tensorboard",
]


def _observation(n, horizon=10):
    eps = make_episodes("lissajous", 0, range(n), purpose="eval")
    plant = eps.plant(QUADROTOR)
    state = eps.initial_state(plant)
    t = torch.full((n,), 0.3)
    return observe(state, plant.ee_offset_b, eps.trajectory.window(t, horizon), t)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("rl")
    out = tmp / "policy_copy.pt"
    argv = [
        "--config",
        "RL-Opt-Liss-FF_quadrotor",
        *TINY,
        "--eval-episodes",
        "4",
        "--run-dir",
        str(tmp / "run"),
        "--export",
        str(out),
    ]
    assert train_rl.main(argv) == 0
    return tmp, out


def test_two_iterations_export_and_load(exported):
    tmp, out = exported
    assert (tmp / "run" / "policy.pt").is_file() and (tmp / "run" / "model_2.pt").is_file()
    assert (tmp / "run" / "progress.jsonl").read_text().count("\n") == 2
    policy = load_policy(out)
    meta = policy.metadata
    for key in ("observation", "action", "vehicle", "task", "config", "command", "commit", "eval"):
        assert key in meta, key
    assert meta["observation"]["size"] == 61 and meta["vehicle"]["name"] == "quadrotor"
    assert meta["eval"]["episodes"] == 4 and meta["eval"]["purpose"] == "eval"
    assert "--config RL-Opt-Liss-FF_quadrotor" in meta["command"]
    # the commit is the one training ran at (config.json's), one per command line
    config = json.loads((tmp / "run" / "config.json").read_text())
    assert meta["commit"] == config["commit"] and meta["commit_history"] == [config["commit"]]
    assert [f[0] for f in meta["observation"]["fields"]][-1] == "horizon"


def test_batch_one_equals_batch(exported):
    controller = PolicyController(str(exported[1]), QUADROTOR)
    ob = _observation(6)
    batch = controller.act(ob)
    assert batch.shape == (6, 4)
    for i in range(6):
        one = _observation(6)
        single = type(one)(
            one.state.index([i]),
            _point(one.com, i),
            _point(one.ee, i),
            type(one.reference)(one.reference.goals[i : i + 1], one.reference.rate[i : i + 1]),
            one.time[i : i + 1],
        )
        torch.testing.assert_close(controller.act(single), batch[i : i + 1], atol=1e-5, rtol=1e-6)


def _point(p, i):
    return type(p)(
        p.position_w[i : i + 1],
        p.velocity_w[i : i + 1],
        p.yaw[i : i + 1],
        p.omega_w[i : i + 1],
        p.rotation_wb[i : i + 1],
    )


def test_mismatches_are_refused(exported, tmp_path):
    policy = load_policy(exported[1])
    with pytest.raises(ValueError, match="vehicle"):
        PolicyController(policy, AERIAL_MANIPULATOR)
    with pytest.raises(ValueError, match="mode 'none'"):
        PolicyController(policy, QUADROTOR, mode="none")
    controller = PolicyController(policy, QUADROTOR)
    with pytest.raises(ValueError, match="future goals"):
        controller.act(_observation(2, horizon=0))
    meta = dict(policy.metadata)
    meta["observation"] = {**meta["observation"], "mode": "none", "size": 21, "fields": []}
    with pytest.raises(ValueError, match="observation size"):
        save_policy(tmp_path / "bad.pt", policy.network, meta)
    with pytest.raises(FileNotFoundError, match="no policy named"):
        load_policy("RL-Does-Not-Exist")


def _tiny(name: str, **overrides):
    """Config NAME under the cpu schedule, shrunk to 8 environments x 4 steps and one hidden
    layer of 16 (seconds per test), with OVERRIDES."""
    return get_config(name, "cpu", num_envs=8, num_steps_per_env=4, hidden_dims=(16,), **overrides)


def test_seeded_training_is_reproducible(tmp_path):
    cfg = _tiny("RL-Opt-Hover-None_quadrotor")
    states = []
    for k in range(2):
        trainer = train_rl.Trainer(cfg, tmp_path / f"r{k}", seed=5, tensorboard=False, quiet=True)
        trainer.train(2)
        states.append(trainer.alg.get_policy().state_dict())
    for name, value in states[0].items():
        assert torch.equal(value, states[1][name]), name
    # the first iteration is checkpointed at once (a run killed in its first minute resumes)
    assert runs.checkpoints(tmp_path / "r1") == [tmp_path / "r1" / f"model_{k}.pt" for k in (1, 2)]
    assert runs.checkpoints(tmp_path / "none") == []
    resumed = train_rl.Trainer(cfg, tmp_path / "r2", seed=5, tensorboard=False, quiet=True)
    resumed.load_checkpoint(tmp_path / "r1" / "model_2.pt")
    assert resumed.iteration == 2 and resumed.env.total_env_steps == 2 * 8 * 4


def test_every_named_config_parses():
    for name in example_names():
        cfg = get_config(name, "paper")
        assert cfg.ppo.hidden_dims == (256, 256, 256) and cfg.steps_per_iteration == 4096 * 64
    assert parse_model_name("RL-Opt-Hover-None-COM_aerial_manipulator").layout.point == "com"
    assert parse_model_name("RL-Opt-Liss-FF-DR20-Realistic_quadrotor").dr_level == 0.2
    with pytest.raises(ValueError, match="only applies"):
        parse_model_name("RL-Opt-Liss-FF-COM_quadrotor")


def test_validation_scores_checkpoints_and_the_best_one_is_exported(tmp_path):
    """With val_every_s, every validation appends a row to val.jsonl (purpose 'val'), the best
    is kept as best_val.pt, and export ships it (not the last iteration) with its val score."""
    cfg = _tiny("RL-Opt-Hover-None_quadrotor", val_every_s=1e-9, val_episodes=3)
    trainer = train_rl.Trainer(cfg, tmp_path / "run", seed=2, tensorboard=False, quiet=True)
    trainer.train(3)
    rows = [json.loads(line) for line in (tmp_path / "run" / "val.jsonl").read_text().splitlines()]
    # after each iteration; the final one is not scored twice
    assert [r["iteration"] for r in rows] == [1, 2, 3]
    assert all(r["val_episodes"] == 3 for r in rows)
    best = max(rows, key=lambda r: r["val_reward_mean"])
    assert trainer.best_val["val_reward_mean"] == best["val_reward_mean"]
    policy = trainer.export(tmp_path / "p.pt", eval_episodes=2, command="test")
    sel = policy.metadata["selection"]
    assert sel["iteration"] == best["iteration"]
    assert sel["val_reward_mean"] == best["val_reward_mean"]
    # the exported network is the best one's, scored again on 'val' it gives the same number
    again = train_rl.evaluate(policy, cfg, 3, purpose="val")
    assert again["reward_mean"] == pytest.approx(best["val_reward_mean"], abs=1e-5)
    assert policy.metadata["eval"]["purpose"] == "eval"
    # the file carries its whole 'val' curve, so the curve can be redrawn without the run dir
    curve = load_policy(tmp_path / "p.pt").metadata["val_curve"]
    assert [r["val_reward_mean"] for r in curve] == [r["val_reward_mean"] for r in rows]
    assert [r["env_steps"] for r in curve] == [r["env_steps"] for r in rows]
    last = trainer.export(tmp_path / "l.pt", eval_episodes=0, command="test", select="last")
    assert last.metadata["selection"] == {"rule": "last iteration"}


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--num-envs", "0"], "num_envs' must be an integer >= 1"),
        (["--init-std", "0.2", "--min-std", "0.3"], "min_std < init_std"),
        (["--entropy-coef", "-1"], "entropy_coef"),
    ],
)
def test_bad_configs_fail_in_one_line_before_training(argv, message, capsys, tmp_path):
    rc = train_rl.main(
        [
            "--config",
            "RL-Opt-Liss-FF_quadrotor",
            *argv,
            "--run-dir",
            str(tmp_path / "r"),
            "--no-tensorboard",
        ]
    )
    err = capsys.readouterr().err.strip()
    assert rc == 2 and message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--iterations", "-1"], "--iterations must be >= 1"),
        (["--iterations", "0"], "--iterations must be >= 1"),
        (["--time-budget-min", "0"], "--time-budget-min must be positive"),
        (["--resume", "/nonexistent/model_3.pt"], "does not exist"),
        (["--device", "banana"], "'banana' is not a torch device"),
    ],
)
def test_bad_arguments_are_usage_errors(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_info:
        train_rl.main(["--config", "RL-Opt-Liss-FF_quadrotor", *argv])
    assert exit_info.value.code == 2 and message in capsys.readouterr().err


def test_evaluate_policy_rewrites_the_held_out_summary_and_keeps_the_network(exported, tmp_path):
    from training import evaluate_policy

    path = tmp_path / "again.pt"
    before = load_policy(exported[1])
    save_policy(path, before.network, before.metadata)
    summary = evaluate_policy.evaluate_file(path, episodes=3)
    after = load_policy(path)
    # (json round trip: an undefined RMSE of a tiny policy whose episodes all fail is NaN, and
    # NaN != NaN; as text the two summaries must be the same)
    assert json.dumps(after.metadata["eval"]) == json.dumps(summary)
    assert summary["episodes"] == 3 and summary["purpose"] == "eval"
    assert json.dumps(after.metadata["eval_previous"]) == json.dumps(before.metadata["eval"])
    assert after.metadata["eval_commit"]
    for name, value in before.network.state_dict().items():
        assert torch.equal(value, after.network.state_dict()[name]), name


def test_float64_batch_one_path_equals_the_batched_network_to_rounding(exported):
    """The policy node runs batch 1 through the numpy copy of the network in the controller's
    precision: in float64 it equals the batched torch network to 1e-12, so a float64 node and a
    float64 rollout agree (the bag-vs-rollout parity)."""
    controller = PolicyController(str(exported[1]), QUADROTOR, dtype=torch.float64)
    ob = _observation(4)
    obs = controller.observe(ob).double()
    batch = controller.act_raw(obs)
    for i in range(4):
        single = torch.from_numpy(controller._numpy(obs[i : i + 1].numpy()))
        assert single.dtype == torch.float64
        torch.testing.assert_close(single, batch[i : i + 1], atol=1e-12, rtol=1e-12)


def test_final_std_ceiling_lowers_the_noise_once_delta_p_is_final(tmp_path):
    """final_max_std caps the action std from the iteration at which δ_p reaches its final
    value (here from the start), survives a resume, and leaves a run before that point alone;
    a checkpoint written before the field existed still resumes."""
    from training.train_config import apply_overrides

    def action_std(tr):  # what the actor samples with
        dist = tr.alg.get_policy().distribution
        return dist.std_param.detach().clamp(*dist.std_range)

    def trainer(final_max_std, initial, name):
        cfg = _tiny("RL-Opt-Hover-None_quadrotor", init_std=0.5, final_max_std=final_max_std)
        cfg = apply_overrides(cfg, curriculum={"initial": initial})
        return train_rl.Trainer(cfg, tmp_path / name, seed=3, tensorboard=False, quiet=True)

    capped = trainer(0.2, 0.1, "capped")
    capped.train(2)
    std = action_std(capped)
    assert std.max().item() <= 0.2 + 1e-7 and std.min().item() > 0.1
    early = trainer(0.2, 0.8, "early")  # δ_p still 0.8: no cap yet
    early.train(2)
    assert action_std(early).min().item() > 0.4
    resumed = trainer(0.2, 0.1, "resumed")
    resumed.load_checkpoint(tmp_path / "capped" / "model_2.pt")
    assert resumed.alg.get_policy().distribution.std_range[1] == 1.0  # as built ...
    resumed.train(1)
    assert resumed.alg.get_policy().distribution.std_range[1] == 0.2  # ... capped again
    assert action_std(resumed).max().item() <= 0.2 + 1e-7
    blob = torch.load(tmp_path / "early" / "model_2.pt", weights_only=False)
    del blob["infos"]["config"]["ppo"]["final_max_std"]  # as written before the field
    torch.save(blob, tmp_path / "old.pt")
    old = trainer(None, 0.8, "old")
    old.load_checkpoint(tmp_path / "old.pt")
    assert old.iteration == 2
    with pytest.raises(ValueError, match="final_max_std"):
        get_config("RL-Opt-Liss-FF_quadrotor", "cpu", final_max_std=1.5)


def _campaign_like(cfg, **schedule):
    """CFG on an env-step validation clock only (no wall-clock dependence)."""
    base = {"val_every_s": None, "save_every_s": None, "time_budget_s": None}
    return dataclasses.replace(
        cfg, schedule=dataclasses.replace(cfg.schedule, **{**base, **schedule})
    )


def test_a_resumed_run_continues_exactly_where_it_stopped(tmp_path):
    """Interrupted after iteration 4 with its newest checkpoint at 2, resumed from that one: the
    run reaches the same weights, learning rate, env-step count, δ_p position, validation clock,
    best policy and logs (no row twice) as the run that was never interrupted."""
    cfg = _campaign_like(
        _tiny("RL-Opt-Liss-FF_quadrotor", val_episodes=2), val_every_steps=64, save_every=2
    )
    straight = train_rl.Trainer(cfg, tmp_path / "a", seed=3, tensorboard=False, quiet=True)
    straight.train(5)
    stopped = train_rl.Trainer(cfg, tmp_path / "b", seed=3, tensorboard=False, quiet=True)
    stopped.train(4)
    (tmp_path / "b" / "model_4.pt").unlink()  # killed before its last checkpoint
    resumed = train_rl.Trainer(cfg, tmp_path / "b", seed=3, tensorboard=False, quiet=True)
    resumed.load_checkpoint(tmp_path / "b" / "model_2.pt")
    assert resumed.iteration == 2 and resumed.env.total_env_steps == 2 * 32
    resumed.train(3)

    a, b = straight.alg.get_policy().state_dict(), resumed.alg.get_policy().state_dict()
    for name, value in a.items():
        assert torch.equal(value, b[name]), name
    assert resumed.alg.learning_rate == straight.alg.learning_rate
    assert resumed.env.total_env_steps == straight.env.total_env_steps == 5 * 32
    assert resumed._next_val_step == straight._next_val_step == 192
    timing = ("train_time_s", "collect_s", "learn_s", "steps_per_s", "val_s")

    def untimed(row):  # (NaN: the undefined RMSE of a validation whose episodes all fail)
        return {k: "nan" if v != v else v for k, v in row.items() if k not in timing}

    assert untimed(resumed.best_val) == untimed(straight.best_val)

    def rows(run, name):
        return [untimed(r) for r in runs.read_jsonl(tmp_path / run / name)]

    assert [r["iteration"] for r in rows("b", "progress.jsonl")] == [1, 2, 3, 4, 5]
    assert rows("b", "progress.jsonl") == rows("a", "progress.jsonl")
    assert [r["iteration"] for r in rows("b", "val.jsonl")] == [2, 4, 5]
    assert rows("b", "val.jsonl") == rows("a", "val.jsonl")
    best_a, best_b = (load_policy(tmp_path / run / "best_val.pt") for run in ("a", "b"))
    for name, value in best_a.network.state_dict().items():
        assert torch.equal(value, best_b.network.state_dict()[name]), name


def test_the_plateau_rule_and_the_step_cap_stop_a_run(tmp_path):
    """max_env_steps stops at the first iteration past it and validates there; with a plateau
    gain the run stops at the first validation where the rule holds, which judge() agrees with."""
    cfg = _campaign_like(
        _tiny("RL-Opt-Hover-None_quadrotor", val_episodes=2),
        val_every_steps=32,
        max_env_steps=4 * 32,
        keep_checkpoints=1,
    )
    capped = train_rl.Trainer(cfg, tmp_path / "cap", tensorboard=False, quiet=True)
    capped.train(100)
    assert capped.iteration == 4 and capped.env.total_env_steps == 128
    assert [r["iteration"] for r in runs.read_jsonl(capped.val_path)] == [1, 2, 3, 4]
    assert runs.checkpoints(tmp_path / "cap") == [tmp_path / "cap" / "model_4.pt"]
    # a huge gain threshold: the plateau holds at the first validation past the minimum
    plateau = dataclasses.replace(
        cfg,
        schedule=dataclasses.replace(
            cfg.schedule, max_env_steps=None, plateau_gain=1e9, plateau_min_env_steps=3 * 32
        ),
    )
    run = train_rl.Trainer(plateau, tmp_path / "plateau", tensorboard=False, quiet=True)
    run.train(100)
    assert run.iteration == 3 and run.verdict.state == "plateau"
    assert run.verdict == judge(runs.read_jsonl(run.val_path), run.plateau_rule)


def test_a_checkpoint_that_runs_code_is_refused(tmp_path):
    """--resume loads with weights_only: a pickled object that would execute is refused in one
    line naming the file, and so is a file that is not a checkpoint."""
    evil = tmp_path / "model_1.pt"
    torch.save({"infos": {}, "actor_state_dict": {}, "payload": _Payload()}, evil)
    with pytest.raises(ValueError, match="not a loadable training checkpoint") as err:
        train_rl.policy_from_checkpoint(evil)
    assert str(evil) in str(err.value) and "weights_only=False" not in str(err.value)
    assert not (Path(__file__).parent / "pwned").exists()
    plain = tmp_path / "model_2.pt"
    torch.save({"weights": torch.zeros(2)}, plain)
    with pytest.raises(ValueError, match="not a training checkpoint"):
        train_rl.policy_from_checkpoint(plain)


class _Payload:
    def __reduce__(self):
        import pathlib

        return (pathlib.Path.touch, (pathlib.Path(__file__).parent / "pwned",))


def test_resume_from_a_file_that_is_not_a_checkpoint_is_one_line(tmp_path, capsys):
    bad = tmp_path / "model_7.pt"
    bad.write_bytes(b"not a checkpoint")
    argv = [
        "--config",
        "RL-Opt-Liss-FF_quadrotor",
        *TINY,
        "--run-dir",
        str(tmp_path / "r"),
        "--resume",
        str(bad),
    ]
    assert train_rl.main(argv) == 2
    err = capsys.readouterr().err
    assert f"--resume '{bad}'" in err and "not a loadable training checkpoint" in err
    assert len(err.strip().splitlines()) == 1 and "weights_only" not in err


def test_a_checkpoint_config_with_the_retired_compiled_field_still_resumes():
    """Checkpoints of the running campaign were written with env.compiled (a no-op since the
    Warp kernels, now gone): they must still load and match the current config."""
    cfg = get_config("RL-Opt-Liss-FF_quadrotor", "cpu")
    old = cfg.to_dict()
    old["env"]["compiled"] = False
    assert train_rl._identity(old) == train_rl._identity(cfg.to_dict())


DATA = Path(__file__).resolve().parents[1] / "data" / "training"


def test_a_checkpoint_written_before_the_trainer_was_split_resumes_exactly(tmp_path):
    """tests/data/training/pre_split_model_2.pt was written by the one-file trainer (commit
    70dd6a2, the format of the running campaign's checkpoints): iteration 2 of the tiny run of
    the test above (seed 3). Resumed by today's code to iteration 5, it reaches the weights,
    learning rate, env-step count, validation clock and log rows that the uninterrupted run of
    that commit reached (pre_split_expected_after_5.pt)."""
    from training.train_config import config_from_dict

    blob = runs.load_checkpoint_blob(DATA / "pre_split_model_2.pt")
    expected = torch.load(DATA / "pre_split_expected_after_5.pt", weights_only=True)
    cfg = config_from_dict(blob["infos"]["config"])
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    checkpoint = run_dir / "model_2.pt"
    checkpoint.write_bytes((DATA / "pre_split_model_2.pt").read_bytes())
    resumed = train_rl.Trainer(cfg, run_dir, seed=3, tensorboard=False, quiet=True)
    resumed.load_checkpoint(checkpoint)
    assert resumed.iteration == 2 and resumed.env.total_env_steps == 64
    resumed.train(3)
    actor = resumed.alg.get_policy().state_dict()
    assert set(actor) == set(expected["actor"])
    for name, value in expected["actor"].items():
        assert torch.equal(actor[name], value), name
    assert resumed.alg.learning_rate == expected["learning_rate"]
    assert resumed.env.total_env_steps == expected["env_steps"] == 160
    assert resumed._next_val_step == expected["next_val_step"] == 192
    timing = ("train_time_s", "collect_s", "learn_s", "steps_per_s", "val_s")

    def untimed(row):
        return {k: "nan" if v != v else v for k, v in row.items() if k not in timing}

    progress = [untimed(r) for r in runs.read_jsonl(run_dir / "progress.jsonl")]
    assert progress == [untimed(r) for r in expected["progress"][2:]]
    val = [untimed(r) for r in runs.read_jsonl(run_dir / "val.jsonl")]
    assert val == [untimed(r) for r in expected["val"] if r["iteration"] > 2]
