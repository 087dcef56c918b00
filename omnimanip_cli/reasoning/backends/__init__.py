"""Reasoner backends; importing a module registers it under ``register("reasoner", name)``."""
