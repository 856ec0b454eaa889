#!/usr/bin/env bash
# Fuzzes every reader of user files. Seeds each target's corpus (fuzz/corpus/, not
# committed) from ../shared and the project's own assets, then runs each target for
# SECONDS (default 600), JOBS at a time (default 2), every input limited to 5 s and
# 1 GiB, so that a hang or a blow-up is a finding. Prints, per target, the executions,
# the coverage and the findings (fuzz/artifacts/TARGET/).
#
#   fuzz/run.sh [SECONDS] [JOBS] [TARGET...]
#
# Needs the nightly toolchain and cargo-fuzz (cargo install cargo-fuzz).
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-600}
jobs=${2:-2}
shift $(( $# >= 2 ? 2 : $# ))
shared=${GRASPFORGE_SHARED:-../shared}
all=(mesh_ply mesh_obj mesh_stl mesh_gltf bvh bvh_mapping exp_map_csv glove_csv glove_mapping
  mano_csv hand_file gltf_hand model_file records)
[ $# -gt 0 ] && targets=("$@") || targets=("${all[@]}")

seed() { # seed TARGET FILE...: copies the files into its corpus (text files cut at 64 KiB).
  local t=$1; shift
  mkdir -p "fuzz/corpus/$t"
  for f in "$@"; do
    case "$f" in
      *.glb | *.stl) [ -f "$f" ] && cp "$f" "fuzz/corpus/$t/" ;;
      *) [ -f "$f" ] && head -c 65536 "$f" > "fuzz/corpus/$t/$(basename "$f")" ;;
    esac
  done
}
seed mesh_ply "$shared"/meshes/stanford/bunny_453.ply "$shared"/meshes/stanford/bunny_1000.ply
seed mesh_obj assets/objects/bottle.obj "$shared"/meshes/misc/suzanne.obj
mkdir -p fuzz/corpus/mesh_stl fuzz/corpus/exp_map_csv
# A tetrahedron as binary and ASCII STL, and exponential-map rows with a class.
python3 - <<'PY'
import struct
v = [(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.1)]
faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
with open("fuzz/corpus/mesh_stl/tetra.stl", "wb") as f:
    f.write(b"tetra".ljust(80, b" ") + struct.pack("<I", len(faces)))
    for a, b, c in faces:
        f.write(struct.pack("<12fH", 0, 0, 0, *v[a], *v[b], *v[c], 0))
with open("fuzz/corpus/mesh_stl/tetra-ascii.stl", "w") as f:
    f.write("solid tetra\n")
    for a, b, c in faces:
        f.write("facet normal 0 0 0\nouter loop\n" + "".join("vertex %g %g %g\n" % v[k] for k in (a, b, c)) + "endloop\nendfacet\n")
    f.write("endsolid tetra\n")
with open("fuzz/corpus/exp_map_csv/postures.csv", "w") as f:
    f.write(",".join("j%d" % k for k in range(45)) + ",class\n")
    for r in range(4):
        f.write(",".join("%.2f" % (0.01 * (k + r)) for k in range(45)) + ",grip%d\n" % (r % 2))
PY
seed mesh_gltf "$shared"/hands/webxr-generic-hand/right.glb
seed gltf_hand "$shared"/hands/webxr-generic-hand/right.glb "$shared"/hands/webxr-generic-hand/left.glb
seed mano_csv "$shared"/data/ycb_affordance_mano/mano_pose_367.csv
seed glove_csv "$shared"/data/cyberglove_reach_to_grasp/reach_to_grasp.csv
seed glove_mapping assets/mappings/*.json
seed bvh_mapping assets/mappings/*.json
seed hand_file assets/hands/*.json
seed model_file assets/models/default.json
mkdir -p fuzz/corpus/bvh fuzz/corpus/records
frame=$(printf '0 %.0s' $(seq 1 48))
{
  printf 'HIERARCHY\nROOT RightHand\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n'
  for f in Index Middle Ring Pinky Thumb; do
    printf 'JOINT RightHand%s1\n{\nOFFSET 9 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT RightHand%s2\n{\nOFFSET 4 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT RightHand%s3\n{\nOFFSET 3 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 2 0 0\n}\n}\n}\n}\n' "$f" "$f" "$f"
  done
  printf '}\nMOTION\nFrames: 2\nFrame Time: 0.033\n%s\n%s\n' "$frame" "$frame"
} > fuzz/corpus/bvh/hand.bvh
zeros=$(printf '0,%.0s' $(seq 1 44))0
printf '{"hand":"default-right","posture":[%s],"wrist":{"rotation":[0,0,0],"translation":[0,0,0.1]},"rank":1}\n' "$zeros" > fuzz/corpus/records/one.jsonl

cargo +nightly fuzz build --release >/dev/null
run() {
  local t=$1
  mkdir -p "fuzz/artifacts/$t"
  cargo +nightly fuzz run --release "$t" "fuzz/corpus/$t" -- \
    -max_total_time="$secs" -timeout=5 -rss_limit_mb=1024 -malloc_limit_mb=1024 \
    -artifact_prefix="fuzz/artifacts/$t/" -print_final_stats=1 > "fuzz/artifacts/$t.log" 2>&1 || true
  local execs cov found
  execs=$(grep -m1 'stat::number_of_executed_units' "fuzz/artifacts/$t.log" | awk '{print $2}')
  cov=$(grep -E '^#[0-9]+' "fuzz/artifacts/$t.log" | tail -1 | grep -o 'cov: [0-9]*' | awk '{print $2}')
  found=$(find "fuzz/artifacts/$t" -type f | wc -l)
  printf '| %s | %s s | %s | %s | %s |\n' "$t" "$secs" "${execs:-?}" "${cov:-?}" "$found"
}
echo "| target | time | executions | coverage (edges) | findings |"
echo "|---|---|---|---|---|"
for t in "${targets[@]}"; do
  run "$t" &
  while [ "$(jobs -r | wc -l)" -ge "$jobs" ]; do sleep 1; done
done
wait
