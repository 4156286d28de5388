"""The paper's detector through the environment against ``bench``, trial by trial.

``python -m tools.env_agreement [--objects paper] [--trials 10] [--first-seed 15000]`` runs each
trial twice in this process: as ``bench`` runs it (:func:`~pipeline.runs.trial.run_trial_safely`,
``task.max_attempts: 1``: the environment has one grasp per episode) and as an episode of
``pickdemo/TopDownGrasp-v0`` with :meth:`~pipeline.envs.top_down.TopDownGraspEnv.paper_action` as the
policy, and prints one row per trial and how many agree.
"""

from __future__ import annotations

import argparse
import sys
from typing import cast

from pipeline.commands.common import expand_objects
from pipeline.envs.top_down import TopDownGraspEnv
from pipeline.runs.trial import Trial, run_trial_safely
from pipeline.settings import load_settings


def agreement(objects: list[str], trials: int, first_seed: int, overrides: list[str]) -> list[dict]:
    """One row per trial: the object, the seed, bench's outcome and the environment's."""
    settings = load_settings(overrides=["task.max_attempts=1", *overrides])
    data = settings.model_dump(mode="json")
    env = TopDownGraspEnv(objects, settings=settings)
    rows = []
    try:
        for k in range(trials):
            for ref in objects:
                seed = first_seed + k
                bench = run_trial_safely(data, Trial(ref, seed))
                env.reset(seed=seed, options={"object": ref})
                _, reward, _, _, info = env.step(env.paper_action())
                rows.append(
                    {
                        "object": ref,
                        "seed": seed,
                        "bench": bench["success"],
                        "bench_reason": bench["failure_reason"],
                        "env": bool(reward),
                        "env_reason": info["failure_reason"],
                        "place_error_diff_mm": _diff(cast(dict | None, bench.get("score")), info.get("score")),
                    }
                )
                print(_row(rows[-1]), flush=True)
    finally:
        env.close()
    return rows


def _diff(a: dict | None, b: dict | None) -> float | None:
    """|place error of one - of the other|, mm (None when either has no score)."""
    if not a or not b or a.get("place_error_mm") is None or b.get("place_error_mm") is None:
        return None
    return abs(float(a["place_error_mm"]) - float(b["place_error_mm"]))


def _row(r: dict) -> str:
    same = "same" if r["bench"] == r["env"] and r["bench_reason"] == r["env_reason"] else "DIFFERENT"
    d = r["place_error_diff_mm"]
    diff = "-" if d is None else f"{d:.4f}"
    return (
        f"{r['object']:<18} {r['seed']:>6}  bench {str(r['bench']):<5}  env {str(r['env']):<5}  {same:<9}"
        f"  place error differs by {diff} mm  {r['bench_reason'] or ''}"
    )


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tools.env_agreement", description=__doc__.splitlines()[0])
    p.add_argument("--objects", default="paper")
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--first-seed", type=int, default=15000)
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    args = p.parse_args(argv)
    rows = agreement(expand_objects(args.objects), args.trials, args.first_seed, args.overrides)
    same = sum(r["bench"] == r["env"] and r["bench_reason"] == r["env_reason"] for r in rows)
    diffs = [r["place_error_diff_mm"] for r in rows if r["place_error_diff_mm"] is not None]
    print(
        f"agree: {same}/{len(rows)} trials (success: bench {sum(r['bench'] for r in rows)}, "
        f"env {sum(r['env'] for r in rows)}); place errors differ by at most {max(diffs, default=0.0):.4f} mm"
    )
    return 0 if same == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
