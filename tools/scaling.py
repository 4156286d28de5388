"""How a bench scales: one local worker vs two, a one-node Ray cluster vs two nodes, the same trials.

``python -m tools.scaling [--objects paper] [--trials 8] [--first-seed 4000] [--out DIR]``
(``make bench-scaling``) runs the same seeded trials four times with :func:`~pipeline.runs.bench.run_bench`:
the local backend with 1 and with 2 workers, then the Ray backend joining a one-node cluster (one
CPU) and a two-node cluster (one CPU per node), each started here on 127.0.0.1
(:func:`loopback_cluster`) and stopped afterwards. It prints each run's throughput, the two ratios
against their targets (:data:`LOCAL_TARGET`, :data:`RAY_TARGET`), and how many trials of each run
equal the one-worker run's trial by trial (:func:`comparable`: every field but wall times), and the
machine's own ceiling just before each run (:func:`cpu_ceiling`: two CPU-bound processes against
one, 2.0 on two free cores; other work on the machine, or cores that share a physical core, give
less: then no bench can reach its target either) and the share of the CPUs that other processes
(not this one or its descendants: Ray's nodes and workers are) took during it. Each run first waits,
up to ``--wait`` seconds, for the machine to be free (:data:`FREE_CEILING`), and a run during which
other processes took more than :data:`FOREIGN_SHARE` is run again, up to ``--tries`` tries; the
table shows the figures and tries of the run it reports (every try's bench stays in ``--out``).
Exit 0 when both ratios reach their targets and every trial is equal, else 1.

How throughput is measured: the bench's own figure, cycles per minute from its clock
(:class:`~pipeline.runs.clock.RunClock`). The local backend counts from the start of the bench
(its workers fork from the warm parent); the Ray backend from its first trial submitted, after it
joined the cluster, shipped the code and warmed one worker per CPU. Cluster start-up, the join and
the warm-up are printed beside it (``set-up s``). Before the Ray runs, one unmeasured trial per
object (seed ``first_seed - 1``) fills the Ray workers' object cache, as the checkout's cache
already is for the local runs.
"""

from __future__ import annotations

import argparse
import contextlib
import inspect
import json
import os
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pipeline.runs import runlog
from pipeline.runs.bench import run_bench
from pipeline.runs.ray_backend import RayOptions
from pipeline.runs.trial import Trial
from pipeline.runs.trial_plan import trials_for
from pipeline.settings import load_settings

LOOPBACK_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"
"""Set to ``0`` before Ray is imported, every node of a cluster started here binds 127.0.0.1."""

LOCAL_TARGET = 1.9
"""Two local workers against one: the throughput ratio to reach."""

RAY_TARGET = 1.8
"""A two-node Ray cluster (one CPU each) against a one-node one: the throughput ratio to reach."""

TIMING_KEYS = frozenset({"time_s", "timings_s", "planning_time_s", "traceback"})
"""Report fields that differ between any two runs of the same trial (wall times; a traceback's paths)."""


def comparable(report: Any) -> Any:
    """``report`` without its wall times, for comparing the same trial run twice."""
    if isinstance(report, dict):
        return {k: comparable(v) for k, v in report.items() if k not in TIMING_KEYS}
    if isinstance(report, list):
        return [comparable(v) for v in report]
    return report


@contextlib.contextmanager
def loopback_cluster(nodes: int, cpus_per_node: int = 1) -> Iterator[Any]:
    """A Ray cluster of ``nodes`` nodes on 127.0.0.1 (a head and ``nodes - 1`` more), each with
    ``cpus_per_node`` CPUs and no dashboard; yields ``ray.cluster_utils.Cluster`` (its ``address``
    is what ``--address`` takes) and shuts it down afterwards. This process is not connected to it."""
    os.environ[LOOPBACK_ENV] = "0"
    from ray.cluster_utils import Cluster

    extra = {"enable_token_auth": False} if "enable_token_auth" in inspect.signature(Cluster).parameters else {}
    cluster = Cluster(
        initialize_head=True, head_node_args={"num_cpus": cpus_per_node, "include_dashboard": False}, **extra
    )
    try:
        for _ in range(nodes - 1):
            cluster.add_node(num_cpus=cpus_per_node)
        cluster.wait_for_nodes()
        yield cluster
    finally:
        cluster.shutdown()


FREE_CEILING = 1.8
"""A ceiling (:func:`cpu_ceiling`) at least this high counts as a free machine: a run waits for one."""

FREE_POLL_S = 5.0
"""Seconds between ceiling checks while a run waits for the machine to be free."""

CEILING_LOOP = 20_000_000
"""Iterations of the pure-Python loop that :func:`cpu_ceiling` times (about a second on one core)."""


def _spin(n: int) -> float:
    """Wall seconds for ``n`` iterations of a pure-Python loop."""
    t0 = time.perf_counter()
    x = 0
    for i in range(n):
        x += i
    return time.perf_counter() - t0


def _spin_into(n: int, queue: Any) -> None:
    queue.put(_spin(n))


