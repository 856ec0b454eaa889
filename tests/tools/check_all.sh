#!/usr/bin/env bash
# Synthesizes 20 grasps (default settings) on every YCB mesh in ../shared,
# bunny_16301, dragon_10000 and the household shapes of shapes.py, and checks them
# independently with check_grasps.py; prints the table.
#
#   tests/tools/check_all.sh OUT_DIR [PYTHON] [extra synth options...]
#
# PYTHON needs numpy, scipy, trimesh, pillow and libigl (default: python3).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:?usage: check_all.sh OUT_DIR [PYTHON] [synth options...]}
py=${2:-python3}
shift $(( $# >= 2 ? 2 : 1 ))
bin=target/release/graspforge
[ -x "$bin" ] || cargo build --release --quiet
mkdir -p "$out/shapes"
"$py" tests/tools/shapes.py "$out/shapes" >/dev/null
objects=(../shared/meshes/ycb/*.{obj,glb,stl} ../shared/meshes/stanford/bunny_16301.ply
  ../shared/meshes/stanford/dragon_10000.ply "$out"/shapes/*.obj)
for mesh in "${objects[@]}"; do
  name=$(basename "${mesh%.*}")
  "$bin" synth "$mesh" --grasps 20 --no-thumbnails -o "$out/$name" --json "$@" > "$out/$name.summary.json" 2>/dev/null
  "$py" tests/tools/check_grasps.py "$mesh" "$out/$name" --json "$out/$name.check.json" > /dev/null &
  # Two checks at a time.
  while [ "$(jobs -r | wc -l)" -ge 2 ]; do sleep 1; done
done
wait
"$py" tests/tools/check_grasps.py --table "$out"/*.check.json
