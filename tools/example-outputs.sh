#!/usr/bin/env bash
# Writes everything the bundled examples produce into one folder, so that two builds can be
# compared byte for byte: `tools/example-outputs.sh build /tmp/before`, change the code, rebuild,
# `tools/example-outputs.sh build /tmp/after`, then `diff -r /tmp/before /tmp/after`.
set -uo pipefail
build=$(cd "${1:?usage: example-outputs.sh BUILD_DIR OUT_DIR}" && pwd)
out=${2:?usage: example-outputs.sh BUILD_DIR OUT_DIR}
root=$(cd "$(dirname "$0")/.." && pwd)
exmo="$build/exmo"
rm -rf "$out" && mkdir -p "$out" && out=$(cd "$out" && pwd)

# Every command runs in OUT_DIR and writes its files there, beside its stdout, stderr and exit
# code, so that the paths it prints are the same in both runs.
run() {
  local name=$1
  shift
  (cd "$out" && "$@" >"$name.stdout" 2>"$name.stderr"; echo $? >"$name.rc")
}

cd "$root"
for program in "$root"/examples/*.yaml "$root"/examples/urdf/cpc-line.yaml "$root"/examples/urdf/ptp2-joints.yaml; do
  name=$(basename "$program" .yaml)
  [ "$name" = excavator ] && continue
  run "plan-$name" "$exmo" plan "$program" --out "plan-$name"
  run "plan-$name-json" "$exmo" plan "$program" --out "plan-$name-json" --json
  run "plan-$name-ros" "$exmo" plan "$program" --out "plan-$name-ros" --format ros
  run "plan-$name-trajectory-json" "$exmo" plan "$program" --out "plan-$name-tj" --format json
  run "simulate-$name" "$exmo" simulate "$program" --out "simulate-$name"
  run "simulate-$name-pi" "$exmo" simulate "$program" --out "simulate-$name-pi" --controller pi
done
run fk "$exmo" fk --machine exact --cylinders 1.2,1.2,1.2 --json
run fk-joints "$exmo" fk --machine exact --joints 0.5,-1.5,-1.0 --json
run ik "$exmo" ik --machine exact --tip "2207.879 mm,127.090 mm" --bucket-angle -2.340554838
run ik-unreachable "$exmo" ik --machine exact --tip 9,9 --bucket-angle 0
run machine-list "$exmo" machine list
for preset in "$root"/machines/*.yaml; do
  run "machine-$(basename "$preset" .yaml)" "$exmo" machine show "$(basename "$preset" .yaml)" --json
done
run import-urdf "$exmo" machine import-urdf "$root"/examples/urdf/excavator.urdf
run teach-dig "$exmo" teach --machine exact --dig-cycle --out "teach-dig"
for example in "$build"/examples/cpp/exmo_example_*; do
  run "$(basename "$example")" "$example" "$root"/examples/urdf/excavator.urdf
done
echo "example outputs in $out: $(find "$out" -type f | wc -l) files"
