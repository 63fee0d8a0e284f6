#!/usr/bin/env bash
# A user's install, checked: build the project from a clean copy of the tree, install it
# NON-editable into a fresh virtual environment and run every command of the README from a
# folder outside the checkout.  Catches what an editable install hides (a missing package
# file, an import that only works from the source tree, a module that tests import first).
#   bash scripts/check_install.sh          (PYTHON=python3.11 to choose the interpreter)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
WORK=$(mktemp -d)
SERVER_PID=
cleanup() { [ -n "$SERVER_PID" ] && kill "$SERVER_PID" 2>/dev/null; rm -rf "$WORK"; }
trap cleanup EXIT

# A clean copy: the files git tracks, as they are in the working tree.
mkdir -p "$WORK/src" "$WORK/run"
git ls-files -z | tar --null -T - -cf - | tar -xf - -C "$WORK/src"

"$PY" -m venv "$WORK/venv"
VPY="$WORK/venv/bin/python"
"$VPY" -m pip install --quiet --disable-pip-version-check "$WORK/src"   # pip's wheel cache keeps this fast
GD="$WORK/venv/bin/gait-designer"

step() { echo "check_install: $*" >&2; }
expect_status() {  # expect_status CODE COMMAND...
  local want=$1; shift
  set +e; "$@" >"$WORK/out.txt" 2>&1; local got=$?; set -e
  if [ "$got" != "$want" ]; then
    echo "check_install: '$*' exited $got, expected $want:" >&2; cat "$WORK/out.txt" >&2; exit 1
  fi
}

cd "$WORK/run"
step "site-packages holds one import name"
SITE=$("$VPY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
for name in app planners robots static; do
  if [ -e "$SITE/$name" ]; then echo "check_install: the wheel installs a top-level '$name'" >&2; exit 1; fi
done
"$VPY" -m pip show -f gait-designer | grep -E '^  (app|planners|robots|static)/' && {
  echo "check_install: pip show -f lists a top-level app/planners/robots/static" >&2; exit 1; } || true

step "README commands"
expect_status 0 "$GD" --help
expect_status 0 "$VPY" -m gait_designer --help
expect_status 0 "$GD" robots
expect_status 0 "$GD" robots --json
"$VPY" -c 'import json,sys; rows=json.load(open(sys.argv[1])); assert len(rows) >= 6, rows' "$WORK/out.txt"
expect_status 0 "$GD" planners
expect_status 0 "$GD" planners --json
"$VPY" -c 'import json,sys; p=json.load(open(sys.argv[1])); assert len(p) == 7, p' "$WORK/out.txt"
expect_status 0 "$GD" plan --robot mk3 --planner sway --set step_length=0.05 --out plan.json
test -s plan.json
expect_status 0 "$GD" plan --preset "$WORK/src/static/presets/02_kurazume_hoap1_straight.json" --out straight.json
test -s straight.json
expect_status 0 "$GD" export --robot mk3 --planner vip --format c-header --rate 50 --out walk.h
test -s walk.h
expect_status 0 "$GD" replay --robot mk3 --planner sway --out walk.html
test -s walk.html
expect_status 0 "$GD" simulate --robot mk3 --planner sway --set n_steps=4 --out sim.json
"$VPY" -c 'import json,sys; s=json.load(open(sys.argv[1]))["sim"]; assert s["walked"], s' sim.json

expect_status 0 "$GD" sweep --robot mk3 --planner sway --set n_steps=4 --set iterations=2 \
  --vary step_length=0.02:0.04:2 --vary step_period=0.6,0.8 --workers 1 --out sweep.parquet
"$VPY" -c 'import pyarrow.parquet as pq,sys; t=pq.read_table(sys.argv[1]); assert t.num_rows == 4, t' sweep.parquet
expect_status 0 "$GD" tune --robot mk3 --planner sway --set n_steps=4 --maximize step_length \
  --subject-to 'zmp_margin_min_m>=0.003' --vary step_length=0.02:0.06 --budget 4 --workers 1 --out tuned.json
expect_status 0 "$GD" plan --preset tuned.json --out tuned_plan.json

step "bad input exits 2 with one line"
expect_status 2 "$GD" plan --planner nosuch --out nothing.json
test ! -e nothing.json
expect_status 2 "$GD" plan --robot mk3 --planner sway --set no_such_key=1 --out nothing.json
test ! -e nothing.json

step "serve answers HTTP 200"
PORT=$("$VPY" -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$GD" serve --port "$PORT" >"$WORK/serve.log" 2>&1 &
SERVER_PID=$!
"$VPY" - "$PORT" <<'PYEOF'
import sys, time, urllib.request
url = f"http://127.0.0.1:{sys.argv[1]}/"
deadline = time.monotonic() + 60
while True:
    try:
        with urllib.request.urlopen(url, timeout=5) as r:
            assert r.status == 200, r.status
            break
    except OSError:
        if time.monotonic() > deadline:
            raise SystemExit(f"check_install: {url} did not answer within 60 s")
        time.sleep(0.5)
PYEOF
step "ok"
