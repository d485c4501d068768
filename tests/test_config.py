"""The config schema (the same one the Snakefile validates with) and the typed configs."""

import copy
from pathlib import Path

import pytest
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from steerbench.config import (
    ConfigError,
    dataclass_from_mapping,
    demo_block_for_task,
    env_block_for_task,
    resolve_scale,
)
from steerbench.data.scripted_demos import DemoConfig, demo_job_from_settings

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = str(ROOT / "workflow" / "schemas" / "config.schema.yaml")


@pytest.fixture
def config():
    return yaml.safe_load((ROOT / "config.yaml").read_text())


def test_shipped_config_is_valid(config):
    validate(copy.deepcopy(config), SCHEMA)


@pytest.mark.parametrize(
    "change, named",
    [
        (lambda c: c.update(scale="huge"), "huge"),
        (lambda c: c["env"].update(action_mode="joint"), "joint"),
        (lambda c: c["env"].update(action_mode={"lift": "position", "stack": "position"}), "stack"),
        (lambda c: c["experts"]["sac"].update(target_clip=[0.0]), "target_clip"),
        (lambda c: c["env"].update(horizon={"lift": "long"}), "long"),
        (lambda c: c["demos"].update(n_episodes=0), "n_episodes"),
        (lambda c: c["demos"].update(n_episodes=2.5), "2.5"),
        (lambda c: c["demos"].update(n_epsiodes=3), "n_epsiodes"),
        (lambda c: c["demos"]["noise"].update(wrong_mode_prob=1.5), "wrong_mode_prob"),
        (lambda c: c["scales"]["lite"].update(demos={"seeds": 3}), "seeds"),
        (lambda c: c.update(tasks=["lift", "stack"]), "stack"),
        (lambda c: c.pop("env"), "env"),
        (lambda c: c["experts"]["sac"].update(utd_ratio=0), "utd_ratio"),
        (lambda c: c["experts"]["sac"].update(hidden_dims=[256, "wide"]), "wide"),
        (lambda c: c["experts"]["total_steps"].update(stack=10), "stack"),
        (lambda c: c["scales"]["smoke"]["experts"].update(sac={"ensemble": 3}), "ensemble"),
        (lambda c: c["humans"]["data"].update(source="survey"), "survey"),
        (lambda c: c["humans"].update(gates=[]), "gates"),  # values inside a gate's block: tests/test_registries.py
        (lambda c: c["humans"]["panel"].update(operator="scripted"), "scripted"),
        (lambda c: c["humans"]["fit"].update(onset_tolerance=-1), "onset_tolerance"),
        (lambda c: c["scales"]["lite"].update(humans={"panels": 3}), "panels"),
        (lambda c: c.pop("figures"), "figures"),
        (lambda c: c["env"]["placement"].update(square={"yaw_range": [0.5]}), "yaw_range"),
        (lambda c: c["env"]["placement"].update(square={"yaw": [0, 1]}), "yaw"),
        (lambda c: c["env"]["placement"].update(stack=None), "stack"),
        (lambda c: c["experts"]["sac"].update(actor_hidden_dims=[512, 0]), "actor_hidden_dims"),
        (lambda c: c["demos"].update(by_task={"square": {"n_episodes": 5}}), "n_episodes"),
        (lambda c: c["demos"].update(by_task={"square": {"noise": {"action_std": -1}}}), "action_std"),
    ],
)
def test_schema_refuses_bad_configs_naming_the_key(config, change, named):
    change(config)
    with pytest.raises(WorkflowError) as refused:
        validate(config, SCHEMA)
    # named in the error itself or in the path of the rule it broke, not only somewhere in the dumped schema
    head = "\n".join(str(refused.value).splitlines()[:4])
    assert named in head, head


def test_scales_override_the_defaults(config):
    smoke = resolve_scale(config, "smoke")
    assert smoke["demos"]["n_episodes"] == config["scales"]["smoke"]["demos"]["n_episodes"]
    assert smoke["demos"]["noise"] == config["demos"]["noise"]  # merged, not replaced
    assert smoke["scale"] == "smoke"
    with pytest.raises(ConfigError, match="scale: expected one of"):
        resolve_scale(config, "huge")


def test_settings_blocks_become_typed_configs(config):
    resolved = resolve_scale(config, "paper")
    job = demo_job_from_settings(
        {"env": env_block_for_task(resolved, "can"), "demos": demo_block_for_task(resolved, "can")}
    )
    assert job.env.task == "can" and job.env.resolved_horizon == config["env"]["horizon"]["can"]
    assert job.demos.n_episodes == 25 and job.demos.source == "scripted"


