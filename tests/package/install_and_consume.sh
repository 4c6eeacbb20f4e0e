#!/usr/bin/env bash
# CTest Package.InstallAndConsume (tests/CMakeLists.txt): graspvs as an installed C++ library.
# Installs BUILD_DIR into a fresh prefix, checks its layout, builds examples/predict against that
# prefix alone (find_package(graspvs), Ninja), trains a one-step checkpoint with the installed
# graspvs and checks that the example's rectangle is `graspvs predict --json`'s "rect".
#   install_and_consume.sh BUILD_DIR SOURCE_DIR [CMAKE]
# Any failure fails the test; the work folder is kept then, and removed on success.
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: $0 BUILD_DIR SOURCE_DIR [CMAKE]" >&2
  exit 2
fi
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
cmake=${3:-cmake}
sample=$src/datasets/cornell-sample
image=$sample/pcd0100r.png
work=$(mktemp -d "${TMPDIR:-/tmp}/graspvs-package.XXXXXX")
prefix=$work/prefix
fail() { echo "Package.InstallAndConsume: FAIL: $*" >&2; exit 1; }
trap 'rc=$?; if [[ $rc -ne 0 ]]; then echo "(work folder kept: $work)" >&2; fi' EXIT

[[ -f $image ]] || fail "no sample image $image (scripts/setup.sh links datasets/cornell-sample)"

echo "== cmake --install $build --prefix $prefix"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log" >&2; fail "cmake --install"; }

# The layout: the binary, both archives, the package files, the public headers without *_internal.h.
for f in bin/graspvs lib/cmake/graspvs/graspvsConfig.cmake lib/cmake/graspvs/graspvsConfigVersion.cmake \
         lib/cmake/graspvs/graspvsTargets.cmake include/graspvs/serve/grasp_predictor.h \
         include/graspvs/data/image_io.h include/graspvs/geometry/rectangle.h; do
  [[ -e $prefix/$f ]] || fail "$f is not installed"
done
ls "$prefix"/lib/libgraspvs_core.* "$prefix"/lib/libgraspvs_torch.* >/dev/null 2>&1 || fail "the libraries are not in lib/"
internal=$(find "$prefix/include" -name '*_internal.h')
[[ -z $internal ]] || fail "internal headers installed: $internal"
# Every header in lib/graspvs (but the internal ones) is there.
while IFS= read -r h; do
  [[ -f $prefix/include/$h ]] || fail "header $h is not installed"
done < <(cd "$src/lib" && find graspvs -name '*.h' ! -name '*_internal.h')
# The installed package must not point back into the source or the build tree.
if grep -rlF -e "$src/" -e "$build/" "$prefix/lib/cmake/graspvs"; then
  fail "the installed CMake files name the source or build tree"
fi

echo "== examples/predict against $prefix"
"$cmake" -S "$src/examples/predict" -B "$work/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log" >&2; fail "configuring examples/predict"; }
grep -q "graspvs_DIR:PATH=$prefix/lib/cmake/graspvs" "$work/example/CMakeCache.txt" ||
  fail "find_package(graspvs) did not find the installed package: $(grep graspvs_DIR "$work/example/CMakeCache.txt")"
nice "$cmake" --build "$work/example" -j 2 >"$work/build.log" 2>&1 || { cat "$work/build.log" >&2; fail "building examples/predict"; }
# The example compiles against the installed headers, not the source tree's.
if grep -qF -- "-I$src/lib" "$work/example/build.ninja"; then fail "the example is compiled with the source tree's headers"; fi

echo "== a one-step checkpoint (configs/grasp_quick.yaml, tiny) with the installed graspvs"
graspvs=$prefix/bin/graspvs
"$graspvs" --version | grep -qx "graspvs [0-9.]*" || fail "the installed graspvs --version: $("$graspvs" --version)"
"$graspvs" --threads 1 -q train --config "$src/configs/grasp_quick.yaml" --set data.root="$sample" \
  --set crop.out_size=64 --set crop.stride=200 --set train.batch_size=8 --set train.epochs=1 \
  --set train.max_steps=1 --out "$work/run" --json >"$work/train.json" 2>"$work/train.log" ||
  { cat "$work/train.log" >&2; fail "graspvs train"; }

echo "== predict: the example against graspvs predict --json"
# One thread in both: another thread count sums in another order (differences of 1e-4 degrees).
"$work/example/predict_example" "$work/run" "$image" 1 >"$work/example.json" 2>"$work/example.log" ||
  { cat "$work/example.log" >&2; fail "predict_example"; }
"$graspvs" --threads 1 -q predict --checkpoint "$work/run" --image "$image" --json >"$work/cli.json" 2>"$work/cli.log" ||
  { cat "$work/cli.log" >&2; fail "graspvs predict"; }
/usr/bin/python3 - "$work/example.json" "$work/cli.json" <<'PY' || fail "the example's rectangle is not graspvs predict's"
import json, sys
got = json.load(open(sys.argv[1]))
want = json.load(open(sys.argv[2]))["rect"]
print("example:", json.dumps(got))
print("predict:", json.dumps(want))
bad = [k for k in ("x", "y", "w", "h", "theta_deg") if abs(float(got[k]) - float(want[k])) > 1e-6]
if len(got.get("corners", [])) != 4:
    bad.append("corners")
if bad:
    sys.exit("differ in: " + ", ".join(bad))
PY
# A missing checkpoint: an error naming it and a non-zero exit, not a crash.
if "$work/example/predict_example" "$work/none" "$image" 2>"$work/missing.log"; then fail "predict_example on a missing checkpoint exited 0"; fi
grep -qF "$work/none" "$work/missing.log" || fail "predict_example's error does not name the checkpoint: $(cat "$work/missing.log")"

echo "Package.InstallAndConsume: OK"
rm -rf "$work"
