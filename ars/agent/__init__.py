"""The ARS agents (``sec:ars``): a proposal subagent and a verifying primary agent that inspect the video
through tools and write per-frame progress.

- :mod:`ars.agent.session`: one trajectory's session over the harness (``open_session``): tools,
  stages, the state both agents share.
- :mod:`ars.agent.loop`: the tool-calling loop against a VLM client (``run_session``), usage per agent.
- :mod:`ars.agent.prompts`: the agents' system and stage prompts.
- :mod:`ars.agent.media_retention`: which images stay in context and which become stubs.
- :mod:`ars.agent.references`: reference files (text, image, clip; positive or negative).

May import ``ars.common``, ``ars.data``, ``ars.harness`` and ``ars.vlm`` (message builders; the client is
passed in).
"""
