"""Simulation: ManiSkill demo scenes and data generation (LIBERO evaluation comes later)."""
