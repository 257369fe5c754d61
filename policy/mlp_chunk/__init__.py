"""A small MLP action-chunk policy in LeRobot's three-file layout (configuration / modeling / processor).

Robot state and environment state in, a chunk of H actions out; trained with a masked regression loss.
It exists for CPU-sized experiments (the curation benchmark, the demo): it trains at over a hundred steps per
second on two cores, where ACT-small manages about 28. Importing this package registers the policy type
``mlp_chunk`` with LeRobot, so ``lerobot.policies.factory.get_policy_class("mlp_chunk")`` and
``PreTrainedPolicy.from_pretrained`` load its checkpoints like any LeRobot policy.
"""

from policy.mlp_chunk.configuration_mlp_chunk import MLPChunkConfig

__all__ = ["MLPChunkConfig"]
