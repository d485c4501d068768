"""The ``steerbench`` command that every Snakemake rule calls.

    steerbench demos --task lift --config config.yaml --out results/smoke/demos/lift.hdf5
    steerbench scripted-eval --task square --episodes 50
    steerbench check-demos path/to/low_dim.hdf5 --task can
    steerbench check-interventions path/to/interventions.parquet

Each subcommand takes its settings either as ``--settings JSON`` (what the
rules pass: the resolved config block) or from ``--config FILE [--scale S]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from .config import (
    ConfigError,
    demo_block_for_task,
    env_block_for_task,
    expert_block_for_task,
    load_config_file,
    parse_settings,
    resolve_scale,
)
from .envs.tasks import ACTION_DIMS, TASKS, obs_key_dims
from .errors import InputError, SteerbenchError
from .jobs.common import load_bundle


# The config block each subcommand needs beside ``env``, and how to cut it for one task.
TASK_BLOCKS = {"demos": demo_block_for_task, "experts": expert_block_for_task}


def _settings(args: argparse.Namespace, block: str) -> dict:
    """The job's settings: ``--settings`` JSON, or the ``--config`` file resolved at ``--scale``."""
    if args.settings is not None:
        return parse_settings(args.settings)
    resolved = resolve_scale(load_config_file(args.config), args.scale)
    return {"env": env_block_for_task(resolved, args.task), block: TASK_BLOCKS[block](resolved, args.task)}


def _add_settings_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", required=True, choices=sorted(TASKS))
    parser.add_argument("--settings", help="resolved settings as JSON (what the Snakemake rules pass)")
    parser.add_argument("--config", default="config.yaml", help="config file, when --settings is not given")
    parser.add_argument("--scale", help="scale block of --config to apply (default: its 'scale:')")


def cmd_demos(args: argparse.Namespace) -> int:
    """Scripted demonstrations, or the user's robomimic file (``demos.file``) imported and checked."""
    from .jobs.demos import make_demos

    make_demos(_settings(args, "demos"), args.task, args.out, log=lambda line: print(line, flush=True))
    return 0


def cmd_train_expert(args: argparse.Namespace) -> int:
    """RLPD expert from the task's demos, or the shipped one installed and verified (``--install-from``)."""
    from .jobs.expert import train_expert

    selection = train_expert(_settings(args, "experts"), args.task, args.out_dir, args.demos, args.install_from,
                             log=lambda line: print(line, flush=True))
    _print_selection(args.task, selection)
    return 0


def cmd_ship_expert(args: argparse.Namespace) -> int:
    """Pack a trained expert for the repository: selection, curve, compact checkpoints of its stages."""
    from .config import dataclass_from_mapping
    from .envs.tasks import EnvConfig
    from .experts.bundle import CheckpointLoader
    from .experts.shipped import ship_expert
    from .experts.train import ExpertConfig

    run = json.loads((Path(args.trained) / "selected.json").read_text())["run"]
    env = dataclass_from_mapping(EnvConfig, run["env"], "run.env")
    experts = dataclass_from_mapping(ExpertConfig, run["experts"], "run.experts")
    selection = ship_expert(args.trained, args.to, CheckpointLoader(args.trained, env, experts), args.stages)
    size = sum(p.stat().st_size for p in Path(args.to).rglob("*") if p.is_file())
    print(f"shipped {args.trained} -> {args.to}: stages {[s['step'] for s in selection['stages']]}, "
          f"{size / 1e6:.2f} MB")
    return 0


def _print_selection(task: str, selection: dict) -> None:
    for role in ("pi_star", "pi_h"):
        entry = selection[role]
        print(f"[expert {task}] {role}: step {entry['step']}, {entry['test_success_rate']:.0%} on "
              f"{entry['test_episodes']} test seeds ({entry['eval_success_rate']:.0%} on the evaluation seeds)")