def cpu_ceiling(n: int = CEILING_LOOP) -> float:
    """What two CPU-bound processes get done here against one: ``2 x t(one alone) / t(two at once)``
    (2.0 on two free cores; less when the cores are shared with other work or with each other)."""
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    alone = _spin(n)
    queue = ctx.Queue()
    procs = [ctx.Process(target=_spin_into, args=(n, queue)) for _ in range(2)]
    t0 = time.perf_counter()
    for proc in procs:
        proc.start()
    for proc in procs:
        proc.join()
    both = time.perf_counter() - t0
    return 2.0 * alone / both


FOREIGN_SHARE = 0.05
"""A try during which other processes (not this one or its descendants) took more than this share
of the machine's CPU time is run again (up to ``--tries``)."""


def _machine_busy_s() -> float:
    """CPU seconds all processes on this machine have used since boot (``/proc/stat``: user, nice,
    system, irq, softirq, steal)."""
    with open("/proc/stat", encoding="ascii") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    return (sum(fields[:8]) - fields[3] - fields[4]) / os.sysconf("SC_CLK_TCK")


OWN_SAMPLE_S = 0.5
"""Seconds between the samples of :class:`OwnCpu` (a process that ends loses at most its last one)."""


def _process_table() -> dict[int, tuple[int, float, float]]:
    """pid -> (parent pid, CPU seconds it has used itself: user + system, and those of its children
    it has reaped)."""
    tick = os.sysconf("SC_CLK_TCK")
    table: dict[int, tuple[int, float, float]] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="ascii", errors="replace") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        own, reaped = int(fields[11]) + int(fields[12]), int(fields[13]) + int(fields[14])
        table[int(entry)] = (int(fields[1]), own / tick, reaped / tick)
    return table