def test_typed_config_errors_name_the_field():
    with pytest.raises(ConfigError, match=r"demos: unknown key\(s\) \['n_epsiodes'\]"):
        dataclass_from_mapping(DemoConfig, {"n_epsiodes": 3}, "demos")
    with pytest.raises(ConfigError, match=r"demos.n_episodes: expected an integer, got '3'"):
        dataclass_from_mapping(DemoConfig, {"n_episodes": "3"}, "demos")
    with pytest.raises(ConfigError, match=r"demos.noise.action_std: expected a number"):
        dataclass_from_mapping(DemoConfig, {"noise": {"action_std": "big"}}, "demos")
    with pytest.raises(ConfigError, match=r"^demos\.noise\.wrong_mode_prob: expected a probability"):
        dataclass_from_mapping(DemoConfig, {"noise": {"wrong_mode_prob": 2.0}}, "demos")
    with pytest.raises(ConfigError, match="demos.file: source is 'file'"):
        dataclass_from_mapping(DemoConfig, {"source": "file"}, "demos")


def test_a_config_s_own_check_is_named_at_the_path_it_was_read_from():
    from steerbench.algorithms import algorithm_config

    # one config class under two names: the message names the block read, not the class's author's name
    for name in ("steer", "steer_no_decay"):
        with pytest.raises(ConfigError, match=rf"^algorithms\.{name}\.decay: expected epsilon in \[0, 1\), got 2\.0$"):
            algorithm_config(name, {"decay": 2.0})
    from steerbench.settings_check import runs_block

    with pytest.raises(ConfigError, match=r"^runs\.sac\.num_min_qs: expected 1\.\.num_qs"):
        runs_block({"sac": {"num_qs": 2, "num_min_qs": 3}})
    with pytest.raises(ConfigError, match=r"^runs\.sac\.bc_weight and sac\.bc_decay_steps must be non-negative"):
        runs_block({"sac": {"bc_weight": -1.0}})  # a check naming two fields: the first one's path in front


def test_expert_settings_become_typed_configs(config):
    from steerbench.config import expert_block_for_task
    from steerbench.experts.train import expert_job_from_settings

    resolved = resolve_scale(config, "smoke")
    job = expert_job_from_settings(
        {"env": env_block_for_task(resolved, "lift"), "experts": expert_block_for_task(resolved, "lift")}
    )
    assert job.experts.total_steps == config["scales"]["smoke"]["experts"]["total_steps"]["lift"]
    assert job.experts.sac.hidden_dims == (64, 64)  # a list in YAML, a (hashable) tuple here
    assert job.experts.sac.discount == config["experts"]["sac"]["discount"]
    paper = expert_block_for_task(resolve_scale(config, "paper"), "lift")
    assert paper["sac"]["utd_ratio"] == 5 and paper["sac"]["num_qs"] == 10 and paper["sac"]["batch_size"] == 256
    with pytest.raises(ConfigError, match=r"experts.sac.num_min_qs"):
        expert_job_from_settings({"env": {"task": "lift"}, "experts": {"sac": {"num_qs": 2, "num_min_qs": 3}}})


def test_action_mode_may_be_given_per_task(config):
    config["env"]["action_mode"] = {"lift": "position", "can": "position", "square": "osc_pose"}
    validate(copy.deepcopy(config), SCHEMA)
    resolved = resolve_scale(config, "smoke")
    assert env_block_for_task(resolved, "lift")["action_mode"] == "position"
    assert env_block_for_task(resolved, "square")["action_mode"] == "osc_pose"
    config["env"]["action_mode"] = "osc_pose"
    assert env_block_for_task(resolve_scale(config, "smoke"), "lift")["action_mode"] == "osc_pose"


def test_the_humans_block_is_the_code_s_defaults(config):
    """config.yaml documents the humans settings; the dataclasses hold the same defaults."""
    from steerbench.humans.fitting import FitConfig
    from steerbench.humans.gates import make_gate
    from steerbench.humans.panel import PanelConfig

    humans = config["humans"]
    assert dataclass_from_mapping(PanelConfig, humans["panel"], "humans.panel") == PanelConfig()
    assert dataclass_from_mapping(FitConfig, humans["fit"], "humans.fit") == FitConfig()
    from steerbench.humans.gates import GATES

    assert set(humans["gates"]) == set(GATES)  # every registered gate's parameters are documented there
    for name, params in humans["gates"].items():
        assert make_gate(name, params) == make_gate(name), name


