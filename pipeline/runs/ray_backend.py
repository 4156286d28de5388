"""Trials as Ray tasks: ``pickdemo bench --backend ray [--address auto|HOST:PORT]``.

**Which Ray.** ``--address`` (or ``RAY_ADDRESS`` in the environment) joins a running cluster
(``ray start --head`` ...) and uses all of its CPUs; with neither, a local Ray is started with
``--workers`` CPUs, and stopped when the bench ends. A Ray this process had already connected to
(``ray.init`` before the bench, as the tests and :mod:`tools.scaling` do) is used as it is
and left running. Ray is an optional extra (``pip install 'pickdemo[ray]'``).

**What travels.** The cluster's nodes need Python and pickdemo's dependencies (with ray), not this
code: the job's runtime_env ships a staged copy of the driver's ``pipeline`` package (code and
data, :func:`pipeline.resources.stage_package`) as a ``py_modules`` entry, so the workers import
exactly the driver's code, and the user's object files (:mod:`pipeline.runs.shipping`) as its
``working_dir``. On the worker a trial whose object is a file runs on the shipped copy; its report
names the object reference as given, as the local backend's does. The settings travel in the task
arguments (the driver loaded the configs); the BLAS thread variables of
:data:`pipeline.THREAD_ENV_VARS` travel with their driver values. Each task takes one CPU. (A Ray
this process connected to before the bench keeps its own job's runtime_env: nothing is shipped.)

**Flow.** At most ``in_flight`` tasks are out at once (``--workers`` when given, else
:data:`IN_FLIGHT_PER_CPU` x the cluster's CPUs); a finished task's result is yielded as soon as
``ray.wait`` returns it, after its replacement has been submitted.

**Faults.** A trial that raises is a failed report already (``run_trial_safely``). A worker process
that dies is retried once by Ray (``max_retries=1``, like the local backend), then the trial is
recorded as failed, ``"worker died twice: WorkerCrashedError"``. On Ctrl-C, or when the caller
stops iterating, the tasks still out are cancelled (their workers killed).

**Throughput.** Connecting, shipping and warming one worker per CPU (a task that imports the cycle's
modules) come before :meth:`~pipeline.runs.clock.RunClock.restart`: the bench's figure counts from
the first trial submitted.
"""

from __future__ import annotations

import contextlib
import logging
import os
import socket
import tempfile
import time
from collections.abc import Callable, Generator, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar, cast

from .. import THREAD_ENV_VARS
from ..errors import InputError
from ..resources import stage_package
from .clock import RunClock
from .shipping import (
    DETECTOR_KEY,
    detector_specs,
    shipped_detector,
    shipped_path,
    stage_detector_files,
    stage_user_files,
)

if TYPE_CHECKING:
    from .trial import Trial

ADDRESS_ENV = "RAY_ADDRESS"
"""Environment variable Ray reads for the cluster to join (``--address`` wins)."""

INSTALL_HINT = "pip install 'pickdemo[ray]'"
MAX_RETRIES = 1
"""Times Ray runs a task again after its worker process died (as the local backend does)."""

IN_FLIGHT_PER_CPU = 2
"""Tasks kept out per cluster CPU when ``--workers`` is not given: one running, one queued beside it."""

CONNECT_TIMEOUT_S = 5.0
"""How long the cluster's address may take to accept a TCP connection before it counts as unreachable."""

WAIT_POLL_S = 0.5
"""``ray.wait`` returns at least this often, so Ctrl-C is seen between calls."""

CRASHES = ("WorkerCrashedError", "NodeDiedError", "LocalRayletDiedError", "ObjectLostError", "OwnerDiedError")
"""Ray's errors for a task whose process (or node) died, after its retries: recorded as a dead worker."""

R = TypeVar("R")
"""A trial's result as the runner gives it (a bench's trial report, a dataset scene's record)."""
_Results = Generator[tuple["Trial", R], None, None]


@dataclass(frozen=True)
class RayOptions:
    """Where and how wide a Ray bench runs.

    Attributes:
        address: the cluster to join (``auto``, ``HOST:PORT``, ``ray://HOST:PORT``); None starts a
            local Ray (or uses the one this process is connected to).
        in_flight: at most this many tasks submitted and not yet returned; None:
            :data:`IN_FLIGHT_PER_CPU` x the cluster's CPUs.
    """

    address: str | None = None
    in_flight: int | None = None


