"""The learning algorithms: routing of hand-made transition streams, their losses, and the registry's contract."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from steerbench.agents.distributions import tanh_gaussian_log_prob
from steerbench.algorithms import ALGORITHMS, LearnerSpec, Transition, algorithm_config, make_algorithm
from steerbench.algorithms.steer import pair_weights
from steerbench.config import ConfigError
from point_mass import point_mass_demos

from point_mass_runs import TINY_BC, TINY_SAC, point_mass_loop

DEMOS = point_mass_demos(2)


def spec(**changes) -> LearnerSpec:
    base = dict(obs_dim=2, action_dim=1, demos=DEMOS, seed=0, sac=TINY_SAC, bc=TINY_BC, replay_capacity=100,
                start_training=0)
    return LearnerSpec(**{**base, **changes})


def transition(step: int, intervening: bool = False, onset: bool = False, reward: float = 0.0) -> Transition:
    """Step ``step`` of a hand-made stream: observation [step, 0.5]; the human acts +0.9, the learner -0.3."""
    return Transition(
        observation=np.array([step, 0.5], np.float32), policy_action=np.array([-0.3], np.float32),
        executed_action=np.array([0.9 if intervening else -0.3], np.float32), reward=reward,
        terminated=reward > 0, next_observation=np.array([step + 1, 0.5], np.float32),
        intervening=intervening, onset=onset, env_step=step, episode_step=step,
    )


# learner, learner, takeover of 3 steps (onset at 2), learner, success
STREAM = [transition(0), transition(1), transition(2, True, True), transition(3, True), transition(4, True),
          transition(5), transition(6, reward=1.0)]


def routed(name: str, **settings):
    algorithm = make_algorithm(name, spec(), settings)
    for step in STREAM:
        algorithm.route(step)
    return algorithm


def rows(buffer) -> np.ndarray:
    """The steps (observation[0]) of a replay buffer's rows, in insertion order."""
    return buffer.data["observations"][: len(buffer), 0]


def test_registry_has_the_papers_algorithms_and_their_variants():
    assert {"steer", "steer_no_decay", "hil", "hg_dagger", "hg_dagger_no_offline", "rlif",
            "rlif_task_reward", "pvp", "iwr", "sirius"} <= set(ALGORITHMS)  # and any added since
    assert algorithm_config("steer_no_decay").decay == 0.0
    assert algorithm_config("steer").decay == 5e-4
    assert algorithm_config("rlif_task_reward").task_reward is True
    assert algorithm_config("hg_dagger_no_offline").with_demos is False


def test_bad_algorithm_settings_name_the_path():
    with pytest.raises(ConfigError, match=r"algorithms\.steer\.decay: expected a number"):
        algorithm_config("steer", {"decay": "fast"})
    with pytest.raises(ConfigError, match=r"^algorithms\.steer\.decay: expected epsilon in \[0, 1\), got 1\.5$"):
        algorithm_config("steer", {"decay": 1.5})
    with pytest.raises(ConfigError, match=r"algorithms\.hil: unknown key\(s\) \['decay'\]"):
        algorithm_config("hil", {"decay": 0.1})
    with pytest.raises(ConfigError, match="algorithm 'dagger': expected one of"):
        algorithm_config("dagger")


# -- routing ------------------------------------------------------------------------------


def test_steer_routes_policy_steps_to_replay_and_pairs_to_intervene():
    steer = routed("steer")
    assert list(rows(steer.replay)) == [0, 1, 5, 6]
    pairs = steer.interventions
    assert list(pairs.observations[: len(pairs), 0]) == [2, 3, 4]
    assert np.allclose(pairs.actions[: len(pairs), 0], 0.9)  # the human's action, not the learner's
    assert len(steer.offline) == len(DEMOS)  # demos only


def test_steer_can_also_give_the_critic_the_human_transitions():
    steer = routed("steer", human_transitions_to_replay=True)
    assert list(rows(steer.replay)) == [0, 1, 2, 3, 4, 5, 6]
    assert len(steer.interventions) == 3


