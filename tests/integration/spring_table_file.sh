#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The spring table as data (docs/design.md, The spring table as data; ctest -L integration): a
# config with other leaves (thickness 1.05 mm instead of the compiled-in table's 1 mm), which the
# firmware refuses on its own, runs in lockstep against the plant with a table file made from it
# (vsa_table_gen --table-out, vsa_firmware --spring-table), to the end and with no fault; and a
# table file that is damaged, cut short or made for another config stops the firmware before
# anything runs, with exit status 2 and the reason. Over udpm in a private network namespace
# (nothing leaves the host); exit 77 (skipped) where no namespace can be made (not root).
#   spring_table_file.sh TABLE_GEN PLANT FIRMWARE ACTUATOR.yaml SIM.yaml CYCLES
set -eu
gen=$1 plant=$2 firmware=$3 config=$4 sim_config=$5 cycles=$6
if [ -z "${VSA_IN_NETNS:-}" ]; then
  unshare -n true 2>/dev/null || { echo "spring_table_file: no private network namespace (needs root): skipped"; exit 77; }
  VSA_IN_NETNS=1 exec unshare -n sh "$0" "$@"
fi
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo
dir=$(mktemp -d)
plant_pid=
trap '[ -n "$plant_pid" ] && kill "$plant_pid" 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "spring_table_file: FAIL: $1"; exit 1; }

# Thicker leaves: another spring section, so another SpringParamsHash than the compiled-in table's.
sed 's/^\(  thickness_m:\) *0\.001\b.*/\1 0.00105/' "$config" >"$dir/thick.yaml"
grep -q '^  thickness_m: 0.00105$' "$dir/thick.yaml" || fail "no spring.thickness_m: 0.001 in $config"
"$gen" --config "$dir/thick.yaml" --table-out "$dir/thick.bin" || fail "vsa_table_gen --table-out failed"
"$gen" --config "$config" --table-out "$dir/default.bin" || fail "vsa_table_gen --table-out failed"

# expect_refused NAME TEXT ARGS...: the firmware exits 2 before the loop, saying TEXT.
expect_refused() {
  name=$1 text=$2
  shift 2
  rc=0
  "$firmware" "$@" --cycles 10 >"$dir/out" 2>&1 || rc=$?
  [ "$rc" = 2 ] || { cat "$dir/out"; fail "$name: exit status $rc, expected 2"; }
  grep -qF -- "$text" "$dir/out" || { cat "$dir/out"; fail "$name: no '$text' in the firmware's message"; }
  ! grep -q "stopped after" "$dir/out" || fail "$name: the loop ran"
  echo "spring_table_file: $name: refused: $(grep -F -- "$text" "$dir/out" | head -n 1)"
}
# Before: the compiled-in table refuses the config with other leaves.
expect_refused "no table file" "differ from the firmware's table" --config "$dir/thick.yaml"
# A damaged file: one byte of the table flipped (the checksum catches it).
{ head -c 4000 "$dir/thick.bin"; printf 'Z'; tail -c +4002 "$dir/thick.bin"; } >"$dir/damaged.bin"
[ "$(wc -c <"$dir/damaged.bin")" = "$(wc -c <"$dir/thick.bin")" ] || fail "the damaged copy has another size"
expect_refused "damaged table" "spring table $dir/damaged.bin: its checksum does not match its contents" \
  --config "$dir/thick.yaml" --spring-table "$dir/damaged.bin"
head -c 3000 "$dir/thick.bin" >"$dir/short.bin"
expect_refused "truncated table" "spring table $dir/short.bin: truncated: 3000 bytes" \
  --config "$dir/thick.yaml" --spring-table "$dir/short.bin"
expect_refused "another config's table" "first difference: spring.thickness_m" \
  --config "$dir/thick.yaml" --spring-table "$dir/default.bin"
expect_refused "missing table" "spring table $dir/absent.bin: cannot read it" \
  --config "$dir/thick.yaml" --spring-table "$dir/absent.bin"
# --spring-table-if-present: an absent file means the compiled-in table, still held to the config.
expect_refused "absent, if present" "differ from the firmware's table" \
  --config "$dir/thick.yaml" --spring-table-if-present "$dir/absent.bin"
expect_refused "damaged, if present" "its checksum does not match" \
  --config "$dir/thick.yaml" --spring-table-if-present "$dir/damaged.bin"

# After: the table file runs the config, in lockstep against a plant with the same leaves.
# No operator here to zero the encoders: the plant's read true; its screw stays incremental, so
# the firmware homes at start (as cross_lockstep.sh).
sed 's/^\(  encoder_offset_seed:\) *[0-9]*/\1 0/' "$sim_config" >"$dir/sim.yaml"
grep -q '^  encoder_offset_seed: 0' "$dir/sim.yaml" || fail "no sensors.encoder_offset_seed in $sim_config"
"$plant" --config "$dir/thick.yaml" --sim-config "$dir/sim.yaml" --clock lockstep >"$dir/plant" 2>&1 &
plant_pid=$!
rc=0
"$firmware" --config "$dir/thick.yaml" --spring-table "$dir/thick.bin" --lockstep --cycles "$cycles" \
  --start-timeout 30 >"$dir/firmware" 2>&1 || rc=$?
cat "$dir/firmware"
[ "$rc" = 0 ] || { cat "$dir/plant"; fail "the firmware with the table file exited with $rc"; }
grep -qF "spring table file $dir/thick.bin (nominal, from thick.yaml" "$dir/firmware" || fail "the firmware did not say it runs the file"
grep -q "stopped after $cycles cycles" "$dir/firmware" || fail "not $cycles cycles"
grep -q "faults 0x0" "$dir/firmware" || { cat "$dir/plant"; fail "the firmware ended with a fault"; }
echo "spring_table_file: thickness 1.05 mm: $cycles lockstep cycles with its table file against the plant, no fault"
