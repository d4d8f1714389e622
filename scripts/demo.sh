#!/usr/bin/env bash
# The main job on the built-in defaults: ground, plan and fly an indoor command in the
# built-in room with the shipped weights (in the digital twin), then ground an outdoor
# command on the shipped Monaco map and plan it over the shipped extract.
# Everything it reads ships in the repository (and the set-up's cached MiniLM encoder).
#
# One build, in the dev profile, for both binaries: the heavy numeric crates (candle, gemm,
# rapier, the twin) are optimised in that profile already (Cargo.toml), a second profile would
# compile every shared dependency twice, and `scripts/test.sh` reuses this build.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out="${AERIE_DEMO_OUT:-out/demo}"
mkdir -p "$out/monaco"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
# --workspace and the window: the features `scripts/test.sh` builds with, so nothing rebuilds
# (the desktop app, `aerie app`, is in this binary too).
cargo build --locked --workspace --bins --features aerie-sim/window
bin="${CARGO_TARGET_DIR:-target}/debug"
agent() { "$bin/aerie-agent" "$@"; }

echo "== indoor: built-in 4 x 4 x 2 room, shipped grounding model"
agent ground "take a photo of the blue box, then go to the green room"

echo
echo "== indoor, flown in the digital twin (offscreen)"
"$bin/aerie" fly --world indoor \
    "take a photo of the blue box, then go to the green room" --headless --out "$out/fly"

echo
echo "== outdoor: Monaco (© OpenStreetMap contributors, ODbL), shipped translation model"
command="go to the casino de monte carlo and then to the cafe de paris"
agent ground --map assets/maps/landmarks/monaco.json "$command" | tee "$out/grounding.txt"
formula=$(sed -n 's/^grounded: *//p' "$out/grounding.txt")
agent plan --osm assets/maps/monaco.osm.pbf --from 43.7393,7.4279 --ltl "$formula" \
    --out "$out/monaco/plan.geojson"

echo
echo "== outdoor, flown over the Monaco city twin (offscreen), from the quay of Port Hercule"
"$bin/aerie" fly --osm assets/maps/monaco.osm.pbf --from 43.7347,7.4222 --ltl "$formula" \
    --headless --out "$out/monaco-fly"

echo
echo "== open these to look at what happened"
echo "  $out/fly/map.png            the indoor flight from above: rooms, boxes, plan, path flown, photo spots"
echo "  $out/fly/photo-0.png        the photo the drone took"
echo "  $out/fly/summary.json       grounding, plan, steps and the result, from the twin's ground truth"
echo "  $out/monaco/map.png         the outdoor plan from above: landmarks, footprints, the path"
echo "  $out/monaco/plan.geojson    the same plan for any map viewer (e.g. geojson.io)"
echo "  $out/monaco-fly/map.png     the city flight from above: buildings, the plan, the path flown"
echo "  $out/monaco-fly/photo-0.png the forward camera's photo of the casino (its beacon)"
