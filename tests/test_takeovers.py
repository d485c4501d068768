"""Takeover lengths, the rollout mixture's routing, and the simulated human as a supervisor."""

import numpy as np
import pytest

from steerbench.agents.sac import SACAgent, SACConfig
from steerbench.experts.bundle import ExpertBundle
from steerbench.humans.gates import GATES, make_gate
from steerbench.runs.mixture import Decision, RolloutMixture
from steerbench.humans.signals import SIGNALS, compute_signals, signal_step
from steerbench.humans.simulated import SimulatedHuman
from steerbench.humans.takeover import SegmentLengths

OBS_DIM, ACT_DIM = 5, 4


@pytest.fixture(scope="module")
def bundle():
    config = SACConfig(hidden_dims=(16,), num_qs=2)
    star = SACAgent.create(0, OBS_DIM, ACT_DIM, config)
    human = SACAgent.create(1, OBS_DIM, ACT_DIM, config)
    return ExpertBundle(task="lift", star=star, human=human, selection={}, loader=None)


class Scripted:
    """A supervisor that replays a fixed list of decisions."""

    def __init__(self, decisions):
        self.decisions = decisions

    def reset(self, seed):
        self.i = 0

    def decide(self, observation, policy_action):
        decision = self.decisions[self.i]
        self.i += 1
        return decision


def test_segment_lengths_keep_the_bottom_three_quarters():
    lengths = SegmentLengths.from_observed([1, 2, 3, 4, 5, 6, 7, 100], quantile=0.75)
    assert lengths.lengths == (1, 2, 3, 4, 5, 6)
    rng = np.random.default_rng(0)
    draws = {lengths.sample(rng) for _ in range(500)}
    assert draws == {1, 2, 3, 4, 5, 6}


def test_segment_lengths_refuse_empty_or_bad_input():
    with pytest.raises(ValueError, match="no takeover"):
        SegmentLengths.from_observed([])
    with pytest.raises(ValueError, match="segment_quantile"):
        SegmentLengths.from_observed([3], quantile=1.5)
    with pytest.raises(ValueError, match="at least 1 step"):
        SegmentLengths((0, 2))


def test_the_mixture_routes_and_numbers_segments():
    human = np.full(2, 0.5, np.float32)
    decisions = [Decision(False), Decision(True, human), Decision(True, human), Decision(False), Decision(True, human)]
    mixture = RolloutMixture(Scripted(decisions))
    mixture.reset(0)
    steps = [mixture.step(np.zeros(3), np.full(2, -0.25)) for _ in decisions]
    assert [s.intervening for s in steps] == [False, True, True, False, True]
    assert [s.onset for s in steps] == [False, True, False, False, True]
    assert [s.segment for s in steps] == [-1, 0, 0, -1, 1]
    assert [float(s.executed_action[0]) for s in steps] == [-0.25, 0.5, 0.5, -0.25, 0.5]
    assert all(float(s.policy_action[0]) == -0.25 for s in steps)  # the learner's proposal is always kept
    assert mixture.takeovers == 2
    mixture.reset(1)
    assert mixture.takeovers == 0


def test_the_mixture_refuses_a_human_action_of_the_wrong_shape():
    mixture = RolloutMixture(Scripted([Decision(True, np.zeros(3))]))
    mixture.reset(0)
    with pytest.raises(ValueError, match=r"supervisor's action has shape \(3,\), the learner's \(2,\)"):
        mixture.step(np.zeros(3), np.zeros(2))


def test_an_intervening_decision_needs_an_action():
    with pytest.raises(ValueError, match="must give its action"):
        Decision(True)


def test_one_step_signals_equal_the_batched_ones(bundle):
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(6, OBS_DIM)).astype(np.float32)
    actions = rng.uniform(-1, 1, size=(6, ACT_DIM)).astype(np.float32)
    batch = compute_signals(bundle, obs, actions)
    one = signal_step(bundle, obs[2], actions[2], SIGNALS)
    for name in SIGNALS:
        assert one[name] == pytest.approx(batch[name][2], rel=1e-5, abs=1e-6)


def test_unknown_policy_actions_give_nan_action_signals(bundle):
    obs = np.zeros((2, OBS_DIM), np.float32)
    actions = np.array([[0.1] * ACT_DIM, [np.nan] * ACT_DIM], np.float32)
    out = compute_signals(bundle, obs, actions)
    assert np.isnan(out["q_policy"][1]) and np.isnan(out["action_diff"][1])
    assert not np.isnan(out["v_star"]).any()


