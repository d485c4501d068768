"""The behaviour-cloning learner: it fits labelled actions, weights decide what counts, and it shares the SAC actor."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from steerbench.agents.bc import BCAgent, BCConfig
from steerbench.agents.losses import bc_loss, weighted_nll
from steerbench.agents.sac import SACAgent, SACConfig


def dataset(n=256, seed=0):
    rng = np.random.default_rng(seed)
    obs = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
    actions = np.tanh(obs[:, :2] * 0.8).astype(np.float32)
    return {"observations": jnp.asarray(obs), "actions": jnp.asarray(actions)}


def test_weighted_nll_on_tiny_inputs():
    log_probs = jnp.array([-1.0, -3.0, -5.0])
    assert float(weighted_nll(log_probs, jnp.ones(3))) == pytest.approx(3.0)
    assert float(weighted_nll(log_probs, jnp.array([1.0, 1.0, 0.0]))) == pytest.approx(2.0)
    assert float(weighted_nll(log_probs, jnp.array([3.0, 1.0, 0.0]))) == pytest.approx(1.5)


def test_bc_fits_the_labelled_actions():
    batch = dataset()
    agent = BCAgent.create(0, 3, 2, BCConfig(hidden_dims=(32, 32), lr=3e-3))
    first_error = float(jnp.mean(jnp.abs(agent.eval_actions(batch["observations"]) - batch["actions"])))
    for _ in range(300):
        agent, info = agent.update(batch)
    final_error = float(jnp.mean(jnp.abs(agent.eval_actions(batch["observations"]) - batch["actions"])))
    assert final_error < 0.05 < first_error
    assert float(info["bc_abs_error"]) == pytest.approx(final_error, abs=0.02)


def test_the_squared_error_loss_is_the_weighted_squared_error_of_the_deterministic_action():
    batch = dataset(64)
    weights = jnp.concatenate([jnp.zeros(32), 2 * jnp.ones(32)])
    agent = BCAgent.create(2, 3, 2, BCConfig(hidden_dims=(16,), lr=1e-3, loss="squared_error"))
    _, info = agent.update({**batch, "weights": weights})
    per_row = jnp.mean((agent.eval_actions(batch["observations"]) - batch["actions"]) ** 2, axis=-1)
    assert float(info["bc_squared_error"]) == pytest.approx(float(jnp.mean(per_row[32:])), rel=1e-5)  # 0: left out
    unweighted = agent.update(batch)[1]["bc_squared_error"]  # all weights 1: the warm start's bc_loss
    assert float(unweighted) == pytest.approx(float(bc_loss(agent.eval_actions(batch["observations"]),
                                                            batch["actions"])), rel=1e-5)
    likelihood = BCAgent.create(2, 3, 2, BCConfig(hidden_dims=(16,), lr=1e-3))
    assert "bc_squared_error" not in likelihood.update(batch)[1]
    for _ in range(300):
        agent, info = agent.update(batch)
    assert float(info["bc_abs_error"]) < 0.05


def test_rows_of_weight_zero_do_not_change_the_update():
    batch = dataset(64)
    noisy = {**batch, "actions": batch["actions"].at[:32].set(-batch["actions"][:32])}
    weights = jnp.concatenate([jnp.zeros(32), jnp.ones(32)])
    agent = BCAgent.create(1, 3, 2, BCConfig(hidden_dims=(16,)))
    a, _ = agent.update({**batch, "weights": weights})
    b, _ = agent.update({**noisy, "weights": weights})
    for x, y in zip(jax.tree_util.tree_leaves(a.actor.params), jax.tree_util.tree_leaves(b.actor.params)):
        np.testing.assert_allclose(x, y, rtol=1e-6, atol=1e-7)


def test_the_bc_actor_has_the_sac_actor_s_shape():
    bc = BCAgent.create(0, 3, 2, BCConfig(hidden_dims=(16, 16)))
    sac = SACAgent.create(0, 3, 2, SACConfig(hidden_dims=(16, 16), num_qs=2))
    shapes = lambda tree: jax.tree_util.tree_map(lambda x: x.shape, tree)  # noqa: E731
    assert shapes(bc.actor.params) == shapes(sac.actor.params)


def test_bad_bc_settings_are_named():
    with pytest.raises(ValueError, match="bc.lr"):
        BCConfig(lr=0.0)
    with pytest.raises(ValueError, match=r"bc.loss: expected one of \['likelihood', 'robomimic_gaussian', 'squared_error'\], got 'mse'"):
        BCConfig(loss="mse")


def test_the_robomimic_gaussian_is_a_normal_on_the_action_around_tanh_of_the_mean():
    from steerbench.agents.distributions import bounded_mean_gaussian_log_prob

    means, log_stds = jnp.array([[0.5, 8.0]]), jnp.array([[jnp.log(0.2), -10.0]])  # the second std: under the floor
    actions = jnp.array([[0.1, 1.0]])  # the second at the bound, where tanh^-1 is infinite
    expected = sum(float(jax.scipy.stats.norm.logpdf(a, np.tanh(m), s))
                   for a, m, s in [(0.1, 0.5, 0.2), (1.0, 8.0, 0.01)])
    assert float(bounded_mean_gaussian_log_prob(means, log_stds, actions)[0]) == pytest.approx(expected, rel=1e-5)


def test_the_robomimic_gaussian_trains_on_actions_at_the_bound():
    batch = dataset()
    saturated = {**batch, "actions": jnp.sign(batch["actions"])}  # every component at +-1, as scripted demos often are
    agent = BCAgent.create(0, 3, 2, BCConfig(hidden_dims=(32, 32), lr=3e-3, loss="robomimic_gaussian"))
    for _ in range(300):
        agent, info = agent.update(saturated)
    assert "bc_nll" in info and np.isfinite(float(info["bc_nll"]))
    assert float(info["bc_abs_error"]) < 0.1


def test_robomimic_gaussian_samples_are_normal_around_tanh_of_the_mean_floored_and_clipped():
    from steerbench.agents.distributions import sample_bounded_mean_gaussian

    n = 4000
    means = jnp.tile(jnp.array([[0.2, 5.0]]), (n, 1))
    log_stds = jnp.tile(jnp.array([[np.log(0.1), -10.0]]), (n, 1))  # the second std under the floor
    samples = np.asarray(sample_bounded_mean_gaussian(jax.random.PRNGKey(0), means, log_stds))
    assert samples[:, 0].mean() == pytest.approx(np.tanh(0.2), abs=4 * 0.1 / np.sqrt(n))
    assert samples[:, 0].std() == pytest.approx(0.1, rel=0.1)
    # around tanh(5) = 0.99991 with the floor's 0.01: about half the draws pass the bound and are clipped to it
    assert samples[:, 1].max() == 1.0 and 0.4 < np.mean(samples[:, 1] == 1.0) < 0.6
    # the spread of min(X, mean) for X ~ N(mean, 0.01): 0.01 sqrt(1/2 - 1/(2 pi))
    assert samples[:, 1].std() == pytest.approx(0.01 * np.sqrt(0.5 - 1 / (2 * np.pi)), rel=0.15)


def test_a_robomimic_gaussian_learner_samples_its_own_distribution():
    observations = jnp.zeros((2000, 3))
    robomimic = BCAgent.create(0, 3, 2, BCConfig(hidden_dims=(32, 32), loss="robomimic_gaussian"))
    samples, moved = robomimic.sample_actions(observations)
    assert not np.array_equal(np.asarray(moved.rng), np.asarray(robomimic.rng))  # the key advanced
    samples = np.asarray(samples)
    # a spread of about 1 at initialisation: clipped draws sit exactly at the bound
    assert np.abs(samples).max() == 1.0 and np.mean(np.abs(samples) == 1.0) > 0.05
    squashed, _ = BCAgent.create(0, 3, 2, BCConfig(hidden_dims=(32, 32))).sample_actions(observations)
    assert np.abs(np.asarray(squashed)).max() < 1.0  # the likelihood learner's tanh(N(.)) stays inside
