"""The live collector through robosuite's real Keyboard driver (pynput), on a virtual X display.

Xvfb gives the display and xdotool types into it, so the path a person uses
(``steerbench collect-interventions --device keyboard``) is tested, not only the
scripted device.  Skipped, with the reason, where Xvfb or xdotool is missing
(``.ci/run`` installs both where apt-get is available); where both are here, a
display that does not open fails the test.
"""

from __future__ import annotations

import os
import select
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from steerbench.data.interventions import takeover_segments, validate_interventions

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


@pytest.fixture
def display():
    """A fresh Xvfb display: it picks a free number itself and writes it once it accepts connections."""
    if not (shutil.which("Xvfb") and shutil.which("xdotool")):
        pytest.skip("needs Xvfb and xdotool (Debian: apt-get install xvfb xdotool)")
    read_end, write_end = os.pipe()
    # -noreset: by default an X server resets when its last client leaves, and a connection opened during the
    # reset is dropped; each xdotool call below is a client that comes and goes while the collector connects.
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-noreset", "-nolisten", "tcp",
                               "-screen", "0", "640x480x24"], pass_fds=(write_end,),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    written, deadline = b"", time.monotonic() + 30
    # Xvfb writes the number and its newline separately, and dies if the pipe closes in between: read to the
    # newline, and keep the pipe open while it runs.
    while not written.endswith(b"\n") and select.select([read_end], [], [], max(0.0, deadline - time.monotonic()))[0]:
        chunk = os.read(read_end, 16)
        if not chunk:
            break
        written += chunk
    if not written.endswith(b"\n"):  # the tools are here, so a display that does not open is a failure
        server.kill()
        server.wait(timeout=10)
        os.close(read_end)
        pytest.fail(f"Xvfb did not open a display within 30 s (it wrote {written!r}, exit code {server.returncode})")
    yield f":{written.decode().strip()}"
    server.terminate()
    server.wait(timeout=10)
    os.close(read_end)


def test_a_person_at_the_keyboard_takes_over_and_hands_back(display, tmp_path):
    env = {**os.environ, "DISPLAY": display, "MUJOCO_GL": "disable"}
    out = tmp_path / "keyboard.parquet"
    collector = subprocess.Popen(
        [str(Path(sys.executable).with_name("steerbench")), "collect-interventions", "--task", "lift",
         "--expert-dir", str(ROOT / "experts/lite/lift"), "--device", "keyboard", "--participant", "xdotool",
         "--episodes", "3", "--release-steps", "5", "--out", str(out)],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    # bursts of key presses with pauses longer than the release: several takeovers, each handed back
    for _ in range(60):
        if collector.poll() is not None:
            break
        subprocess.run(["xdotool", "key", "--delay", "20", "Up", "Up", "period", "space"], env=env, check=False)
        time.sleep(1.0)
    output, _ = collector.communicate(timeout=300)
    assert collector.returncode == 0, output
    table = validate_interventions(pd.read_parquet(out), str(out))
    segments = takeover_segments(table)
    assert len(segments) >= 3, output  # the person took over, handed back and took over again
    assert 0 < table["intervening"].mean() < 1  # the learner also acted
    person = table[table["intervening"]]
    moved = np.stack(person["executed_action"].to_numpy())
    assert np.abs(moved[:, :3]).max() > 0  # the arrow keys moved the arm
    assert set(table["source"]) == {"collected"}  # a person's data, never labelled simulated or synthetic