class OwnCpu:
    """CPU seconds this process and its descendants use while it runs (a ``with`` block): sampled
    every :data:`OWN_SAMPLE_S` from ``/proc``, each process's own time, so Ray's nodes and workers
    count even after a worker ends (Ray's nodes reap their workers without adding their time to
    their own); this process's children that ended (the bench's workers) count in full, from what
    it reaped."""

    def __init__(self) -> None:
        self._first: dict[int, float] = {}
        self._last: dict[int, float] = {}
        self._parent: dict[int, int] = {}
        self._reaped = [0.0, 0.0]
        self._alive: set[int] = set()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def __enter__(self) -> OwnCpu:
        self._sample(first=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
        self._sample()

    def _run(self) -> None:
        while not self._stop.wait(OWN_SAMPLE_S):
            self._sample()

    def _sample(self, first: bool = False) -> None:
        table = _process_table()
        me = os.getpid()
        self._reaped[0 if first else 1] = table[me][2] if me in table else 0.0
        self._alive = set(table)

        def mine(pid: int) -> bool:
            for _ in range(64):
                if pid == me:
                    return True
                if pid <= 1 or pid not in table:
                    return False
                pid = table[pid][0]
            return False

        for pid, (parent, used, _) in table.items():
            if mine(pid):
                if first:
                    self._first[pid] = used
                self._first.setdefault(pid, 0.0)
                self._last[pid] = used
                self._parent[pid] = parent

    @property
    def seconds(self) -> float:
        """CPU seconds used between entering and leaving the block."""
        me = os.getpid()
        # a child of this process that is gone was reaped by it: its whole time is in ``reaped``
        sampled = sum(
            self._last[pid] - self._first[pid]
            for pid in self._last
            if pid in self._alive or self._parent.get(pid) != me
        )
        return sampled + self._reaped[1] - self._reaped[0]


def _wait_until_free(wait_s: float) -> float:
    """Measure the ceiling until it reaches :data:`FREE_CEILING` or ``wait_s`` seconds have passed;
    returns the last figure (the run goes ahead either way, its row shows the figure)."""
    end = time.monotonic() + wait_s
    ceiling = cpu_ceiling()
    while ceiling < FREE_CEILING and time.monotonic() < end:
        print(f"scaling: the machine is busy (ceiling {ceiling:.2f}x): waiting", file=sys.stderr, flush=True)
        time.sleep(FREE_POLL_S)
        ceiling = cpu_ceiling()
    return ceiling


def _trial_reports(out: Path) -> dict[str, Any]:
    return {
        p.name: comparable(json.loads(p.read_text(encoding="utf-8"))) for p in sorted((out / "trials").glob("*.json"))
    }


def _equal_trials(reference: Path, other: Path) -> int:
    a, b = _trial_reports(reference), _trial_reports(other)
    return sum(1 for name, report in a.items() if b.get(name) == report)


@dataclass(frozen=True)
class Run:
    """One configuration's measured bench: its throughput (``run_bench``'s), the set-up it did not
    count (cluster start, join, shipping, warm-up; seconds), the machine's ceiling just before it,
    the share of the machine's CPU time other processes took during it, and the tries it took."""

    label: str
    folder: Path
    throughput: dict[str, Any]
    setup_s: float
    ceiling_before: float
    foreign: float
    tries: int


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.scaling", description=__doc__.split("\n\n")[0])
    p.add_argument("--objects", default="paper", help="comma-separated object names, or paper (the default)")
    p.add_argument("--trials", type=int, default=8, help="seeds per object (default 8: 40 trials of the paper's five)")
    p.add_argument("--first-seed", type=int, default=4000, help="first seed (default 4000)")
    p.add_argument("--out", type=Path, help="folder for the benches (default logs/scaling_<UTC time>)")
    p.add_argument(
        "--wait",
        type=float,
        default=300.0,
        metavar="S",
        help=f"before each try, wait up to S seconds for the machine to be free (ceiling >= {FREE_CEILING}x; default 300)",
    )
    p.add_argument(
        "--tries",
        type=int,
        default=3,
        metavar="N",
        help=f"run a configuration again (up to N tries in all) when other processes took more than "
        f"{100 * FOREIGN_SHARE:.0f}%% of the CPUs during it (default 3)",
    )
    args = p.parse_args(argv)
    from pipeline.objects.catalog import PAPER_OBJECTS

    settings = load_settings()
    names = [o.strip() for o in args.objects.split(",") if o.strip()]
    objects = [o for n in names for o in (PAPER_OBJECTS if n == "paper" else [n])]
    trials = trials_for(objects, args.trials, args.first_seed)
    out = args.out or runlog.logs_dir() / f"scaling_{runlog.utc_stamp()}"
    runs: dict[str, Run] = {}

    def bench(label: str, name: str, workers: int, options: RayOptions | None = None, setup_s: float = 0.0) -> None:
        for k in range(1, max(1, args.tries) + 1):
            before = _wait_until_free(args.wait)
            print(f"scaling: {label}, try {k} (ceiling {before:.2f}x) ...", file=sys.stderr, flush=True)
            folder = out / (name if k == 1 else f"{name}_try{k}")
            t0, busy0 = time.perf_counter(), _machine_busy_s()
            with OwnCpu() as own:
                summary = run_bench(
                    settings, trials, folder, workers, "ray" if options else "local", ray_options=options
                )
            wall = time.perf_counter() - t0
            foreign = max(0.0, _machine_busy_s() - busy0 - own.seconds) / ((os.cpu_count() or 1) * wall)
            t = summary["throughput"]
            runs[name] = Run(label, folder, t, setup_s + wall - t["wall_s"], before, foreign, k)
            if foreign <= FOREIGN_SHARE:
                return
            print(
                f"scaling: other processes took {100 * foreign:.0f}% of the CPUs meanwhile", file=sys.stderr, flush=True
            )

    bench("local, 1 worker", "local_1", 1)
    bench("local, 2 workers", "local_2", 2)
    for nodes in (1, 2):
        t0 = time.perf_counter()
        with loopback_cluster(nodes) as cluster:
            started = time.perf_counter() - t0
            if nodes == 1:  # unmeasured: the Ray workers' object cache
                prime = [Trial(o, args.first_seed - 1) for o in dict.fromkeys(t.object_ref for t in trials)]
                run_bench(settings, prime, out / "prime", 1, "ray", ray_options=RayOptions(cluster.address))
            label = f"ray, {nodes} node{'s' if nodes > 1 else ''} x 1 CPU"
            bench(label, f"ray_{nodes}", nodes, RayOptions(cluster.address), started)
    print(_table(list(runs.values()), len(trials)))
    per = {name: r.throughput["per_minute"] or 0.0 for name, r in runs.items()}
    local_ratio = per["local_2"] / per["local_1"] if per["local_1"] else 0.0
    ray_ratio = per["ray_2"] / per["ray_1"] if per["ray_1"] else 0.0
    equal = {name: _equal_trials(runs["local_1"].folder, r.folder) for name, r in runs.items() if name != "local_1"}
    print(
        f"local 2 / 1 workers: {local_ratio:.2f}x (target {LOCAL_TARGET}x)    "
        f"ray 2 / 1 nodes: {ray_ratio:.2f}x (target {RAY_TARGET}x)"
    )
    print("equal to local, 1 worker, trial by trial: " + ", ".join(f"{n} {k}/{len(trials)}" for n, k in equal.items()))
    print(f"benches: {out}")
    ok = local_ratio >= LOCAL_TARGET and ray_ratio >= RAY_TARGET and all(k == len(trials) for k in equal.values())
    return 0 if ok else 1


def _table(runs: list[Run], n: int) -> str:
    head = f"{'run':<24} {'trials':>6} {'wall s':>7} {'cycles/min':>11} {'set-up s':>9} {'ceiling':>8} {'others':>7} {'tries':>5}"
    lines = [
        f"{n} trials each; cycles per minute from the first trial submitted (set-up not counted); ceiling: "
        "2 CPU-bound processes against 1 just before the run (2.00x: two free cores); others: the share of "
        "the CPUs other processes on the machine took during it",
        head,
        "-" * len(head),
    ]
    for r in runs:
        t = r.throughput
        lines.append(
            f"{r.label:<24} {t['trials_run']:>6} {t['wall_s']:>7.1f} {t['per_minute'] or 0:>11.1f} {r.setup_s:>9.1f} "
            f"{r.ceiling_before:>7.2f}x {100 * r.foreign:>6.0f}% {r.tries:>5}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
