"""Interaction primitives and constraints (paper 3.2): geometric candidates, the reasoner's choices, K_i per stage."""
