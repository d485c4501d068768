"""Expert training on the 1-D point mass: learning, value sanity, checkpoints and resume."""

import csv
import json

import jax
import numpy as np
import pytest

from steerbench.agents.sac import SACConfig
from steerbench.experts.cloning import bc_warmstart
from point_mass import PointMassEnv, point_mass_demos
from steerbench.experts.train import (
    ExpertConfig,
    ExpertTrainer,
    measure_selection,
    select_checkpoints,
    settings_compatible,
    write_selection,
)

from steerbench.runs.evaluation import discounted_returns

from conftest import POINT_MASS_STEPS, TINY_SAC, quiet, tiny_config


@pytest.mark.slow
def test_sac_learns_the_point_mass_and_q_stays_in_the_unit_interval(trained_point_mass):
    trained = trained_point_mass
    out, rows = trained
    # evaluations happen at the first episode boundary (horizon 30) at or past each
    # multiple of eval_every, the last at the end of the budget
    steps = [r["step"] for r in rows]
    marks = list(range(1000, POINT_MASS_STEPS + 1, 1000))
    assert steps[0] == 0 and len(steps) == len(marks) + 1
    for mark, step in zip(marks, steps[1:]):
        assert mark <= step < mark + 30
    assert rows[0]["success_rate"] < 0.5  # the untrained policy mostly fails
    assert max(r["success_rate"] for r in rows[-2:]) >= 0.9
    # backup entropy off and a 0/1 reward that ends the episode: true Q lies in [0, 1]
    for row in rows[1:]:
        assert -0.05 <= row["q_mean"] <= 1.05, row


@pytest.mark.slow
def test_eval_csv_and_checkpoints_are_written(trained_point_mass):
    trained = trained_point_mass
    out, rows = trained
    with open(out / "eval.csv") as handle:
        table = list(csv.DictReader(handle))
    assert list(table[0]) == ["step", "success_rate", "return", "episode_length", "q_mean", "q_bias",
                              "q_abs_error", "wall_s", "kind"]
    assert {row["kind"] for row in table} == {"rl"}
    for row in table:
        assert float(row["q_abs_error"]) >= abs(float(row["q_bias"]))
    assert [int(r["step"]) for r in table] == [r["step"] for r in rows]
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == sorted(
        f"step_{r['step']}.msgpack" for r in rows
    )
    assert not list(out.glob("**/*.tmp"))


def test_a_rerun_over_a_complete_state_writes_eval_csv_again(tmp_path):
    """Snakemake's --forcerun deletes the outputs (eval.csv), not state.pkl: the rerun resumes a finished run,
    trains nothing, and must still leave eval.csv with the same rows."""
    config = tiny_config(total_steps=120, eval_every=60)
    rows = ExpertTrainer(PointMassEnv(), point_mass_demos(2), config, tmp_path, log=quiet).run()
    written = (tmp_path / "eval.csv").read_text()
    (tmp_path / "eval.csv").unlink()
    lines = []
    again = ExpertTrainer(PointMassEnv(), point_mass_demos(2), config, tmp_path, log=lines.append).run()
    assert any(line.startswith("[resume]") for line in lines)
    assert [r["step"] for r in again] == [r["step"] for r in rows]
    assert (tmp_path / "eval.csv").read_text() == written


@pytest.mark.slow
def test_killed_run_resumes_to_the_same_result(tmp_path):
    config = tiny_config(total_steps=1000, eval_every=500)
    reference = ExpertTrainer(PointMassEnv(), point_mass_demos(5), config, tmp_path / "a", log=quiet)
    reference_rows = reference.run()

    # "kill" after the first half: a run whose budget ends at 500, then a fresh process-like restart
    partial = ExpertTrainer(PointMassEnv(), point_mass_demos(5), tiny_config(total_steps=500, eval_every=500), tmp_path / "b", log=quiet)
    partial.run()
    resumed = ExpertTrainer(PointMassEnv(), point_mass_demos(5), config, tmp_path / "b", log=quiet)
    resumed_rows = resumed.run()

    assert [r["success_rate"] for r in resumed_rows] == [r["success_rate"] for r in reference_rows]
    for a, b in zip(jax.tree_util.tree_leaves(reference.agent.actor.params),
                    jax.tree_util.tree_leaves(resumed.agent.actor.params)):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    assert [r["step"] for r in resumed_rows] == [r["step"] for r in reference_rows]
    last = f"step_{reference_rows[-1]['step']}.msgpack"
    assert (tmp_path / "a" / "checkpoints" / last).read_bytes() == (tmp_path / "b" / "checkpoints" / last).read_bytes()