def cmd_plot_experts(args: argparse.Namespace) -> int:
    from .plots.expert_curves import plot_expert_curves, read_eval_tables, read_selections

    paths = {}
    for item in args.eval_csv:
        task, sep, path = item.partition("=")
        if not sep:
            raise ConfigError(f"plot-experts: expected TASK=PATH, got {item!r}")
        paths[task] = path
    table, selections = read_eval_tables(paths), read_selections(paths)
    for path in plot_expert_curves(table, Path(args.out).with_suffix(''), args.scale, selections):
        print(f"wrote {path}")
    return 0


def cmd_scripted_eval(args: argparse.Namespace) -> int:
    """Success rate of a scripted expert over seeded episodes (not a test: a measurement)."""
    from .config import dataclass_from_mapping
    from .envs.scripted import ExpertNoise, make_expert, rollout
    from .envs.tasks import EnvConfig, ManipulationEnv

    env_config = EnvConfig(task=args.task, action_mode=args.action_mode, randomize_init=not args.fixed_init)
    noise = dataclass_from_mapping(
        ExpertNoise, {"action_std": args.action_std, "wrong_mode_prob": args.wrong_mode_prob}, "noise"
    )
    env = ManipulationEnv(env_config)
    expert = make_expert(env, noise=noise, seed=args.seed)
    successes, lengths = [], []
    start = time.perf_counter()
    for i in range(args.episodes):
        episode = rollout(env, expert, seed=args.seed + i)
        successes.append(episode["success"])
        lengths.append(len(episode["actions"]))
        print(f"episode {i + 1}/{args.episodes}: {'success' if episode['success'] else 'FAILURE'} "
              f"in {lengths[-1]} steps (running success {np.mean(successes):.1%})", flush=True)
    wall = time.perf_counter() - start
    result = {
        "task": args.task,
        "action_mode": args.action_mode,
        "episodes": args.episodes,
        "success_rate": float(np.mean(successes)),
        "mean_length": float(np.mean(lengths)),
        "mean_length_successful": float(np.mean([n for n, s in zip(lengths, successes) if s])) if any(successes) else None,
        "env_steps_per_s": float(sum(lengths) / wall),
        "wall_s": wall,
        "action_std": args.action_std,
        "wrong_mode_prob": args.wrong_mode_prob,
    }
    print(json.dumps(result, indent=2))
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    return 0 if result["success_rate"] >= args.min_success else 1


def partial_path(out: str) -> Path:
    """Where a collection session that stopped early writes its finished episodes: ``<out>.partial.parquet``."""
    path = Path(out)
    return path.with_name(f"{path.stem}.partial{path.suffix or '.parquet'}")


def cmd_collect_interventions(args: argparse.Namespace) -> int:
    """A person supervises one stage of an expert live (keyboard or SpaceMouse); every step is logged."""
    from .data.interventions import write_interventions
    from .envs.tasks import ManipulationEnv
    from .humans.collect import SessionStopped, collect_interventions, policy_from_expert, real_time
    from .humans.devices import DeviceSupervisor, DeviceUnavailableError, open_device

    policy = policy_from_expert(args.expert_dir, args.stage)
    if policy.env.task != args.task:
        raise ConfigError(f"--expert-dir {args.expert_dir} is a {policy.env.task!r} expert but --task is {args.task!r}")
    env_config = policy.env.replace(randomize_init=False) if args.fixed_init else policy.env
    if env_config.action_mode != "position":
        print(f"warning: this expert acts in {env_config.action_mode} ({ACTION_DIMS[env_config.action_mode]}-D); "
              "the paper's human study used 4-D position actions, so the person's rotation is zero",
              file=sys.stderr, flush=True)
    env = ManipulationEnv(env_config, has_renderer=args.render)
    try:
        device = open_device(args.device, env)
    except DeviceUnavailableError as error:
        print(f"steerbench collect-interventions: {error}", file=sys.stderr)
        return 2
    supervisor = DeviceSupervisor(device, env_config.action_mode, release_steps=args.release_steps)
    print(f"[collect {args.task} {args.participant}] supervising stage {args.stage} (step {policy.step}): hold input "
          f"on the {args.device} to take over; let go for {args.release_steps} steps to hand back", flush=True)
    try:
        table = collect_interventions(env, policy, supervisor, args.episodes, args.seed, args.task,
                                      args.participant, learner_step=policy.step,
                                      on_step=real_time(env_config.control_freq))
    except SessionStopped as stopped:
        # Beside --out, not in it: Snakemake removes the outputs of a job that fails, and this one does.
        kept = partial_path(args.out)
        write_interventions(stopped.table, kept)
        print(f"steerbench collect-interventions: {stopped}\nwrote the finished episodes to {kept}: "
              f"{stopped.table['episode'].nunique()} episodes, {len(stopped.table)} steps", file=sys.stderr)
        return 2
    except DeviceUnavailableError as error:
        print(f"steerbench collect-interventions: {error}", file=sys.stderr)
        return 2
    write_interventions(table, args.out)
    print(f"wrote {args.out}: {table['episode'].nunique()} episodes, {len(table)} steps", flush=True)
    return 0


