#!/usr/bin/env bash
# Train small, induce rules, guide large: SR-DQN on DoorKey-5x5 with one key (100k steps),
# a trace of its greedy network on 200 layouts, rules induced from it with DoorKey's bias,
# then a sweep of SR-DQN with those rules against SR-DQN with the paper's rules and DQN on
# 8x8 with 2 and 4 keys and 16x16 with 1 key, 5 seeds (the experiment file is written into
# OUT, beside the rules it reads).
# Usage: tools/induce_doorkey.sh [OUT]   (default runs/induce_doorkey)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
out=${1:-runs/induce_doorkey}
bin=${SRDQN:-target/release/srdqn}
[ -x "$bin" ] || cargo build --release -p srdqn
mkdir -p "$out"
"$bin" train --config configs/doorkey5_dqn.toml --out "$out/teacher" \
  --set budget.total_timesteps=100000 --set eval.eval_freq=20000 \
  --set advisor.mode=both --set advisor.rho=0.8 --force
"$bin" eval --checkpoint "$out/teacher" --episodes 200 --seed 1000 --quiet --trace "$out/doorkey5.jsonl"
"$bin" induce "$out/doorkey5.jsonl" --bias rules/doorkey/bias.toml --out "$out/induced.lp"
cat >"$out/transfer.toml" <<TOML
# Rules induced on DoorKey-5x5 with one key against the paper's rules and DQN, 5 seeds.
base = "$root/configs/paper/doorkey.toml"
seeds = 5
strict = true

[variants.dqn]

[variants.srdqn_paper_rules]
"advisor.mode" = "both"
"advisor.rho" = 0.8

[variants.srdqn_induced_rules]
"advisor.mode" = "both"
"advisor.rho" = 0.8
"advisor.policy" = "induced.lp"

[axes.setting]
"8x8_2keys" = { "env.size" = 8, "env.keys" = 2, "budget.total_timesteps" = 5000000, "eval.eval_freq" = 500000 }
"8x8_4keys" = { "env.size" = 8, "env.keys" = 4, "budget.total_timesteps" = 5000000, "eval.eval_freq" = 500000 }
"16x16_1key" = { "env.size" = 16, "env.keys" = 1, "budget.total_timesteps" = 10000000, "eval.eval_freq" = 1000000 }
TOML
"$bin" sweep "$out/transfer.toml" --out "$out/transfer"
"$bin" summary "$out/transfer"
