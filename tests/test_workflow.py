"""The Snakemake DAG: dry run, lint, refusal of bad configs, and a tiny real run."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from steerbench.data.demos import load_demos, read_env_args
from steerbench.humans.gates import fitted_gates

pytestmark = pytest.mark.slow  # each test runs Snakemake on a copy of the workflow

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


@pytest.fixture
def workdir(tmp_path):
    """A copy of the workflow, so test runs never touch the checkout's results/."""
    for item in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / item, tmp_path / item)
    shutil.copytree(ROOT / "workflow", tmp_path / "workflow")
    shutil.copytree(ROOT / "experts", tmp_path / "experts")
    shutil.copytree(ROOT / "shipped", tmp_path / "shipped")
    return tmp_path


def snakemake(workdir, *args):
    bin_dir = str(Path(sys.executable).parent)  # so rules find the `steerbench` command
    env = {"PATH": f"{bin_dir}:/usr/bin:/bin", "HOME": str(workdir), "MUJOCO_GL": "disable"}
    return subprocess.run([*SNAKEMAKE, *args], cwd=workdir, capture_output=True, text=True, env=env, timeout=900)  # a guard, not a timing


def test_dry_run_plans_the_demos_for_every_task(workdir):
    result = snakemake(workdir, "-n", "--quiet", "rules")
    assert result.returncode == 0, result.stderr
    out = result.stdout + result.stderr
    assert re.search(r"^demos\s+3\s*$", out, re.M), out  # the job-stats row: one demos job per task


def test_lint_is_clean(workdir):
    result = snakemake(workdir, "--lint")
    assert result.returncode == 0, result.stdout + result.stderr


def test_bad_config_fails_before_any_job_naming_the_key(workdir):
    result = snakemake(workdir, "-n", "--config", "scale=huge")
    assert result.returncode != 0
    message = result.stdout + result.stderr
    assert "huge" in message and "scale" in message
    assert not (workdir / "results").exists()


def test_every_job_asks_a_cluster_for_the_scales_resources(workdir):
    import re

    rules = re.findall(r"^rule (\w+):", "".join(p.read_text() for p in (workdir / "workflow/rules").glob("*.smk")), re.M)
    result = snakemake(workdir, "-n", "-p", "--config", "scale=lite", "--forceall",
                       "results/lite/runs/lift/steer/stagnation/seed0/metrics.csv", "results/lite/figures/fig2.pdf")
    assert result.returncode == 0, result.stderr
    out = result.stdout + result.stderr
    jobs = dict(re.findall(r"^(?:local)?rule (\w+):.*?resources: ([^\n]*)", out, re.M | re.S))
    assert "runtime=75" in jobs["run"] and "mem_mb=8000" in jobs["run"] and "cpus_per_task=1" in jobs["run"]
    assert "runtime=30" in jobs["expert"]  # lite Lift: twice the measured 12 min, rounded up
    assert "runtime=10" in jobs["figure"] and "gres" not in jobs["figure"]
    assert set(jobs) <= set(rules)
    for rule in set(rules) - {"collect_interventions"}:  # a person at a keyboard: never a cluster job
        block = re.search(rf"^rule {rule}:(.*?)(?=^rule |\Z)", "".join(
            p.read_text() for p in (workdir / "workflow/rules").glob("*.smk")), re.M | re.S).group(1)
        assert "job_resources(" in block, f"rule {rule} declares no resources"


def test_the_gpu_profile_gives_a_gpu_to_the_training_rules_only():
    import yaml

    profile = yaml.safe_load((ROOT / "workflow/profiles/gpu/config.yaml").read_text())
    assert set(profile["set-resources"]) == {"expert", "run"}
    assert all(block["gres"] == "gpu:1" for block in profile["set-resources"].values())  # not slurm_extra
    assert "default-resources" not in profile  # plotting and fitting never hold a GPU


