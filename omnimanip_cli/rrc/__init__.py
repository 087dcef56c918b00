"""Resample, Render, Check (paper 3.3, Algorithm 1): closed-loop planning over a stage's constraint list."""
