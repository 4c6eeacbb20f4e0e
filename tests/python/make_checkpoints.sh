#!/usr/bin/env bash
# CTest fixture of Python.Twin: a grasp run (one step, 3 rotations x mirror as test-time views), a
# grasp run with model.hypotheses 3 (two steps, 2 rotations)
# and a VS Model 1 run (one step at 160x128 on a 2-scene dataset) in DIR, for the twin's
# end-to-end tests (python/tests/test_twin.py: export, then the twin against graspvs).
#   make_checkpoints.sh GRASPVS SAMPLE_DIR DIR
set -euo pipefail
graspvs=$1 sample=$2 dir=$3
rm -rf "$dir"
mkdir -p "$dir"
g() { "$graspvs" -q --threads 1 "$@"; }
g train --set data.root="$sample" --set crop.stride=200 --set train.batch_size=8 --set train.epochs=1 \
  --set train.max_steps=1 --set predict.rotations=3 --set predict.mirror=true --out "$dir/grasp" > /dev/null
# and one with 3 hypotheses (K rectangles and scores: the twin must answer with the top-scored one)
g train --set data.root="$sample" --set crop.stride=200 --set train.batch_size=8 --set train.epochs=1 \
  --set train.max_steps=2 --set model.angle=sincos --set model.hypotheses=3 --set train.target=nearest \
  --set predict.rotations=2 --out "$dir/grasp_h3" > /dev/null
cat > "$dir/vs.yaml" <<YAML
data: {split: pairs, train_fraction: 0.8, val_fraction: 0.1, test_fraction: 0.1}
scenes:
  textures: [single:$sample/pcd0153r.png, single:$sample/pcd0155r.png]
  copies: 1
poses: {high: 6, mid: 6, low: 6}
model: {name: vs1, width: 160, height: 128}
optim: {name: adam}
train: {epochs: 1, batch_size: 8, max_steps: 1}
YAML
g vs-dataset make --config "$dir/vs.yaml" --out "$dir/vs-data" > /dev/null
g train --config "$dir/vs.yaml" --set data.root="$dir/vs-data" --out "$dir/vs" > /dev/null
echo "make_checkpoints.sh: $dir/grasp, $dir/grasp_h3 and $dir/vs"