def test_checkpoint_round_trip_is_bit_exact(tmp_path):
    trainer = ExpertTrainer(PointMassEnv(), point_mass_demos(2), tiny_config(total_steps=200, eval_every=200), tmp_path, log=quiet)
    trainer.run()
    restored = ExpertTrainer(PointMassEnv(), point_mass_demos(2), tiny_config(total_steps=200, eval_every=200), tmp_path, log=quiet)
    assert restored.load_state()
    for a, b in zip(jax.tree_util.tree_leaves(trainer.agent), jax.tree_util.tree_leaves(restored.agent)):
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    assert restored.online.size == trainer.online.size >= 200  # runs end at an episode boundary
    np.testing.assert_array_equal(restored.online.data["observations"], trainer.online.data["observations"])
    assert restored.rng.bit_generator.state == trainer.rng.bit_generator.state


def test_selection_picks_the_best_and_the_in_band_checkpoint_closest_to_60_percent(tmp_path):
    rates = [(0, 0.0), (10, 0.5), (15, 0.66), (20, 0.58), (30, 0.9), (40, 0.9)]
    rows = [{"step": s, "success_rate": r} for s, r in rates]
    chosen = select_checkpoints(rows)
    assert chosen["pi_star"]["step"] == 40 and chosen["pi_star"]["eval_success_rate"] == 0.9
    assert chosen["pi_h"]["step"] == 20 and chosen["pi_h"]["in_band"]  # 0.58 is nearer 0.6 than 0.66 or 0.5
    outside = select_checkpoints([{"step": 0, "success_rate": 0.0}, {"step": 5, "success_rate": 0.8}])
    assert outside["pi_h"]["step"] == 5 and not outside["pi_h"]["in_band"] and "closest" in outside["pi_h"]["note"]
    write_selection(tmp_path, {**chosen, "task": "lift"})
    assert json.loads((tmp_path / "selected.json").read_text())["pi_star"]["checkpoint"] == "checkpoints/step_40.msgpack"


@pytest.mark.slow
def test_selected_checkpoints_are_measured_again_on_disjoint_test_seeds(trained_point_mass):
    trained = trained_point_mass
    out, rows = trained
    config = tiny_config(test_episodes=30)
    seen = []

    class RecordingEnv(PointMassEnv):
        def reset(self, *, seed=None, options=None):
            seen.append(seed)
            return super().reset(seed=seed, options=options)

    from steerbench.experts.bundle import load_agent

    template = ExpertTrainer(PointMassEnv(), point_mass_demos(1), config, out / "unused", log=quiet).agent
    measured = measure_selection(select_checkpoints(rows), lambda rel: load_agent(out / rel, template),
                                 RecordingEnv(), config, log=quiet)
    assert seen == list(range(config.test_seed, config.test_seed + 30)) * 2  # pi*, then pi_h
    assert not set(seen) & set(range(config.eval_seed, config.eval_seed + config.eval_episodes))
    star = measured["pi_star"]
    assert star["test_episodes"] == 30 and star["test_seeds"] == [config.test_seed, config.test_seed + 29]
    assert star["test_success_rate"] >= 0.8  # the trained point-mass policy generalises to new starts
    human = measured["pi_h"]
    assert human["test_episodes"] == 30 and human["test_seeds"] == star["test_seeds"]  # the same held-out seeds
    assert np.isfinite(human["test_q_bias"]) and human["test_success_rate"] in {k / 30 for k in range(31)}


def test_discounted_returns_of_a_sparse_terminal_reward():
    np.testing.assert_allclose(discounted_returns(np.array([0.0, 0.0, 1.0]), 0.9), [0.81, 0.9, 1.0])
    np.testing.assert_allclose(discounted_returns(np.zeros(4), 0.99), np.zeros(4))


def test_test_seeds_overlapping_the_evaluation_seeds_are_refused():
    with pytest.raises(ValueError, match="experts.test_seed: test episodes 100010.. overlap"):
        tiny_config(eval_seed=100_000, eval_episodes=20, test_seed=100_010)


def test_evaluations_come_closer_together_while_the_curve_rises(tmp_path):
    trainer = ExpertTrainer(PointMassEnv(), point_mass_demos(1), tiny_config(eval_every=1000, rise_eval_every=250),
                            tmp_path, log=quiet)
    assert trainer._eval_spacing() == 1000  # nothing evaluated yet
    trainer.eval_rows = [{"success_rate": 0.0}, {"success_rate": 0.1}]
    assert trainer._eval_spacing() == 1000  # not yet rising (below rise_from, 0.2)
    trainer.eval_rows.append({"success_rate": 0.3})
    assert trainer._eval_spacing() == 250  # rising
    trainer.eval_rows.append({"success_rate": 0.75})
    assert trainer._eval_spacing() == 1000  # past the pi_h band
    # the training episodes can start the rise before any evaluation does
    trainer.eval_rows = [{"success_rate": 0.0}]
    trainer.recent.extend([True] * 5 + [False] * 15)  # 25 % of the last 20
    assert trainer._eval_spacing() == 250
    with pytest.raises(ValueError, match="experts.rise_eval_every"):
        tiny_config(eval_every=1000, rise_eval_every=2000)