def test_hil_puts_everything_in_replay_and_interventions_in_the_offline_half():
    hil = routed("hil")
    assert list(rows(hil.replay)) == [0, 1, 2, 3, 4, 5, 6]
    assert np.allclose(hil.replay.data["actions"][2:5, 0], 0.9)
    assert list(rows(hil.offline)[len(DEMOS):]) == [2, 3, 4]
    assert len(routed("hil", interventions_to_offline=False).offline) == len(DEMOS)


def test_hil_can_keep_the_human_transitions_out_of_the_critic_to_diagnose_it():
    kept_out = routed("hil", interventions_to_offline=False, human_transitions_to_replay=False)
    assert list(rows(kept_out.replay)) == [0, 1, 5, 6]  # the learner's own steps; the human's were 2-4
    assert len(kept_out.offline) == len(DEMOS)
    copy_only = routed("hil", human_transitions_to_replay=False)
    assert list(rows(copy_only.replay)) == [0, 1, 5, 6]
    assert list(rows(copy_only.offline)[len(DEMOS):]) == [2, 3, 4]


def test_rlif_penalises_the_learners_transition_that_led_to_the_takeover():
    rlif = routed("rlif")
    # stored one step late: the learner's step 1 waits for step 2 (the onset) and is stored with -1
    assert list(rows(rlif.replay)) == [0, 1, 2, 3, 4, 5, 6]
    assert list(rlif.replay.data["rewards"][:7]) == [0, -1, 0, 0, 0, 0, 0]  # the success reward is dropped
    assert np.isclose(rlif.replay.data["actions"][1, 0], -0.3)  # the penalised action is the learner's
    assert np.all(rlif.offline.data["rewards"][: len(DEMOS)] == 0)
    assert len(rlif.offline) == len(DEMOS)  # the original has no second buffer for the human's steps
    assert rlif.sac.target_clip == pytest.approx((-100.0, 0.0))  # penalty / (1 - gamma): a -1 at most every step
    with_task = routed("rlif_task_reward")
    assert list(with_task.replay.data["rewards"][:7]) == [0, -1, 0, 0, 0, 0, 1]
    assert np.array_equal(with_task.offline.data["rewards"][: len(DEMOS)], DEMOS.rewards)
    assert with_task.sac.target_clip == pytest.approx((-100.0, 1.0))


def test_rlif_gives_no_penalty_to_a_takeover_at_the_episodes_first_step():
    rlif = make_algorithm("rlif", spec(), {})
    # episode A: one learner step, truncated; episode B: a takeover from t = 0, then a learner step
    stream = [transition(0), replace(transition(1, True, True), episode_step=0), replace(transition(2), episode_step=1),
              replace(transition(3, True, True), episode_step=2)]
    for step in stream:
        rlif.route(step)
    assert list(rows(rlif.replay)) == [0, 1, 2, 3]  # episode A's last step is stored when B starts
    assert list(rlif.replay.data["rewards"][:4]) == [0, 0, -1, 0]  # A's step is not blamed for B's first takeover
    assert rlif.pending is None


def test_rlif_returns_fit_inside_its_target_clip():
    from steerbench.algorithms.rlif import penalty_return_floor

    gamma = TINY_SAC.discount
    takeovers = np.array([0, 3, 9, 14])  # four takeovers in one episode: the return goes well below -1
    discounted = float(np.sum(-1.0 * gamma ** takeovers))
    clip = make_algorithm("rlif", spec(), {}).sac.target_clip
    assert discounted < -1.0 and clip[0] <= discounted <= clip[1]
    # the worst case, a takeover at every step of a long episode, still fits: the floor is -1 / (1 - gamma)
    worst = -float(np.sum(gamma ** np.arange(10_000)))
    assert clip[0] == pytest.approx(-1.0 / (1.0 - gamma)) and clip[0] <= worst and clip[1] == 0.0
    assert penalty_return_floor(-1.0, gamma) == clip[0]