def require_ray() -> None:
    """InputError (exit 2) naming how to install Ray when it is not installed."""
    try:
        import ray  # noqa: F401
    except ImportError:
        raise InputError(f"--backend ray needs the optional 'ray' package: {INSTALL_HINT}") from None


def cluster_address(given: str | None) -> tuple[str | None, str]:
    """The cluster to join and what named it: ``--address``, else ``RAY_ADDRESS``, else (None, "")."""
    if given is not None:
        return given.strip(), "--address"
    env = os.environ.get(ADDRESS_ENV, "").strip()
    return (env, ADDRESS_ENV) if env else (None, "")


def check_reachable(address: str, source: str = "--address") -> str:
    """Check that a Ray cluster's GCS answers at ``address`` within :data:`CONNECT_TIMEOUT_S` (so a
    dead address is a one-line error, not Ray's minute of retries); returns the ``HOST:PORT``
    checked (``auto``: the cluster ``ray start`` last started on this machine).

    Raises:
        InputError: a malformed address, no cluster found for ``auto``, or nothing answering.
    """
    label = f"{source} {address}" if source == "--address" else f"{source}={address}"
    target = address.removeprefix("ray://")
    if address == "auto":
        try:
            from ray._private.services import canonicalize_bootstrap_address_or_die

            target = canonicalize_bootstrap_address_or_die("auto")
        except ConnectionError:
            raise InputError(
                f"{label}: no running Ray cluster found on this machine (start one: ray start --head)"
            ) from None
        except ImportError:  # another Ray version: let ray.init find it
            return address
    host, _, port = target.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"{label}: expected auto, HOST:PORT or ray://HOST:PORT")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=CONNECT_TIMEOUT_S):
            pass
    except OSError as exc:
        why = "timed out" if isinstance(exc, socket.timeout) else (exc.strerror or type(exc).__name__)
        raise InputError(f"{label}: no Ray cluster answers at {host}:{port} ({why})") from None
    return target


# --- the submission loop (no Ray in it: tested with fakes) --------------------------------------------


def stream(
    todo: Iterable[Trial],
    in_flight: int,
    submit: Callable[[Trial], Any],
    wait: Callable[[list[Any]], list[Any]],
    collect: Callable[[Trial, Any], R],
    cancel: Callable[[list[Any]], None],
    timeout_s: float | None = None,
    timed_out: Callable[[Trial, str], R] | None = None,
    clock: Callable[[], float] = time.monotonic,
) -> _Results[R]:
    """Yield ``(trial, report)`` for every trial of ``todo`` (taken as room frees up) as its task
    finishes, at most ``in_flight`` out: ``submit(trial)`` gives a handle, ``wait(handles)`` some
    finished ones (maybe none), ``collect(trial, handle)`` its report; one out for ``timeout_s``
    (``clock``) is cancelled and gets ``timed_out(trial, reason)``. Replacements go out before
    results are yielded; what is out when the loop ends early (Ctrl-C) goes to ``cancel``."""
    pending = iter(todo)
    out: dict[Any, tuple[Trial, float]] = {}

    def fill() -> None:
        while len(out) < in_flight and (trial := next(pending, None)) is not None:
            out[submit(trial)] = (trial, clock())

    try:
        fill()
        while out:
            done = [(out.pop(h)[0], h) for h in wait(list(out))]
            late: list[tuple[Trial, Any]] = []
            if timeout_s is not None and timed_out is not None:
                now = clock()
                late = [(t, h) for h, (t, sent) in out.items() if now - sent >= timeout_s]
                for _, h in late:
                    del out[h]
                if late:
                    cancel([h for _, h in late])
            fill()
            for trial, handle in done:
                yield trial, collect(trial, handle)
            for trial, _ in late:
                assert timed_out is not None  # (late is empty without it)
                yield (
                    trial,
                    timed_out(trial, f"timed out: still running after {timeout_s:g} s (its task was cancelled)"),
                )
    finally:
        if out:
            cancel(list(out))


# --- on the worker ----------------------------------------------------------------------------------


