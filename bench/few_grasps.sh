#!/usr/bin/env bash
# A few grasps, whole process: `synth MESH --grasps 12` with its defaults (the hold
# test required, scenes and thumbnails written) on the six YCB meshes of ../shared and
# a mug, a box and a torus (tests/tools/shapes.py), each binary in turn per object so
# that both run in the same minute:
#
#     bench/few_grasps.sh BEFORE_BINARY AFTER_BINARY [OUT]
#
# prints one line per object: its name, then seconds/grasps found of each binary, and
# the medians at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
before=$1 after=$2 out=${3:-$(mktemp -d)}
shared=../shared/meshes/ycb
python3 tests/tools/shapes.py "$out/shapes" > /dev/null
meshes=("$shared/banana.obj" "$shared/mustard_bottle.obj" "$shared/tomato_soup_can.obj" "$shared/power_drill.glb"
    "$shared/scissors.obj" "$shared/cracker_box.stl" "$out/shapes/mug.obj" "$out/shapes/box.obj" "$out/shapes/torus.obj")
: > "$out/times"
for m in "${meshes[@]}"; do
    name=$(basename "${m%.*}")
    line=$name
    for b in "$before" "$after"; do
        tag=$([ "$b" = "$before" ] && echo before || echo after)
        start=$(date +%s.%N)
        "$b" synth "$m" --grasps 12 -o "$out/$tag/$name" --json > "$out/$name.$tag.json" 2> /dev/null
        end=$(date +%s.%N)
        s=$(python3 -c "print(f'{$end - $start:.2f}')")
        g=$(python3 -c "import json; print(json.load(open('$out/$name.$tag.json'))['grasps'])")
        line="$line $tag ${s}s/$g"
        echo "$tag $s" >> "$out/times"
    done
    echo "$line"
done
python3 - "$out/times" <<'PY'
import statistics, sys
t = {}
for line in open(sys.argv[1]):
    tag, s = line.split()
    t.setdefault(tag, []).append(float(s))
print(" ".join(f"{k}: median {statistics.median(v):.2f} s, slowest {max(v):.2f} s" for k, v in t.items()))
PY
