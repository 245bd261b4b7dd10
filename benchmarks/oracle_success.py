"""Success rate of the scripted oracle on each task (docs/ENVIRONMENTS.md).

    python benchmarks/oracle_success.py --episodes 200 --seed 11
"""

import argparse

from torchrl_demoaug.oracles import run_oracle
from torchrl_demoaug.tasks import TASKS

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("--episodes", type=int, default=200)
parser.add_argument("--seed", type=int, default=11)
args = parser.parse_args()
print(f"| task | oracle success ({args.episodes} episodes, seed {args.seed}) |\n|---|---|")
for task in TASKS:
    print(f"| {task} | {run_oracle(task, args.episodes, seed=args.seed):.3f} |")
