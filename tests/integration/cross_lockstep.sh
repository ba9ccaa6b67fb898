#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Cross builds (ctest -L integration in build/board-aarch64): the board's vsa_firmware, run through
# the emulator, against the host's vsa_sim_plant in lockstep over udpm, in a private network
# namespace (nothing leaves the host). Passes when the firmware runs its cycles to the end with no
# fault; exit 77 (skipped) where no network namespace can be made (not root).
#   cross_lockstep.sh PLANT ACTUATOR.yaml SIM.yaml CYCLES -- EMULATOR... FIRMWARE
set -eu
plant=$1 config=$2 sim_config=$3 cycles=$4
shift 4
[ "$1" = -- ] && shift
if [ -z "${VSA_IN_NETNS:-}" ]; then
  unshare -n true 2>/dev/null || { echo "cross_lockstep: no private network namespace (needs root): skipped"; exit 77; }
  VSA_IN_NETNS=1 exec unshare -n sh "$0" "$plant" "$config" "$sim_config" "$cycles" -- "$@"
fi
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo
log=$(mktemp -d)
trap 'kill "$plant_pid" 2>/dev/null || true; rm -rf "$log"' EXIT
# No operator here to zero the encoders: the plant's read true (a zero-less deflection would latch
# its limit at the first cycle); its screw stays incremental, so the firmware homes at start.
sed 's/^\(  encoder_offset_seed:\) *[0-9]*/\1 0/' "$sim_config" >"$log/sim.yaml"
grep -q '^  encoder_offset_seed: 0' "$log/sim.yaml" || { echo "cross_lockstep: no sensors.encoder_offset_seed in $sim_config"; exit 1; }
"$plant" --config "$config" --sim-config "$log/sim.yaml" --clock lockstep >"$log/plant" 2>&1 &
plant_pid=$!
# The firmware waits for the plant (--start-timeout) and gives each lockstep answer 2 s: the
# emulator is slow, and a loaded machine slower; the test asserts what happened, not how fast.
# No mlockall: under qemu-user it locks the emulator's own translation buffers (800 MB here), not
# the board's memory, which a runner with a memory limit may refuse or kill for.
rc=0
"$@" --config "$config" --lockstep --cycles "$cycles" --lockstep-timeout 2 --start-timeout 30 --no-mlockall \
  >"$log/firmware" 2>&1 || rc=$?
cat "$log/firmware"
fail() { echo "cross_lockstep: FAIL: $1; the plant said:"; cat "$log/plant"; exit 1; }
killed=""
[ "$rc" -le 128 ] || killed=" (killed by signal $((rc - 128)))"
[ "$rc" = 0 ] || fail "the firmware exited with $rc$killed"
grep -q "stopped after $cycles cycles" "$log/firmware" || fail "not $cycles cycles"
grep -q "faults 0x0" "$log/firmware" || fail "the firmware ended with a fault"
echo "cross_lockstep: $cycles lockstep cycles of the board's firmware against the host's plant over LCM, no fault"
