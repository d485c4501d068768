"""SAC/RLPD core: the pure loss pieces on hand-checked inputs, sampling, one fused update."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from steerbench.agents.distributions import sample_tanh_gaussian
from steerbench.agents.losses import actor_loss, bc_loss, critic_loss, td_target, temperature_loss
from steerbench.agents.networks import CriticEnsemble
from steerbench.agents.sac import SACAgent, SACConfig
from steerbench.data.replay import ReplayBuffer, sample_symmetric


def test_td_target_takes_the_min_over_the_subset_and_masks_termination():
    next_qs = jnp.array([[0.5, 0.9], [0.7, 0.2]])  # 2 members x 2 transitions
    targets = td_target(
        rewards=jnp.array([0.0, 1.0]), masks=jnp.array([1.0, 0.0]), next_qs=next_qs,
        next_log_probs=jnp.array([-1.0, -1.0]), temperature=0.1, discount=0.9, backup_entropy=False,
    )
    # first: 0 + 0.9 * min(0.5, 0.7); second: terminated, so just the reward
    np.testing.assert_allclose(targets, [0.45, 1.0], rtol=1e-6)


def test_td_targets_are_clipped_to_the_configured_range():
    kwargs = dict(rewards=jnp.array([1.0, 0.0, 0.0]), masks=jnp.array([1.0, 1.0, 1.0]),
                  next_qs=jnp.array([[0.9, 1.5, -0.4]]), next_log_probs=jnp.zeros(3), temperature=0.1,
                  discount=0.9, backup_entropy=False)
    np.testing.assert_allclose(td_target(**kwargs, clip=(0.0, 1.0)), [1.0, 1.0, 0.0], rtol=1e-6)
    np.testing.assert_allclose(td_target(**kwargs), [1.81, 1.35, -0.36], rtol=1e-6)  # no clip: as computed


def test_target_clip_must_be_a_low_high_pair():
    assert SACConfig().target_clip == (0.0, 1.0)
    assert SACConfig(target_clip=None).target_clip is None
    with pytest.raises(ValueError, match="sac.target_clip: expected \\[low, high\\]"):
        SACConfig(target_clip=(1.0, 0.0))


def test_backup_entropy_adds_the_entropy_bonus_only_when_asked():
    kwargs = dict(rewards=jnp.zeros(1), masks=jnp.ones(1), next_qs=jnp.array([[0.5]]),
                  next_log_probs=jnp.array([-2.0]), temperature=0.1, discount=1.0)
    np.testing.assert_allclose(td_target(**kwargs, backup_entropy=False), [0.5])
    np.testing.assert_allclose(td_target(**kwargs, backup_entropy=True), [0.5 + 0.2], rtol=1e-6)


def test_critic_actor_and_temperature_losses():
    np.testing.assert_allclose(critic_loss(jnp.array([[1.0, 2.0], [3.0, 2.0]]), jnp.array([1.0, 2.0])), 1.0)
    qs = jnp.array([[1.0, 3.0], [3.0, 1.0]])  # ensemble mean 2 for both
    np.testing.assert_allclose(actor_loss(jnp.array([-1.0, -3.0]), qs, temperature=0.5), 0.5 * -2.0 - 2.0)
    # entropy above target: the loss grows with alpha, so gradient descent lowers alpha
    grad = jax.grad(lambda a: temperature_loss(a, entropy=2.0, target_entropy=-1.0))(0.3)
    assert grad == pytest.approx(3.0)


def test_tanh_gaussian_log_prob_matches_change_of_variables():
    key = jax.random.PRNGKey(0)
    means, log_stds = jnp.array([[0.3]]), jnp.array([[-0.5]])
    actions, log_probs = sample_tanh_gaussian(key, means, log_stds)
    u = jnp.arctanh(actions)
    std = jnp.exp(log_stds)
    expected = (-0.5 * ((u - means) / std) ** 2 - log_stds - 0.5 * jnp.log(2 * jnp.pi) - jnp.log(1 - actions**2)).sum()
    np.testing.assert_allclose(log_probs[0], expected, rtol=1e-4)
    assert jnp.all(jnp.abs(actions) < 1)


def test_symmetric_sampling_takes_half_of_each_minibatch_from_each_buffer():
    online, offline = ReplayBuffer(2, 1, 100), ReplayBuffer(2, 1, 100)
    for i in range(50):
        online.insert(np.zeros(2), np.zeros(1), 0.0, False, np.zeros(2))  # reward 0 marks online
        offline.insert(np.ones(2), np.ones(1), 1.0, True, np.ones(2))
    batch = sample_symmetric(online, offline, np.random.default_rng(0), batch_size=8, num_minibatches=3)
    per_minibatch = batch["rewards"].reshape(3, 8)
    np.testing.assert_array_equal(per_minibatch.sum(axis=1), [4, 4, 4])
    np.testing.assert_array_equal(batch["masks"], 1.0 - batch["rewards"])
    empty = ReplayBuffer(2, 1, 10)
    assert sample_symmetric(empty, offline, np.random.default_rng(0), 8)["rewards"].sum() == 8


def test_buffer_wraps_around_and_sampling_is_seeded():
    buffer = ReplayBuffer(1, 1, capacity=3)
    for i in range(5):
        buffer.insert([i], [0], float(i), False, [i + 1])
    assert len(buffer) == 3 and sorted(buffer.data["rewards"]) == [2.0, 3.0, 4.0]
    a = buffer.sample(np.random.default_rng(1), 10)["rewards"]
    b = buffer.sample(np.random.default_rng(1), 10)["rewards"]
    np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="empty replay buffer"):
        ReplayBuffer(1, 1, 3).sample(np.random.default_rng(0), 1)


def test_bc_loss_is_the_squared_error_to_the_clipped_demo_action():
    policy = jnp.array([[0.5, 1.0]])
    demo = jnp.array([[0.0, 1.7]])  # 1.7 counts as 1: the policy's actions are squashed into (-1, 1)
    np.testing.assert_allclose(bc_loss(policy, demo), (0.25 + 0.0) / 2)


def test_gathered_target_members_equal_the_full_ensembles_rows():
    config = SACConfig(hidden_dims=(8,), num_qs=5)
    agent = SACAgent.create(seed=0, obs_dim=3, action_dim=2, config=config)
    obs, actions = jnp.ones((4, 3)), jnp.zeros((4, 2))
    full = agent.q_values(obs, actions)
    subset = jnp.array([4, 1])
    params = jax.tree_util.tree_map(lambda p: p[subset], agent.critic.params)
    gathered = CriticEnsemble(config.hidden_dims, config.critic_layer_norm, 2).apply({"params": params}, obs, actions)
    np.testing.assert_allclose(gathered, full[subset], rtol=1e-6)


def tiny_agent_and_batch(utd_ratio=3):
    config = SACConfig(hidden_dims=(16, 16), batch_size=4, utd_ratio=utd_ratio, num_qs=4)
    agent = SACAgent.create(seed=0, obs_dim=3, action_dim=2, config=config)
    rng = np.random.default_rng(0)
    n = config.utd_ratio * config.batch_size
    batch = {
        "observations": rng.normal(size=(n, 3)).astype(np.float32),
        "actions": rng.uniform(-1, 1, size=(n, 2)).astype(np.float32),
        "rewards": rng.integers(0, 2, size=n).astype(np.float32),
        "masks": np.ones(n, np.float32),
        "next_observations": rng.normal(size=(n, 3)).astype(np.float32),
    }
    return agent, batch


def test_critic_only_update_leaves_the_actor_and_temperature_alone():
    agent, batch = tiny_agent_and_batch()
    new_agent, info = agent.update(batch, update_actor=False)
    assert int(new_agent.critic.step) == 3 and int(new_agent.actor.step) == 0
    for before, after in ((agent.actor.params, new_agent.actor.params),
                          (agent.temperature.params, new_agent.temperature.params)):
        for a, b in zip(jax.tree_util.tree_leaves(before), jax.tree_util.tree_leaves(after)):
            np.testing.assert_array_equal(a, b)
    assert "actor_loss" not in info and np.isfinite(float(info["critic_loss"]))


def test_one_fused_update_runs_all_critic_steps_and_is_deterministic():
    agent, batch = tiny_agent_and_batch()
    config = agent.config
    n = config.utd_ratio * config.batch_size
    compiled_before = SACAgent.update._cache_size()
    new_agent, info = agent.update(batch)
    again, _ = agent.update(batch)
    third, _ = new_agent.update(batch)
    # the agent that comes out has the same types as the one that went in: one compilation
    assert SACAgent.update._cache_size() == compiled_before + 1 and int(third.critic.step) == 6
    assert int(new_agent.critic.step) == 3 and int(new_agent.actor.step) == 1
    leaves = jax.tree_util.tree_leaves(new_agent.critic.params)
    np.testing.assert_array_equal(leaves[0], jax.tree_util.tree_leaves(again.critic.params)[0])
    assert np.isfinite(float(info["critic_loss"])) and np.isfinite(float(info["actor_loss"]))
    assert new_agent.q_values(batch["observations"], batch["actions"]).shape == (4, n)
    assert new_agent.eval_actions(batch["observations"]).shape == (n, 2)
    assert new_agent.target_entropy == -1.0


def test_config_refuses_an_impossible_subset():
    with pytest.raises(ValueError, match="num_min_qs"):
        SACConfig(num_qs=2, num_min_qs=3)


@pytest.mark.parametrize("clip, inside", [((0.0, 1.0), True), (None, False)])
def test_a_clipped_critic_stays_in_the_return_range_where_bootstrapping_alone_would_leave_it(clip, inside):
    # reward 1 on a step that does not end the episode: the unclipped target
    # 1 + 0.99 Q' keeps climbing toward 100, the clipped one stops at 1
    config = SACConfig(hidden_dims=(32,), batch_size=16, utd_ratio=4, num_qs=2, tau=0.1, critic_lr=3e-3,
                       target_clip=clip)
    agent = SACAgent.create(0, 3, 2, config)
    rng = np.random.default_rng(0)
    rows = 16 * 4
    batch = {"observations": rng.normal(size=(rows, 3)).astype(np.float32),
             "actions": rng.uniform(-1, 1, (rows, 2)).astype(np.float32),
             "rewards": np.ones(rows, np.float32), "masks": np.ones(rows, np.float32),
             "next_observations": rng.normal(size=(rows, 3)).astype(np.float32)}
    for _ in range(150):
        agent, info = agent.update(batch, update_actor=False)
    q = np.asarray(agent.q_values(batch["observations"], batch["actions"]))
    assert (q.max() <= 1.05) == inside, q.max()


def test_actor_width_is_its_own_when_given_and_the_critics_keep_hidden_dims():
    from steerbench.agents.sac import SACAgent

    def widths(params):
        return [params[k]["kernel"].shape[1] for k in sorted(params) if k.startswith("Dense")]

    shared = SACAgent.create(0, 5, 2, SACConfig(hidden_dims=(16, 16), num_qs=2))
    wide = SACAgent.create(0, 5, 2, SACConfig(hidden_dims=(16, 16), actor_hidden_dims=(32, 32, 32), num_qs=2))
    assert widths(shared.actor.params["MLP_0"]) == [16, 16]
    assert widths(wide.actor.params["MLP_0"]) == [32, 32, 32]
    same_critic = jax.tree_util.tree_map(lambda a, b: bool(np.array_equal(a, b)), shared.critic.params,
                                         wide.critic.params)
    assert all(jax.tree_util.tree_leaves(same_critic))
    with pytest.raises(ValueError, match="sac.actor_hidden_dims"):
        SACConfig(actor_hidden_dims=(64, 0))


def test_the_spread_term_fits_only_the_log_std_and_is_smallest_at_the_demos_spread():
    from steerbench.agents.losses import spread_nll

    rng = np.random.default_rng(0)
    means = jnp.asarray(rng.normal(scale=0.3, size=(2000, 2)), jnp.float32)
    demo_actions = jnp.tanh(means + 0.05 * rng.standard_normal(means.shape))  # the demos: 0.05 around the mean
    grad_means, grad_log_stds = jax.grad(spread_nll, argnums=(0, 1))(means, jnp.full_like(means, -1.0), demo_actions)
    assert float(jnp.abs(grad_means).max()) == 0.0 and float(jnp.abs(grad_log_stds).max()) > 0
    grid = np.linspace(-5.0, 0.0, 101)
    losses = [float(spread_nll(means, jnp.full_like(means, g), demo_actions)) for g in grid]
    assert np.exp(grid[int(np.argmin(losses))]) == pytest.approx(0.05, rel=0.1)


def test_bc_spread_adds_exactly_the_weighted_spread_term_to_the_actor_loss():
    from steerbench.agents.losses import spread_nll

    agent, batch = tiny_agent_and_batch()
    config = agent.config
    plain = agent.replace(config=SACConfig(**{**config.__dict__, "bc_weight": 2.0}))
    spread = agent.replace(config=SACConfig(**{**config.__dict__, "bc_weight": 2.0, "bc_spread": True}))
    _, plain_info = plain.update(batch)
    _, spread_info = spread.update(batch)
    last = slice((config.utd_ratio - 1) * config.batch_size, None)  # the actor steps on the last minibatch
    demo = slice(config.batch_size // 2, None)  # and its demo half
    means, log_stds = agent.actor.apply_fn({"params": agent.actor.params}, batch["observations"][last])
    expected = 2.0 * float(spread_nll(means[demo], log_stds[demo], batch["actions"][last][demo]))
    assert float(spread_info["actor_loss"]) - float(plain_info["actor_loss"]) == pytest.approx(expected, rel=1e-4)
    assert abs(expected) > 1e-3


def test_bc_over_the_batch_adds_the_online_halfs_squared_error_to_the_executed_actions():
    from steerbench.agents.losses import bc_loss

    agent, batch = tiny_agent_and_batch()
    config = agent.config
    demos = agent.replace(config=SACConfig(**{**config.__dict__, "bc_weight": 2.0}))
    whole = agent.replace(config=SACConfig(**{**config.__dict__, "bc_weight": 2.0, "bc_rows": "batch"}))
    _, demos_info = demos.update(batch)
    _, whole_info = whole.update(batch)
    last = slice((config.utd_ratio - 1) * config.batch_size, None)  # the actor steps on the last minibatch
    demo = slice(config.batch_size // 2, None)
    means, _ = agent.actor.apply_fn({"params": agent.actor.params}, batch["observations"][last])
    actions = batch["actions"][last]
    expected = 2.0 * (float(bc_loss(jnp.tanh(means), actions)) - float(bc_loss(jnp.tanh(means[demo]), actions[demo])))
    assert float(whole_info["actor_loss"]) - float(demos_info["actor_loss"]) == pytest.approx(expected, rel=1e-4)
    assert abs(expected) > 1e-4
    with pytest.raises(ValueError, match=r"sac.bc_rows: expected one of \['demos', 'batch'\], got 'online'"):
        SACConfig(bc_rows="online")


def test_the_log_std_cap_bounds_the_policys_noise_and_must_lie_in_rlpds_range():
    config = SACConfig(hidden_dims=(16, 16), batch_size=4, num_qs=2, log_std_max=-2.0)
    agent = SACAgent.create(seed=0, obs_dim=3, action_dim=2, config=config)
    params = jax.tree_util.tree_map(lambda x: x + 5.0, agent.actor.params)  # a head that asks for a huge std
    _, log_stds = agent.actor.apply_fn({"params": params}, np.ones((8, 3), np.float32))
    assert float(log_stds.max()) == -2.0
    with pytest.raises(ValueError, match=r"sac.log_std_max: expected a number in \(-20.0, 2.0\], got 3.0"):
        SACConfig(log_std_max=3.0)