def test_simulated_human_holds_a_whole_segment_without_deciding(bundle):
    human = SimulatedHuman(make_gate("random", {"rate": 1.0}), bundle, SegmentLengths((3,)), seed=0)
    mixture = RolloutMixture(human)
    mixture.reset(0)
    obs = np.zeros(OBS_DIM, np.float32)
    steps = [mixture.step(obs, np.zeros(ACT_DIM)) for _ in range(7)]
    assert [s.intervening for s in steps] == [True] * 7
    # The gate decides again at steps 3 and 6 and fires at once; back-to-back takeovers
    # are one segment, as in the intervention data (a run of intervening steps).
    assert human.decisions_made == 3
    assert [s.onset for s in steps] == [True] + [False] * 6
    expected = bundle.pi_h(obs[None])[0]
    assert np.allclose(steps[0].executed_action, expected)


def test_simulated_human_never_takes_over_at_rate_zero(bundle):
    human = SimulatedHuman(make_gate("random", {"rate": 0.0}), bundle, SegmentLengths((3,)))
    mixture = RolloutMixture(human)
    mixture.reset(0)
    assert not any(mixture.step(np.zeros(OBS_DIM), np.zeros(ACT_DIM)).intervening for _ in range(20))


def test_perfect_expert_corrects_with_pi_star_and_noise_is_seeded(bundle):
    obs = np.ones(OBS_DIM, np.float32) * 0.3
    gate = make_gate("perfect_expert", {"k": 1, "delta": 10.0, "alpha": 1.0})  # always stagnating
    exact = SimulatedHuman(gate, bundle, SegmentLengths((2,)))
    exact.reset(0)
    assert np.allclose(exact.decide(obs, np.zeros(ACT_DIM)).action, bundle.pi_star(obs[None])[0])
    noisy = [SimulatedHuman(gate, bundle, SegmentLengths((2,)), seed=5, action_noise=0.1) for _ in range(2)]
    actions = []
    for h in noisy:
        h.reset(3)
        actions.append(h.decide(obs, np.zeros(ACT_DIM)).action)
    assert np.array_equal(actions[0], actions[1])
    assert not np.allclose(actions[0], bundle.pi_star(obs[None])[0])


@pytest.fixture(scope="module")
def episode():
    """30 states and the learner's actions there."""
    rng = np.random.default_rng(3)
    return (rng.normal(size=(30, OBS_DIM)).astype(np.float32),
            rng.uniform(-1, 1, size=(30, ACT_DIM)).astype(np.float32))


def decisions_along(human, observations, actions) -> dict[int, float]:
    """step -> g, at the steps where the human decided (outside a takeover), over one episode."""
    human.reset(0)
    decided = {}
    for t, (observation, action) in enumerate(zip(observations, actions)):
        before = human.decisions_made
        human.decide(observation, action)  # a KeyError here: the gate reads a signal it does not declare
        if human.decisions_made > before:
            decided[t] = human.last_probability
    return decided


STAGNATION_K4 = {"k": 4, "delta": 0.0, "alpha": 0.5, "beta": 0.1}


@pytest.mark.parametrize("name", sorted(GATES))
def test_every_gate_decides_online_as_it_does_on_the_whole_episode(bundle, episode, name):
    """The contract a gate module signs: fitting hands a gate every signal over whole episodes, a run only the
    signals it declares (``signals``) over the last ``window`` + 1 steps; the two must give the same g."""
    obs, actions = episode
    gate = make_gate(name, STAGNATION_K4 if name == "stagnation" else None)
    online = decisions_along(SimulatedHuman(gate, bundle, SegmentLengths((3,)), seed=2), obs, actions)
    batched = gate.probability({**compute_signals(bundle, obs, actions), "t": np.arange(len(obs))})
    assert any(t > gate.window for t in online)  # decisions with a full window of history
    # float32 networks on one state and on a batch differ in the last bits, which a sharp link (boltzmann's
    # 1 / temperature = 50) amplifies to 1e-5 relative; a window shorter than what the gate reads is far more.
    for t, p in online.items():
        assert p == pytest.approx(batched[t], rel=1e-3, abs=1e-9), (name, t)


