"""Evaluation of the stages against simulator ground truth (``omnimanip eval ...``)."""
