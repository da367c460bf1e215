#!/usr/bin/env bash
# Builds the GNM runtime's parity fixtures: random GNMs saved the way the authors save theirs,
# converted with export_gnm.py, and PyTorch's answers on test images (reference_outputs.py).
#   make_fixtures.sh PYTHON OUT_DIR
# Runs once per ctest run as a CTest fixture; the policy tests read what it writes.
set -euo pipefail
python="$1"
out="$2"
scripts="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../scripts" && pwd)"
rm -rf "$out"
mkdir -p "$out"

make_one() {  # name preprocess checkpoint-args...
  local name="$1" preprocess="$2"
  shift 2
  local dir="$out/$name"
  mkdir -p "$dir"
  "$python" "$scripts/make_authors_checkpoint.py" --out "$dir/model.pth" "$@" >/dev/null
  "$python" "$scripts/export_gnm.py" "$dir/model.pth" --out "$dir/model" --preprocess "$preprocess" >/dev/null
  "$python" "$scripts/make_test_images.py" "$dir/img" --size 200x120 --frames 8 >/dev/null
  local ctx=() goals=()
  for i in 0 1 2 3 4 5; do ctx+=("$dir/img/frame_0$i.png"); done
  for g in frame_07.png odd_171x128.png portrait_90x120.png wide_1280x720.jpg narrow_100x90.png \
    square_100x100.png; do goals+=("$dir/img/$g"); done
  "$python" "$scripts/reference_outputs.py" "$dir/model.yaml" --checkpoint "$dir/model.pth" \
    --out "$dir/ref.yaml" --context "${ctx[@]}" --goal "${goals[@]}" >/dev/null
}

make_one crop crop_4_3_bicubic --seed 3
make_one bilinear resize_bilinear --seed 4 --style visualnav-transformer --data-parallel
touch "$out/READY"
echo "fixtures written to $out"