def override(workdir, name, text):
    """A --configfile with overrides (merged key by key over config.yaml by Snakemake)."""
    path = workdir / name
    path.write_text(text)
    return str(path)


def test_tiny_run_builds_a_valid_demo_file(workdir):
    two = override(workdir, "two.yaml", "scales: {smoke: {demos: {n_episodes: 2}}}\n")
    result = snakemake(workdir, "--cores", "1", "results/smoke/demos/lift.hdf5", "--configfile", two)
    assert result.returncode == 0, result.stderr
    path = workdir / "results/smoke/demos/lift.hdf5"
    transitions = load_demos(path, action_dim=7)
    assert transitions.num_episodes == 2 and transitions.terminals.sum() == 2
    record = read_env_args(path)["steerbench"]
    assert record["demos"]["n_episodes"] == 2 and "git_revision" in record and record["versions"]["robosuite"] == "1.5.2"
    log = (workdir / "results/smoke/logs/demos/lift.log").read_text()
    assert "wrote results/smoke/demos/lift.hdf5: 2 episodes" in log


def test_user_demo_file_is_checked_and_used(workdir):
    one = override(workdir, "one.yaml", "scales: {smoke: {demos: {n_episodes: 1}}}\n")
    first = snakemake(workdir, "--cores", "1", "results/smoke/demos/lift.hdf5", "--configfile", one)
    assert first.returncode == 0, first.stderr
    mine = workdir / "mine.hdf5"
    shutil.move(workdir / "results/smoke/demos/lift.hdf5", mine)
    use_mine = override(workdir, "mine.yaml", json.dumps({"demos": {"files": {"lift": str(mine)}}}))
    result = snakemake(workdir, "--cores", "1", "results/smoke/demos/lift.hdf5", "--configfile", use_mine)
    assert result.returncode == 0, result.stderr
    assert "imported" in (workdir / "results/smoke/logs/demos/lift.log").read_text()


def test_tiny_expert_run_writes_eval_and_selection(workdir):
    result = snakemake(workdir, "--cores", "1", "results/smoke/experts/lift/selected.json")
    assert result.returncode == 0, result.stderr
    expert = workdir / "results/smoke/experts/lift"
    table = (expert / "eval.csv").read_text().splitlines()
    assert table[0] == "step,success_rate,return,episode_length,q_mean,q_bias,q_abs_error,wall_s,kind" and len(table) >= 3
    selection = json.loads((expert / "selected.json").read_text())
    assert (expert / selection["pi_star"]["checkpoint"]).is_file()
    assert (expert / selection["pi_h"]["checkpoint"]).is_file()
    for role in ("pi_star", "pi_h"):  # chosen on the evaluation seeds, measured on the test seeds
        assert selection[role]["test_episodes"] >= 1 and 0 <= selection[role]["test_success_rate"] <= 1
    assert selection["run"]["demos"]["episodes"] == 3
    assert selection["run"]["experts"]["total_steps"] == 300 and selection["run"]["git_revision"]
    log = (workdir / "results/smoke/logs/experts/lift.log").read_text()
    assert "[train] step 100/300" in log and "env steps/s" in log and "critic updates/s" in log
    assert "[threads] pinned to cores" in log and "[test] pi_star" in log


def test_lite_expert_is_installed_from_the_repository_and_verified(workdir):
    shipped = json.loads((ROOT / "experts/lite/lift/selected.json").read_text())
    result = snakemake(workdir, "--cores", "1", "results/lite/experts/lift/selected.json", "--config", "scale=lite")
    assert result.returncode == 0, result.stdout + result.stderr
    installed = json.loads((workdir / "results/lite/experts/lift/selected.json").read_text())
    assert installed["pi_star"] == shipped["pi_star"] and installed["install"]["from"] == "experts/lite/lift"
    assert not (workdir / "results/lite/demos").exists()  # nothing was trained, so no demos were made
    log = (workdir / "results/lite/logs/experts/lift.log").read_text()
    assert "[install] pi* (step" in log and "re-measured" in log
    from steerbench.experts.bundle import ExpertBundle

    bundle = ExpertBundle.load(workdir / "results/lite/experts/lift")
    assert bundle.pi_star(np.zeros((2, 19), np.float32)).shape == (2, 4)  # the lite Lift expert acts in 4-D


