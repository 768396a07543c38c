#!/usr/bin/env bash
# Touchdown-docking sweeps of docs/touchdown.md and docs/robustness.md. CPU heavy: run on a
# quiet machine. Usage: scripts/touchdown_sweeps.sh [OUT_ROOT] [N] [WORKERS]
set -uo pipefail
out=${1:-runs/touchdown}
n=${2:-200}
w=${3:-2}
run() { name=$1; shift; echo "== $name: uav-ugv sweep $*" >&2
        nice -n 10 uav-ugv sweep --n "$n" --workers "$w" --seed 0 --out "$out/$name" "$@" \
            --json > "$out/$name.json"; }
mkdir -p "$out"
run nominal
run wind4 --wind-steady 4 --wind 1
run wind5 --wind-steady 5
run noise2 --noise 0.02
run noise5 --noise 0.05
run rough3 --terrain rough:0.03:1
run all --delay 0.2 --loss 0.3 --noise 0.01 --wind-steady 3 --wind 1 --terrain rough:0.02:1