def run_shipped(runner: Callable[[dict, Trial], R], data: dict, trial: Trial, shipped: dict[str, str]) -> R:
    """Run ``trial`` on this worker: on the shipped copy of its object file, if it names one
    (``shipped``: reference -> path in :mod:`~pipeline.runs.shipping`'s package), with the report
    naming the reference as given."""
    shipped_data, shipped_trial = _with_shipped_detectors(data, trial, shipped)
    back = _detector_names(data, trial, shipped_data, shipped_trial)
    relative = shipped.get(trial.object_ref)
    if relative is None:
        return _renamed(runner(shipped_data, shipped_trial), back)
    local = str(shipped_path(relative))
    report = _renamed(runner(shipped_data, replace(shipped_trial, object_ref=local)), back)
    report["object_ref"] = trial.object_ref
    if isinstance(report.get("failure_reason"), str):
        report["failure_reason"] = report["failure_reason"].replace(local, trial.object_ref)
    return report


def _with_shipped_detectors(data: dict, trial: Trial, shipped: dict[str, str]) -> tuple[dict, Trial]:
    """``data`` and ``trial`` with each detector file spec pointing at its shipped copy."""
    task = data.get("task", {})
    if "detector" in task:
        local = shipped_detector(str(task["detector"]), shipped)
        if local != task["detector"]:
            data = {**data, "task": {**task, "detector": local}}
    pairs = tuple(
        (key, shipped_detector(str(value), shipped) if key == DETECTOR_KEY else value) for key, value in trial.overrides
    )
    return data, replace(trial, overrides=pairs) if pairs != trial.overrides else trial


def _detector_names(data: dict, trial: Trial, shipped_data: dict, shipped_trial: Trial) -> dict[str, str]:
    """Each shipped detector spec -> the spec as the driver gave it."""
    out = {}
    if shipped_data.get("task", {}).get("detector") != data.get("task", {}).get("detector"):
        out[str(shipped_data["task"]["detector"])] = str(data["task"]["detector"])
    for (_, given), (_, local) in zip(trial.overrides, shipped_trial.overrides, strict=True):
        if given != local:
            out[str(local)] = str(given)
    return out


def _renamed(value: Any, names: dict[str, str]) -> Any:
    """``value`` (a report) with each string in ``names`` replaced by its value (a report names the
    detector as the driver gave it, not its shipped copy)."""
    if not names:
        return value
    if isinstance(value, dict):
        return {k: _renamed(v, names) for k, v in value.items()}
    if isinstance(value, list):
        return [_renamed(v, names) for v in value]
    return names.get(value, value) if isinstance(value, str) else value


def warm() -> str:
    """Import what a cycle needs (a worker's first trial would otherwise pay for it); returns the
    file the worker's ``pipeline`` package was imported from."""
    import pipeline

    from ..task import cycle  # noqa: F401
    from . import bench  # noqa: F401

    return str(pipeline.__file__)


# --- on the driver ----------------------------------------------------------------------------------


def execute(
    data: dict,
    todo: Iterable[Trial],
    plan: Sequence[Trial],
    workers: int,
    runner: Callable[[dict, Trial], R],
    dead: Callable[[Trial, str], R],
    clock: RunClock,
    options: RayOptions | None = None,
    timed_out: Callable[[Trial, str], R] | None = None,
) -> _Results[R]:
    """Run ``todo`` (trials of ``plan``) as Ray tasks and yield ``(trial, report)`` as each
    finishes; one still out after ``task.trial_timeout_s`` is cancelled and gets ``timed_out``.

    ``workers``: the CPUs of a local Ray this starts; ``runner(data, trial)`` runs a trial on the
    worker (it must be importable there from the shipped package, or picklable by value);
    ``dead(trial, reason)`` is the report of a trial without one.

    Raises:
        InputError: the cluster cannot be reached, has no CPUs, or a user's file cannot be shipped.
    """
    require_ray()
    import ray

    options = options or RayOptions()
    with tempfile.TemporaryDirectory(prefix="pickdemo-ray-") as tmp:
        env, shipped = runtime_env(_one_seed(plan), Path(tmp), data)
        started = _connect(ray, options.address, workers, env)
        if not started:  # a Ray the caller connected: its job's runtime_env is what the workers have
            shipped = {}
        try:
            cpus = int(ray.cluster_resources().get("CPU", 0))
            if cpus < 1:
                raise InputError("the Ray cluster has no CPUs to run trials on")
            in_flight = options.in_flight or IN_FLIGHT_PER_CPU * cpus
            task: Any = ray.remote(num_cpus=1, max_retries=MAX_RETRIES)(run_shipped)
            data_ref, shipped_ref = ray.put(data), ray.put(shipped)  # sent once, not with every task
            warm_workers(ray, min(cpus, in_flight, len(plan)))
            clock.restart(min(cpus, in_flight))

            def collect(trial: Trial, ref: Any) -> R:
                try:
                    return cast(R, ray.get(ref))  # what run_shipped returned
                except ray.exceptions.RayTaskError as exc:  # raised outside the runner's own try
                    return dead(trial, _task_error(exc))
                except ray.exceptions.RayError as exc:
                    name = type(exc).__name__
                    return dead(trial, f"worker died twice: {name}" if name in CRASHES else f"error: ray: {name}")

            yield from stream(
                todo,
                in_flight,
                lambda trial: task.remote(runner, data_ref, trial, shipped_ref),
                lambda refs: ray.wait(refs, num_returns=1, timeout=WAIT_POLL_S)[0],
                collect,
                lambda refs: _cancel(ray, refs),
                float(data["task"]["trial_timeout_s"]),
                timed_out,
            )
        finally:
            if started:
                ray.shutdown()