def test_a_shipped_expert_under_other_settings_is_refused_with_the_way_out(workdir):
    other = override(workdir, "other.yaml", "scales: {lite: {experts: {seed: 3}}}\n")
    result = snakemake(workdir, "--cores", "1", "results/lite/experts/lift/selected.json", "--config", "scale=lite",
                       "--configfile", other)
    assert result.returncode != 0
    log = (workdir / "results/lite/logs/experts/lift.log").read_text()
    assert "differing: experts.seed" in log and "retrain_experts=True" in log


def test_humans_dag_fits_table1_and_draws_figures_2_and_4(workdir):
    tiny = override(workdir, "tiny.yaml", json.dumps({"scales": {"lite": {
        "tasks": ["lift"],
        "humans": {"tasks": ["lift"], "recompute_data": True,
                   "panel": {"participants": 2, "stages": 2, "episodes_per_stage": 1, "max_steps": 80},
                   "fit": {"grids": {"stagnation": {"k": [3, 9], "delta": [-0.1, 0.0]}}}},
        "runs": {"grid": [{"tasks": ["lift"], "algorithms": ["steer"], "humans": ["stagnation"], "seeds": [0]}]},
    }}}))
    targets = [f"results/lite/figures/{name}" for name in ("table1.csv", "fig2.pdf", "fig4.pdf")]
    result = snakemake(workdir, "--cores", "2", *targets, "--config", "scale=lite", "--configfile", tiny)
    assert result.returncode == 0, result.stdout + result.stderr
    panel = workdir / "results/lite/humans/panel/lift.parquet"
    assert panel.is_file() and (workdir / "results/lite/humans/signals/lift.parquet").is_file()
    table = (workdir / "results/lite/figures/table1.csv").read_text()
    assert table.startswith("model,precision,recall,f1,rule_precision") and "synthetic panel" in table
    fitted = json.loads((workdir / "results/lite/humans/fitted.json").read_text())
    assert set(fitted["gates"]) == set(fitted_gates())  # humans.fit.gates: null fits every registered gate
    assert fitted["segment_lengths"]["lengths"] and fitted["provenance"]["git_revision"]
    assert "[panel] lift stage" in (workdir / "results/lite/logs/humans/panel/lift.log").read_text()
    assert not (workdir / "figures").exists()  # only the reproduction rules write figures/


def shipped_runs(workdir, *runs):
    """Replace the shipped lite runs by made-up ones (task, algorithm, seed), so the test owns what is shipped."""
    root = workdir / "shipped/lite/runs"
    shutil.rmtree(root, ignore_errors=True)
    for task, algorithm, seed in runs:
        folder = root / task / algorithm / "stagnation" / f"seed{seed}"
        folder.mkdir(parents=True)
        folder.joinpath("metrics.csv").write_text(
            "env_step,success_rate,eval_return,interventions,intervention_steps,intervention_rate,train_episodes,"
            "train_success,wall_s\n0,0.0,0.0,0,0,0.0,0,0.0,0.0\n10000,0.4,0.4,50,400,0.1,90,0.3,600.0\n"
            "20000,0.6,0.6,80,700,0.05,190,0.5,1200.0\n")
        folder.joinpath("run.json").write_text(json.dumps({
            "settings": {"runs": {"eval_episodes": 20}}, "protocol": 2, "experts": {"pi_star_test_success": 1.0}}))