def test_rlif_resumes_with_its_pending_transition():
    rlif = make_algorithm("rlif", spec(), {})
    for step in STREAM[:2]:
        rlif.route(step)
    state = rlif.state()
    resumed = make_algorithm("rlif", spec(), {})
    resumed.load_state(state)
    for algorithm in (rlif, resumed):
        for step in STREAM[2:]:
            algorithm.route(step)
    assert np.array_equal(rlif.replay.data["rewards"], resumed.replay.data["rewards"])
    assert list(resumed.replay.data["rewards"][:7]) == [0, -1, 0, 0, 0, 0, 0]


def test_hg_dagger_learns_from_demos_and_human_labels_only():
    dagger = routed("hg_dagger")
    assert len(dagger.data) == len(DEMOS) + 3
    assert np.allclose(dagger.data.actions[len(DEMOS): len(dagger.data), 0], 0.9)
    no_offline = routed("hg_dagger_no_offline")
    assert len(no_offline.data) == 3
    assert list(no_offline.data.observations[:3, 0]) == [2, 3, 4]


def test_pvp_routes_takeovers_with_both_actions_to_the_human_buffer():
    pvp = routed("pvp")
    assert list(rows(pvp.replay)) == [0, 1, 5, 6]  # the novice buffer: the learner's own steps
    human = slice(len(DEMOS), len(pvp.offline))
    assert list(pvp.offline.data["observations"][human, 0]) == [2, 3, 4]
    assert np.allclose(pvp.offline.data["actions"][human, 0], 0.9)  # a_h
    assert np.allclose(pvp.novice_actions[human, 0], -0.3)  # a_novice, what the learner proposed
    assert list(pvp.novice_known[: len(pvp.offline)]) == [0] * len(DEMOS) + [1, 1, 1]  # demos: no novice action
    assert np.all(pvp.replay.data["rewards"][:4] == 0) and np.all(pvp.offline.data["rewards"][: len(pvp.offline)] == 0)
    assert pvp.sac.target_clip == (-1.0, 1.0)


def test_pvp_proxy_targets_land_on_the_right_actions():
    pvp = routed("pvp", demos_as_human=False)
    batch, extra = pvp.sample(minibatches=2)
    human = extra["human_rows"] == 1
    assert human.sum() == len(human) // 2  # half of every minibatch from each buffer
    assert np.allclose(extra["human_actions"][human, 0], 0.9) and np.allclose(extra["novice_actions"][human, 0], -0.3)
    assert np.all(extra["novice_mask"][human] == 1) and np.all(extra["novice_mask"][~human] == 0)
    assert np.all(batch["rewards"] == 0)
    # the loss: mean over human rows of (Q(s,a_h) - 1)^2 + (Q(s,a_n) + 1)^2
    agent = pvp.agent
    params = agent.critic.params
    q = lambda actions: np.asarray(agent.critic.apply_fn({"params": params}, extra["observations"], actions))  # noqa: E731
    expected = np.mean(((q(extra["human_actions"]) - 1) ** 2).mean(0)[human] + ((q(extra["novice_actions"]) + 1) ** 2).mean(0)[human])
    assert np.isclose(float(agent.extra_critic_loss(params, extra)), expected, rtol=1e-5)
    assert np.isfinite(float(pvp.update(1)["critic_loss"]))


