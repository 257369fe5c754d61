"""Two-process CPU training through accelerate (gloo), launched by ``torch.distributed.run``.

Usage: python -m torch.distributed.run --nproc_per_node 2 ddp_smoke.py DEMOS ROLLOUTS OUT STEPS
Rank 0 prints the summary as one JSON line, plus the draws each rank made (to check the shards).
"""

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import torch.distributed as dist  # noqa: E402
from act_helpers import build_act, load_chunks, pools  # noqa: E402

from policy import sampler as sampler_module  # noqa: E402
from policy.trainer import TrainSettings, train  # noqa: E402


def main() -> None:
    demos, rollouts, out, steps = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3]), int(sys.argv[4])
    chunks = load_chunks(demos, rollouts)
    draws: list = []
    original = sampler_module.StratifiedSampler.take_arrays  # the trainer draws a batch at a time

    def recording_take(self, n):
        pool, index = original(self, n)
        draws.extend([self.pools[int(p)], int(i)] for p, i in zip(pool, index, strict=True))
        return pool, index

    sampler_module.StratifiedSampler.take_arrays = recording_take
    settings = TrainSettings(steps=steps, batch_size=4, save_every=1, progress=False)
    summary = train(out, build_act(chunks), pools(), chunks, settings)
    gathered = [None] * dist.get_world_size()
    dist.all_gather_object(gathered, draws)
    if dist.get_rank() == 0:
        print(json.dumps({"summary": summary, "draws": gathered}))


if __name__ == "__main__":
    main()