def _one_seed(plan: Sequence[Trial]) -> list[Trial]:
    """The trials of ``plan``'s first seed (every object and condition of a TrialPlan), else all."""
    per_seed = getattr(plan, "per_seed", None)
    return list(plan[:per_seed]) if isinstance(per_seed, int) else list(plan)


def runtime_env(todo: Sequence[Trial], dest: Path, data: dict | None = None) -> tuple[dict[str, Any], dict[str, str]]:
    """The job's runtime_env and the shipped user files (reference -> path in their package).

    The staged ``pipeline`` package is a ``py_modules`` entry; the user files' package is the
    ``working_dir`` (the workers' current folder, on their ``sys.path``), which also keeps Ray from
    putting the driver's current folder first on the workers' ``sys.path`` (where a checkout's
    ``pipeline`` would shadow the shipped one). The thread variables keep their driver values.
    """
    package = stage_package(dest / "code")
    files, shipped = stage_user_files([t.object_ref for t in todo if t.kind == "pick"], dest / "files")
    shipped |= stage_detector_files(detector_specs(data or {}, [t.overrides for t in todo]), files)
    env_vars = {v: os.environ[v] for v in THREAD_ENV_VARS if v in os.environ}
    return {"py_modules": [str(package)], "working_dir": str(dest / "files"), "env_vars": env_vars}, shipped


def warm_workers(ray: Any, n: int) -> list[str]:
    """Start ``n`` workers, spread over the nodes, and import the cycle in each (a failure is left
    for the trials to record); returns where each imported ``pipeline``."""
    task = ray.remote(num_cpus=1, max_retries=MAX_RETRIES, scheduling_strategy="SPREAD")(warm)
    try:
        return list(ray.get([task.remote() for _ in range(n)]))
    except ray.exceptions.RayError:
        return []


def _connect(ray: Any, address: str | None, workers: int, env: dict[str, Any]) -> bool:
    """Join ``address``, or start a local Ray with ``workers`` CPUs, as a job with the runtime_env
    ``env``, unless this process is already connected; True when this call started (or joined) the
    Ray, which it must then shut down (leave, for a cluster it joined)."""
    if ray.is_initialized():
        return False
    quiet = {"runtime_env": env, "log_to_driver": False, "logging_level": logging.WARNING}
    if address is None:
        ray.init(address="local", num_cpus=workers, include_dashboard=False, **quiet)
        return True
    check_reachable(address)
    try:
        ray.init(address=address, **quiet)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise InputError(f"--address {address}: cannot join the Ray cluster: {first}") from None
    return True


def _cancel(ray: Any, refs: list[Any]) -> None:
    for ref in refs:
        with contextlib.suppress(Exception):
            ray.cancel(ref, force=True)


def _task_error(exc: Any) -> str:
    cause = getattr(exc, "cause", None)
    if isinstance(cause, BaseException):
        message = " ".join(str(cause).split())
        return f"error: {type(cause).__name__}: {message}" if message else f"error: {type(cause).__name__}"
    return f"error: ray: {type(exc).__name__}"


__all__ = ["RayOptions", "check_reachable", "cluster_address", "execute", "require_ray", "stream"]
