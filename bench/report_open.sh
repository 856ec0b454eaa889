#!/usr/bin/env bash
# How fast a report of 100 grasps opens from disk in headless Chromium, with its 3D
# views: `synth --grasps 100 --report` of a mug (tests/tools/shapes.py), then the page
# opened three times by tests/tools/report_views.js (playwright-core, as
# .ci/install-deps installs it), each time a fresh browser: the load event's time and
# when the first 3D view was drawn (model-viewer's model-visibility), the first 3
# views visited.
#
#     bench/report_open.sh [BIN]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/graspforge}"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
python3 tests/tools/shapes.py "$dir/shapes" >/dev/null
"$bin" synth "$dir/shapes/mug.obj" --grasps 100 --report -o "$dir/out" >/dev/null 2>&1
echo "grasps: $(grep -c . "$dir/out/grasps.jsonl"), views: $(grep -o 'class="view"' "$dir/out/report/index.html" | wc -l), page $(du -h "$dir/out/report/index.html" | cut -f1), view scripts $(du -sh "$dir/out/report/views" | cut -f1)"
mkdir -p "$dir/shots"
for run in 1 2 3; do
node tests/tools/report_views.js "$dir/out/report/index.html" "$dir/shots" --views=3 | sed -n 's/^RESULT //p' |
  python3 -c 'import json,sys; r=json.load(sys.stdin); print(json.dumps({"load_ms": r["loadMs"], "first_view_ms": r["firstViewMs"], "views_shown": sum(v["state"] == "shown" for v in r["views"]), "console_errors": len(r["errors"]), "network_requests": len(r["network"])}))'
done
