"""The cluster path against a real Slurm: benchmarks/slurm_local.sh starts a one-node cluster on this
machine, runs the smoke targets through the slurm profile and the Lift expert through the gpu profile,
and compares them with a local run (docs/cluster.md).

The marked test takes minutes and needs root: it runs only when asked for (`pytest tests/test_slurm.py`
or `-m slurm`, tests/conftest.py) and skips, naming why, where Slurm, the executor plugin or the daemons
are missing.  The profile checks below need no Slurm and always run."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "slurm_local.sh"
PROFILES = ROOT / "workflow" / "profiles"
CANNOT = 3  # the script's exit status where the cluster cannot be set up here


def profile(name):
    return yaml.safe_load((PROFILES / name / "config.yaml").read_text())


def test_the_test_layer_keeps_the_profiles_resources():
    """Snakemake 9 merges `--profile a --profile b` per top-level key: a set-resources in the layer would
    drop the gpu profile's GPUs; and it only adds settings, it names no executor of its own."""
    layer = profile("slurm-test")
    assert "set-resources" not in layer and "default-resources" not in layer
    assert "executor" not in layer
    assert layer["slurm-status-command"] == "squeue"  # no accounting database on the test node


def test_the_gpu_profile_asks_for_gpus_as_the_plugin_allows():
    """The plugin refuses --gres (and --gpus, --mem, ...) inside slurm_extra: the GPU is its gres resource."""
    for name in ("slurm", "gpu"):
        for rule, block in (profile(name).get("set-resources") or {}).items():
            assert "--gres" not in str(block.get("slurm_extra", "")), (name, rule)
    assert {rule: block["gres"] for rule, block in profile("gpu")["set-resources"].items()} == {
        "expert": "gpu:1", "run": "gpu:1"}


def test_the_plugin_accepts_the_profiles_slurm_extra():
    validation = pytest.importorskip("snakemake_executor_plugin_slurm.validation", exc_type=ImportError,
                                     reason="the executor plugin is not installed (pip install -e \".[slurm]\")")
    from types import SimpleNamespace

    for name in ("slurm", "gpu"):
        for block in (profile(name).get("set-resources") or {}).values():
            validation.validate_slurm_extra(SimpleNamespace(resources=SimpleNamespace(**block)))


def cluster_already_up(state_dir):
    """The script's own cluster, started earlier with `slurm_local.sh start`, still answering."""
    pidfile = state_dir / "slurmctld.pid"
    if not pidfile.exists():
        return False
    env = {**os.environ, "SLURM_CONF": str(state_dir / "slurm.conf")}
    return subprocess.run(["scontrol", "ping"], env=env, capture_output=True, text=True).returncode == 0


@pytest.mark.slurm
def test_smoke_targets_through_a_real_slurm_equal_a_local_run(tmp_path):
    if shutil.which("sbatch") is None or shutil.which("slurmctld") is None:
        pytest.skip("Slurm is not installed (no sbatch/slurmctld): apt-get install slurm-wlm munge")
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        pytest.skip("the Slurm executor plugin is not installed: pip install -e \".[slurm]\"")
    state_dir = Path(os.environ.get("SLURM_LOCAL_DIR", "/tmp/steerbench-slurm"))
    # A cluster this script started and left up is used as it is (and left up); else start one, stop it after.
    mode = "smoke" if cluster_already_up(state_dir) else "all"
    bin_dir = str(Path(sys.executable).parent)  # this environment's snakemake, steerbench and python3
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ.get('PATH', '/usr/bin:/bin')}",
           "MUJOCO_GL": "disable", "SLURM_LOCAL_WORK": str(tmp_path)}
    result = subprocess.run(["bash", str(SCRIPT), mode], env=env, capture_output=True, text=True, timeout=1800)
    out = result.stdout + result.stderr
    if result.returncode == CANNOT:
        pytest.skip("the Slurm daemons cannot start here: " + out.strip().splitlines()[-1])
    print(result.stdout)  # the check's table of jobs and compared files (pytest -rP or -s shows it)
    assert result.returncode == 0, out[-5000:]
    assert "OK: every job ran through Slurm" in result.stdout, out[-5000:]
    for side in ("slurm", "gpu", "local"):
        assert (tmp_path / side / "results/smoke/experts/lift/eval.csv").exists()
    assert "the resubmitted job resumed from its state.pkl" in result.stdout, out[-5000:]
    for side in ("cancel", "cancel-local"):
        assert (tmp_path / side / "results/smoke/runs/lift/steer/stagnation/seed0/metrics.csv").exists()


def test_the_cluster_profiles_resubmit_a_cancelled_job():
    """A preempted, cancelled or timed-out job is failed for Snakemake: only retries resubmit it (and the run
    resumes from its state.pkl because keep-incomplete leaves the run folder alone)."""
    for name in ("slurm", "gpu"):
        settings = profile(name)
        assert settings["retries"] >= 1 and settings["keep-incomplete"] and settings["rerun-incomplete"], name
    assert "retries" not in profile("slurm-test")  # the test layer keeps the profiles' own