def test_the_reproduction_renders_from_the_shipped_tables(workdir):
    shipped_runs(workdir, *[("lift", a, s) for a in ("steer", "pvp", "sirius", "iwr", "hil") for s in (0, 1, 2)])
    targets = ["figures/table1.csv", "figures/table1.md", "figures/fig2.pdf", "figures/fig4.pdf", "figures/fig5.pdf",
               "figures/fig10.pdf", "figures/headline.csv"]
    result = snakemake(workdir, "--cores", "1", *targets)
    assert result.returncode == 0, result.stdout + result.stderr
    assert not (workdir / "results/lite/experts").exists()  # nothing was recomputed
    assert not (workdir / "results/lite/runs").exists()
    markdown = (workdir / "figures/table1.md").read_text()
    assert "scale: lite" in markdown and "synthetic panel" in markdown
    assert (workdir / "figures/fig5.png").stat().st_size > 10_000
    fig10 = (workdir / "figures/fig10.md").read_text()
    assert all(f"| {name} |" in fig10 for name in ("STEER", "PVP", "SIRIUS", "IWR")) and "| HIL |" not in fig10
    assert "| HIL | lift | 0.60 | 0.60 | +0.00 | +0% |" in (workdir / "figures/headline.md").read_text()


def test_the_reproduction_renders_from_the_shipped_subset_and_names_the_missing_runs(workdir):
    shipped_runs(workdir, ("lift", "hil", 0), ("lift", "steer_no_decay", 2))
    result = snakemake(workdir, "--cores", "1", "figures/fig5.pdf")
    assert result.returncode == 0, result.stdout + result.stderr
    markdown = (workdir / "figures/fig5.md").read_text()
    # algorithms missing the same seeds share an entry
    assert "lift: STEER, HG-DAgger, RLIF seed 0,1,2,3,4; STEER w/o decay seed 0,1,3,4; HIL seed 1,2,3,4 |" in markdown
    assert "can: STEER, STEER w/o decay, HIL, HG-DAgger, RLIF seed 0,1,2 |" in markdown  # the grid's Can has 3 seeds
    assert "| STEER |" not in markdown and "| HIL |" in markdown


def test_a_reproduction_with_no_shipped_run_says_how_to_recompute_it(workdir):
    shutil.rmtree(workdir / "shipped/lite/runs")
    result = snakemake(workdir, "-n", "figures/fig5.pdf")
    assert result.returncode != 0
    said = result.stdout + result.stderr
    assert "none of its 55 runs' metrics.csv is shipped under shipped/lite/runs/" in said  # 25 + 15 + 15
    assert "(lift: steer, steer_no_decay, hil, hg_dagger, rlif seed 0,1,2,3,4 under stagnation | can: " in said
    assert "--config scale=lite" in result.stdout + result.stderr


def test_the_report_shows_the_shipped_reproduction_from_a_fresh_copy(workdir):
    shutil.copytree(ROOT / "figures", workdir / "figures")  # the committed reproduction; nothing computed yet
    result = snakemake(workdir, "--report", "report.html")
    assert result.returncode == 0, result.stdout + result.stderr
    html = (workdir / "report.html").read_text()
    assert "Reproduction (figures/, from the shipped tables)" in html
    for name in ("fig5.png", "table1.csv", "table4.csv", "headline.csv"):
        assert f'"{name}"' in html, name
    assert "Success rate against environment steps, simulated humans (Fig. 5)" in html  # the caption
    assert not (workdir / "results").exists()  # reporting ran no job


