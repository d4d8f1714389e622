#!/usr/bin/env bash
# The main job on the built-in defaults: ground and plan an indoor command in the built-in
# room with the shipped weights, then plan an outdoor task over the shipped city extract.
# Everything it reads ships in the repository (and the set-up's cached MiniLM encoder).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out="${AERIE_DEMO_OUT:-out/demo}"
mkdir -p "$out"
cargo build --release --locked -p aerie-agent
agent=target/release/aerie-agent

echo "== indoor: built-in 4 x 4 x 2 room, shipped grounding model"
"$agent" ground "take a photo of the blue box, then go to the green room"

echo
echo "== outdoor: Monaco (© OpenStreetMap contributors, ODbL)"
"$agent" plan --osm assets/maps/monaco.osm.pbf --from 43.7393,7.4279 \
    --ltl 'F ( Casino_de_Monte_Carlo & F ( Café_de_Paris ) )' --out "$out/monaco-plan.geojson"
echo "wrote $out/monaco-plan.geojson"
