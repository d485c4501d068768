"""benchmarks/slurm_local.sh's check: did every job go through Slurm, and are the results the local run's?

    python benchmarks/slurm_local_check.py WORK JOBCOMP SCALE

WORK holds the runs slurm/ (slurm profile, the smoke targets), gpu/ (gpu profile, the Lift expert),
local/ (--cores 1, the smoke targets), cancel/ (slurm profile, one longer run cancelled with scancel after
its first checkpoint, the Slurm job id in cancel.cancelled) and cancel-local/ (the same run uninterrupted,
--cores 1), each with NAME.log and NAME.seconds beside it, and squeue.txt (`squeue --states=all -o
'%i|%b'`: each Slurm job's GRES).  JOBCOMP is Slurm's jobcomp/filetxt record.
Prints one line per Slurm job and per compared file; exits 1 on any failure.
"""

import json
import re
import sys
from datetime import datetime
from pathlib import Path

import pandas as pd

TRAINING_RULES = {"expert", "run"}  # the rules the gpu profile gives a GPU


def slurm_jobs(log_text, failures, name):
    """{Slurm job id: rule} of a run, from the plugin's submission lines and Snakemake's finished lines."""
    submitted = {job: (slurm_id, Path(slurm_log)) for job, slurm_id, slurm_log in re.findall(
        r"Job (\d+) has been submitted with SLURM jobid (\d+) \(log: (.*?)\)\.", log_text)}
    finished = dict(re.findall(r"Finished jobid: (\d+) \(Rule: (\w+)\)", log_text))
    total = re.findall(r"(\d+) of (\d+) steps \(100%\) done", log_text)
    if not total or len(finished) != int(total[-1][1]):
        failures.append(f"{name}: the run did not finish all its jobs")
    for job, rule in finished.items():
        if job not in submitted:
            failures.append(f"{name}: job {job} ({rule}) finished without a Slurm submission")
        elif not submitted[job][1].exists():
            failures.append(f"{name}: job {job} ({rule}) has no plugin log {submitted[job][1]}")
    return {slurm_id: finished.get(job, "?") for job, (slurm_id, _) in submitted.items()}


def jobcomp_records(path):
    records = {}
    if path.exists():
        for line in path.read_text().splitlines():
            fields = dict(kv.split("=", 1) for kv in line.split() if "=" in kv)
            records[fields.get("JobId")] = fields
    return records


def table(path, drop):
    frame = pd.read_csv(path)
    return frame.drop(columns=[c for c in frame.columns if c in drop])


WALL = {"wall_s"}  # the only wall-time column of the compared tables


def compare_tables(a_path, b_path):
    """(rows, columns, identical) of two CSV tables, wall times left out."""
    a, b = table(a_path, WALL), table(b_path, WALL)
    return len(a), a.shape[1], list(a.columns) == list(b.columns) and a.equals(b)


def check_cancelled_run(work, records, scale, failures):
    """The cancelled run: resubmitted by Snakemake (a second Slurm job), resumed from its checkpoint, and
    ending with the uninterrupted run's numbers."""
    log_text = (work / "cancel.log").read_text()
    cancelled = (work / "cancel.cancelled").read_text().strip()
    submissions = re.findall(r"Job \d+ has been submitted with SLURM jobid (\d+)", log_text)
    states = [records.get(s, {}).get("JobState", "not in jobcomp") for s in submissions]
    print(f"cancel: Slurm jobs {', '.join(f'{s} {state}' for s, state in zip(submissions, states))}, "
          f"{float((work / 'cancel.seconds').read_text()):.0f} s wall; uninterrupted (--cores 1) "
          f"{float((work / 'cancel-local.seconds').read_text()):.0f} s")
    if len(submissions) < 2 or submissions[0] != cancelled:
        failures.append(f"cancel: expected Slurm job {cancelled} cancelled and then a resubmission, "
                        f"found submissions {submissions}")
    elif states[0] != "CANCELLED" or states[-1] != "COMPLETED":
        failures.append(f"cancel: the Slurm jobs ended {states}, expected CANCELLED first and COMPLETED last")
    run_log = work / "cancel" / f"results/{scale}/logs/runs/lift/steer/stagnation/seed0.log"
    resumed = re.search(r"\[resume\] from .*?: step (\d+)", run_log.read_text()) if run_log.exists() else None
    if resumed is None or int(resumed.group(1)) == 0:
        failures.append(f"cancel: {run_log} does not show a resume from a checkpoint past step 0")
    else:
        print(f"  the resubmitted job resumed from its state.pkl at env step {resumed.group(1)}")
    rel = Path(f"results/{scale}/runs/lift/steer/stagnation/seed0")
    for name in ("metrics.csv", "takeover_points.csv"):
        rows, columns, same = compare_tables(work / "cancel" / rel / name, work / "cancel-local" / rel / name)
        print(f"  cancelled and resumed vs uninterrupted, {rel / name}: {rows} rows x {columns} columns "
              f"(without wall_s): {'identical' if same else 'DIFFERENT'}")
        if not same:
            failures.append(f"cancel: {rel / name} of the resumed run differs from the uninterrupted run's")


