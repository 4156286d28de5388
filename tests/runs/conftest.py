"""A fake cycle runner for bench tests: ``trial.run_trial`` replaced by a function that needs no
simulation, inherited by the forked workers; it logs its calls to a file so the test process
sees them, and can raise or kill its own worker on chosen trials."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

from pipeline.runs.trial import Trial


def fake_report(obj, ok, reason=None, wall=1.0, limits_ok=True, contacts=0):
    """A compact trial report with the fields the summary reads."""
    return {
        "kind": "pick",
        "object": obj,
        "success": ok,
        "grasp_success": ok,
        "place_success": ok,
        "failure_reason": reason,
        "timings_s": {"execute": wall / 2, "total_wall": wall},
        "limits": {"respected": limits_ok},
        "score": {"unwanted_contacts": [{}] * contacts, "place_error_mm": 5.0, "grasp_offset_true_mm": 20.0},
    }


class FakeRunner:
    """``fail_on``: trial keys that raise RuntimeError; ``kill_once``: keys whose first run SIGKILLs
    its worker; ``kill_always``: keys that SIGKILL their worker every time."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.log = root / "calls.log"
        self.fail_on: set[str] = set()
        self.kill_once: set[str] = set()
        self.kill_always: set[str] = set()

    @property
    def calls(self) -> list[Trial]:
        """The trials run (or started, for those that killed their worker), in order."""
        if not self.log.exists():
            return []
        out = []
        for line in self.log.read_text().splitlines():
            ref, seed = line.rsplit(" ", 1)
            out.append(Trial(ref, int(seed)))
        return out

    def clear(self) -> None:
        self.log.unlink(missing_ok=True)

    def __call__(self, data, trial):
        assert "task" in data  # the settings, as JSON data
        with self.log.open("a") as f:
            f.write(f"{trial.object_ref} {trial.seed}\n")
        if trial.key in self.fail_on:
            raise RuntimeError(f"crash in {trial.key}")
        marker = self.root / f"killed_{trial.key}"
        if trial.key in self.kill_always or (trial.key in self.kill_once and not marker.exists()):
            marker.touch()
            os.kill(os.getpid(), signal.SIGKILL)
        return fake_report(
            trial.object_ref,
            trial.seed % 2 == 0,
            None if trial.seed % 2 == 0 else "object not lifted",
            wall=1.0 + trial.seed,
        ) | {"seed": trial.seed, "object_ref": trial.object_ref}


@pytest.fixture
def fake_runner(monkeypatch, tmp_path) -> FakeRunner:
    """Replaces the cycle: ``trial.run_trial`` (looked up at call time, in the forked workers too)."""
    from pipeline.runs import trial

    root = tmp_path / "fake_runner"
    root.mkdir()
    runner = FakeRunner(root)
    monkeypatch.setattr(trial, "run_trial", runner)
    return runner