def test_smoke_runs_every_fig5_algorithm_and_draws_fig5(workdir):
    lift_only = override(workdir, "lift.yaml", json.dumps({"scales": {"smoke": {
        "tasks": ["lift"], "humans": {"tasks": ["lift"]},
        "runs": {"grid": [{"tasks": ["lift"], "algorithms": ["steer", "steer_no_decay", "hil", "hg_dagger", "rlif"],
                           "humans": ["stagnation"], "seeds": [0]},
                          {"tasks": ["lift"], "algorithms": ["hil"], "humans": ["random"], "seeds": [1]}]},
    }}}))
    result = snakemake(workdir, "--cores", "2", "results/smoke/figures/fig5.pdf", "results/smoke/runs/lift/hil/random/seed1/metrics.csv",
                       "--configfile", lift_only)
    assert result.returncode == 0, result.stdout + result.stderr
    run = workdir / "results/smoke/runs/lift/steer/stagnation/seed0"
    metrics = (run / "metrics.csv").read_text().splitlines()
    assert metrics[0].startswith("env_step,success_rate,eval_return,interventions,intervention_steps,intervention_rate")
    assert [line.split(",")[0] for line in metrics[1:]] == ["0", "60", "120"]
    record = json.loads((run / "run.json").read_text())
    assert record["algorithm"] == "steer" and record["human"] == "stagnation" and record["seed"] == 0
    assert record["git_revision"] and record["versions"]["jax"] and record["experts"]["pi_star_step"] >= 0
    assert record["human_model"]["gate"]["k"] >= 1 and record["settings"]["algorithm"]["decay"] == 5e-4
    assert set(record["time_per_step"]) >= {"env_ms", "human_ms", "update_ms", "bookkeeping_ms"}
    log = (workdir / "results/smoke/logs/runs/lift/steer/stagnation/seed0.log").read_text()
    assert "[train] step 60/120" in log and "env steps/s" in log and "takeovers" in log
    assert (workdir / "results/smoke/figures/fig5.png").is_file()
    assert not (workdir / "figures").exists()
    import pandas as pd

    log = pd.read_parquet(run / "takeovers.parquet", columns=["participant", "source"])
    assert set(log["participant"]) == {"stagnation"} and set(log["source"]) == {"simulated human: stagnation"}


def test_a_bad_setting_stops_the_dag_before_any_job_touches_its_outputs(workdir):
    done = workdir / "results/lite/runs/lift/steer/stagnation/seed0"
    done.mkdir(parents=True)
    (done / "metrics.csv").write_text("env_step,success_rate\n0,0.5\n")
    bad = override(workdir, "bad.yaml", "algorithms: {steer: {decay: 2.0}}\n")
    result = snakemake(workdir, "--cores", "1", "--forcerun", "run", "--configfile", bad, "--config", "scale=lite",
                       "--", "results/lite/runs/lift/steer/stagnation/seed0/metrics.csv")
    assert result.returncode != 0
    assert "algorithms.steer.decay: expected epsilon in [0, 1), got 2.0  [algorithms, run lift/steer" in result.stderr + result.stdout
    assert "so no job was started" in result.stderr + result.stdout
    assert (done / "metrics.csv").read_text() == "env_step,success_rate\n0,0.5\n"


@pytest.mark.slow
def test_a_persons_run_on_disk_is_read_by_the_reference_figures_and_never_made_by_a_rule(workdir):
    person = workdir / "results/smoke/runs/lift/steer/person/seed0"
    person.mkdir(parents=True)
    (person / "metrics.csv").write_text("env_step,success_rate,interventions,intervention_steps\n0,0.0,0,0\n")
    result = snakemake(workdir, "-n", "-p", "results/smoke/figures/fig6.pdf", "results/smoke/figures/fig5.pdf")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()  # the jobs print in no fixed order
    [fig6] = [line for line in lines if "steerbench figure fig6 " in line]
    [fig5] = [line for line in lines if "steerbench figure fig5 " in line]
    assert "runs/lift/steer/person/seed0/metrics.csv" in fig6  # fig6 shows the reference humans
    assert "/person/" not in fig5  # fig5 shows the default simulated human only
    assert "--human person" not in result.stdout  # the person's run is a source file, not a job
    result = snakemake(workdir, "-n", "results/smoke/runs/lift/hil/person/seed1/metrics.csv")
    assert result.returncode != 0 and "MissingRuleException" in result.stdout + result.stderr