def main(work, jobcomp, scale):
    failures = []
    records = jobcomp_records(jobcomp)
    gres = dict(line.split("|", 1) for line in (work / "squeue.txt").read_text().split())
    for name in ("slurm", "gpu"):
        rule_of = slurm_jobs((work / f"{name}.log").read_text(), failures, name)
        print(f"{name} profile: {len(rule_of)} jobs, each submitted with sbatch, "
              f"{float((work / f'{name}.seconds').read_text()):.0f} s wall")
        busy = 0.0
        for jobid, rule in sorted(rule_of.items(), key=lambda kv: int(kv[0])):
            r = records.get(jobid)
            if r is None:
                failures.append(f"{name}: Slurm job {jobid} ({rule}) is not in {jobcomp}")
                continue
            if r.get("JobState") != "COMPLETED":
                failures.append(f"{name}: Slurm job {jobid} ({rule}) ended {r.get('JobState')}")
            start, end = (datetime.fromisoformat(r[k]) for k in ("StartTime", "EndTime"))
            busy += (end - start).total_seconds()
            job_gres = gres.get(jobid, "?")
            wants_gpu = name == "gpu" and rule in TRAINING_RULES
            if ("gpu" in job_gres) != wants_gpu:
                failures.append(f"{name}: Slurm job {jobid} ({rule}) has GRES {job_gres}")
            print(f"  Slurm job {jobid:>3} {rule:<14} {r['JobState']} on {r.get('NodeList')}, "
                  f"{r['StartTime'][11:]}..{r['EndTime'][11:]} ({(end - start).total_seconds():.0f} s), "
                  f"{r.get('Tres')}, gres {job_gres}")
        print(f"  {busy:.0f} s inside the Slurm jobs (start to end, summed)")
    print(f"local (--cores 1): {float((work / 'local.seconds').read_text()):.0f} s wall")

    compared = [
        ("slurm", f"results/{scale}/runs/lift/steer/stagnation/seed0/metrics.csv"),
        ("slurm", f"results/{scale}/experts/lift/eval.csv"),
        ("gpu", f"results/{scale}/experts/lift/eval.csv"),
    ]
    for name, rel in compared:
        rows, columns, same = compare_tables(work / name / rel, work / "local" / rel)
        print(f"  {name} vs local, {rel}: {rows} rows x {columns} columns (without wall_s): "
              f"{'identical' if same else 'DIFFERENT'}")
        if not same:
            failures.append(f"{rel} differs between the {name} and the local run")
    rel = f"results/{scale}/experts/lift/selected.json"
    local = json.loads((work / "local" / rel).read_text())
    for name in ("slurm", "gpu"):
        other = json.loads((work / name / rel).read_text())
        same = all(other[k] == local[k] for k in ("pi_star", "pi_h"))
        print(f"  {name} vs local, {rel} (pi_star, pi_h): {'identical' if same else 'DIFFERENT'}")
        if not same:
            failures.append(f"{rel} differs between the {name} and the local run")

    check_cancelled_run(work, records, scale, failures)

    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    print("OK: every job ran through Slurm (GPU jobs with gres:gpu:1), the results equal the local run's, "
          "and the cancelled run was resubmitted and resumed to the uninterrupted run's numbers")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]))