def test_the_algorithms_block_names_every_setting_of_every_registered_algorithm(config):
    """config.yaml is where a reader looks up what a run used: each algorithm's block lists all its settings,
    per task for every task where given so, and keeps the values that make a registered variant what it is."""
    import dataclasses

    from steerbench.algorithms import ALGORITHMS

    blocks = config["algorithms"]
    assert set(blocks) == set(ALGORITHMS)
    for name, entry in ALGORITHMS.items():
        assert set(blocks[name]) == {f.name for f in dataclasses.fields(entry.cls.Config)}, name
        for key, value in blocks[name].items():
            if isinstance(value, dict):
                assert set(value) == set(config["tasks"]), (name, key)
        assert {key: blocks[name][key] for key in entry.defaults} == entry.defaults, name  # e.g. steer_no_decay: 0


# -- the run grid and one run's settings ---------------------------------------------------------


def test_the_smoke_grid_runs_every_algorithm_and_every_human_model(config):
    from steerbench.algorithms import ALGORITHMS
    from steerbench.config import run_grid
    from steerbench.humans.models import human_model_names

    runs = run_grid(resolve_scale(config, "smoke"))
    assert {r["algorithm"] for r in runs} == set(ALGORITHMS)
    assert {r["human"] for r in runs} == set(human_model_names())
    from steerbench.humans.models import STAGNATION_CANDIDATES

    assert {r["human"] for r in runs if r["algorithm"] == "steer"} == set(human_model_names())
    assert set(STAGNATION_CANDIDATES) <= {r["human"] for r in runs}
    assert len(runs) == len({tuple(r.values()) for r in runs})  # no run twice


def test_the_smoke_grid_gives_every_runs_figure_runs_to_draw(config):
    from steerbench.config import run_grid
    from steerbench.plots.registry import TARGETS

    runs = run_grid(resolve_scale(config, "smoke"))
    for name, target in TARGETS.items():
        if target.reads != "signals":
            shown = target.drawn_runs(runs)
            assert shown, name
            if name in ("fig18", "fig19"):  # each compares variants: all of them ran
                assert {r["algorithm"] for r in shown} == set(target.algorithms), name
    # Table 3 and Fig. 12 rank the algorithms: some gating model shares at least three with the panel
    panel = {r["algorithm"] for r in runs if r["human"] == "panel"}
    shared = {h: len(panel & {r["algorithm"] for r in runs if r["human"] == h}) for h in TARGETS["table3"].humans}
    assert max(n for h, n in shared.items() if h != "panel") >= 3


def test_the_lite_grid_is_the_three_task_grid_then_the_human_model_figures_block(config):
    """The shipped reproduction's runs; runs of an algorithm or human model added beyond them are the user's."""
    from steerbench.config import run_grid

    algorithms = {"steer", "steer_no_decay", "hil", "hg_dagger", "hg_dagger_no_offline", "rlif", "rlif_task_reward",
                  "pvp", "iwr", "sirius"}
    humans = {"panel", "q_value", "action_diff", "random", "boltzmann", "probit", "perfect_expert", "stagnation",
              "stagnation_rates"}
    runs = [r for r in run_grid(resolve_scale(config, "lite")) if r["algorithm"] in algorithms and r["human"] in humans]
    main = [r for r in runs if r["human"] == "stagnation" and r["algorithm"] != "hg_dagger_no_offline"]
    assert {r["algorithm"] for r in main} == {"steer", "steer_no_decay", "hil", "hg_dagger", "rlif", "pvp", "iwr", "sirius"}
    seeds = {task: sorted({r["seed"] for r in main if r["task"] == task}) for task in ("lift", "can", "square")}
    assert seeds == {"lift": [0, 1, 2, 3, 4], "can": [0, 1, 2], "square": [0, 1, 2]}
    assert len(main) == 8 * (5 + 3 + 3)
    # the human-model figures' block: Lift only, 3 seeds, save Fig. 19's Can runs
    rest = [r for r in runs if r not in main]
    assert {r["seed"] for r in rest} == {0, 1, 2}
    assert {r["task"] for r in rest if r["human"] != "perfect_expert"} == {"lift"}
    assert {(r["task"], r["algorithm"]) for r in rest if r["task"] == "can"} == {
        ("can", "steer"), ("can", "rlif"), ("can", "rlif_task_reward")}
    assert {r["human"] for r in rest} == humans and {r["algorithm"] for r in runs} == algorithms
    # 126 runs for the figures, and 12 for Table 3's sensitivity to how the stagnation human was fitted
    assert {r["algorithm"] for r in rest if r["human"] == "stagnation_rates"} == {"steer", "steer_no_decay",
                                                                                  "hg_dagger", "hil"}
    assert len(rest) == 126 + 12 and len({tuple(r.values()) for r in runs}) == len(runs)  # no run twice