def test_pvp_masks_td_on_the_takeover_start_as_the_original():
    pvp = routed("pvp", demos_as_human=False)  # human buffer: steps 2 (onset), 3, 4
    assert list(pvp.takeover_start[: len(pvp.offline)]) == [1, 0, 0]
    batch, extra = pvp.sample(minibatches=4)
    human = extra["human_rows"] == 1
    onset = human & (np.round(batch["observations"][:, 0]) == 2)
    assert onset.any() and np.all(extra["td_mask"][onset] == 0)
    assert np.all(extra["td_mask"][~onset] == 1)
    # the critic's TD term leaves the masked rows out: their targets do not matter
    agent = pvp.agent
    assert agent.td_mask(extra) is extra["td_mask"]
    from steerbench.agents.losses import critic_loss

    qs, targets = np.ones((2, 4)), np.array([1.0, 1.0, 9.0, 1.0])
    assert float(critic_loss(qs, targets, np.array([1.0, 1.0, 0.0, 1.0]))) == 0.0
    assert float(critic_loss(qs, targets)) == 16.0
    unmasked = routed("pvp", demos_as_human=False, intervention_start_stop_td=False)
    assert np.all(unmasked.sample(minibatches=4)[1]["td_mask"] == 1)


def test_iwr_gives_interventions_half_of_every_batch():
    from steerbench.algorithms.base import DEMO, INTERVENTION, ROBOT

    iwr = routed("iwr")
    counts = iwr.data.counts()
    assert counts == {DEMO: len(DEMOS), ROBOT: 4, INTERVENTION: 3}  # a successful episode: all of it
    # through IWR's own minibatches: uniform sampling would put only 3 of the samples' mass on the corrections
    actions = np.concatenate([iwr.minibatch()["actions"][:, 0] for _ in range(400)])
    share = np.mean(actions == np.float32(0.9))
    assert abs(share - 0.5) < 0.03 and 3 / sum(counts.values()) < 0.3
    from steerbench.algorithms.iwr import class_masses

    masses = class_masses(0.5, counts)
    assert masses[INTERVENTION] == 0.5 and np.isclose(masses[DEMO] + masses[ROBOT], 0.5)
    assert np.isclose(masses[DEMO] / masses[ROBOT], len(DEMOS) / 4)  # the rest by count


@pytest.mark.parametrize("name", ["iwr", "sirius"])
def test_robot_steps_of_failed_episodes_are_not_imitated(name):
    from steerbench.algorithms.base import INTERVENTION, ROBOT

    failed = [replace(step, reward=0.0, terminated=False) for step in STREAM]  # truncated: no success
    next_episode = replace(transition(100), episode_step=0)
    algorithm = make_algorithm(name, spec(), {})
    for step in failed + [next_episode]:
        algorithm.route(step)
    counts = algorithm.data.counts()
    assert counts.get(ROBOT, 0) == 0 and counts[INTERVENTION] == 3  # corrections kept, the failure's steps dropped
    assert len(algorithm.episode_robot) == 1  # the new episode's step waits for its outcome
    keep_all = make_algorithm(name, spec(), {"robot_samples": "all"})
    for step in failed + [next_episode]:
        keep_all.route(step)
    assert sum(c for label, c in keep_all.data.counts().items() if label != INTERVENTION) - len(DEMOS) == 4
    with pytest.raises(ConfigError, match=rf"^algorithms\.{name}\.robot_samples: expected one of"):
        algorithm_config(name, {"robot_samples": "some"})


