#!/usr/bin/env bash
# Learning parity: DoorKey-5x5 with SB3's defaults, 200k steps, 5 seeds, SB3 2.9.2
# and srdqn; then srdqn alone on OfficeWorld DeliverCoffee with SB3 defaults, 250k steps, 5 seeds.
# Greedy evaluations every 20k steps (50 episodes). Results under runs/parity/.
# Usage: bench/parity_sb3.sh [SEEDS]   (about 25 minutes on one core for 5 seeds)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-5}
out=runs/parity
mkdir -p "$out"
bench/sb3_setup.sh >/dev/null
cargo build -q --release -p srdqn
for seed in $(seq 0 $((seeds - 1))); do
  ./target/release/srdqn train --config configs/parity_doorkey5_sb3.toml --seed "$seed" \
    --out "$out/srdqn-doorkey5-seed$seed" --force --quiet >/dev/null
  ./target/release/srdqn train --config configs/officeworld_coffee_dqn_sb3.toml --seed "$seed" \
    --out "$out/srdqn-office-seed$seed" --force --quiet >/dev/null
  OMP_NUM_THREADS=1 bench/.venv-sb3/bin/python bench/sb3_dqn.py --size 5 --steps 200000 \
    --seed "$seed" --gamma 0.99 --learning-starts 100 --buffer-size 1000000 --target-update 10000 \
    --eval-freq 20000 --eval-episodes 50 --out "$out/sb3-doorkey5-seed$seed.csv" >/dev/null
  echo "seed $seed done"
done
python3 bench/parity_report.py "$out" "$seeds"