def test_a_saved_run_without_a_newer_field_resumes_only_if_that_field_is_at_its_default():
    defaults = {"a": 1, "new": None, "sac": {"lr": 3e-4, "clip": (0.0, 1.0)}}
    saved = {"a": 1, "sac": {"lr": 3e-4}}
    assert settings_compatible(saved, defaults, defaults)
    assert not settings_compatible(saved, {**defaults, "new": 5}, defaults)
    assert not settings_compatible(saved, {**defaults, "sac": {"lr": 3e-4, "clip": None}}, defaults)
    assert not settings_compatible({**saved, "gone": 1}, defaults, defaults)  # a field the code no longer has
    assert not settings_compatible(None, defaults, defaults)


def test_demos_of_another_action_mode_are_refused(tmp_path):
    demos = point_mass_demos(1)

    class TwoDimActions(PointMassEnv):
        def __init__(self):
            super().__init__()
            import gymnasium as gym

            self.action_space = gym.spaces.Box(-1, 1, (2,), np.float32)

    with pytest.raises(ValueError, match="another env.action_mode"):
        ExpertTrainer(TwoDimActions(), demos, tiny_config(), tmp_path, log=quiet)


def test_bundle_serves_pi_star_q_star_v_star_and_pi_h(tmp_path):
    from steerbench.envs.tasks import EnvConfig, ManipulationEnv
    from steerbench.experts.bundle import ExpertBundle
    from steerbench.config import to_jsonable

    # a real (tiny) Lift run, so the bundle is loaded exactly as the rule writes it
    env = ManipulationEnv(EnvConfig(task="lift", horizon=20))
    sac = SACConfig(hidden_dims=(16,), batch_size=8, utd_ratio=1, num_qs=2)
    config = ExpertConfig(total_steps=40, start_training=10, eval_every=20, eval_episodes=1, log_every=40, replay_capacity=100, sac=sac)
    from steerbench.data.demos import TransitionDataset

    obs, _ = env.reset(seed=0)
    step = env.step(np.zeros(7, np.float32))
    demos = TransitionDataset(obs[None], np.zeros((1, 7), np.float32), np.zeros(1, np.float32), step[0][None],
                        np.zeros(1, np.float32), np.zeros(1, np.int64))
    rows = ExpertTrainer(env, demos, config, tmp_path, log=quiet).run()
    write_selection(tmp_path, {**select_checkpoints(rows),
                               "run": {"env": to_jsonable(env.config), "experts": to_jsonable(config)}})

    bundle = ExpertBundle.load(tmp_path)
    states = np.stack([obs, step[0], obs])
    actions = bundle.pi_star(states)
    assert actions.shape == (3, 7) and np.all(np.abs(actions) <= 1)
    assert bundle.pi_h(states).shape == (3, 7)
    q = bundle.q_star(states, actions)
    v = bundle.v_star(states)
    assert q.shape == v.shape == (3,)
    np.testing.assert_array_equal(v[0], v[2])  # fixed key: the same state, the same value
    # independent of the batch, up to float32 rounding: XLA's CPU kernels block a 1-row and a 3-row matmul
    # differently on some CPUs (1e-6 failed by 3e-8 in 0.032 on an AMD EPYC; a batch-coupled V* would be off by far more)
    np.testing.assert_allclose(bundle.v_star(states[:1]), v[:1], rtol=1e-5)
    # V*(s) is the average of Q*(s, a) over the documented draws a = tanh(mean + std * eps)
    from steerbench.experts.bundle import V_KEY

    noise = np.asarray(jax.random.normal(jax.random.PRNGKey(V_KEY), (bundle.v_samples, 7)))
    means, log_stds = bundle.star.actor.apply_fn({"params": bundle.star.actor.params}, states)
    manual = np.mean([bundle.q_star(states, np.tanh(means + np.exp(log_stds) * eps)) for eps in noise], axis=0)
    np.testing.assert_allclose(v, manual, rtol=1e-4, atol=1e-6)


def test_bundle_reports_a_missing_selection(tmp_path):
    from steerbench.errors import InputError
    from steerbench.experts.bundle import ExpertBundle

    with pytest.raises(InputError, match="selected.json: no selection; run the expert rule first"):
        ExpertBundle.load(tmp_path)


