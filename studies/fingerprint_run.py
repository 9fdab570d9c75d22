"""One line for a finished run directory (or population): each member's final evaluation and a digest of the
trained weights (the loss's and the weight average's), independent of the state dicts' key names and of which of
the two holds a tensor (each tensor's bytes hashed, the hashes sorted)."""

import hashlib
import sys
from pathlib import Path

import torch

from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.run_result import RunResult

run = Path(sys.argv[1])
members = sorted(run.glob("member_*")) or [run]
fields = ("return", "eta", "energy", "processed", "updates", "online_return")
parts = []
for member in members:
    result = RunResult.read(member / "eval.json")
    values = {**result.metrics, "updates": result.updates}
    parts.append(" ".join(f"{k}={values[k]!r}" for k in fields if k in values))
agent_state = read_checkpoint(run / "checkpoint.pt")["agent_state"]
weights = [v for part in ("loss", "policy_average") for v in agent_state.get(part, {}).values()]
digests = sorted(hashlib.sha256(v.detach().contiguous().numpy().tobytes()).hexdigest()
                 for v in weights if isinstance(v, torch.Tensor))
parts.append("weights=" + hashlib.sha256("".join(digests).encode()).hexdigest()[:16])
print(" | ".join(parts))