def test_a_grid_task_outside_the_scale_is_refused(config):
    from steerbench.config import run_grid

    resolved = resolve_scale(config, "smoke")
    resolved["runs"]["grid"] = [{"tasks": ["kitchen"], "algorithms": ["steer"], "humans": ["random"], "seeds": [0]}]
    with pytest.raises(ConfigError, match=r"runs.grid\[0\].tasks: 'kitchen' is not among"):
        run_grid(resolved)


def test_run_settings_pick_per_task_values(config):
    from steerbench.algorithms import algorithm_config
    from steerbench.config import run_settings_for
    from steerbench.settings_check import runs_block

    resolved = resolve_scale(config, "paper")
    lift, can = (run_settings_for(resolved, task, "steer") for task in ("lift", "can"))
    assert lift["algorithm"]["decay"] == 5e-4 and can["algorithm"]["decay"] == 1e-4  # Table 4
    assert algorithm_config("steer", can["algorithm"]).decay == 1e-4
    run, learner = runs_block(lift["runs"])
    assert run.total_steps == 40000 and learner.sac.utd_ratio == 5 and learner.sac.bc_weight == 0.0
    assert set(lift) == {"env", "runs", "algorithm", "humans"} and "grid" not in lift["runs"]
    with pytest.raises(ConfigError, match=r"runs.sac.utd_ratio: expected an integer"):
        runs_block({**lift["runs"], "sac": {"utd_ratio": "five"}})
    with pytest.raises(ConfigError, match=r"runs: unknown key\(s\) \['sack'\]; expected some of \[.*'eval_every'.*'sac'"):
        runs_block({**lift["runs"], "sack": {}})  # one block, two layers: a key neither knows is refused


def test_placement_is_per_task_and_absent_when_null(config):
    from steerbench.envs.tasks import EnvConfig

    config["env"]["action_mode"] = {"lift": "position", "can": "position", "square": "osc_yaw"}
    config["env"]["placement"]["square"] = {"yaw_range": [-0.4, 0.4], "x_range": None}
    validate(copy.deepcopy(config), SCHEMA)
    resolved = resolve_scale(config, "smoke")
    square = env_block_for_task(resolved, "square")
    assert square["placement"] == {"yaw_range": [-0.4, 0.4], "x_range": None}
    assert "placement" not in env_block_for_task(resolved, "lift")  # the settings a null placement gives are as before
    env = dataclass_from_mapping(EnvConfig, square, "env")
    assert env.placement.yaw_range == (-0.4, 0.4) and env.placement.x_range is None and env.action_mode == "osc_yaw"
    with pytest.raises(ConfigError, match=r"env.placement.yaw_range: expected \[low, high\] with low <= high"):
        dataclass_from_mapping(EnvConfig, {**square, "placement": {"yaw_range": [0.4, -0.4]}}, "env")
    with pytest.raises(ConfigError, match=r"env.placement: unknown key\(s\) \['yaw'\]"):
        dataclass_from_mapping(EnvConfig, {**square, "placement": {"yaw": [0, 1]}}, "env")


def test_actor_width_is_typed_and_defaults_to_the_shared_one(config):
    from steerbench.config import expert_block_for_task
    from steerbench.experts.train import expert_job_from_settings

    resolved = resolve_scale(config, "smoke")
    block = expert_block_for_task(resolved, "square")
    job = expert_job_from_settings({"env": env_block_for_task(resolved, "square"), "experts": block})
    assert job.experts.sac.actor_hidden_dims is None and job.experts.sac.actor_widths == (64, 64)
    block["sac"]["actor_hidden_dims"] = [512, 512, 512]
    job = expert_job_from_settings({"env": env_block_for_task(resolved, "square"), "experts": block})
    assert job.experts.sac.actor_widths == (512, 512, 512) and job.experts.sac.hidden_dims == (64, 64)
    block["sac"]["actor_hidden_dims"] = [512, "wide"]
    with pytest.raises(ConfigError, match=r"experts.sac.actor_hidden_dims\[1\]: expected an integer"):
        expert_job_from_settings({"env": env_block_for_task(resolved, "square"), "experts": block})


def test_demo_noise_may_be_given_for_one_task(config):
    config["demos"]["by_task"] = {"square": {"noise": {"action_std": 0.1}}}
    validate(copy.deepcopy(config), SCHEMA)
    resolved = resolve_scale(config, "smoke")
    square, lift = demo_block_for_task(resolved, "square"), demo_block_for_task(resolved, "lift")
    assert square["noise"] == {**config["demos"]["noise"], "action_std": 0.1}  # merged, not replaced
    assert lift["noise"] == config["demos"]["noise"] and "by_task" not in lift
    job = demo_job_from_settings({"env": env_block_for_task(resolved, "square"), "demos": square})
    assert job.demos.noise.action_std == 0.1 and job.demos.noise.wrong_mode_steps == 5