def test_sirius_relabels_the_steps_before_a_takeover_and_never_imitates_them():
    from steerbench.algorithms.base import DEMO, INTERVENTION, PRE_INTERVENTION, ROBOT

    sirius = make_algorithm("sirius", spec(), {"pre_intervention_steps": 2})
    stream = [transition(t) for t in range(5)] + [transition(5, True, True), transition(6, True),
                                                    transition(7), transition(8, True, True),
                                                    transition(9, True, reward=1.0)]
    for step in stream:
        sirius.route(step)
    labels = sirius.data.labels[len(DEMOS): len(sirius.data)]
    # corrections join at once, the robot's steps when the episode succeeds (at its end)
    assert list(labels) == [INTERVENTION, INTERVENTION, INTERVENTION, INTERVENTION, ROBOT, ROBOT, ROBOT,
                            PRE_INTERVENTION, PRE_INTERVENTION, PRE_INTERVENTION]
    robot_steps = sirius.data.observations[len(DEMOS) + 4: len(sirius.data), 0]
    assert list(robot_steps) == [0, 1, 2, 3, 4, 7]  # the window stops at the previous takeover
    batch = sirius.minibatch()
    sampled = set(np.round(batch["observations"][:, 0]).astype(int))
    assert not sampled & {3, 4, 7}  # weight 0: pre-intervention steps are never fitted
    assert {5, 6, 8, 9} & sampled
    weighted = make_algorithm("sirius", spec(), {"pre_intervention_steps": 2, "pre_intervention_weight": 1.0})
    for step in stream:
        weighted.route(step)
    many = np.concatenate([weighted.minibatch()["observations"][:, 0] for _ in range(200)])
    robot, pre = np.isin(many, [0, 1, 2]).mean() / 3, np.isin(many, [3, 4, 7]).mean() / 3
    assert abs(pre - robot) < 0.3 * robot  # weight 1: a pre-intervention step counts as a robot step
    assert DEMO in weighted.data.counts()


def test_sirius_forgets_the_oldest_deployment_samples_first():
    sirius = make_algorithm("sirius", spec(), {"memory_size": 3})
    for episode in range(3):
        for t in range(2):
            sirius.route(replace(transition(10 * episode + t, reward=float(t == 1)), episode_step=t))  # successes
    # checked at each episode start: the 3 newest of the 4 held when the last episode began, plus its 2
    kept = sirius.data.observations[len(DEMOS): len(sirius.data), 0]
    assert list(kept) == [1, 10, 11, 20, 21]
    assert np.array_equal(sirius.data.observations[: len(DEMOS)], DEMOS.observations)  # demos are kept


# -- losses ---------------------------------------------------------------------------------


def test_steer_weight_after_n_actor_updates_is_one_minus_epsilon_to_the_n():
    eps = 0.01
    steer = make_algorithm("steer", spec(), {"decay": eps})
    for step in STREAM[:3]:  # one pair, stored before any update
        steer.route(step)
    for n in range(1, 6):
        steer.update(env_step=n)
        assert steer.actor_updates == n
        weights = steer.actor_extra()["weights"]
        assert np.allclose(weights, (1 - eps) ** n, rtol=1e-6)
    # a pair stored now starts again at lambda_0, beside the first pair's decayed weight
    steer.route(transition(9, True, True))
    assert list(steer.interventions.births[:2]) == [0, 5]
    weights = steer.actor_extra()["weights"]
    assert np.allclose(sorted(set(weights.tolist())), [(1 - eps) ** 5, 1.0], rtol=1e-6)
    assert np.isclose(pair_weights(np.array([0, 5]), 5, 1.0, eps)[1], 1.0)
    assert np.allclose(pair_weights(np.array([0, 5]), 8, 2.0, eps), 2.0 * (1 - eps) ** np.array([8, 3]))
    assert np.allclose(make_algorithm("steer_no_decay", spec(), {}).config.decay, 0.0)


def test_steer_extra_loss_is_the_weighted_negative_log_likelihood():
    steer = make_algorithm("steer", spec(), {})
    extra = {"observations": np.array([[0.1, 0.5], [0.4, 0.9]], np.float32),
             "actions": np.array([[0.5], [-0.2]], np.float32), "weights": np.array([1.0, 0.25], np.float32)}
    params = steer.agent.actor.params
    term, info = steer.agent.extra_actor_loss(params, extra)
    means, log_stds = steer.agent.actor.apply_fn({"params": params}, extra["observations"])
    log_probs = np.asarray(tanh_gaussian_log_prob(means, log_stds, extra["actions"]))
    assert np.isclose(float(term), np.mean(extra["weights"] * -log_probs), rtol=1e-5)
    zero, _ = steer.agent.extra_actor_loss(params, {**extra, "weights": np.zeros(2, np.float32)})
    assert float(zero) == 0.0