def cmd_check_demos(args: argparse.Namespace) -> int:
    from .data.demos import load_demos

    transitions = load_demos(args.path, obs_dims=obs_key_dims(args.task), action_dim=args.action_dim)
    print(f"{args.path}: {transitions.num_episodes} episodes, {len(transitions)} transitions, "
          f"obs {transitions.observations.shape[1]}-D, actions {transitions.actions.shape[1]}-D, "
          f"{int(transitions.terminals.sum())} successful endings")
    return 0


def cmd_check_interventions(args: argparse.Namespace) -> int:
    """Validate an intervention file (Parquet, CSV, or human-in-the-loop HDF5 with --task) and summarise it."""
    from .data.hitl_import import load_interventions_source

    table = load_interventions_source(args.path, task=args.task)
    _print_intervention_summary(args.path, table)
    return 0


def cmd_import_interventions(args: argparse.Namespace) -> int:
    """Convert intervention data (HDF5, Parquet or CSV) into the project's Parquet file."""
    from .data.hitl_import import load_interventions_source
    from .data.interventions import write_interventions

    table = load_interventions_source(args.source, args.task, args.participant)
    write_interventions(table, args.out)
    _print_intervention_summary(args.out, table)
    return 0


def _print_intervention_summary(path: str, table) -> None:
    from .data.hitl_import import SKIPPED_ATTR
    from .data.interventions import summary

    skipped = table.attrs.get(SKIPPED_ATTR, [])
    print(f"{path}: valid, {len(table)} steps" + (f" ({len(skipped)} pure demonstrations skipped)" if skipped else ""))
    for row in summary(table).itertuples():
        print(f"  {row.task} {row.participant}: {row.episodes} episodes, {row.steps} steps, "
              f"{row.takeovers} takeovers, intervening {row.intervening_share:.1%}, "
              f"success {row.episode_success:.0%} ({row.source})")


# -- humans: the synthetic panel, signals, fitting and the Section 4 figures ---------------


def _block(text: str | None, cls: type, where: str):
    """A config dataclass from a ``--settings`` JSON block (its defaults when none is given)."""
    from .config import dataclass_from_mapping

    return dataclass_from_mapping(cls, parse_settings(text) if text else {}, where)


def _task_paths(pairs: list[str], flag: str) -> dict[str, str]:
    """``TASK=path`` arguments as a mapping, refusing anything else by name."""
    paths = {}
    for pair in pairs:
        task, sep, path = pair.partition("=")
        if not sep or task not in TASKS or not path:
            raise ConfigError(f"{flag}: expected TASK=path with TASK one of {sorted(TASKS)}, got {pair!r}")
        paths[task] = path
    return paths


def cmd_panel(args: argparse.Namespace) -> int:
    """The synthetic panel supervises the expert run's learning stages; its log in the intervention schema."""
    from .data.interventions import write_interventions
    from .humans.panel import PanelConfig, run_panel

    from .config import dataclass_from_mapping

    if args.settings is not None:
        block = parse_settings(args.settings)
    else:
        block = resolve_scale(load_config_file(args.config), args.scale).get("humans", {}).get("panel", {})
    config = dataclass_from_mapping(PanelConfig, block, "humans.panel")
    table = write_interventions(run_panel(load_bundle(args.expert_dir, args.task), config), args.out)
    _print_intervention_summary(args.out, table)
    return 0


