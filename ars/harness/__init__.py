"""The ARS harness: timeline, evidence, progress state and the checks of the agentic workflow.

Pure (no I/O, no network, no torch): may import ``ars.common`` and the pure parts of ``ars.data``
(``Trajectory`` for frame counts and instructions); the agents in ``ars.agent`` drive it.
"""
