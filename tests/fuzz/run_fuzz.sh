#!/usr/bin/env bash
# Build and run one libFuzzer target (issue 9): tests/fuzz/run_fuzz.sh TARGET RUNS [BUILD_DIR]
#   TARGET: scene | mesh | mesh_check | cli.  The readers' sources are compiled with clang and
#   -fsanitize=fuzzer,address,undefined (coverage-guided, every error a crash).
#   Two modes:
#   - RUNS inputs from seed 1 (the test suite's mode): the seed corpus tests/fuzz/corpus_TARGET/
#     and an empty working corpus, so a fast and a loaded machine try the same number of
#     inputs from the same start (a time limit made the work depend on the machine: issue
#     36's CI run found a toml++ path the earlier runs had not). The runs are not bit for
#     bit the same: the coverage of one input differs slightly between runs (two runs of
#     3000 inputs part at the 1725th), so the inputs tried after that differ too.
#   - CAPSULE_FUZZ_SECONDS=S: an exploration of S seconds from a random seed (CAPSULE_FUZZ_SEED
#     to fix it), whose working corpus BUILD_DIR/fuzz/corpus_TARGET/ grows over runs. Copy a
#     finding's reproducer into tests/fuzz/corpus_TARGET/ once it is fixed.
#   Exit 0 if no crash, leak, timeout or finding; otherwise the reproducer is in
#   BUILD_DIR/fuzz/ (crash-*, timeout-*) and the exit is 1.
set -euo pipefail
target=$1
runs=$2
seconds=${CAPSULE_FUZZ_SECONDS:-}
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
mkdir -p "${3:-$src/build}"
build=$(cd "${3:-$src/build}" && pwd)
out=$build/fuzz
mkdir -p "$out/corpus_$target"
CXX=${CLANGXX:-clang++}
if ! command -v "$CXX" >/dev/null; then
  echo "run_fuzz: $CXX not found (scripts/install-deps.sh installs clang)" >&2
  exit 1
fi
# toml++ is compiled in (header-only, instrumented) with NDEBUG as in Debian's shared
# library that capsule links: its debug assertions are not what users run.
flags=(-std=c++20 -O1 -g -DNDEBUG -fsanitize=fuzzer,address,undefined
       -fno-sanitize-recover=undefined -I"$src/src" -I/usr/include/gmsh)
