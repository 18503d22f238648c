"""One DD-PPO worker for test_distributed.py: train, then save this rank's weights (started by torchrun)."""

import os
import sys

import torch

from rfsg.config import load_config
from rfsg.rl.trainer import Trainer

if __name__ == "__main__":
    out, *overrides = sys.argv[1:]
    trainer = Trainer(load_config(None, overrides))
    try:
        trainer.train()
        torch.save({"model": trainer.policy.state_dict(), "frames": trainer.counters["frames"]},
                   os.path.join(out, f"rank{os.environ['RANK']}.pt"))
    finally:
        trainer.close()
