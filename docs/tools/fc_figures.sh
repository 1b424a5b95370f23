#!/usr/bin/env bash
# Flash, RAM and loop costs of the flight controller's image (docs/PERFORMANCE.md,
# "The firmware on the MCU"): the f32 build that flies, beside the same firmware in
# f64 (software floating point on the Cortex-M4F) as the baseline, both flying the same
# seeded mission on QEMU's mps2-an386. Instruction counts under -icount shift=0 do not
# depend on the host or its load; the real-time factor does.
set -euo pipefail
cd "$(dirname "$0")/../.."
script=${1:-assets/scenarios/mission.txt}
out=${TMPDIR:-/tmp}/hexa_fc_figures
mkdir -p "$out"
cargo build -q -p hexa-fc --target thumbv7em-none-eabihf --profile fc
cargo build -q -p hexa-fc --target thumbv7em-none-eabihf --profile fc --features double \
    --target-dir target/fc-double
cargo build -q --release -p hexa-sim
f32=target/thumbv7em-none-eabihf/fc/hexa-fc
f64=target/fc-double/thumbv7em-none-eabihf/fc/hexa-fc
for image in "$f32" "$f64"; do
    echo "== $image"
    llvm-size -A "$image" | grep -E '^\.(vector_table|text|rodata|data|bss|uninit) '
    target/release/hexa-sim pil --camera model --seed 1 --script "$script" \
        --out "$out/pil.csv" --image "$image" 2>&1 | grep 'hexa-sim:'
done
echo "== hexa-fc-f405 (the STM32F405 board, f32)"
llvm-size -A target/thumbv7em-none-eabihf/fc/hexa-fc-f405 | grep -E '^\.(vector_table|text|rodata|data|bss|uninit) '
target/release/hexa-sim pil --board f405 --camera model --seed 1 --script "$script" \
    --out "$out/pil_f405.csv" 2>&1 | grep 'hexa-sim:'
echo "== native (host, f64)"
target/release/hexa-sim run --camera model --seed 1 --script "$script" --out "$out/native.csv" 2>&1 | grep 'hexa-sim:'
