#!/usr/bin/env bash
# Learning parity in a regime where DQN learns: DoorKey-5x5, the paper's five actions, the SR-DQN
# authors' lab settings (gamma 0.95, learning_starts 1000; SB3 defaults otherwise: buffer 1M,
# target update 10k, exploration 0.1 -> 0.05), 200k steps, 5 seeds, SB3 2.9.2 and srdqn; then
# srdqn DQN on OfficeWorld DeliverCoffee (tuned settings and SB3's defaults), 5 seeds.
# srdqn's side is two sweeps (experiments/parity_doorkey5_lab.toml, experiments/officeworld_coffee.toml).
# Usage: bench/parity_lab.sh [SEEDS]   (about 40 minutes on one core for 5 seeds)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-5}
out=runs/parity_lab
mkdir -p "$out"
bench/sb3_setup.sh >/dev/null
cargo build -q --release -p srdqn
./target/release/srdqn sweep experiments/parity_doorkey5_lab.toml --quiet
./target/release/srdqn sweep experiments/officeworld_coffee.toml --quiet
for seed in $(seq 0 $((seeds - 1))); do
  OMP_NUM_THREADS=1 bench/.venv-sb3/bin/python bench/sb3_dqn.py --size 5 --steps 200000 \
    --seed "$seed" --gamma 0.95 --learning-starts 1000 --buffer-size 1000000 --target-update 10000 \
    --actions paper --eval-freq 20000 --eval-episodes 50 --out "$out/sb3-doorkey5-seed$seed.csv" >/dev/null
  echo "SB3 seed $seed done"
done
python3 bench/parity_report.py "$out" "$seeds"
./target/release/srdqn summary "$out/officeworld"
