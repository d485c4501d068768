"""The synthetic panel's participants: perception, patience, lapses, hand-back, and its protocol."""

import numpy as np
import pytest

from steerbench.humans.panel import PanelConfig, Participant, ParticipantSupervisor, TaskView, pick_stages


class ProgressIsFirstEntry:
    """A view whose visible progress is the observation's first entry."""

    def progress(self, observation):
        return float(observation[0])


def supervisor(**traits):
    base = dict(name="T", reaction_delay=0, perception_noise=0.0, perception_smoothing=1.0, patience=3,
                min_improvement=0.01, drop_tolerance=0.5, lapse_rate=0.0, hold_min=2, hold_max=6,
                handback_gain=0.2, operator_noise=0.0, saturation=1.0, device_smoothing=0.0, style_prob=0.0)
    base.update(traits)
    operator = lambda obs: np.tile(np.array([0.5, -2.0, 0.1, 0.3], np.float32), (len(obs), 1))  # noqa: E731
    s = ParticipantSupervisor(Participant(**base), operator, lambda obs: ProgressIsFirstEntry())
    s.reset(0)
    return s


def run(s, progress):
    return [s.decide(np.array([p, 0.0]), np.zeros(4, np.float32)) for p in progress]


def test_a_participant_takes_over_when_its_patience_runs_out():
    decisions = run(supervisor(patience=3), [0.1, 0.1, 0.1, 0.1, 0.1])
    # stall counts 0 (first glimpse is an improvement), 1, 2, 3, 4 > 3 at the fifth step
    assert [d.intervening for d in decisions] == [False, False, False, False, True]


def test_improvement_resets_patience():
    decisions = run(supervisor(patience=2), [0.1, 0.1, 0.2, 0.2, 0.3, 0.3, 0.4])
    assert not any(d.intervening for d in decisions)


def test_a_drop_triggers_at_once():
    decisions = run(supervisor(drop_tolerance=0.1, patience=100), [0.5, 0.5, 0.3])
    assert [d.intervening for d in decisions] == [False, False, True]


def test_reaction_delay_acts_on_what_was_seen_earlier():
    decisions = run(supervisor(drop_tolerance=0.1, patience=100, reaction_delay=2), [0.5, 0.5, 0.3, 0.3, 0.3])
    assert [d.intervening for d in decisions] == [False, False, False, False, True]


def test_hand_back_after_enough_visible_gain_or_at_hold_max():
    s = supervisor(drop_tolerance=0.1, patience=100, hold_min=2, hold_max=1000, handback_gain=0.2)
    flags = [d.intervening for d in run(s, [0.5, 0.3, 0.35, 0.45, 0.55, 0.6])]
    assert flags == [False, True, True, True, False, False]  # gained 0.25 >= 0.2 by the fifth step
    s = supervisor(drop_tolerance=0.1, patience=100, hold_min=4, hold_max=4, handback_gain=1.0)
    flags = [d.intervening for d in run(s, [0.5, 0.3, 0.3, 0.3, 0.3, 0.3])]
    assert flags == [False, True, True, True, True, False]


def test_each_takeover_draws_its_own_hold_limit():
    s = supervisor(drop_tolerance=0.05, patience=2, hold_min=2, hold_max=12, handback_gain=1.0)
    progress = [0.5, 0.3] + [0.3] * 400
    flags = [d.intervening for d in run(s, progress)]
    starts = [t for t in range(1, len(flags)) if flags[t] and not flags[t - 1]]
    lengths = [next((u for u in range(t, len(flags)) if not flags[u]), len(flags)) - t for t in starts]
    complete = lengths[:-1]
    assert len(complete) >= 10 and all(2 <= n <= 12 for n in complete)
    assert len(set(complete)) > 3  # not every takeover at hold_max


def test_the_device_saturates_position_and_makes_the_gripper_a_button():
    s = supervisor(drop_tolerance=0.1, patience=100, saturation=0.8)
    decision = run(s, [0.5, 0.2])[-1]
    assert decision.intervening
    assert decision.action.tolist() == pytest.approx([0.5, -0.8, 0.1, 1.0])


def test_a_lapsing_participant_misses_what_happens():
    s = supervisor(drop_tolerance=0.1, patience=100, lapse_rate=1.0, lapse_steps=10)
    assert not any(d.intervening for d in run(s, [0.5, 0.2, 0.2, 0.2]))


def test_participants_are_drawn_reproducibly_within_the_population():
    config = PanelConfig(participants=3, seed=4)
    a, b = config.draw_participants(), config.draw_participants()
    assert a == b and [p.name for p in a] == ["P1", "P2", "P3"]
    for person in a:
        low, high = config.population["patience"]
        assert low <= person.patience <= high and isinstance(person.patience, int)
        assert person.hold_max >= person.hold_min
    assert len({p.reaction_delay for p in a} | {p.perception_noise for p in a}) > 2  # they differ


def test_panel_config_refuses_unknown_traits_and_bad_ranges():
    with pytest.raises(ValueError, match=r"panel\.population: unknown trait 'telepathy'"):
        PanelConfig(population={"telepathy": [0, 1]})
    with pytest.raises(ValueError, match=r"panel\.population\.patience: expected \[low, high\]"):
        PanelConfig(population={"patience": [9, 2]})
    with pytest.raises(ValueError, match="panel.operator"):
        PanelConfig(operator="scripted")


def test_stages_are_spread_over_the_curve():
    stages = [{"step": s} for s in (0, 10, 20, 30, 40, 50)]
    assert [s["step"] for s in pick_stages(stages, 3)] == [0, 20, 50]  # index 2.5 rounds to even
    assert len(pick_stages(stages, None)) == 6


def test_lift_view_sees_reach_grasp_and_height():
    view = TaskView("lift", start_height=0.82, goal=None)
    far = np.zeros(19)
    far[7:9] = [0.04, -0.04]
    far[9:12] = [0, 0, 0.82]
    far[16:19] = [0.3, 0, 0]  # gripper 30 cm away, open
    held = far.copy()
    held[7:9] = [0.02, -0.02]
    held[11] = 0.87
    held[16:19] = [0.0, 0, 0.01]
    assert view.progress(far) == pytest.approx(0.0)
    assert view.features(held)["holding"] == 1.0
    assert view.progress(held) == pytest.approx(0.4 * (1 - 0.01 / 0.3) + 0.2 + 0.4)


def test_can_view_reads_robosuite_s_object_order():
    # Can's object state: can-to-gripper vector (3), its quaternion (4), the can's position (3), quaternion (4).
    view = TaskView("can", start_height=0.86, goal=np.array([0.2, 0.4, 0.8]))
    obs = np.zeros(23)
    obs[7:9] = [0.025, -0.025]  # closed on the can
    obs[9:12] = [0.0, 0.01, 0.0]
    obs[16:19] = [0.2, 0.4, 0.95]  # lifted over the bin
    features = view.features(obs)
    assert features["holding"] == 1.0 and features["gripper_distance"] == pytest.approx(0.01)
    assert features["lifted"] == 1.0 and features["goal_distance"] == pytest.approx(0.0)
    assert view.progress(obs) == pytest.approx(0.3 * (1 - 0.01 / 0.3) + 0.15 + 0.15 + 0.4)
