#!/usr/bin/env bash
# fuzz/run.sh [SECONDS]: builds the libFuzzer targets (fuzz/CMakeLists.txt) with clang in
# build-fuzz/ and runs each for SECONDS (default 60) on a seed corpus made from examples/, under
# AddressSanitizer and UndefinedBehaviorSanitizer. Prints one line a target (executions,
# crashes); exits 1 on any crash, leak or timeout, with the input kept in build-fuzz/crashes/.
# Skips (exit 0, saying why) where clang or its libFuzzer runtime is missing: Debian's clang-14
# and libclang-rt-14-dev provide them. GNM_FUZZ_TARGETS limits the targets run.
set -euo pipefail
seconds="${1:-60}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${GNM_FUZZ_DIR:-build-fuzz}"
targets="${GNM_FUZZ_TARGETS:-robot teleop_path mission model_bundle map_database}"

cxx="${GNM_FUZZ_CXX:-$(command -v clang++-14 || command -v clang++ || true)}"
if [ -z "$cxx" ]; then
  echo "fuzz: skipped: no clang++ (apt-get install clang-14 libclang-rt-14-dev)"
  exit 0
fi
probe="$(mktemp -d)"
trap 'rm -rf "$probe"' EXIT
echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' \
  > "$probe/probe.cpp"
if ! "$cxx" -fsanitize=fuzzer,address "$probe/probe.cpp" -o "$probe/probe" 2>/dev/null; then
  echo "fuzz: skipped: $cxx has no libFuzzer runtime (apt-get install libclang-rt-14-dev)"
  exit 0
fi

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
mkdir -p "$out"
# Quiet when it builds; the build's own output (the failing command, the compiler's error) when
# it does not.
if ! { cmake -S fuzz -B "$out" "${generator[@]}" -DCMAKE_CXX_COMPILER="$cxx" &&
  cmake --build "$out" -j "${GNM_JOBS:-$(nproc)}"; } >"$out/build.log" 2>&1; then
  tail -n 40 "$out/build.log"
  echo "fuzz: the fuzz targets do not build (whole log: $out/build.log)"
  exit 1
fi

# Seeds: the shipped files each parser reads, so the fuzzer starts from valid inputs.
seeds="$out/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{robot,teleop_path,mission,model_bundle,map_database} "$out/crashes"
cp examples/robots/*.yaml "$seeds/robot/"
cp examples/worlds/*route*.yaml "$seeds/teleop_path/"
cp examples/missions/*.yaml "$seeds/mission/"
# The shipped bundle's yaml, pointed at the stand-in graphs the target writes beside its input.
obs_sha="$(printf 'graph fuzz.obs.onnx\n' | sha256sum | cut -d' ' -f1)"
goal_sha="$(printf 'graph fuzz.goal.onnx\n' | sha256sum | cut -d' ' -f1)"
sed -e "s/file: gnm_sim.obs.onnx/file: fuzz.obs.onnx/; s/file: gnm_sim.goal.onnx/file: fuzz.goal.onnx/" \
  -e "0,/sha256: [0-9a-f]\{64\}/s//sha256: $obs_sha/" \
  -e "0,/sha256: [0-9a-f]\{64\}/{/sha256: $obs_sha/!s/sha256: [0-9a-f]\{64\}/sha256: $goal_sha/}" \
  examples/models/gnm_sim.yaml > "$seeds/model_bundle/gnm_sim.yaml"
# A small real map database, when the gnm binary is built.
gnm="${GNM_BINARY:-build/cli/gnm}"
if [ -x "$gnm" ]; then
  python3 - "$probe/topomap" <<'PY'
import os, sys, zlib, struct
d = sys.argv[1]
os.makedirs(d)
def png(w, h, shade):
    raw = b"".join(b"\0" + bytes([shade, 255 - shade, 90]) * w for _ in range(h))
    chunk = lambda t, b: struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
for i in range(4):
    open(os.path.join(d, "%d.png" % i), "wb").write(png(8, 6, 40 * i))
PY
  "$gnm" -q map import --topomap "$probe/topomap" --out "$probe/map" >/dev/null
  "$gnm" -q map edit "$probe/map" -c "name 1 door; tag 2 narrow; save" >/dev/null || true
  cp "$probe/map/graph.sqlite" "$seeds/map_database/graph.sqlite"
fi

status=0
for t in $targets; do
  corpus="$out/corpus/$t"
  mkdir -p "$corpus"
  log="$out/$t.log"
  if "$out/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$out/crashes/$t-" "$corpus" "$seeds/$t" \
      >"$log" 2>&1; then
    runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
    echo "fuzz: $t: $runs executions in ${seconds} s, 0 crashes (corpus $(ls "$corpus" | wc -l) inputs)"
  else
    echo "fuzz: $t: FAILED (input in $out/crashes/, log $log):"
    grep -m 20 -E 'ERROR|SUMMARY|==[0-9]+==|#[0-9]+ 0x' "$log" || tail -20 "$log"
    status=1
  fi
done
exit $status