def cmd_human_signals(args: argparse.Namespace) -> int:
    """V*, Q* and the other gate signals at every logged step of one task's intervention data."""
    from .data.hitl_import import load_interventions_source
    from .fileio import atomic_write_with
    from .humans.fitting import signals_table

    interventions = load_interventions_source(args.data, task=args.task, participant=args.participant)
    bundle = load_bundle(args.expert_dir, args.task)
    table = signals_table(interventions, bundle, bundle.discount)
    star = bundle.selection["pi_star"]
    table["expert"] = f"{args.expert_dir} (pi* step {star['step']}, {star.get('test_success_rate', float('nan')):.0%} on test seeds)"
    atomic_write_with(args.out, lambda tmp: table.to_parquet(tmp, index=False))
    print(f"wrote {args.out}: {len(table)} steps of {args.task}, V* mean {table['v_star'].mean():.3f}", flush=True)
    return 0


def _read_signal_tables(pairs: list[str]):
    from .data.signals_table import read_signals

    paths = _task_paths(pairs, "--signals")
    return {task: read_signals({task: path}) for task, path in paths.items()}


def cmd_figure(args: argparse.Namespace) -> int:
    """Render one registered figure or table (plots/registry.py) from its sources."""
    from .plots.registry import Sources, target

    spec = target(args.name)
    if spec.reads == "signals" and not args.signals:
        raise ConfigError(f"{args.name} reads signals tables: give --signals TASK=path ...")
    if spec.reads != "signals" and not args.runs:
        raise ConfigError(f"{args.name} reads runs: give --runs .../seed<n>/{spec.run_file} ...")
    sources = Sources(signals=_task_paths(args.signals, "--signals") if args.signals else {},
                      runs=tuple(args.runs), tasks=tuple(args.tasks), missing=tuple(args.missing),
                      no_expert=tuple(args.no_expert))
    written = spec.render(sources, Path(args.out).with_suffix(""), args.scale)
    print("wrote " + " and ".join(str(p) for p in written), flush=True)
    return 0


def cmd_fit_humans(args: argparse.Namespace) -> int:
    """Fit every gate to the intervention data (leave-one-task-out), write fitted.json and Table 1."""
    from .humans.fitting import FitConfig
    from .jobs.fit import fit_humans

    fit_humans(_read_signal_tables(args.signals), _block(args.settings, FitConfig, "humans.fit"), args.scale,
               args.out_table, args.out_fit, args.out_candidates, log=lambda line: print(line, flush=True))
    print(f"wrote {args.out_table} and {Path(args.out_table).with_suffix('.md')}"
          + (f" and {args.out_fit}" if args.out_fit else ""), flush=True)
    return 0


def cmd_ship_runs(args: argparse.Namespace) -> int:
    """Copy the runs' small tables (metrics.csv, run.json, takeover_points.csv) into a folder for the repository."""
    from .jobs.ship import SHIPPED_RUN_FILES, ship_runs

    copied = ship_runs(args.runs, args.to)
    print(f"shipped {copied} runs' {', '.join(SHIPPED_RUN_FILES)}: {args.runs} -> {args.to}", flush=True)
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """One learning run (``jobs/run.py``): ``--algorithm`` against ``--human`` on ``--task`` with ``--seed``."""
    from .config import run_settings_for
    from .humans.devices import DeviceUnavailableError
    from .jobs.run import learning_run

    if args.settings is not None:
        settings = parse_settings(args.settings)
    else:
        settings = run_settings_for(resolve_scale(load_config_file(args.config), args.scale), args.task, args.algorithm)
    person = _person_from_arguments(args)
    try:
        learning_run(args.task, args.algorithm, args.human, args.seed, settings, args.demos, args.expert_dir,
                     args.fitted, args.out_dir, args.scale_label, log=lambda line: print(line, flush=True),
                     person=person)
    except DeviceUnavailableError as error:
        print(f"steerbench run: {error}", file=sys.stderr)
        return 2
    return 0


