#!/usr/bin/env bash
# The main job on the built-in defaults: ground, plan and fly an indoor command in the
# built-in room with the shipped weights (in the digital twin), then ground an outdoor
# command on the shipped Monaco map and plan it over the shipped extract.
# Everything it reads ships in the repository (and the set-up's cached MiniLM encoder).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out="${AERIE_DEMO_OUT:-out/demo}"
mkdir -p "$out"
cargo build --release --locked -p aerie-agent
agent() { cargo run -q --release --locked -p aerie-agent -- "$@"; }

echo "== indoor: built-in 4 x 4 x 2 room, shipped grounding model"
agent ground "take a photo of the blue box, then go to the green room"

echo
echo "== indoor, flown in the digital twin (offscreen)"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
cargo run --locked -p aerie-sim --bin aerie -- fly --world indoor \
    "take a photo of the blue box, then go to the green room" --headless --out "$out/fly"

echo
echo "== outdoor: Monaco (© OpenStreetMap contributors, ODbL), shipped translation model"
command="go to the casino de monte carlo and then to the cafe de paris"
agent ground --map assets/maps/landmarks/monaco.json "$command" | tee "$out/grounding.txt"
formula=$(sed -n 's/^grounded: *//p' "$out/grounding.txt")
agent plan --osm assets/maps/monaco.osm.pbf --from 43.7393,7.4279 --ltl "$formula" \
    --out "$out/monaco-plan.geojson"