def test_the_stagnation_human_decides_before_and_after_its_window_fills_and_takes_over(bundle, episode):
    human = SimulatedHuman(make_gate("stagnation", STAGNATION_K4), bundle, SegmentLengths((3,)), seed=2)
    decided = decisions_along(human, *episode)
    assert any(t < 4 for t in decided) and any(t >= 4 for t in decided) and len(decided) < 30  # it also took over


def test_stagnation_human_decides_from_its_history_window(bundle):
    # delta below any possible progress: never fires; above any: always fires, from the first step on (before k
    # steps of history exist, the look-back reaches the episode's start: `lagged`).
    never = SimulatedHuman(make_gate("stagnation", {"k": 3, "delta": -10.0, "alpha": 1.0}), bundle, SegmentLengths((1,)))
    never.reset(0)
    assert not any(never.decide(np.zeros(OBS_DIM), np.zeros(ACT_DIM)).intervening for _ in range(10))
    assert len(never.history) == 4  # k + 1 states kept
    always = SimulatedHuman(make_gate("stagnation", {"k": 3, "delta": 10.0, "alpha": 1.0}), bundle, SegmentLengths((1,)))
    always.reset(0)
    fired = [always.decide(np.zeros(OBS_DIM), np.zeros(ACT_DIM)).intervening for _ in range(10)]
    assert all(fired) and always.decisions_made == 10  # a 1-step takeover ends where it began: every step decides


def test_human_models_come_from_the_fitted_file(bundle, tmp_path):
    import json

    from steerbench.humans.models import human_model_names, load_fit, simulated_human

    fit = {"gates": {"stagnation": {"params": {"k": 4, "delta": -0.05, "alpha": 0.3, "beta": 0.01}},
                     "random": {"params": {"rate": 0.07}}},
           "segment_lengths": {"quantile": 0.75, "lengths": [2, 3, 3]}}
    path = tmp_path / "fitted.json"
    path.write_text(json.dumps(fit))
    loaded = load_fit(path)
    human = simulated_human("perfect_expert", bundle, loaded, seed=1)
    assert (human.gate.k, human.gate.delta, human.gate.alpha) == (4, -0.05, 0.3)  # stagnation's fit
    assert human.corrective_policy == bundle.pi_star and human.lengths.lengths == (2, 3, 3)
    assert simulated_human("random", bundle, loaded).gate.rate == 0.07
    with pytest.raises(ValueError, match=r"no fitted parameters for gate 'probit'"):
        simulated_human("probit", bundle, loaded)
    with pytest.raises(ValueError, match=r"human model 'oracle': expected one of"):
        simulated_human("oracle", bundle, loaded)
    with pytest.raises(ValueError, match="needs the environment"):
        simulated_human("panel", bundle, loaded)
    assert "panel" in human_model_names() and "stagnation" in human_model_names()
    (tmp_path / "bad.json").write_text('{"gates": {}}')
    with pytest.raises(ValueError, match=r"missing key 'segment_lengths'"):
        load_fit(tmp_path / "bad.json")


def test_a_run_s_human_takes_fitted_or_configured_parameters(bundle):
    from steerbench.config import ConfigError, dataclass_from_mapping
    from steerbench.humans.models import SimulatedHumanConfig, human_for_run

    fit = {"gates": {"stagnation": {"params": {"k": 4, "delta": -0.05, "alpha": 0.3, "beta": 0.01}}},
           "segment_lengths": {"lengths": [2, 3]}}
    paper = {"stagnation": {"k": 9, "delta": -0.158, "alpha": 0.599, "beta": 0.0}}
    fitted = human_for_run("stagnation", bundle, fit, SimulatedHumanConfig(gates=paper, action_noise=0.1))
    configured = human_for_run("stagnation", bundle, fit, SimulatedHumanConfig(parameters="config", gates=paper))
    assert (fitted.gate.k, fitted.action_noise) == (4, 0.1)
    assert (configured.gate.k, configured.gate.alpha) == (9, 0.599)
    assert configured.lengths.lengths == (2, 3)  # lengths come from the data either way
    with pytest.raises(ConfigError, match=r"humans\.parameters: expected 'fitted' or 'config'"):
        dataclass_from_mapping(SimulatedHumanConfig, {"parameters": "paper"}, "humans")