def test_steer_actor_loss_includes_the_intervention_term():
    """With D_intervene empty the update equals plain SAC's; with pairs it adds exactly the weighted NLL."""
    plain = make_algorithm("hil", spec(), {"interventions_to_offline": False})
    steer, twin = make_algorithm("steer", spec(), {}), make_algorithm("steer", spec(), {})
    for algorithm in (plain, steer, twin):
        for step in STREAM[:2]:
            algorithm.route(step)
    assert np.isclose(float(plain.update(1)["actor_loss"]), float(steer.update(1)["actor_loss"]), rtol=1e-5)
    twin.update(1)
    for algorithm in (steer, twin):
        algorithm.route(transition(7, True, True))
    # the twin draws the same minibatches (the same random stream) with the pairs' weights set to zero
    drawn = twin.actor_extra
    twin.actor_extra = lambda: {**(extra := drawn()), "weights": np.zeros_like(extra["weights"])}
    info, without = steer.update(2), twin.update(2)
    assert float(info["steer_weight"]) > 0 and float(info["steer_loss"]) > 0
    assert float(without["steer_loss"]) == 0.0
    assert np.isclose(float(info["actor_loss"]) - float(without["actor_loss"]), float(info["steer_loss"]), rtol=1e-4)


def test_hg_dagger_loss_is_pure_likelihood():
    dagger = routed("hg_dagger_no_offline")
    batch = {"observations": dagger.data.observations[:3], "actions": dagger.data.actions[:3],
             "weights": np.ones(3, np.float32)}
    agent = dagger.agent
    means, log_stds = agent.actor.apply_fn({"params": agent.actor.params}, batch["observations"])
    expected = -np.mean(np.asarray(tanh_gaussian_log_prob(means, log_stds, batch["actions"])))
    _, info = agent.update(batch)
    assert np.isclose(float(info["bc_nll"]), expected, rtol=1e-5)


def test_nothing_is_learned_before_start_training_or_without_data():
    assert make_algorithm("steer", spec(start_training=10), {}).update(5) == {}
    assert make_algorithm("hg_dagger_no_offline", spec(), {}).update(5) == {}


# -- the contract, for every registered algorithm ---------------------------------------------


class Killed(Exception):
    pass


def kill_at(prefix: str):
    def log(line: str) -> None:
        if line.startswith(prefix):
            raise Killed(line)
    return log


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_contract_on_the_point_mass(name, tmp_path):
    """Finite losses, metrics in the schema, same seed same numbers, and an interrupted run resumes to them."""
    infos = []
    loop = point_mass_loop(name, tmp_path / "a")
    update = loop.algorithm.update
    loop.algorithm.update = lambda step: infos.append(update(step)) or infos[-1]
    first = loop.run()
    losses = [float(v) for info in infos for k, v in info.items() if k.endswith("loss") or k.endswith("nll")]
    assert losses and np.all(np.isfinite(losses))
    table = pd.read_csv(tmp_path / "a" / "metrics.csv")
    assert list(table["env_step"]) == [0, 100, 200, 300]
    assert table["interventions"].is_monotonic_increasing and table["intervention_steps"].iloc[-1] > 0
    assert table["success_rate"].between(0, 1).all()
    assert strip_wall(point_mass_loop(name, tmp_path / "b").run()) == strip_wall(first)

    # Stopped between its first and second evaluations: the rerun resumes and reaches the same rows.
    with pytest.raises(Killed):
        point_mass_loop(name, tmp_path / "c", log=kill_at("[train] step 200")).run()
    assert not (tmp_path / "c" / "metrics.csv").exists()
    resumed = point_mass_loop(name, tmp_path / "c")
    assert strip_wall(resumed.run()) == strip_wall(first)
    assert resumed.rows[0]["env_step"] == 0 and len(resumed.rows) == 4


