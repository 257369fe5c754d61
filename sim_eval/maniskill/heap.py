"""Keep ManiSkill's per-rebuild garbage collection cheap in long-running simulation processes.

Every ``reset(options={"reconfigure": True})`` ends ManiSkill's ``_clear`` with a full ``gc.collect()``,
which walks every object of the process: with torch and LeRobot imported that is ~580 K objects and
~250 ms per episode, more than the episode's physics. ``freeze_set_up_heap`` moves the objects alive once
a process is set up (its imports, the scene, the policy) into the collector's permanent generation
(``gc.freeze``), so each later collect walks only what was made since: the rebuilt scenes it must free.
What it frees, and so every simulated episode, is unchanged; the one scene alive at the freeze is kept
for the life of the process.
"""

from __future__ import annotations

import gc

_frozen = False


def freeze_set_up_heap() -> bool:
    """Collect once, then freeze the heap; only the first call in a process does anything (returns
    whether this call froze)."""
    global _frozen
    if _frozen:
        return False
    gc.collect()
    gc.freeze()
    _frozen = True
    return True