def test_resume_with_other_settings_is_refused(tmp_path):
    ExpertTrainer(PointMassEnv(), point_mass_demos(1), tiny_config(total_steps=100, eval_every=100), tmp_path, log=quiet).run()
    changed = ExpertTrainer(PointMassEnv(), point_mass_demos(1), tiny_config(total_steps=100, eval_every=50), tmp_path, log=quiet)
    with pytest.raises(ValueError, match="state.pkl: holds a run with other experts settings"):
        changed.run()
    assert (tmp_path / "state.pkl").is_file()  # nothing already computed is thrown away


def test_bc_warm_start_then_critic_warm_up_before_the_actor_learns(tmp_path):
    # updates happen at env steps 50..end (the run ends at the episode boundary at or after 200);
    # the actor joins from step 50 + 100 = 150 on
    config = tiny_config(total_steps=200, start_training=50, eval_every=200, eval_episodes=1,
                         bc_warmstart_steps=10, critic_warmup_steps=100)
    trainer = ExpertTrainer(PointMassEnv(), point_mass_demos(2), config, tmp_path, log=quiet)
    trainer.run()
    end = trainer.step
    assert end >= 200
    assert int(trainer.agent.actor.step) == 10 + (end - 150 + 1)
    assert int(trainer.agent.critic.step) == (end - 50 + 1) * TINY_SAC.utd_ratio
    assert int(trainer.agent.temperature.step) == end - 150 + 1


def test_bc_warm_start_keeps_the_clone_that_scored_best(tmp_path):
    trainer = ExpertTrainer(PointMassEnv(), point_mass_demos(2), tiny_config(), tmp_path, log=quiet)
    demos, start = trainer.algorithm.offline, trainer.agent
    scores = iter([0.2, 0.6, 0.6, 0.1])  # at BC steps 3, 6, 9 and the last, 10: the later of the ties wins

    def score(_agent):
        return next(scores)

    kept, rows = bc_warmstart(start, demos, 10, 8, 1e-3, np.random.default_rng(0), quiet, select_every=3, score=score)
    assert rows == [{"bc_step": 3, "success_rate": 0.2}, {"bc_step": 6, "success_rate": 0.6},
                    {"bc_step": 9, "success_rate": 0.6}, {"bc_step": 10, "success_rate": 0.1}]
    nine, no_rows = bc_warmstart(start, demos, 9, 8, 1e-3, np.random.default_rng(0), quiet)
    assert no_rows == []
    for got, want in zip(jax.tree_util.tree_leaves(kept.actor.params), jax.tree_util.tree_leaves(nine.actor.params)):
        np.testing.assert_array_equal(got, want)
    assert kept.actor.tx is start.actor.tx  # RL starts with its own optimiser, not the warm start's


def test_bc_selection_is_written_and_its_seeds_kept_apart(tmp_path):
    config = tiny_config(total_steps=60, start_training=50, eval_every=60, eval_episodes=1, bc_warmstart_steps=4,
                         bc_select_every=2, bc_select_episodes=2)
    ExpertTrainer(PointMassEnv(), point_mass_demos(2), config, tmp_path, log=quiet).run()
    with open(tmp_path / "bc_selection.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["bc_step"]) for r in rows] == [2, 4]
    assert all(0.0 <= float(r["success_rate"]) <= 1.0 for r in rows)
    with pytest.raises(ValueError, match="experts.bc_select_seed: selection episodes 100005.. overlap the evaluation"):
        tiny_config(bc_warmstart_steps=4, bc_select_every=2, bc_select_seed=100_005)
    with pytest.raises(ValueError, match=r"experts.bc_select_every: expected at most bc_warmstart_steps \(4\)"):
        tiny_config(bc_warmstart_steps=4, bc_select_every=5)


def test_negative_budgets_are_refused_by_name():
    with pytest.raises(ValueError, match="experts.critic_warmup_steps"):
        tiny_config(critic_warmup_steps=-1)


def test_a_rise_brings_the_next_evaluation_forward(tmp_path):
    config = tiny_config(total_steps=1000, eval_every=1000, rise_eval_every=250, eval_episodes=10)
    rows = ExpertTrainer(PointMassEnv(), point_mass_demos(5), config, tmp_path, log=quiet).run()
    steps = [r["step"] for r in rows]
    assert rows[0]["success_rate"] >= config.rise_from  # rising from the start
    for mark, step in zip([250, 500, 750], steps[1:4]):  # at the first episode boundary past each mark
        assert mark <= step < mark + 30