case $target in
  scene) # the scene's key table reads the flow and scheme names from their registries
         sources=("$here/fuzz_scene.cpp" "$src/src/io/scene.cpp" "$src/src/io/key_table.cpp"
                  "$src/src/io/toml_reader.cpp" "$src"/src/flow/*.cpp "$src"/src/time/*.cpp
                  "$src/src/numerics/gmres.cpp" "$src/src/io/law_file.cpp")
         flags+=(-I/usr/include/eigen3)
         libs=(-ltomlplusplus -lfmt) ;;
  mesh)  sources=("$here/fuzz_mesh.cpp" "$src/src/mesh/surface_mesh.cpp" "$src/src/mesh/sphere_mesh.cpp"
                  "$src/src/mesh/gmsh_mesh.cpp" "$src/src/mesh/mesh_source.cpp")
         libs=(-lgmsh -lfmt) ;;
  mesh_check) sources=("$here/fuzz_mesh_check.cpp" "$src/src/mesh/surface_mesh.cpp")
         libs=(-lfmt) ;;
  cli)   # capsule characterize / wrinkles / motion arguments (issue 20), through analysis_commands
         sources=("$here/fuzz_cli.cpp" "$src/src/analysis/analysis_commands.cpp"
                  "$src/src/analysis/characterize.cpp" "$src/src/analysis/wrinkles_report.cpp"
                  "$src/src/analysis/wrinkles.cpp" "$src/src/analysis/motion.cpp"
                  "$src/src/analysis/motion_report.cpp" "$src/src/analysis/run_files.cpp"
                  "$src/src/io/field_reader.cpp" "$src/src/io/output.cpp"
                  "$src/src/mesh/surface_mesh.cpp" "$src/src/mesh/sphere_mesh.cpp"
                  "$src/src/mesh/gmsh_mesh.cpp" "$src/src/mesh/mesh_source.cpp"
                  "$src/src/geometry/plane_section.cpp")
         flags+=(-I"$build/generated" -I/usr/include/hdf5/openmpi -I/usr/lib/x86_64-linux-gnu/openmpi/include
                 -I/usr/include/eigen3)
         libs=(-lgmsh -lfmt -L/usr/lib/x86_64-linux-gnu/hdf5/openmpi -lhdf5 -lmpi)
         if [ ! -f "$out/fixture_run/summary.json" ]; then
           # The finished run that `wrinkles` inputs read (written by the capsule binary).
           "$build/capsule" run "$src/demos/shear_membrane/scene.toml" --no-progress \
             --set capsule.mesh='"icosphere:80"' --set time.t_end=0.6 \
             --set output.fields_interval=0.2 --out "$out/fixture_run" >/dev/null
         fi ;;
  *) echo "run_fuzz: unknown target '$target' (scene | mesh | mesh_check | cli)" >&2; exit 1 ;;
esac
bin=$out/fuzz_$target
# Each source compiled to its own object (CAPSULE_FUZZ_JOBS at a time, default 2), shared
# by the targets that use it (objects are written under a temporary name and renamed, so
# two targets building at once only repeat work), then linked: an object is rebuilt when
# its source or any header of src/ is newer.
jobs=${CAPSULE_FUZZ_JOBS:-2}
mkdir -p "$out/obj"
headers=("$src"/src/*/*.h)
[ -d "$build/generated" ] && headers+=("$build"/generated/*.h)
objects=()
stale_sources=()
for f in "${sources[@]}"; do
  o="$out/obj/$(echo "${f#$src/}" | tr '/' '_').o"
  objects+=("$o")
  stale=0
  if [ ! -f "$o" ] || [ "$f" -nt "$o" ]; then
    stale=1
  else
    for h in "${headers[@]}"; do
      if [ "$h" -nt "$o" ]; then stale=1; break; fi
    done
  fi
  [ "$stale" = 1 ] && stale_sources+=("$f")
done
if [ ${#stale_sources[@]} -gt 0 ]; then
  echo "run_fuzz: compiling ${#stale_sources[@]} source(s) for $bin ($jobs at a time)"
  export CXX src out
  printf '%s\0' "${stale_sources[@]}" | xargs -0 -P "$jobs" -I{} bash -c '
    f="$1"; shift
    o="$out/obj/$(echo "${f#$src/}" | tr "/" "_").o"
    "$CXX" "$@" -c "$f" -o "$o.tmp.$$" && mv -f "$o.tmp.$$" "$o"' _ {} "${flags[@]}"
fi
stale=1
if [ -x "$bin" ]; then
  stale=0
  for o in "${objects[@]}"; do
    [ "$o" -nt "$bin" ] && stale=1
  done
fi
if [ "$stale" = 1 ]; then
  echo "run_fuzz: linking $bin"
  "$CXX" "${flags[@]}" "${objects[@]}" "${libs[@]}" -o "$bin"
fi
cd "$out"
rm -f crash-* leak-* timeout-* oom-*
# gmsh (not instrumented) keeps global state: leaks inside it are not ours.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The fuzzer's own exit code counts (a finding, a leak, an out-of-memory): taken before
# its log is filtered.
set +e
if [ -n "$seconds" ]; then
  limit=(-max_total_time="$seconds" ${CAPSULE_FUZZ_SEED:+-seed=$CAPSULE_FUZZ_SEED})
  work="corpus_$target"
else
  limit=(-runs="$runs" -seed=1)
  work=$(mktemp -d "$out/corpus_${target}_run.XXXXXX") || exit 1
fi
CAPSULE_FUZZ_TMP=$(mktemp -d "${TMPDIR:-/tmp}/capsule_fuzz.XXXXXX") || exit 1
export CAPSULE_FUZZ_TMP
# A kill by ctest's timeout leaves no temporary directory behind.
trap 'rm -rf "$CAPSULE_FUZZ_TMP"; [ -n "$seconds" ] || rm -rf "$work"' EXIT
"$bin" "${limit[@]}" -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
  $( [ -f "$here/$target.dict" ] && echo "-dict=$here/$target.dict" ) "$work" "$here/corpus_$target" \
  > "fuzz_$target.log" 2>&1
status=$?
rm -rf "$CAPSULE_FUZZ_TMP"
[ -n "$seconds" ] || rm -rf "$work"
set -e
grep -E "^#[0-9]+ +(INITED|DONE)|stat::|ERROR|SUMMARY|fuzz_$target:|Test unit written" "fuzz_$target.log" || true
if ls crash-* leak-* timeout-* oom-* >/dev/null 2>&1; then
  echo "run_fuzz: $target: finding(s) written to $out: $(ls crash-* leak-* timeout-* oom-* 2>/dev/null)"
  exit 1
fi
exit "$status"
