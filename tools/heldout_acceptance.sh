#!/usr/bin/env bash
# Issue 31's acceptance benches, in order (about 20 minutes on two cores): each writes its folder
# under DIR (default logs/acceptance); then python -m tools.heldout table --bench-out DIR.
set -u
cd "$(dirname "$0")/.."
source .venv/bin/activate
A=${1:-logs/acceptance}
mkdir -p $A
python -m tools.heldout build --set heldout
python -m tools.heldout pick --set heldout --trials 3 --first-seed 25000 --bench-out $A/heldout_pick > $A/heldout_pick.json 2> $A/heldout_pick.err
python -m tools.heldout pick --set heldout --only white_box,grey_bar --trials 20 --first-seed 25100 --bench-out $A/boxes_ideal > $A/boxes_ideal.json 2>&1
python -m tools.heldout pick --set heldout --only white_box,grey_bar --trials 20 --first-seed 25100 --bench-out $A/boxes_d435 -- --set scene.camera.sensor=d435 > $A/boxes_d435.json 2>&1
python -m tools.heldout pick --set heldout --only test_rod,test_roll,test_bottle --trials 20 --first-seed 25200 --bench-out $A/round > $A/round.json 2>&1
python -m tools.heldout clear --set heldout --layout scattered --scenes 30 --first-seed 25300 --bench-out $A/clear_scattered > $A/clear_scattered.json 2>&1
python -m tools.heldout clear --set heldout --layout pile --scenes 30 --first-seed 25400 --bench-out $A/clear_pile > $A/clear_pile.json 2>&1
python -m tools.heldout pick --set heldout --trials 3 --first-seed 25000 --bench-out $A/heldout_pick_as_given -- --set objects.inertia=as_given > $A/heldout_pick_as_given.json 2>&1
pickdemo bench --objects paper --trials 50 --first-seed 12000 --out $A/paper --json > $A/paper.json 2> $A/paper.err
pickdemo bench --objects primitives:20000-20199 --trials 1 --first-seed 12000 --out $A/primitives --json > $A/primitives.json 2> $A/primitives.err
python - "$A" <<'PY'
import json, sys
from pathlib import Path
from tools.heldout import _stamp
for name, command in (
    ("paper", "pickdemo bench --objects paper --trials 50 --first-seed 12000"),
    ("primitives", "pickdemo bench --objects primitives:20000-20199 --trials 1 --first-seed 12000"),
):
    folder = Path(sys.argv[1]) / name
    _stamp(folder, [])
    stamp = json.loads((folder / "stamp.json").read_text()) | {"command": f"{command} --out {folder}"}
    (folder / "stamp.json").write_text(json.dumps(stamp, indent=1))
PY
echo done > $A/DONE