@pytest.mark.slow
def test_a_run_killed_with_sigkill_resumes_to_the_same_numbers(tmp_path):
    """SIGKILL at an arbitrary moment after the first checkpoint; the rerun continues from state.pkl."""
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    script = str(Path(__file__).with_name("point_mass_runs.py"))
    whole = tmp_path / "whole"
    subprocess.run([sys.executable, script, "steer", str(whole), "400"], check=True, capture_output=True)
    killed = tmp_path / "killed"
    process = subprocess.Popen([sys.executable, script, "steer", str(killed), "400"], stdout=subprocess.PIPE, text=True)
    for line in process.stdout:  # wait until it is past its second evaluation, mid-way
        if line.startswith("[train] step 200"):
            break
    time.sleep(0.3)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert not (killed / "metrics.csv").exists() and (killed / "state.pkl").exists()
    rerun = subprocess.run([sys.executable, script, "steer", str(killed), "400"], check=True, capture_output=True, text=True)
    assert "[resume]" in rerun.stdout
    columns = lambda path: pd.read_csv(path).drop(columns="wall_s")  # noqa: E731
    pd.testing.assert_frame_equal(columns(killed / "metrics.csv"), columns(whole / "metrics.csv"))


def test_the_takeover_log_follows_the_intervention_schema(tmp_path):
    from steerbench.data.interventions import validate_interventions

    loop = point_mass_loop("hil", tmp_path)
    loop.run()
    log = pd.read_parquet(tmp_path / "takeovers.parquet")
    table = validate_interventions(log, "takeovers.parquet")
    assert table["intervening"].sum() == loop.intervention_steps
    takeover = table[table["intervening"]].iloc[0]
    assert takeover["executed_action"][0] != takeover["policy_action"][0]  # the human's action, and the learner's


def strip_wall(rows):
    return [{k: v for k, v in row.items() if k != "wall_s"} for row in rows]


def test_a_diverging_run_stops_at_the_first_non_finite_value_and_keeps_its_checkpoint(tmp_path):
    import pickle

    from flax import serialization

    from steerbench.errors import DivergedError

    from point_mass_runs import tiny_learner_settings, tiny_run_config

    config = tiny_run_config(total_steps=400)
    learner = tiny_learner_settings(sac=replace(TINY_SAC, actor_lr=1e6, critic_lr=1e6))
    loop = point_mass_loop("hil", tmp_path, config=config, learner=learner)
    with pytest.raises(DivergedError, match=r"^run diverged at env step (\d+): .* is .*last finite checkpoint") as error:
        loop.run()
    import re

    step = int(re.match(r"run diverged at env step (\d+)", str(error.value)).group(1))
    assert step == loop.step < config.total_steps  # stopped at once, not at the end
    assert not (tmp_path / "metrics.csv").exists() and not (tmp_path / "final.msgpack").exists()
    state = pickle.loads((tmp_path / "state.pkl").read_bytes())
    assert state["step"] <= loop.step
    agent = serialization.from_bytes(loop.algorithm.agent, state["algorithm"]["agent"])
    leaves = [np.asarray(leaf) for leaf in __import__("jax").tree_util.tree_leaves(agent)]
    assert all(np.all(np.isfinite(leaf)) for leaf in leaves if leaf.dtype.kind == "f")
    print(error.value)


def test_a_saved_run_resumes_only_under_the_human_and_participant_that_supervised_it(tmp_path):
    from steerbench.errors import InputError

    first = point_mass_loop("hg_dagger", tmp_path)
    first.save_state()
    again = point_mass_loop("hg_dagger", tmp_path)
    assert again.load_state()  # the same supervisor: resumes
    other = point_mass_loop("hg_dagger", tmp_path)
    other.participant = "P2"  # the same settings, another person at the device
    with pytest.raises(InputError, match=r"supervised by \{'source': 'simulated human: scripted', 'participant': "
                                         r"'simulated'\}, not by .*'P2'"):
        other.load_state()
