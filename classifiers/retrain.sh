#!/bin/sh
# Reproduce the shipped classifiers from recordings/ (docs/classifiers.md). Run from the repo root.
set -e
GRASPSIM=${GRASPSIM:-.venv/bin/graspsim}
$GRASPSIM classify train --data recordings/synthetic --model gmm -o classifiers/default --seed 0 --force
$GRASPSIM classify train --data recordings/synthetic --model mlp -o classifiers/default-mlp --seed 0 --force