def _person_from_arguments(args: argparse.Namespace):
    """``--human person``'s PersonAtDevice from the person's options (refused for a simulated human), else None."""
    from .jobs.run import PersonAtDevice
    from .runs.mixture import PERSON
    from .settings_check import run_human_names

    if args.human not in run_human_names():  # before the options' checks, so a misspelt name is named as such
        raise InputError(f"--human {args.human!r}: expected one of {list(run_human_names())}")
    person_options = {"--participant": args.participant, "--device": args.device,
                      "--release-steps": args.release_steps, "--no-render": args.no_render or None}
    if args.human != PERSON:
        given = [name for name, value in person_options.items() if value is not None]
        if given:
            raise InputError(f"{', '.join(given)}: only for --human {PERSON} (a real person at a device)")
        if not args.fitted:
            raise InputError(f"--fitted: the human model {args.human!r} needs the fit's fitted.json")
        return None
    if not args.participant:
        raise InputError(f"--human {PERSON}: say who supervises with --participant (a name or id)")
    if args.fitted:
        raise InputError(f"--fitted: a {PERSON}'s run has no fitted gate (the person decides); leave it out")
    return PersonAtDevice(args.participant, args.device or "keyboard", args.release_steps, render=not args.no_render)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="steerbench", description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)

    demos = commands.add_parser("demos", help="make (or import) one task's demonstrations")
    _add_settings_arguments(demos)
    demos.add_argument("--out", required=True, help="HDF5 file to write (robomimic layout)")
    demos.set_defaults(func=cmd_demos)

    expert = commands.add_parser("train-expert", help="train one task's RLPD expert and select pi*/pi_h")
    _add_settings_arguments(expert)
    expert.add_argument("--demos", help="the task's demonstrations (robomimic HDF5), to train")
    expert.add_argument("--install-from", help="a shipped expert folder to install and verify instead of training")
    expert.add_argument("--out-dir", required=True, help="folder for eval.csv, selected.json, checkpoints/")
    expert.add_argument("--threads", type=int, help="pin the job to this many free cores (Snakemake's threads)")
    expert.set_defaults(func=cmd_train_expert)

    ship = commands.add_parser("ship-expert", help="pack a trained expert into a folder for the repository")
    ship.add_argument("trained", help="the trained expert's folder (results/<scale>/experts/<task>)")
    ship.add_argument("--to", required=True, help="where to write it (experts/<scale>/<task>)")
    ship.add_argument("--stages", type=int, default=6, help="checkpoints to keep, spanning the learning curve")
    ship.set_defaults(func=cmd_ship_expert)

    curves = commands.add_parser("plot-experts", help="learning curves of the experts (PDF and PNG)")
    curves.add_argument("eval_csv", nargs="+", help="TASK=path/to/eval.csv")
    curves.add_argument("--out", required=True, help="output path; the .pdf and .png beside it are written")
    curves.add_argument("--scale", required=True)
    curves.set_defaults(func=cmd_plot_experts)

    scripted = commands.add_parser("scripted-eval", help="measure a scripted expert's success rate")
    scripted.add_argument("--task", required=True, choices=sorted(TASKS))
    scripted.add_argument("--episodes", type=int, default=50)
    scripted.add_argument("--seed", type=int, default=1000, help="episode i uses seed + i")
    scripted.add_argument("--action-mode", default="osc_pose", choices=sorted(ACTION_DIMS))
    scripted.add_argument("--fixed-init", action="store_true", help="fixed instead of randomised initial poses")
    scripted.add_argument("--action-std", type=float, default=0.0)
    scripted.add_argument("--wrong-mode-prob", type=float, default=0.0)
    scripted.add_argument("--min-success", type=float, default=0.0, help="exit 1 below this success rate")
    scripted.add_argument("--out", help="also write the result as JSON here")
    scripted.set_defaults(func=cmd_scripted_eval)

    from .humans.devices import RELEASE_STEPS

    collect = commands.add_parser("collect-interventions", help="a person supervises an expert stage live; log it")
    collect.add_argument("--task", required=True, choices=sorted(TASKS))
    collect.add_argument("--expert-dir", required=True, help="expert folder with selected.json (the policy supervised)")
    collect.add_argument("--stage", default="pi_h", help="pi_h, pi_star, or a checkpoint step among its stages")
    collect.add_argument("--device", default="keyboard", choices=["keyboard", "spacemouse"])
    collect.add_argument("--participant", required=True, help="who supervises (a name or id)")
    collect.add_argument("--episodes", type=int, default=5)
    collect.add_argument("--seed", type=int, default=0, help="episode i resets with seed + i")
    collect.add_argument("--fixed-init", action="store_true", help="the same initial poses every episode (the paper)")
    collect.add_argument("--release-steps", type=int, default=RELEASE_STEPS, help="quiet steps before control returns")
    collect.add_argument("--render", action="store_true", help="open robosuite's on-screen viewer (needs a display)")
    collect.add_argument("--out", required=True, help="Parquet file to write (the intervention schema)")
    collect.set_defaults(func=cmd_collect_interventions)

    check = commands.add_parser("check-demos", help="validate a robomimic low_dim HDF5 against a task")
    check.add_argument("path")
    check.add_argument("--task", required=True, choices=sorted(TASKS))
    check.add_argument("--action-dim", type=int, default=None)
    check.set_defaults(func=cmd_check_demos)

    check_hitl = commands.add_parser("check-interventions", help="validate an intervention file and summarise it")
    check_hitl.add_argument("path", help="Parquet or CSV (the intervention table), or human-in-the-loop HDF5")
    check_hitl.add_argument("--task", help="the task: required for HDF5; for a table, check only its rows")
    check_hitl.set_defaults(func=cmd_check_interventions)

    import_hitl = commands.add_parser("import-interventions", help="convert intervention data into our Parquet")
    import_hitl.add_argument("source", help="human-in-the-loop HDF5, or Parquet/CSV in the intervention schema")
    import_hitl.add_argument("--task", required=True, help="the task (for a table: keep its rows only)")
    import_hitl.add_argument("--participant", required=True, help="who supervised (for a table: keep their rows)")
    import_hitl.add_argument("--out", required=True, help="Parquet file to write")
    import_hitl.set_defaults(func=cmd_import_interventions)

    panel = commands.add_parser("panel", help="the synthetic human panel supervises an expert's learning stages")
    _add_settings_arguments(panel)
    panel.add_argument("--expert-dir", required=True, help="the task's expert (results/<scale>/experts/<task>)")
    panel.add_argument("--out", required=True, help="Parquet file to write (intervention schema)")
    panel.set_defaults(func=cmd_panel)

    signals = commands.add_parser("human-signals", help="V*, Q* and gate signals at every step of intervention data")
    signals.add_argument("--data", required=True, help="intervention data: Parquet, CSV, or HITL HDF5")
    signals.add_argument("--task", required=True, choices=sorted(TASKS))
    signals.add_argument("--participant", help="participant label for an HDF5 import (or a filter for a table)")
    signals.add_argument("--expert-dir", required=True)
    signals.add_argument("--out", required=True, help="Parquet signals table to write")
    signals.set_defaults(func=cmd_human_signals)

    fit = commands.add_parser("fit-humans", help="fit the gating models (leave-one-task-out) and write Table 1")
    fit.add_argument("--out-candidates", help="also compare the stagnation candidates by their per-stage takeover "
                     "rates; write this CSV (and a .md beside it) and their parameters into --out-fit")
    fit.add_argument("--signals", nargs="+", required=True, help="TASK=path/to/signals.parquet")
    fit.add_argument("--settings", help="the humans.fit block as JSON (default: its defaults)")
    fit.add_argument("--out-table", required=True, help="table1.csv to write (table1.md beside it)")
    fit.add_argument("--out-fit", help="fitted.json to write: parameters and takeover lengths for later runs")
    fit.add_argument("--scale", required=True)
    fit.set_defaults(func=cmd_fit_humans)

    from .plots.registry import RENDERED

    figure = commands.add_parser("figure", help="render a registered figure or table (plots/registry.py)")
    figure.add_argument("name", choices=RENDERED)
    figure.add_argument("--signals", nargs="*", default=[], help="TASK=path/to/signals.parquet (signals targets)")
    figure.add_argument("--runs", nargs="*", default=[],
                        help="each run's file the target reads (.../runs/<task>/<algorithm>/<human>/seed<n>/"
                             "metrics.csv, takeover_points.csv or run.json)")
    figure.add_argument("--out", required=True, help="output path; the .pdf, .png and .md (or .csv and .md) beside it")
    figure.add_argument("--scale", required=True, help="the scale, for the caption")
    figure.add_argument("--tasks", nargs="*", default=[], help="the panels of a runs figure (default: the runs' tasks)")
    figure.add_argument("--missing", nargs="*", default=[],
                        help="runs of the grid not shipped yet (task/algorithm/human/seed<n>), for the caption")
    figure.add_argument("--no-expert", nargs="*", default=[], help="tasks without an expert yet (their panels say so)")
    figure.set_defaults(func=cmd_figure)
    run = commands.add_parser("run", help="one learning run: an algorithm against a simulated human or a person")
    _add_settings_arguments(run)
    run.add_argument("--algorithm", required=True, help="registered name (steer, hil, hg_dagger, rlif, ...)")
    run.add_argument("--human", required=True,
                     help="human model: a gate name, perfect_expert or panel; or person (a real person, live)")
    run.add_argument("--participant", help="--human person: who supervises (a name or id, recorded in run.json)")
    run.add_argument("--device", choices=["keyboard", "spacemouse"], help="--human person (default keyboard)")
    run.add_argument("--release-steps", type=int, help="--human person: quiet steps before control returns "
                     f"(default {RELEASE_STEPS})")
    run.add_argument("--no-render", action="store_true", help="--human person: no on-screen viewer")
    run.add_argument("--seed", type=int, default=0)
    run.add_argument("--demos", required=True, help="the task's demos HDF5 (the offline data)")
    run.add_argument("--expert-dir", required=True, help="the task's expert folder (pi*, Q*, pi_h)")
    run.add_argument("--fitted", help="fitted.json of the human models (parameters, lengths); not for a person")
    run.add_argument("--out-dir", required=True)
    run.add_argument("--scale-label", default="", help="the scale, recorded in run.json")
    run.add_argument("--threads", type=int, help="pin to this many cores")
    run.set_defaults(func=cmd_run)

    ship_runs = commands.add_parser("ship-runs", help="copy complete runs' small tables (metrics.csv, run.json, takeover_points.csv) for the repository")
    ship_runs.add_argument("runs", help="a runs folder, e.g. results/lite/runs")
    ship_runs.add_argument("--to", required=True, help="e.g. shipped/lite/runs")
    ship_runs.set_defaults(func=cmd_ship_runs)


    return parser


def main(argv: list[str] | None = None) -> int:
    from .jax_cache import enable_compilation_cache, share_accelerator

    enable_compilation_cache()  # docs/software.md, "Compilation cache"
    share_accelerator()  # several jobs on one GPU: no preallocation of its memory (docs/scales.md, "On a cluster")
    args = build_parser().parse_args(argv)
    try:
        if getattr(args, "threads", None) is not None:
            from .threads import pin_threads

            print(f"[threads] pinned to cores {pin_threads(args.threads)}", flush=True)
        return args.func(args)
    except ConfigError as error:
        print(f"steerbench {args.command}: configuration error: {error}", file=sys.stderr)
        return 2
    except SteerbenchError as error:  # bad data files, missing results, a device that cannot start
        print(f"steerbench {args.command}: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
