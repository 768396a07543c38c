#!/usr/bin/env bash
# Robustness sweeps of docs/robustness.md. CPU heavy: run on a quiet machine.
# Usage: scripts/robustness_sweeps.sh [OUT_ROOT] [N_NOMINAL] [N_FAULT]
set -uo pipefail
out=${1:-runs/robustness}
n_nom=${2:-200}
n_f=${3:-100}
man="--rover-accel 0.3 --rover-turns 0.2"  # a manoeuvring rover: the prediction is not exact
run() { name=$1; shift; echo "== $name: uav-ugv sweep $*" >&2
        nice -n 10 uav-ugv sweep --workers 2 --out "$out/$name" "$@" --json > "$out/$name.json"; }
mkdir -p "$out"
run nominal --n "$n_nom" --seed 0
run delay --n "$n_f" --seed 1 --delay 0,0.1,0.2,0.3 $man
run loss --n "$n_f" --seed 2 --loss 0,0.1,0.25,0.5 $man
run delay-hold --n "$n_f" --seed 1 --delay 0,0.1,0.2,0.3 $man --no-predict
run noise-wind --n "$n_f" --seed 3 --noise 0,0.002,0.005,0.01 --wind 0,0.5,1,2
run combined --n "$n_f" --seed 4 --delay 0:0.3 --loss 0:0.5 --noise 0:0.005 --wind 0:1 $man
# beyond the required ranges
run delay-far --n 80 --seed 5 --delay 0.5,1,1.5,2 $man
run delay-far-hold --n 80 --seed 5 --delay 0.5,1,1.5,2 $man --no-predict
run loss-far --n 80 --seed 6 --loss 0.75,0.9,0.95,0.98 $man
run wind-far --n 60 --seed 7 --wind 3,4,5
run noise-far --n 60 --seed 8 --noise 0.02,0.05,0.1
